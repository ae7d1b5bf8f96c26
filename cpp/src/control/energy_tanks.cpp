#include "seaic/control/energy_tanks.hpp"

#include <algorithm>
#include <cmath>

namespace seaic {

const char* to_string(TankPolicy policy) noexcept {
  switch (policy) {
    case TankPolicy::per_joint: return "per_joint";
    case TankPolicy::shared: return "shared";
    case TankPolicy::budgeted: return "budgeted";
  }
  return "unknown";
}

namespace {
// The largest s ∈ [0, 1] whose foreseen draw s a + s² b (b ≥ 0) stays within `allowed`, in a form that is
// stable for b → 0: s = 2A / (a + √(a² + 4bA)). Precondition: a + b > allowed.
double guard_scale(double a, double b, double allowed) noexcept {
  const double root = a + std::sqrt(a * a + 4.0 * b * allowed);
  return allowed > 0.0 && root > 0.0 ? std::min(1.0, 2.0 * allowed / root) : 0.0;
}

// charge_tank() and gate_tank() as inline functions, so that EnergyTanks' per-joint loops inline them (called, they
// cost about 20 instructions a joint more).
inline TankCharge charge_one(double energy, double torque_held, double dq, double max_energy) noexcept {
  TankCharge c;
  c.energy = energy - torque_held * dq;
  if (c.energy < 0.0) {
    c.deficit = -c.energy;
    c.energy = 0.0;
  }
  if (c.energy > max_energy) {
    c.discarded = c.energy - max_energy;
    c.energy = max_energy;
  }
  return c;
}

inline TankGate gate_one(double energy, double torque, double qd, double inertia, double epsilon, double period,
                         DepletedLaw law, double position_noise, double unfaded = 0.0) noexcept {
  TankGate g;
  g.depleted = !(energy > epsilon);
  g.torque = torque;
  if (g.depleted) {
    if (law == DepletedLaw::fade) {
      g.torque = unfaded + (torque - unfaded) * (energy / epsilon);  // (28)-(29): τ_o = −u s = τ_c s²/γ² = τ_c H/ε
    } else if (!(torque * qd < 0.0)) {
      g.torque = 0.0;  // (26): decoupled unless the power flows back into the tank
    }
  }
  // The draw foreseen for the torque s·τ: s a + s² b with a = τ q̇ h + |τ| 2δ, b = ½ τ² h² / m (≥ 0).
  const double h = tank_guard_horizon * period;
  const double a = g.torque * qd * h + std::abs(g.torque) * 2.0 * position_noise;
  const double b = 0.5 * g.torque * g.torque * h * h / inertia;
  const double allowed = tank_guard_fraction * energy;
  if (a + b > allowed) {
    g.torque *= guard_scale(a, b, allowed);
    g.guarded = true;
  }
  return g;
}
}  // namespace

TankCharge charge_tank(double energy, double torque_held, double dq, double max_energy) noexcept {
  return charge_one(energy, torque_held, dq, max_energy);
}

TankGate gate_tank(double energy, double torque, double qd, double inertia, double epsilon, double period,
                   DepletedLaw law, double position_noise) noexcept {
  return gate_one(energy, torque, qd, inertia, epsilon, period, law, position_noise);
}

EnergyTanks::EnergyTanks(int n)
    : energy_(Eigen::VectorXd::Zero(n)),
      discarded_(Eigen::VectorXd::Zero(n)),
      deficit_(Eigen::VectorXd::Zero(n)),
      refilled_(Eigen::VectorXd::Zero(n)) {}

void EnergyTanks::reset(const Eigen::Ref<const Eigen::VectorXd>& initial, TankPolicy policy) noexcept {
  policy_ = policy;
  if (policy_ == TankPolicy::shared)
    energy_.setConstant(initial.sum());
  else
    energy_ = initial;
  discarded_.setZero();
  deficit_.setZero();
  refilled_.setZero();
  budget_spent_ = 0.0;
}

double EnergyTanks::refill_from_budget(const Eigen::Ref<const Eigen::VectorXd>& target, double budget,
                                       double most) noexcept {
  const double left = std::max(0.0, budget - budget_spent_);
  const double added = refill(target, std::min(most, left));
  budget_spent_ += added;
  return added;
}

void EnergyTanks::set_policy(TankPolicy policy, const Eigen::Ref<const Eigen::VectorXd>& initial) noexcept {
  const bool was_shared = policy_ == TankPolicy::shared, shared = policy == TankPolicy::shared;
  if (shared && !was_shared) {
    energy_.setConstant(energy_.sum());
  } else if (was_shared && !shared) {
    const double total = energy_(0), weight = initial.sum();
    if (weight > 0.0)
      energy_ = initial * (total / weight);
    else
      energy_.setConstant(total / static_cast<double>(energy_.size()));
  }
  policy_ = policy;
}

void EnergyTanks::absorb(const Eigen::Ref<const Eigen::VectorXd>& torque_held,
                         const Eigen::Ref<const Eigen::VectorXd>& dq, double max_energy) noexcept {
  if (policy_ == TankPolicy::shared) {
    const TankCharge c = charge_one(energy_(0), 1.0, torque_held.dot(dq), max_energy * energy_.size());
    energy_.setConstant(c.energy);
    deficit_(0) += c.deficit;
    discarded_(0) += c.discarded;
    return;
  }
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    const TankCharge c = charge_one(energy_(n), torque_held(n), dq(n), max_energy);
    energy_(n) = c.energy;
    deficit_(n) += c.deficit;
    discarded_(n) += c.discarded;
  }
}

