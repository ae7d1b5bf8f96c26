// Shared helpers of the C++ tests.
#pragma once

#include <Eigen/Core>
#include <random>

#include "seaic/robot_model.hpp"

namespace seaic_test {

inline seaic::RobotModel lwr4() {
  return seaic::RobotModel::from_urdf_file(SEAIC_LWR4_URDF, "lwr_base_link", "lwr_7_link");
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

}  // namespace seaic_test
