#include "seaic/control/monitor_config.hpp"

#include <algorithm>

namespace seaic {

MonitorConfig monitor_config(const ControllerParams& p) {
  MonitorConfig c;
  c.E_max = p.E_max;
  c.P_max = p.P_max;
  c.energy_limit = p.energy_limit;
  c.power_limit = p.power_limit;
  c.tanks = p.tanks;
  c.gravity_compensation = p.gravity_compensation;
  c.torque_limit = p.torque_limit;
  c.kinetic_energy_includes_armature = p.kinetic_energy_includes_armature;
  c.tank_initial_energy = p.tank_initial_energy;
  c.tank_max_energy = p.tank_max_energy;
  c.tank_policy = p.tank_policy;
  c.tank_budget = p.tank_budget;
  c.payload = p.payload;
  c.tank_tolerance = std::max(c.tank_tolerance, p.overdraft_tolerance);
  return c;
}

}  // namespace seaic
