// seaic.invariants (python/seaic/invariants.py re-exports these under their C++ names): the safety invariants of
// seaic/safety/invariants.hpp, one definition for the monitor, the runner, the suites and the experiments.
#include "seaic/safety/invariants.hpp"
#include "bindings.hpp"
#include "seaic/errors.hpp"

namespace seaic_py {

void bind_invariants(py::module_& m) {
  namespace inv = seaic::invariants;
  m.attr("invariants_tolerance") = inv::tolerance;
  m.def("invariants_exceeds", &inv::exceeds, py::arg("value"), py::arg("limit"), py::arg("relative_tolerance"),
        "True if value > limit (1 + relative_tolerance); NaN counts as above.");
  py::class_<inv::EnergyVerdict>(m, "EnergyVerdict", "One sample against the energy limit (check_energy).")
      .def_readonly("below_limit", &inv::EnergyVerdict::below_limit, "T + V_b < E_max: E_tot is held to E_max")
      .def_readonly("energy_excess", &inv::EnergyVerdict::energy_excess, "(E_tot - E_max) / E_max, or -inf")
      .def_readonly("injected_power", &inv::EnergyVerdict::injected_power, "tau_o^T qd at the limit, W, or -inf")
      .def_readonly("ok", &inv::EnergyVerdict::ok)
      .def("__repr__", [](const inv::EnergyVerdict& v) {
        return "EnergyVerdict(below_limit=" + std::string(v.below_limit ? "True" : "False") +
               ", energy_excess=" + std::to_string(v.energy_excess) +
               ", injected_power=" + std::to_string(v.injected_power) + ", ok=" + (v.ok ? "True" : "False") + ")";
      });
  py::class_<inv::PowerVerdict>(m, "PowerVerdict", "One sample against the power limit (check_power).")
      .def_readonly("power_excess", &inv::PowerVerdict::power_excess, "(P - P_max) / P_max")
      .def_readonly("ok", &inv::PowerVerdict::ok)
      .def("__repr__", [](const inv::PowerVerdict& v) {
        return "PowerVerdict(power_excess=" + std::to_string(v.power_excess) + ", ok=" + (v.ok ? "True" : "False") +
               ")";
      });
  m.def("invariants_check_energy", &inv::check_energy, py::arg("kinetic_energy"), py::arg("barrier_energy"),
        py::arg("total_energy"), py::arg("delivered_power"), py::arg("E_max"), py::arg("tol") = inv::tolerance,
        "While T + V_b < E_max: E_tot <= E_max (1 + tol); from T + V_b >= E_max on: delivered power <= tol W.");
  m.def("invariants_check_power", &inv::check_power, py::arg("delivered_power"), py::arg("P_max"),
        py::arg("tol") = inv::tolerance, "tau_o^T qd <= P_max (1 + tol).");
  m.def("invariants_tank_balance_error", &inv::tank_balance_error, py::arg("stored"), py::arg("initial"),
        py::arg("delivered"), py::arg("discarded"), py::arg("deficit"), py::arg("refilled"),
        "|stored - (initial - delivered - discarded + deficit + refilled)|, J (sums over the tanks).");
  m.def(
      "invariants_tank_ledger_error",
      [](seaic::TankPolicy policy, bool capped, py::handle tank_energy, py::handle ledger, py::handle refilled,
         double stored_total, double initial_total, double delivered, double discarded_total) {
        const FloatArray h = as_float_array(tank_energy, "tank_energy");
        if (h.ndim() != 1 || h.size() == 0)
          throw seaic::InvalidParameter("tank_energy",
                                        "expected one entry per tank (1-D, n >= 1), got shape " + shape_of(h));
        const auto n = static_cast<Eigen::Index>(h.size());
        const Vector l(ledger, n, "ledger"), r(refilled, n, "refilled");
        return inv::tank_ledger_error(policy, capped, Eigen::Map<const Eigen::VectorXd>(h.data(), n), l.map(), r.map(),
                                      stored_total, initial_total, delivered, discarded_total);
      },
      py::arg("policy"), py::arg("capped"), py::arg("tank_energy"), py::arg("ledger"), py::arg("refilled"),
      py::arg("stored_total"), py::arg("initial_total"), py::arg("delivered"), py::arg("discarded_total"),
      "The tanks against the monitor's ledger, J: per_joint and shared entry by entry; budgeted with the refills, "
      "or with a cap the totals. @throws InvalidParameter naming an array of the wrong shape.");
}

}  // namespace seaic_py