double EnergyTanks::bill(const Eigen::Ref<const Eigen::VectorXd>& torque_held,
                         const Eigen::Ref<const Eigen::VectorXd>& dq, bool billed, double max_energy,
                         Eigen::Ref<Eigen::VectorXd> port_energy) noexcept {
  double delivered = 0.0;
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    port_energy(n) = torque_held(n) * dq(n);
    delivered += port_energy(n);
  }
  if (billed) absorb(torque_held, dq, max_energy);
  return delivered;
}

void EnergyTanks::cap(double max_energy) noexcept {
  if (policy_ == TankPolicy::shared) {
    const TankCharge c = charge_one(energy_(0), 0.0, 0.0, max_energy * energy_.size());
    energy_.setConstant(c.energy);
    discarded_(0) += c.discarded;
    return;
  }
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    const TankCharge c = charge_one(energy_(n), 0.0, 0.0, max_energy);
    energy_(n) = c.energy;
    discarded_(n) += c.discarded;
  }
}

double EnergyTanks::refill(const Eigen::Ref<const Eigen::VectorXd>& target, double most) noexcept {
  if (policy_ == TankPolicy::shared || !(most > 0.0)) return 0.0;
  double shortfall = 0.0;
  for (Eigen::Index n = 0; n < energy_.size(); ++n) shortfall += std::max(0.0, target(n) - energy_(n));
  if (!(shortfall > 0.0)) return 0.0;
  const double fraction = std::min(1.0, most / shortfall);
  double added = 0.0;
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    const double gap = std::max(0.0, target(n) - energy_(n));
    const double put = fraction < 1.0 ? gap * fraction : gap;
    energy_(n) += put;
    refilled_(n) += put;
    added += put;
  }
  return added;
}

bool EnergyTanks::gate(const Eigen::Ref<const Eigen::VectorXd>& torque, const Eigen::Ref<const Eigen::VectorXd>& qd,
                       const Eigen::Ref<const Eigen::VectorXd>& inertia, double epsilon, double period, DepletedLaw law,
                       Eigen::Ref<Eigen::VectorXd> out, Eigen::Ref<VectorXb> depleted, double position_noise,
                       const Eigen::VectorXd* unfaded) const noexcept {
  if (policy_ == TankPolicy::shared)
    return gate_shared(torque, qd, inertia, epsilon, period, law, out, depleted, position_noise, unfaded);
  bool guarded = false;
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    const TankGate g = gate_one(energy_(n), torque(n), qd(n), inertia(n), epsilon, period, law, position_noise,
                                unfaded ? (*unfaded)(n) : 0.0);
    out(n) = g.torque;
    depleted(n) = g.depleted;
    guarded |= g.guarded;
  }
  return guarded;
}

