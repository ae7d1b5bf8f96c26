#include "seaic/control/spatial_spring.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "seaic/checks.hpp"
#include "seaic/errors.hpp"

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

void SpatialSpring::validate(const Eigen::Matrix3d& K_o, const Eigen::Matrix3d& K_t, const Eigen::Matrix3d& K_c) {
  checks::positive_definite(K_t, "K_t");
  checks::positive_definite(K_o, "K_o");
  const double lmin = checks::min_eigenvalue(co_stiffness(K_o));
  if (lmin < -1e-12 * K_o.trace()) {
    std::ostringstream os;
    os << "co-stiffness G_o = tr(K_o)/2 I - K_o must be positive semidefinite (its eigenvalues must obey the "
          "triangle inequality); smallest eigenvalue of G_o is "
       << lmin;
    throw InvalidParameter("K_o", os.str());
  }
  checks::finite(K_c, "K_c");
  checks::symmetric(K_c, "K_c");
  Eigen::Matrix<double, 6, 6> K;
  K << K_o, K_c, K_c.transpose(), K_t;
  const double kmin = checks::min_eigenvalue(K);
  if (!(kmin > 0.0)) {
    std::ostringstream os;
    os << "too large: the stiffness [[K_o, K_c], [K_c^T, K_t]] must be positive definite (smallest eigenvalue " << kmin
       << ")";
    throw InvalidParameter("K_c", os.str());
  }
}

SpatialSpring::SpatialSpring(const Eigen::Matrix3d& K_o, const Eigen::Matrix3d& K_t, const Eigen::Matrix3d& K_c)
    : SpatialSpring((validate(K_o, K_t, K_c), Unchecked{}), K_o, K_t, K_c) {}

SpatialSpring SpatialSpring::prevalidated(const Eigen::Matrix3d& K_o, const Eigen::Matrix3d& K_t,
                                          const Eigen::Matrix3d& K_c) noexcept {
  return SpatialSpring(Unchecked{}, K_o, K_t, K_c);
}

SpatialSpring::Pose SpatialSpring::check_pose(const Eigen::Matrix4d& H) noexcept {
  if (!H.allFinite()) return Pose::nonfinite;
  const bool rigid = is_rigid_transform(H, 1e-6, 1e-9);
  return rigid ? Pose::ok : Pose::not_rigid;
}

bool SpatialSpring::at_rotational_saddle(const Eigen::Matrix4d& H_tv, double tolerance) const noexcept {
  const Eigen::Matrix3d R = H_tv.topLeftCorner<3, 3>();
  // The rotation angle from the trace (tr R = 1 + 2 cos θ): θ within `tolerance` of π, and no moment left.
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  if (!(std::acos(c) > M_PI - tolerance)) return false;
  const double scale = std::max(1.0, G_o_.cwiseAbs().maxCoeff());
  return vee_twice_as(G_o_ * R).norm() <= tolerance * scale;
}

SpatialSpring::SpatialSpring(Unchecked, const Eigen::Matrix3d& K_o, const Eigen::Matrix3d& K_t,
                             const Eigen::Matrix3d& K_c) noexcept
    : G_o_(co_stiffness(K_o)),
      G_t_(co_stiffness(K_t)),
      G_c_(co_stiffness(K_c)),
      K_t_(K_t),
      coupled_(!K_c.isZero(0.0)) {}

// The translational terms in closed form. For a symmetric G with K = tr(G) I − G (eq. 8 inverted):
//   2 as(G p̃) = G p̃ + p̃ G = (K p)~,   Rᵀ p̃ R = r̃ with r = Rᵀ p,   r̃ r̃ = r rᵀ − |r|² I,   2 as(a bᵀ) = (b × a)~,
// so in (10) 2 as(G_t r̃ r̃) = 2 as((G_t r) rᵀ) = (r × G_t r)~, in (11) Rᵀ 2as(G_t p̃) R = (Rᵀ K_t p)~ and
// 2 as(G_t r̃) = (K_t r)~, and in (17) tr(p̃ G_t p̃) = tr(G_t p̃ p̃) = pᵀ G_t p − |p|² tr(G_t) = −pᵀ K_t p (the
// same with r for the second term). Only G_o R, G_c R and G_c p̃ R are formed as products.
void SpatialSpring::evaluate(const Eigen::Matrix4d& H_tv, Vector6d& W, double& V) const noexcept {
  const Eigen::Matrix3d R = H_tv.topLeftCorner<3, 3>();
  const Eigen::Vector3d p = H_tv.topRightCorner<3, 1>();
  const Eigen::Vector3d r = R.transpose() * p;
  const Eigen::Matrix3d GoR = G_o_ * R;

  // (10): m̃ = −2as(G_o R) − as(G_t Rᵀ p̃ p̃ R) − 2as(G_c p̃ R)
  W.head<3>() = -vee_twice_as(GoR) - 0.5 * r.cross(G_t_ * r);
  // (11): f̃ = −Rᵀ as(G_t p̃) R − as(G_t Rᵀ p̃ R) − 2as(G_c R)
  W.tail<3>() = -0.5 * (R.transpose() * (K_t_ * p)) - 0.5 * (K_t_ * r);

  // (17) corrected: V_t = −¼tr(p̃ G_t p̃) − ¼tr(p̃ R G_t Rᵀ p̃); V_o = tr(G_o) − tr(G_o R); V_c = tr(G_c Rᵀ p̃).
  const double V_t = 0.25 * p.dot(K_t_ * p) + 0.25 * r.dot(K_t_ * r);
  const double V_o = G_o_.trace() - GoR.trace();
  double V_c = 0.0;
  if (coupled_) {  // the coupling terms (K_c = 0, the usual case: all three vanish)
    W.head<3>() -= vee_twice_as(G_c_ * skew(p) * R);
    W.tail<3>() -= vee_twice_as(G_c_ * R);
    V_c = (G_c_ * R.transpose() * skew(p)).trace();
  }
  V = V_t + V_o + V_c;
}

Vector6d SpatialSpring::wrench(const Eigen::Matrix4d& H_tv) const noexcept {
  if (check_pose(H_tv) != Pose::ok) return Vector6d::Zero();
  Vector6d W;
  double V;
  evaluate(H_tv, W, V);
  return W;
}

double SpatialSpring::energy(const Eigen::Matrix4d& H_tv) const noexcept {
  if (check_pose(H_tv) != Pose::ok) return std::numeric_limits<double>::quiet_NaN();
  Vector6d W;
  double V;
  evaluate(H_tv, W, V);
  return V;
}

}  // namespace seaic
