// seaic: small shared types.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>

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

/// The inverse of a rigid transform H = [R p; 0 1]: [Rᵀ −Rᵀp; 0 1]. noexcept.
inline Eigen::Matrix4d rigid_inverse(const Eigen::Matrix4d& H) noexcept {
  Eigen::Matrix4d inverse = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d R = H.topLeftCorner<3, 3>();
  inverse.topLeftCorner<3, 3>() = R.transpose();
  inverse.topRightCorner<3, 1>() = -R.transpose() * H.topRightCorner<3, 1>();
  return inverse;
}

/// True if the finite 4×4 H is a rigid transform: its rotation R orthonormal (max |RᵀR − I| < rotation_tolerance),
/// proper (|det R − 1| < rotation_tolerance), and its bottom row [0 0 0 1] to within bottom_tolerance (0: exactly).
/// Precondition: H is finite (the callers check it first). noexcept.
inline bool is_rigid_transform(const Eigen::Matrix4d& H, double rotation_tolerance, double bottom_tolerance) noexcept {
  const Eigen::Matrix3d R = H.topLeftCorner<3, 3>();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < rotation_tolerance &&
         std::abs(R.determinant() - 1.0) < rotation_tolerance &&
         (H.bottomRows<1>() - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <= bottom_tolerance;
}

}  // namespace seaic
