#include "seaic/spatial_spring.hpp"

#include <Eigen/Geometry>

namespace seaic {
namespace {

// 2 as(A) = A − Aᵀ, returned as the vector of that skew matrix: vee(2 as(A)).
Eigen::Vector3d vee_twice_as(const Eigen::Matrix3d& A) {
  return Eigen::Vector3d(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1));
}

}  // namespace

Eigen::Matrix3d SpatialSpring::co_stiffness(const Eigen::Matrix3d& K) noexcept {
  return 0.5 * K.trace() * Eigen::Matrix3d::Identity() - K;
}

SpatialSpring::SpatialSpring(const Eigen::Matrix3d& K_o, const Eigen::Matrix3d& K_t,
                             const Eigen::Matrix3d& K_c) noexcept
    : G_o_(co_stiffness(K_o)), G_t_(co_stiffness(K_t)), G_c_(co_stiffness(K_c)) {}

void SpatialSpring::evaluate(const Eigen::Matrix4d& H_tv, Vector6d& W, double& V) const noexcept {
  const Eigen::Matrix3d R = H_tv.topLeftCorner<3, 3>();
  const Eigen::Matrix3d P = skew(H_tv.topRightCorner<3, 1>());
  const Eigen::Matrix3d RtP = R.transpose() * P;  // Rᵀ p̃
  const Eigen::Matrix3d RtPR = RtP * R;           // Rᵀ p̃ R
  const Eigen::Matrix3d GtP = G_t_ * P;           // G_t p̃

  // (10): m̃ = −2as(G_o R) − as(G_t Rᵀ p̃ p̃ R) − 2as(G_c p̃ R)
  const Eigen::Vector3d m =
      -vee_twice_as(G_o_ * R) - 0.5 * vee_twice_as(G_t_ * RtP * P * R) - vee_twice_as(G_c_ * P * R);
  // (11): f̃ = −Rᵀ as(G_t p̃) R − as(G_t Rᵀ p̃ R) − 2as(G_c R); Rᵀ as(A) R = as(Rᵀ A R).
  const Eigen::Vector3d f =
      -0.5 * vee_twice_as(R.transpose() * GtP * R) - 0.5 * vee_twice_as(G_t_ * RtPR) - vee_twice_as(G_c_ * R);
  W.head<3>() = m;
  W.tail<3>() = f;

  // (17) corrected: V_t = −¼tr(p̃ G_t p̃) − ¼tr(p̃ R G_t Rᵀ p̃); V_o = tr(G_o) − tr(G_o R); V_c = tr(G_c Rᵀ p̃).
  const double V_t = -0.25 * (P * GtP).trace() - 0.25 * (P * R * G_t_ * RtP).trace();
  const double V_o = G_o_.trace() - (G_o_ * R).trace();
  const double V_c = (G_c_ * RtP).trace();
  V = V_t + V_o + V_c;
}

Vector6d SpatialSpring::wrench(const Eigen::Matrix4d& H_tv) const noexcept {
  Vector6d W;
  double V;
  evaluate(H_tv, W, V);
  return W;
}

double SpatialSpring::energy(const Eigen::Matrix4d& H_tv) const noexcept {
  Vector6d W;
  double V;
  evaluate(H_tv, W, V);
  return V;
}

}  // namespace seaic
