#include "seaic/energy_tanks.hpp"

#include <cmath>

namespace seaic {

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
    double H = energy_(n) - torque_held(n) * dq(n);
    if (H < 0.0) {
      deficit_(n) += -H;
      H = 0.0;
    }
    energy_(n) = H;
  }
  cap(max_energy);
}

void EnergyTanks::cap(double max_energy) noexcept {
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    if (energy_(n) > max_energy) {
      discarded_(n) += energy_(n) - max_energy;
      energy_(n) = max_energy;
    }
  }
}

bool EnergyTanks::gate(const Eigen::Ref<const Eigen::VectorXd>& torque, const Eigen::Ref<const Eigen::VectorXd>& qd,
                       double epsilon, double period, DepletedLaw law, Eigen::Ref<Eigen::VectorXd> out,
                       Eigen::Ref<Eigen::Array<bool, Eigen::Dynamic, 1>> depleted) const noexcept {
  bool guarded = false;
  for (Eigen::Index n = 0; n < energy_.size(); ++n) {
    const double H = energy_(n);
    const bool is_depleted = !(H > epsilon);
    depleted(n) = is_depleted;
    double tau = torque(n);
    if (is_depleted) {
      if (law == DepletedLaw::fade) {
        tau *= H / epsilon;  // (28)-(29): τ_o = −u s = τ_c s²/γ² = τ_c H/ε
      } else if (!(tau * qd(n) < 0.0)) {
        tau = 0.0;  // (26): decoupled unless the power flows back into the tank
      }
    }
    const double draw = tau * qd(n) * period;  // foreseen energy taken from the tank over the next period
    const double allowed = guard_fraction * H;
    if (draw > allowed) {
      tau *= allowed / draw;  // draw > allowed ≥ 0, so the ratio is in [0, 1)
      guarded = true;
    }
    out(n) = tau;
  }
  return guarded;
}

}  // namespace seaic
