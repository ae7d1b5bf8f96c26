// Shared helpers of the C++ tests.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "seaic/model/lwr4.hpp"
#include "seaic/model/robot_model.hpp"

namespace seaic_test {

inline seaic::RobotModel lwr4() {
  return seaic::RobotModel::from_urdf_file(SEAIC_LWR4_URDF, "lwr_base_link", "lwr_7_link");
}

inline Eigen::VectorXd lwr4_drive_inertia() {
  return seaic::lwr4::drive_inertia();
}
inline Eigen::VectorXd elbow_low() {
  return seaic::lwr4::elbow_low();
}

/// A configuration drawn uniformly within the joint limits.
inline Eigen::VectorXd random_q(const seaic::RobotModel& m, std::mt19937& rng) {
  Eigen::VectorXd q(m.dof());
  for (int i = 0; i < m.dof(); ++i) {
    std::uniform_real_distribution<double> u(m.lower_limits()(i), m.upper_limits()(i));
    q(i) = u(rng);
  }
  return q;
}

/// A random serial chain base -> l1 -> ... -> ln of revolute joints (axes alternating z and y, small random
/// tilts), each link a solid box of 0.3-5 kg and 3-30 cm sides with its CoM and principal axes offset at
/// random: principal moments from about 5e-5 to 0.1 kg·m², the light distal links where sampled loops break.
inline std::string random_chain_urdf(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto log_uniform = [&](double a, double b) { return std::exp(std::log(a) + (std::log(b) - std::log(a)) * u(rng)); };
  std::ostringstream os;
  os.precision(17);
  os << "<robot name=\"chain\"><link name=\"base\"/>";
  for (int i = 1; i <= n; ++i) {
    const double m = log_uniform(0.3, 5.0), x = log_uniform(0.03, 0.3), y = log_uniform(0.03, 0.3),
                 z = log_uniform(0.03, 0.3);
    os << "<link name=\"l" << i << "\"><inertial><origin xyz=\"" << 0.05 * (u(rng) - 0.5) << " "
       << 0.05 * (u(rng) - 0.5) << " " << 0.1 * u(rng) << "\" rpy=\"" << u(rng) << " " << u(rng) << " " << u(rng)
       << "\"/><mass value=\"" << m << "\"/><inertia ixx=\"" << m / 12 * (y * y + z * z) << "\" iyy=\""
       << m / 12 * (x * x + z * z) << "\" izz=\"" << m / 12 * (x * x + y * y)
       << "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>";
    os << "<joint name=\"j" << i << "\" type=\"revolute\"><parent link=\""
       << (i == 1 ? "base" : "l" + std::to_string(i - 1)) << "\"/><child link=\"l" << i << "\"/><origin xyz=\"0 0 "
       << (i == 1 ? 0.1 : 0.05 + 0.3 * u(rng)) << "\" rpy=\"" << 0.2 * (u(rng) - 0.5) << " " << 0.2 * (u(rng) - 0.5)
       << " 0\"/><axis xyz=\"" << (i % 2 ? "0 0 1" : "0 1 0")
       << "\"/><limit lower=\"-3\" upper=\"3\" velocity=\"3\" effort=\"200\"/></joint>";
  }
  os << "</robot>";
  return os.str();
}

}  // namespace seaic_test
