// seaic: the safety layer (paper §III, eqs. 2, 4, 19, 22, corrected), shared by the arm and 1-DOF controllers:
// the energy scale λ of the spring, the damping scale β, and the damping that a sampled loop can absorb.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "seaic/types.hpp"

namespace seaic {

/// λ of eq. (19), corrected: the factor on the spring (all three co-stiffness blocks, eq. 18) that keeps the
/// total energy at E_max.
///
///   λ = 1                                  if the limit is off or T_k + V_pi ≤ E_max
///   λ = clamp((E_max − T_k) / V_pi, 0, 1)  otherwise (V_pi ≤ 0 there: λ = 0, the spring is released)
///
/// @param kinetic_energy T_k, J; @param potential_energy V_pi, the spring energy at the initial stiffness, J.
double energy_scale(double kinetic_energy, double potential_energy, double E_max, bool on) noexcept;

/// Joint damping that a sampled-data (zero-order-hold) loop can absorb, and the damping scale β of eq. (22).
///
/// A damping torque −B q̇(k) held over one period Δt on an inertia M changes the velocity by
/// q̇ ← (I − Δt M⁻¹B) q̇. It removes kinetic energy only while every eigenvalue of Δt M⁻¹B is ≤ 2, and it does
/// so without reversing the motion only while they are ≤ 1; above 2 the "damping" pumps energy into the arm
/// (b·Δt/M ≈ 50 on the last joint of a 7-DOF arm with B = 50 N·m·s/rad at 1 kHz). With the Cholesky factor
/// M = L Lᵀ and the eigen-decomposition L⁻¹ B̄ L⁻ᵀ = V Λ Vᵀ (Λ = the modal damping rates of M⁻¹B̄, 1/s), the
/// damping applied for a scale β is
///
///   B_a(β) = L V Φ(β) Vᵀ Lᵀ,   Φ(β) = diag(min(β λ_i, bound / Δt)),
///
/// i.e. β B̄ with every mode whose rate would exceed bound/Δt held at that rate. So Δt·eig(M⁻¹ B_a) ≤ bound for
/// any SPD B̄, M and β; with bound ≤ 1 (the default) the held damping never reverses a motion. B_a = β B̄
/// exactly whenever no mode reaches the bound (checked first, cheaply, with a Gershgorin bound; the
/// eigen-decomposition is computed only when a mode may reach it). The power q̇ᵀ B_a(β) q̇ grows with β and
/// tends to (bound/Δt)·q̇ᵀ M q̇, the most a held damping torque can remove in one period.
///
/// Allocation-free and noexcept after construction; one workspace per controller.
class SampledDamping {
 public:
  /// @throws std::bad_alloc only.
  explicit SampledDamping(int n);

  /// Sets the requested damping B̄ (n×n, SPD), N·m·s/rad, kept for the steps that follow (with its Gershgorin
  /// bound: B̄ changes with the parameters, not from step to step). Zero until the first call.
  /// @return false if B is not n×n (B̄ is then left as it was).
  bool set_damping(const Eigen::Ref<const Eigen::MatrixXd>& B) noexcept;

  /// Prepares one step with the B̄ of set_damping().
  /// @param M joint inertia (n×n, symmetric positive definite; its lower triangle is read), kg·m²; @param qd joint
  /// velocities, rad/s; @param period Δt, s (> 0); @param bound largest Δt·eig(M⁻¹B_a) (> 0).
  /// @return false if M is not positive definite or a size is wrong (nothing else is then valid).
  bool prepare(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::Ref<const Eigen::VectorXd>& qd, double period,
               double bound) noexcept;
  /// set_damping(B), then prepare(M, qd, period, bound).
  bool prepare(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::VectorXd>& qd, double period, double bound) noexcept;

