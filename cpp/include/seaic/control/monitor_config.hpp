// seaic: the adapter from a controller's parameters to the independent monitor's configuration (the monitor itself
// sees no controller type).
#pragma once

#include "seaic/control/controller_params.hpp"
#include "seaic/safety/energy_monitor.hpp"

namespace seaic {

/// The monitor configuration that matches a controller's parameters: its limits (E_max, P_max and whether each is
/// on), tanks (initial and maximum energy, policy, budget), gravity compensation, torque limit, kinetic-energy
/// convention and payload, with a tank tolerance of at least its overdraft_tolerance (the deficit the controller
/// is allowed before it stops). Throws nothing but std::bad_alloc; MonitorConfig::validate checks the result
/// (the monitor's constructor does).
MonitorConfig monitor_config(const ControllerParams& params);

}  // namespace seaic
