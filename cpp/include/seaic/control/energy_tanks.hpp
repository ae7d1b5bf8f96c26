// seaic: energy tanks (paper §IV, eqs. 24-29) with the energy-exact discrete update.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "seaic/tank_policy.hpp"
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
/// `position_noise` δ (rad or m, ≥ 0): the largest error of a measured position. The tank is billed τ·Δq on
/// measured positions, whose Δq carries up to 2δ of noise that no q̇ foresees; the guard then adds |τ|·2δ to the
/// draw's linear term (s τ q̇ h + s |τ| 2δ), so that an empty tank passes no torque whatever the noise within δ.
/// 0 (the default): the paper's noise-free prediction.
TankGate gate_tank(double energy, double torque, double qd, double inertia, double epsilon, double period,
                   DepletedLaw law, double position_noise = 0.0) noexcept;

/// The arm's energy tanks over charge_tank() and gate_tank(), organised by a TankPolicy: n tanks (per_joint,
/// budgeted) or one reservoir (shared). The energy balance
///   Σ H(k) = Σ H(0) − Σ τ·Δq − discarded + deficit + refilled
/// holds to rounding at every step (Σ H is total_energy(): the reservoir's energy under shared). No function
/// allocates or throws after construction.
///
/// Per-joint records under shared: energy() shows the reservoir's energy in every entry (each joint draws on
/// it); discarded() and deficit() hold the reservoir's in entry 0 and zero elsewhere, so their sums are its.
class EnergyTanks {
 public:
  /// @throws std::bad_alloc only.
  explicit EnergyTanks(int n);

  int size() const noexcept { return static_cast<int>(energy_.size()); }
  TankPolicy policy() const noexcept { return policy_; }

  /// Starts the tanks under `policy` from `initial` (size n; the reservoir holds its sum under shared) and
  /// clears the discarded, deficit and refilled records and the budget spent.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& initial, TankPolicy policy = TankPolicy::per_joint) noexcept;

  /// Changes the policy keeping the total energy: to shared, the reservoir gets the tanks' sum; from shared,
  /// the reservoir is split in proportion to `initial` (size n, the initial energies). Records are kept.
  void set_policy(TankPolicy policy, const Eigen::Ref<const Eigen::VectorXd>& initial) noexcept;

  /// Charges the tanks with the port energy of the last period: H ← H − torque_held ⊙ dq (the reservoir:
  /// H ← H − torque_heldᵀ dq).
  /// @param max_energy upper bound of every tank, J (+infinity for none); the reservoir's is n·max_energy.
  void absorb(const Eigen::Ref<const Eigen::VectorXd>& torque_held, const Eigen::Ref<const Eigen::VectorXd>& dq,
              double max_energy) noexcept;

  /// Stage 1 of both controllers' steps (the arm's Controller and the OneDofController): the port energy of the
  /// period just ended, port_energy_n = torque_held_n·dq_n, J, written into `port_energy` (size n), and charged to
  /// the tanks (absorb()) when that torque was `billed` (the tanks were on). @return Σ_n port_energy_n, J.
  double bill(const Eigen::Ref<const Eigen::VectorXd>& torque_held, const Eigen::Ref<const Eigen::VectorXd>& dq,
              bool billed, double max_energy, Eigen::Ref<Eigen::VectorXd> port_energy) noexcept;

  /// Lowers every tank above `max_energy` (the reservoir above n·max_energy) to it; the excess is discarded.
  void cap(double max_energy) noexcept;

  /// Tops the tanks up toward `target` (size n, J) by at most `most` J in all, shared among the tanks below
  /// their target in proportion to their shortfall; never above the target. Per-joint policies only (the
  /// reservoir is not refilled: returns 0). @return the energy added, J (≥ 0, ≤ most).
  double refill(const Eigen::Ref<const Eigen::VectorXd>& target, double most) noexcept;

  /// TankPolicy::budgeted: refill() toward `target` by at most `most` J and at most what is left of `budget` J after
  /// what it paid since reset (budget_spent()). @return the energy added, J (≥ 0).
  double refill_from_budget(const Eigen::Ref<const Eigen::VectorXd>& target, double budget, double most) noexcept;
  /// What refill_from_budget() added since reset, J (≤ the budget).
  double budget_spent() const noexcept { return budget_spent_; }