// The reservoir's gate: every joint's torque faded by the reservoir's H/ε (or, under DepletedLaw::decouple,
// the whole τ_c dropped unless its power flows back), then one guard factor s for the arm's foreseen draw
// Σ_n (s a_n + s² b_n).
bool EnergyTanks::gate_shared(const Eigen::Ref<const Eigen::VectorXd>& torque,
                              const Eigen::Ref<const Eigen::VectorXd>& qd,
                              const Eigen::Ref<const Eigen::VectorXd>& inertia, double epsilon, double period,
                              DepletedLaw law, Eigen::Ref<Eigen::VectorXd> out, Eigen::Ref<VectorXb> depleted,
                              double position_noise, const Eigen::VectorXd* unfaded) const noexcept {
  const double energy = energy_(0);
  const bool empty = !(energy > epsilon);
  double fade = 1.0;
  if (empty) fade = law == DepletedLaw::fade ? energy / epsilon : (torque.dot(qd) < 0.0 ? 1.0 : 0.0);
  const double h = tank_guard_horizon * period;
  double a = 0.0, b = 0.0;
  const bool exempt = unfaded && law == DepletedLaw::fade && fade < 1.0;
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    const double tau = exempt ? (*unfaded)(n) + fade * (torque(n) - (*unfaded)(n)) : fade * torque(n);
    out(n) = tau;
    a += tau * qd(n) * h + std::abs(tau) * 2.0 * position_noise;
    b += 0.5 * tau * tau * h * h / inertia(n);
  }
  const double allowed = tank_guard_fraction * energy;
  const bool guarded = a + b > allowed;
  if (exempt) {
    if (guarded) out *= guard_scale(a, b, allowed);
  } else {
    out = (fade * (guarded ? guard_scale(a, b, allowed) : 1.0)) * torque;
  }
  depleted.setConstant(empty);
  return guarded;
}

TaskEnergyRate::TaskEnergyRate(int n)
    : done_(Eigen::MatrixXd::Zero(n, buckets)), current_(Eigen::VectorXd::Zero(n)), sum_(Eigen::VectorXd::Zero(n)) {}

void TaskEnergyRate::reset() noexcept {
  done_.setZero();
  current_.setZero();
  sum_.setZero();
  span_.fill(0.0);
  current_span_ = done_span_ = 0.0;
  next_ = count_ = 0;
}

void TaskEnergyRate::add(const Eigen::Ref<const Eigen::VectorXd>& energy, double dt, double window) noexcept {
  current_ += energy;
  current_span_ += dt;
  if (current_span_ < window / buckets) return;
  // The sub-window is full: it replaces the oldest of the buckets − 1 kept, and the sums are taken afresh.
  done_.col(next_) = current_;
  span_[next_] = current_span_;
  next_ = (next_ + 1) % (buckets - 1);
  count_ = std::min(count_ + 1, buckets - 1);
  sum_.setZero();
  done_span_ = 0.0;
  for (int b = 0; b < count_; ++b) {
    sum_ += done_.col(b);
    done_span_ += span_[b];
  }
  current_.setZero();
  current_span_ = 0.0;
}

double TaskEnergyRate::rate(bool pooled) const noexcept {
  const double span = done_span_ + current_span_;
  if (!(span > 0.0)) return 0.0;
  if (pooled) return std::max(0.0, (sum_ + current_).sum()) / span;
  double positive = 0.0;
  for (Eigen::Index n = 0; n < sum_.size(); ++n) positive += std::max(0.0, sum_(n) + current_(n));
  return positive / span;
}

}  // namespace seaic
