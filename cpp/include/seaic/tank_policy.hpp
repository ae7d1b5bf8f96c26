// seaic: how the arm's energy tanks are organised, shared by the tanks (control/energy_tanks.hpp) and the
// independent monitor's ledger (safety/energy_monitor.hpp).
#pragma once

#include <cstdint>

namespace seaic {

/// How the arm's tanks are organised (ControllerParams::tank_policy). docs/controller.md, "Tank policies".
enum class TankPolicy : std::uint8_t {
  /// One tank per joint, law (27)-(29) (the paper): joint n's torque is paid from tank n only.
  per_joint = 0,
  /// One reservoir for the arm holding the sum of the initial energies (at most n·tank_max_energy): every
  /// joint draws from it and returns to it, so energy a still joint does not use is not stranded. The gate
  /// fades every joint by H/ε of the reservoir and the guard scales the whole τ_c by one factor.
  shared,
  /// Per-joint tanks topped up from a declared budget (tank_budget, J) at a bounded power (tank_refill_power,
  /// W): each step the tanks below their initial energy receive together at most tank_refill_power·period, in
  /// proportion to their shortfall, until the budget is spent; then they run down as in per_joint.
  budgeted,
};

/// Name of a policy, e.g. "shared".
const char* to_string(TankPolicy policy) noexcept;

}  // namespace seaic
