// seaic: the arm's reflected (effective) mass along a direction, m_u = 1 / (uᵀ J_v M⁻¹ J_vᵀ u) (Khatib's
// operational-space inertia; ISO/TS 15066's m_R uses it, safety/iso15066.hpp).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

namespace seaic {

/// m_u = 1 / (uᵀ J_v M⁻¹ J_vᵀ u) without allocating (a workspace for n joints). M: n×n symmetric positive
/// definite; J_v: the Jacobian's 3 linear rows at the point; u: a unit direction (not normalised here).
class ReflectedMass {
 public:
  /// @throws std::bad_alloc only.
  explicit ReflectedMass(int dof);
  /// kg; 0 when M is not positive definite or J_vᵀu = 0 (the arm cannot move along u: no mass to report).
  double along(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::Ref<const Eigen::MatrixXd>& J_v,
               const Eigen::Vector3d& u) noexcept;
  /// The same from L⁻¹ of M = L Lᵀ (SampledDamping::inverse_factor(): no second factorization; its strict upper
  /// triangle is not read), kg; 0 also when L⁻¹ is not n×n or J_v not 3×n.
  double along_factored(const Eigen::Ref<const Eigen::MatrixXd>& lower_inverse,
                        const Eigen::Ref<const Eigen::MatrixXd>& J_v, const Eigen::Vector3d& u) noexcept;

 private:
  double from_inverse(double inverse) const noexcept {
    return inverse > 0.0 && std::isfinite(inverse) ? 1.0 / inverse : 0.0;
  }
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd x_, y_;
};

}  // namespace seaic
