#include "seaic/one_dof_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "seaic/errors.hpp"

namespace seaic {
namespace {
void require_positive(double x, const char* name) {
  if (!std::isfinite(x) || !(x > 0.0)) {
    std::ostringstream os;
    os << "must be finite and > 0 (got " << x << ")";
    throw InvalidParameter(name, os.str());
  }
}
using Vector1d = Eigen::Matrix<double, 1, 1>;
}  // namespace

void OneDofParams::validate() const {
  require_positive(mass, "mass");
  require_positive(stiffness, "stiffness");
  require_positive(damping, "damping");
  require_positive(E_max, "E_max");
  require_positive(P_max, "P_max");
  require_positive(period, "period");
  require_positive(tank_initial_energy, "tank_initial_energy");
  require_positive(tank_epsilon, "tank_epsilon");
  if (!(tank_epsilon < tank_initial_energy)) throw InvalidParameter("tank_epsilon", "must be below tank_initial_energy");
  if (tank_max_energy && !(std::isfinite(*tank_max_energy) && *tank_max_energy >= tank_initial_energy))
    throw InvalidParameter("tank_max_energy", "must be finite and >= tank_initial_energy (or None)");
}

OneDofController::OneDofController(const OneDofParams& params) : params_(params), tank_(1) {
  params_.validate();
  reset(0.0);
  has_previous_ = false;
}

void OneDofController::set_params(const OneDofParams& params) {
  params.validate();
  params_ = params;
  tank_.cap(params_.tank_max_energy ? *params_.tank_max_energy : std::numeric_limits<double>::infinity());
}

void OneDofController::reset(double x) noexcept {
  const Vector1d initial(params_.tank_initial_energy);
  tank_.reset(initial);
  force_previous_ = 0.0;
  latched_ = !std::isfinite(x);
  x_previous_ = x;
  has_previous_ = !latched_;
  telemetry_.tank_energy = tank_.energy()(0);
}

double OneDofController::step(double x, double xd) noexcept {
  OneDofTelemetry& t = telemetry_;
  if (latched_ || !std::isfinite(x) || !std::isfinite(xd) || !std::isfinite(reference_)) {
    latched_ = true;
    t = OneDofTelemetry{};
    t.fault = true;
    t.tank_energy = tank_.energy()(0);
    t.tank_depleted = !(t.tank_energy > params_.tank_epsilon);
    force_previous_ = 0.0;
    has_previous_ = false;
    return 0.0;
  }
  const double max_energy = params_.tank_max_energy ? *params_.tank_max_energy : std::numeric_limits<double>::infinity();
  if (has_previous_ && params_.tank) {
    const Vector1d held(force_previous_), dx(x - x_previous_);  // real vectors: no temporaries behind the Refs
    tank_.absorb(held, dx, max_energy);
  }

  const double m = params_.mass, k0 = params_.stiffness, b0 = params_.damping;
  const double x_e = reference_ - x;
  const double T_k = 0.5 * m * xd * xd;
  const double V_i = 0.5 * k0 * x_e * x_e;
  double k = k0;
  if (params_.energy_limit && T_k + V_i > params_.E_max)
    k = x_e != 0.0 ? std::clamp((2.0 * params_.E_max - m * xd * xd) / (x_e * x_e), 0.0, k0) : 0.0;
  double b = b0;
  const double spring_power = k * x_e * xd;
  if (params_.power_limit && spring_power - b0 * xd * xd > params_.P_max && xd != 0.0)
    b = (spring_power - params_.P_max) / (xd * xd);
  const double F_c = k * x_e - b * xd;

  double F = F_c;
  bool depleted = false, guarded = false;
  if (params_.tank) {
    const Vector1d force(F_c), velocity(xd);
    Vector1d out;
    Eigen::Array<bool, 1, 1> dep;
    guarded = tank_.gate(force, velocity, params_.tank_epsilon, params_.period, DepletedLaw::decouple, out, dep);
    F = out(0);
    depleted = dep(0);
  } else {
    depleted = !(tank_.energy()(0) > params_.tank_epsilon);
  }

  t.kinetic_energy = T_k;
  t.initial_potential_energy = V_i;
  t.potential_energy = 0.5 * k * x_e * x_e;
  t.total_energy = T_k + t.potential_energy;
  t.stiffness = k;
  t.energy_scale = k / k0;
  t.damping = b;
  t.damping_scale = b / b0;
  t.controller_power = F_c * xd;
  t.tank_energy = tank_.energy()(0);
  t.force_before_tank = F_c;
  t.force = F;
  t.energy_limit_active = k < k0;
  t.power_limit_active = b > b0;
  t.tank_depleted = depleted;
  t.tank_guard_active = guarded;
  t.fault = false;

  x_previous_ = x;
  force_previous_ = params_.tank ? F : 0.0;
  has_previous_ = true;
  return F;
}

}  // namespace seaic
