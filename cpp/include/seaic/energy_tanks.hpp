// seaic: energy tanks (paper §IV, eqs. 24-29) with the energy-exact discrete update.
#pragma once

#include <Eigen/Core>

#include "seaic/types.hpp"

namespace seaic {

/// What a depleted tank does to the torque it carries.
enum class DepletedLaw {
  /// Multi-DOF law (28)-(29): τ_o = τ_c · min(1, H/ε); continuous at H = ε, fading to 0 as the tank empties.
  fade,
  /// 1-DOF law (26): τ_o = τ_c while H > ε or the power τ_c·q̇ is negative (the tank is refilled), else 0.
  decouple,
};

/// Fraction of a tank's energy that the draw foreseen over the guard's horizon may use at most (gate_tank()).
constexpr double tank_guard_fraction = 0.5;
/// The guard's horizon, in nominal periods: a period up to this much longer than nominal is covered.
constexpr double tank_guard_horizon = 2.0;

/// One tank's charge over one period.
struct TankCharge {
  double energy = 0;     ///< H after the charge, J (≥ 0)
  double deficit = 0;    ///< energy delivered beyond what the tank held (it is set to 0), J
  double discarded = 0;  ///< energy refused above the upper bound, J
};

/// The scalar tank core, shared by EnergyTanks and OneDofController. A tank storing H = ½ s² (J) is charged
/// with the exact sampled-data port energy of the last period (Stramigioli et al. 2005, the paper's ref. [26]):
/// the torque held over the period times the measured joint increment, H ← H − τ(k−1)·(q(k) − q(k−1)); no
/// velocity integration, no dt. Below zero it is set to 0 and the shortfall is reported as deficit; above
/// `max_energy` (+infinity for none) the excess is discarded.
TankCharge charge_tank(double energy, double torque_held, double dq, double max_energy) noexcept;

/// One tank's gate over one step.
struct TankGate {
  double torque = 0;      ///< τ_o, what the tank passes on
  bool depleted = false;  ///< H ≤ ε
  bool guarded = false;   ///< the guard reduced the torque
};

/// Gates τ_c into τ_o by the depleted law, then the guard. One period's draw is only known afterwards, so the
/// guard foresees it over h = tank_guard_horizon·period for the held torque τ on the joint's effective inertia
/// m (kg·m², +infinity if unknown): Δq̂ = q̇ h + ½ τ h²/m, draw(s) = s τ q̇ h + ½ s² τ² h²/m for the torque s τ;
/// if draw(1) exceeds tank_guard_fraction·H, τ is scaled by the largest s ∈ [0, 1) that meets it. On a light
/// link the acceleration term dominates: a held torque's own motion can empty a tank in one period. The charge
/// reports any shortfall the guard did not foresee as deficit.
TankGate gate_tank(double energy, double torque, double qd, double inertia, double epsilon, double period,
                   DepletedLaw law) noexcept;

/// n energy tanks, one per joint, over charge_tank() and gate_tank(). The energy balance
/// H(k) = H(0) − Σ τ·Δq − discarded + deficit holds to rounding at every step. No function allocates or
/// throws after construction.
class EnergyTanks {
 public:
  /// @throws std::bad_alloc only.
  explicit EnergyTanks(int n);

  int size() const noexcept { return static_cast<int>(energy_.size()); }

  /// Sets every tank to `initial` (size n) and clears the discarded and deficit records.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& initial) noexcept;

  /// Charges the tanks with the port energy of the last period: H ← H − torque_held ⊙ dq.
  /// @param max_energy upper bound of every tank, J (+infinity for none).
  void absorb(const Eigen::Ref<const Eigen::VectorXd>& torque_held, const Eigen::Ref<const Eigen::VectorXd>& dq,
              double max_energy) noexcept;

  /// Lowers every tank above `max_energy` to it (the excess is discarded).
  void cap(double max_energy) noexcept;

  /// Gates the torque τ_c into τ_o (written into `out`, size n); `depleted` per joint H_n ≤ ε.
  /// @param inertia each joint's effective inertia for the guard, 1/(M⁻¹)_nn, kg·m².
  /// @return true if the guard reduced any torque.
  bool gate(const Eigen::Ref<const Eigen::VectorXd>& torque, const Eigen::Ref<const Eigen::VectorXd>& qd,
            const Eigen::Ref<const Eigen::VectorXd>& inertia, double epsilon, double period, DepletedLaw law,
            Eigen::Ref<Eigen::VectorXd> out, Eigen::Ref<VectorXb> depleted) const noexcept;

  /// Energy in each tank, J (≥ 0).
  const Eigen::VectorXd& energy() const noexcept { return energy_; }
  /// Energy refused by each tank because it was full, J, since reset.
  const Eigen::VectorXd& discarded() const noexcept { return discarded_; }
  /// Energy each tank delivered beyond what it held (set back to 0), J, since reset. 0 in normal operation.
  const Eigen::VectorXd& deficit() const noexcept { return deficit_; }
  /// Sum of deficit(), J.
  double total_deficit() const noexcept { return deficit_.sum(); }

 private:
  Eigen::VectorXd energy_, discarded_, deficit_;
};

}  // namespace seaic