  /// Gates the torque τ_c into τ_o (written into `out`, size n); `depleted` per joint: its tank H_n ≤ ε (under
  /// shared, every joint: the reservoir's H ≤ ε).
  /// @param inertia each joint's effective inertia for the guard, 1/(M⁻¹)_nn, kg·m².
  /// @param position_noise δ of gate_tank(), rad (every joint; under shared, added over the joints).
  /// @param unfaded the part of `torque` a depleted tank does not fade (DepletedLaw::fade: τ_o = u + (τ_c − u)·H/ε),
  ///        or null: the barriers and the protective stop, which must act with empty tanks. The guard still acts on
  ///        the whole, so that no tank pays beyond what it holds.
  /// @return true if the guard reduced any torque.
  bool gate(const Eigen::Ref<const Eigen::VectorXd>& torque, const Eigen::Ref<const Eigen::VectorXd>& qd,
            const Eigen::Ref<const Eigen::VectorXd>& inertia, double epsilon, double period, DepletedLaw law,
            Eigen::Ref<Eigen::VectorXd> out, Eigen::Ref<VectorXb> depleted, double position_noise = 0.0,
            const Eigen::VectorXd* unfaded = nullptr) const noexcept;

  /// Energy in each tank, J (≥ 0); under shared, the reservoir's in every entry.
  const Eigen::VectorXd& energy() const noexcept { return energy_; }
  /// The energy stored in all: Σ H_n, or the reservoir's, J.
  double total_energy() const noexcept { return policy_ == TankPolicy::shared ? energy_(0) : energy_.sum(); }
  /// Energy refused by each tank because it was full, J, since reset.
  const Eigen::VectorXd& discarded() const noexcept { return discarded_; }
  /// Energy each tank delivered beyond what it held (set back to 0), J, since reset. 0 in normal operation.
  const Eigen::VectorXd& deficit() const noexcept { return deficit_; }
  /// Energy refill() added to each tank, J, since reset.
  const Eigen::VectorXd& refilled() const noexcept { return refilled_; }
  /// Sum of deficit(), J.
  double total_deficit() const noexcept { return deficit_.sum(); }

 private:
  bool gate_shared(const Eigen::Ref<const Eigen::VectorXd>& torque, const Eigen::Ref<const Eigen::VectorXd>& qd,
                   const Eigen::Ref<const Eigen::VectorXd>& inertia, double epsilon, double period, DepletedLaw law,
                   Eigen::Ref<Eigen::VectorXd> out, Eigen::Ref<VectorXb> depleted, double position_noise,
                   const Eigen::VectorXd* unfaded) const noexcept;

  TankPolicy policy_ = TankPolicy::per_joint;
  Eigen::VectorXd energy_, discarded_, deficit_, refilled_;
  double budget_spent_ = 0.0;
};

/// The energy rate a task draws, averaged over a sliding window (ControllerParams::task_energy_window): what
/// a set of tanks must be refilled at to last. Each step adds the port energy τ_o,n(k−1)·Δq_n per joint; the
/// rate is Σ_n max(0, E_n)/T over the window's energies E_n and its span T (per-joint tanks: a joint that
/// returns energy over the window needs none; `pooled`: max(0, Σ_n E_n)/T, as a shared reservoir sees it). The
/// window is kept as `buckets` sub-windows, so it slides in steps of window/buckets and covers between
/// (buckets−1)/buckets and all of the window (or the time since reset, if shorter). Allocation-free after
/// construction.
class TaskEnergyRate {
 public:
  static constexpr int buckets = 50;
  /// @throws std::bad_alloc only.
  explicit TaskEnergyRate(int n);
  void reset() noexcept;
  /// One period of `dt` s (> 0) in which joint n took energy(n) J; `window` s (> 0).
  void add(const Eigen::Ref<const Eigen::VectorXd>& energy, double dt, double window) noexcept;
  /// W (≥ 0); 0 before the first period.
  double rate(bool pooled) const noexcept;

 private:
  Eigen::MatrixXd done_;                // n × buckets: the energies of the finished sub-windows (a ring)
  Eigen::VectorXd current_;             // the sub-window being filled
  Eigen::VectorXd sum_;                 // per joint: Σ of the finished sub-windows kept plus current_
  std::array<double, buckets> span_{};  // each finished sub-window's duration, s
  double current_span_ = 0, done_span_ = 0;
  int next_ = 0, count_ = 0;
};

}  // namespace seaic
