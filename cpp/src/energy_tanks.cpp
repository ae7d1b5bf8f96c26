#include "seaic/energy_tanks.hpp"

#include <cmath>

namespace seaic {

TankCharge charge_tank(double energy, double torque_held, double dq, double max_energy) noexcept {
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

TankGate gate_tank(double energy, double torque, double qd, double inertia, double epsilon, double period,
                   DepletedLaw law) noexcept {
  TankGate g;
  g.depleted = !(energy > epsilon);
  g.torque = torque;
  if (g.depleted) {
    if (law == DepletedLaw::fade) {
      g.torque *= energy / epsilon;  // (28)-(29): τ_o = −u s = τ_c s²/γ² = τ_c H/ε
    } else if (!(torque * qd < 0.0)) {
      g.torque = 0.0;  // (26): decoupled unless the power flows back into the tank
    }
  }
  // The draw foreseen for the torque s·τ: s a + s² b with a = τ q̇ h, b = ½ τ² h² / m (≥ 0).
  const double h = tank_guard_horizon * period;
  const double a = g.torque * qd * h, b = 0.5 * g.torque * g.torque * h * h / inertia;
  const double allowed = tank_guard_fraction * energy;
  if (a + b > allowed) {
    // The largest s with s a + s² b ≤ allowed, in a form that is stable for b → 0: s = 2A / (a + √(a² + 4bA)).
    const double root = a + std::sqrt(a * a + 4.0 * b * allowed);
    g.torque *= allowed > 0.0 && root > 0.0 ? std::min(1.0, 2.0 * allowed / root) : 0.0;
    g.guarded = true;
  }
  return g;
}

EnergyTanks::EnergyTanks(int n)
    : energy_(Eigen::VectorXd::Zero(n)), discarded_(Eigen::VectorXd::Zero(n)), deficit_(Eigen::VectorXd::Zero(n)) {}

void EnergyTanks::reset(const Eigen::Ref<const Eigen::VectorXd>& initial) noexcept {
  energy_ = initial;
  discarded_.setZero();
  deficit_.setZero();
}

void EnergyTanks::absorb(const Eigen::Ref<const Eigen::VectorXd>& torque_held,
                         const Eigen::Ref<const Eigen::VectorXd>& dq, double max_energy) noexcept {
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    const TankCharge c = charge_tank(energy_(n), torque_held(n), dq(n), max_energy);
    energy_(n) = c.energy;
    deficit_(n) += c.deficit;
    discarded_(n) += c.discarded;
  }
}

void EnergyTanks::cap(double max_energy) noexcept {
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    const TankCharge c = charge_tank(energy_(n), 0.0, 0.0, max_energy);
    energy_(n) = c.energy;
    discarded_(n) += c.discarded;
  }
}

bool EnergyTanks::gate(const Eigen::Ref<const Eigen::VectorXd>& torque, const Eigen::Ref<const Eigen::VectorXd>& qd,
                       const Eigen::Ref<const Eigen::VectorXd>& inertia, double epsilon, double period, DepletedLaw law,
                       Eigen::Ref<Eigen::VectorXd> out, Eigen::Ref<VectorXb> depleted) const noexcept {
  bool guarded = false;
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    const TankGate g = gate_tank(energy_(n), torque(n), qd(n), inertia(n), epsilon, period, law);
    out(n) = g.torque;
    depleted(n) = g.depleted;
    guarded |= g.guarded;
  }
  return guarded;
}

}  // namespace seaic