  /// q̇ᵀ B̄ q̇: the power the requested damping would remove at β = 1, W.
  double requested_power() const noexcept { return requested_power_; }
  /// q̇ᵀ B_a(β) q̇: the power the applied damping removes, W (≤ β · requested_power()).
  double power(double beta) noexcept;
  /// sup over β of power(β) = (bound/Δt) q̇ᵀ M q̇, W.
  double saturation_power() const noexcept { return (bound_ / period_) * momentum_norm_; }
  /// The smallest β ≥ 1 with power(β) = target, W; +infinity if target > saturation_power().
  /// Precondition: target ≥ power(1).
  double scale_for_power(double target) noexcept;
  /// The smallest β at which every mode is held at the bound (power(β) = saturation_power()).
  double saturation_scale() noexcept;
  /// B_a(β) q̇ into `out` (the damping torque is −out), N·m.
  void torque(double beta, Eigen::Ref<Eigen::VectorXd> out) noexcept;
  /// True if some mode is held at the bound at this β (B_a(β) ≠ β B̄).
  bool capped(double beta) noexcept;
  /// Each joint's effective inertia 1/(M⁻¹)_nn (the inertia it moves with the other joints free), into `out`.
  void effective_inertia(Eigen::Ref<Eigen::VectorXd> out) noexcept;
  /// L⁻¹ for M = L Lᵀ (lower triangular), as prepare() left it: M⁻¹ = L⁻ᵀ L⁻¹.
  const Eigen::MatrixXd& inverse_factor() const noexcept { return Linv_; }

 private:
  bool may_cap(double beta) noexcept;
  void compute_s() noexcept;
  void compute_modes() noexcept;
  double modal_rate(int i, double beta) const noexcept;

  int n_;
  double period_ = 1e-3, bound_ = 1.0;
  double requested_power_ = 0.0, momentum_norm_ = 0.0, rate_bound_ = 0.0, damping_gershgorin_ = 0.0;
  bool modes_valid_ = false, s_valid_ = false;
  // Small dense kernels written out (a 7×7 through Eigen's blocked paths costs several times more).
  Eigen::MatrixXd B_, L_, Linv_, T_;  // B̄ of set_damping(), M = L Lᵀ, L⁻¹, L⁻¹ B̄
  Eigen::MatrixXd S_;                 // L⁻¹ B̄ L⁻ᵀ
  // The eigen-decomposition of S in steps that allocate nothing (SelfAdjointEigenSolver::compute allocates a
  // workspace when it forms Q): tridiagonalize, form Q into our storage, solve the tridiagonal problem.
  Eigen::Tridiagonalization<Eigen::MatrixXd> tridiagonal_;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig_;
  Eigen::MatrixXd Q_, V_;
  Eigen::VectorXd diagonal_, subdiagonal_, workspace_;
  Eigen::VectorXd Bqd_, Ltqd_, y_, w_, phi_, tmp_, inverse_diagonal_;  // inverse_diagonal_: 1/L_ii
  Eigen::VectorXd inverse_mass_diagonal_;                              // (M⁻¹)_jj
  VectorXb saturated_;
};

/// The result of limit_power().
struct PowerScaling {
  double damping_scale = 1.0;  ///< β ≥ 1 (22)
  double spring_scale = 1.0;   ///< α ∈ (0, 1]: < 1 only when even the saturated damping cannot hold P_max
};

/// β of eq. (22) on the damping actually applied: the smallest β ≥ 1 with P_s − q̇ᵀ B_a(β) q̇ = P_max, when
/// P_s − q̇ᵀ B_a(1) q̇ > P_max and the limit is on; else β = 1. If no β can remove enough power (every mode at
/// the sampled-data bound), β is the saturation scale and the spring torque is scaled by
/// α = (P_max + saturation power) / P_s, which keeps P_c = α P_s − q̇ᵀ B_a q̇ = P_max exactly.
/// @param spring_power P_s = τ_sᵀ q̇, W.
PowerScaling limit_power(double spring_power, SampledDamping& damping, double P_max, bool on) noexcept;

/// Lowers the joints that deliver power (τ_n q̇_n > 0) by one common factor s ∈ [0, 1], each kept inside
/// [lo_n, hi_n], to the largest s with τᵀq̇ ≤ cap (the per-joint tank fade and output limits can raise the
/// power of the controller's torque above what β allowed). Precondition: lo ≤ τ ≤ hi.
struct PowerGuard {
  bool acted = false;      ///< some torque was lowered
  bool within_cap = true;  ///< false if τᵀq̇ still exceeds the cap with every such joint at s = 0 (the boxes forbid it)
};
PowerGuard limit_delivered_power(Eigen::Ref<Eigen::VectorXd> tau, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const Eigen::Ref<const Eigen::VectorXd>& lo,
                                 const Eigen::Ref<const Eigen::VectorXd>& hi, double cap) noexcept;

}  // namespace seaic
