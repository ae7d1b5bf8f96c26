// seaic: small shared types.
#pragma once

#include <Eigen/Core>

namespace seaic {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Matrix3Xd = Eigen::Matrix<double, 3, Eigen::Dynamic>;
/// One flag per joint.
using VectorXb = Eigen::Array<bool, Eigen::Dynamic, 1>;

/// The skew-symmetric matrix x̃ of x, so that x̃ y = x × y.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) noexcept {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace seaic
