// seaic: the safety invariants, written once. The independent monitor, the C++ episode runner, both test suites'
// checkers and the experiments' summaries judge a sample with these functions (Python: seaic.invariants).
#pragma once

#include <Eigen/Core>
#include <limits>

#include "seaic/tank_policy.hpp"

namespace seaic::invariants {

/// The tolerance of the suites, the runner and the experiments: relative for energy and power, J for the tanks.
inline constexpr double tolerance = 1e-9;

/// True if `value` is above `limit` by more than the relative `relative_tolerance`: value > limit (1 + tol).
/// A NaN value counts as above. noexcept.
inline bool exceeds(double value, double limit, double relative_tolerance) noexcept {
  return !(value <= limit * (1.0 + relative_tolerance));
}

/// One sample against the energy limit (paper §III-B, docs/controller.md, law 19 corrected). While the kinetic
/// energy T and the barriers' stored energy V_b are below E_max the total energy E_tot = T + V (+ V_b) is held to
/// E_max; from T + V_b ≥ E_max on (the spring can no longer be scaled to make room) no power may be delivered:
/// τ_oᵀq̇ ≤ tolerance, W.
struct EnergyVerdict {
  bool below_limit = true;  ///< T + V_b < E_max: E_tot is held to E_max (else the power is)
  /// (E_tot − E_max) / E_max when below_limit, else −∞
  double energy_excess = -std::numeric_limits<double>::infinity();
  /// τ_oᵀq̇ when not below_limit, W, else −∞
  double injected_power = -std::numeric_limits<double>::infinity();
  bool ok = true;
};

/// @param kinetic_energy T, J; barrier_energy V_b, J (0 without barriers); total_energy E_tot, J;
/// delivered_power τ_oᵀq̇, W; E_max > 0, J; tol: relative for E_tot, W for the power. A NaN energy or power is
/// not ok. noexcept.
inline EnergyVerdict check_energy(double kinetic_energy, double barrier_energy, double total_energy,
                                  double delivered_power, double E_max, double tol = tolerance) noexcept {
  EnergyVerdict v;
  const double stored = kinetic_energy + barrier_energy;
  v.below_limit = stored < E_max;
  if (v.below_limit) {
    v.energy_excess = (total_energy - E_max) / E_max;
    v.ok = !exceeds(total_energy, E_max, tol);
  } else {
    v.injected_power = delivered_power;
    v.ok = stored >= E_max && delivered_power <= tol;  // a NaN energy or power is no proof: not ok
  }
  return v;
}

/// One sample against the power limit (paper §III-C): the power delivered τ_oᵀq̇ ≤ P_max (1 + tol).
struct PowerVerdict {
  double power_excess = 0;  ///< (τ_oᵀq̇ − P_max) / P_max
  bool ok = true;
};
inline PowerVerdict check_power(double delivered_power, double P_max, double tol = tolerance) noexcept {
  return {(delivered_power - P_max) / P_max, !exceeds(delivered_power, P_max, tol)};
}

/// The tanks' energy balance over a run (paper §IV, eqs. 24-29, with the discrete update of docs/controller.md):
/// Σ H = Σ H(0) − Σ τ_o·Δq − discarded + deficit + refilled. Returns |stored − that|, J: the stored energy
/// against the initial energy, the energy delivered through the ports, what a cap discarded, the deficit an
/// overdraft left, and what a budget refilled (each summed over the tanks). noexcept.
inline double tank_balance_error(double stored, double initial, double delivered, double discarded, double deficit,
                                 double refilled) noexcept {
  const double expected = initial - delivered - discarded + deficit + refilled;
  const double error = stored - expected;
  return error < 0.0 ? -error : error;
}

/// The tanks against an independent ledger (EnergyMonitor::tank_ledger(): L_n = H_n(0) − Σ τ_o,n·Δq_n, capped like
/// a tank), J. per_joint and shared: max_n |H_n − L_n| (under shared both hold the reservoir in every entry).
/// budgeted: the ledger does not see the refills, the controller's record of them does: max_n |H_n − L_n − r_n|
/// without a cap; with a cap (where the ledger's cap and the tank's differ) the totals,
/// tank_balance_error(stored_total, initial_total, delivered, discarded_total, 0, Σ r_n). tank_energy, ledger and
/// refilled: one entry per tank (size n ≥ 1, the same). NaN if the sizes differ. noexcept.
double tank_ledger_error(TankPolicy policy, bool capped, const Eigen::Ref<const Eigen::VectorXd>& tank_energy,
                         const Eigen::Ref<const Eigen::VectorXd>& ledger,
                         const Eigen::Ref<const Eigen::VectorXd>& refilled, double stored_total, double initial_total,
                         double delivered, double discarded_total) noexcept;

}  // namespace seaic::invariants
