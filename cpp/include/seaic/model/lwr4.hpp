// seaic: the KUKA LWR 4+ of the paper's experiments, its figures in one place (C++ side; Python: seaic.robots).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace seaic {
namespace lwr4 {

constexpr const char* base_link = "lwr_base_link";
constexpr const char* tip_link = "lwr_7_link";  ///< the flange

/// Reflected rotor inertia of the drives, joints 1-7, kg·m² (Jubien, Gautier, Janot 2014, identified base
/// parameters: E1…A6 2.01, 1.92, 0.776, 0.391, 0.399; A1 and A2 are not separable there and are taken as 2.0).
inline Eigen::VectorXd drive_inertia() {
  Eigen::VectorXd a(7);
  a << 2.0, 2.0, 2.01, 1.92, 0.776, 0.391, 0.399;
  return a;
}

/// The well-conditioned "elbow-low" solution of the paper's reference (30) at y = 0, rad: the flange exactly on
/// the reference at t = 0 ([0, 101.29, 0, 81.86, 0, 70.57, 0] deg).
inline Eigen::VectorXd elbow_low() {
  Eigen::VectorXd q(7);
  q << 0, 101.29, 0, 81.86, 0, 70.57, 0;
  return q * (M_PI / 180.0);
}

/// The paper's reference (30): p = [−0.6, 0.3 sin(2πt/4), 0.6] m in the base frame, R = R_y(−90°).
inline Eigen::Matrix4d paper_reference(double t) {
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  H.topLeftCorner<3, 3>() << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  H.topRightCorner<3, 1>() << -0.6, 0.3 * std::sin(2.0 * M_PI * t / 4.0), 0.6;
  return H;
}

}  // namespace lwr4
}  // namespace seaic
