// seaic: per-joint energy tanks (paper §IV, eqs. 24-29) with the energy-exact discrete update.
#pragma once

#include <Eigen/Core>

namespace seaic {

/// What a depleted tank does to the torque it carries.
enum class DepletedLaw {
  /// Multi-DOF law (28)-(29): τ_o = τ_c · min(1, H/ε); continuous at H = ε, fading to 0 as the tank empties.
  fade,
  /// 1-DOF law (26): τ_o = τ_c while H > ε or the power τ_c·q̇ is negative (the tank is refilled), else 0.
  decouple,
};

/// n energy tanks, one per joint. Tank n stores H_n = ½ s_n² (J) and pays for the torque it passes.
///
/// Discrete time (Stramigioli et al. 2005, the paper's ref. [26]): at each step the tank is charged with the
/// exact sampled-data port energy of the last period, `H_n ← H_n − τ_n(k−1)·(q_n(k) − q_n(k−1))`, the
/// torque held over the period times the measured joint increment: no velocity integration, no dt.
/// The energy balance H(k) = H(0) − Σ τ·Δq − discarded + deficit holds to rounding at every step.
///
/// Guard: one period's draw is only known afterwards, so `gate()` scales the torque down whenever the
/// draw it foresees, τ·q̇·period, would exceed half of what the tank holds. If a tank still ends below
/// zero (a much longer period than foreseen, a jump in q), it is set to 0 and the shortfall is
/// recorded in `deficit()` (so the balance stays exact and the event is visible).
///
/// An optional upper bound caps each tank; energy offered above it is discarded (recorded in
/// `discarded()`), which keeps the controller passive. No function allocates or throws after construction.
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

  /// Gates the torque τ_c into the torque the tanks pass on, τ_o (written into `out`, size n).
  /// @param qd measured joint velocities, rad/s (for the guard's forecast and the decouple law)
  /// @param epsilon depletion threshold ε, J (> 0)
  /// @param period the nominal control period, s
  /// @param depleted per joint, set to H_n ≤ ε
  /// @return true if the guard reduced any torque.
  bool gate(const Eigen::Ref<const Eigen::VectorXd>& torque, const Eigen::Ref<const Eigen::VectorXd>& qd,
            double epsilon, double period, DepletedLaw law, Eigen::Ref<Eigen::VectorXd> out,
            Eigen::Ref<Eigen::Array<bool, Eigen::Dynamic, 1>> depleted) const noexcept;

  /// Energy in each tank, J (≥ 0).
  const Eigen::VectorXd& energy() const noexcept { return energy_; }
  /// Energy refused by each tank because it was full, J, since reset.
  const Eigen::VectorXd& discarded() const noexcept { return discarded_; }
  /// Energy each tank delivered beyond what it held (set back to 0), J, since reset. 0 in normal operation.
  const Eigen::VectorXd& deficit() const noexcept { return deficit_; }

  /// Fraction of a tank's energy that one period may use at most (the guard).
  static constexpr double guard_fraction = 0.5;

 private:
  Eigen::VectorXd energy_, discarded_, deficit_;
};

}  // namespace seaic
