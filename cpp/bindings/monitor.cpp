// seaic.EnergyMonitor, seaic.MonitorConfig, seaic.MonitorReport.
#include "fields.hpp"
#include "seaic/control/monitor_config.hpp"
#include "seaic/safety/energy_monitor.hpp"

namespace seaic_py {

namespace {

using MC = seaic::MonitorConfig;

#define SEAIC_REAL(field, doc)                                                                                      \
  Field<MC> {                                                                                                       \
#field, "float",                                                                                                \
        [](const MC& c)                                                                                             \
             -> py::object { return py::float_(c.field); }, [](MC & c,                                              \
                                                               py::handle v) { c.field = as_real(v, #field); }, doc \
  }
#define SEAIC_FLAG(field, doc)                                                                                     \
  Field<MC> {                                                                                                      \
#field, "bool",                                                                                                \
        [](const MC& c)                                                                                            \
             -> py::object { return py::bool_(c.field); }, [](MC & c,                                              \
                                                              py::handle v) { c.field = as_bool(v, #field); }, doc \
  }

std::vector<Field<MC>> monitor_fields() {
  return {
      SEAIC_REAL(E_max, "J (> 0)."),
      SEAIC_REAL(P_max, "W (> 0)."),
      SEAIC_FLAG(energy_limit, "Check the energy (armed)."),
      SEAIC_FLAG(power_limit, "Check the delivered power (armed)."),
      SEAIC_FLAG(tanks, "Check the tank ledger."),
      SEAIC_FLAG(gravity_compensation, "The torque sent includes G(q): the monitor subtracts its own."),
      SEAIC_FLAG(kinetic_energy_includes_armature, "The kinetic energy with the model's armature."),
      Field<MC>{"tank_initial_energy", "numpy.typing.ArrayLike",
                [](const MC& c) -> py::object {
                  if (c.tank_initial_energy.size() == 1) return py::float_(c.tank_initial_energy(0));
                  return read_only(c.tank_initial_energy);
                },
                [](MC& c, py::handle v) {
                  FloatArray a = as_float_array(v, "tank_initial_energy");
                  if (a.ndim() > 1)
                    throw seaic::InvalidParameter("tank_initial_energy", "expected a number or a 1-D array");
                  c.tank_initial_energy = Eigen::Map<const Eigen::VectorXd>(a.data(), a.size());
                },
                "J: one value for every joint, or one per joint."},
      Field<MC>{"tank_max_energy", "float | None",
                [](const MC& c) -> py::object {
                  return c.tank_max_energy ? py::object(py::float_(*c.tank_max_energy)) : py::none();
                },
                [](MC& c, py::handle v) {
                  if (v.is_none())
                    c.tank_max_energy.reset();
                  else
                    c.tank_max_energy = as_real(v, "tank_max_energy");
                },
                "J, or None."},
      Field<MC>{"tank_policy", "TankPolicy", [](const MC& c) -> py::object { return py::cast(c.tank_policy); },
                [](MC& c, py::handle v) { c.tank_policy = as_tank_policy(v, "tank_policy"); },
                "As ControllerParams.tank_policy: one ledger per joint, one for the arm (shared), or per joint "
                "with the budget over all (budgeted)."},
      Field<MC>{"torque_limit", "numpy.typing.ArrayLike | None",
                [](const MC& c) -> py::object {
                  return c.torque_limit.size() == 0 ? py::none() : py::object(read_only(c.torque_limit));
                },
                [](MC& c, py::handle v) {
                  if (v.is_none())
                    c.torque_limit.resize(0);
                  else
                    c.torque_limit = any_vector(v, "torque_limit");
                },
                "N m per joint, or None: the gravity compensation subtracted is then the monitor's own G within "
                "+-torque_limit (what a drive can send; as ControllerParams.torque_limit)."},
      SEAIC_REAL(tank_budget, "J (>= 0): the budget a budgeted controller may refill its tanks from."),
      SEAIC_REAL(energy_tolerance, "Relative tolerance on E_max."),
      SEAIC_REAL(power_tolerance, "Relative tolerance on P_max."),
      SEAIC_REAL(tank_tolerance, "J: a ledger below minus this is a violation."),
      Field<MC>{"payload", "Payload", [](const MC& c) -> py::object { return py::cast(c.payload); },
                [](MC& c, py::handle v) {
                  if (!py::isinstance<seaic::Payload>(v)) throw py::type_error("payload: expected a seaic.Payload");
                  c.payload = v.cast<seaic::Payload>();
                },
                "A payload at the tip beyond the model's."},
  };
}
#undef SEAIC_REAL
#undef SEAIC_FLAG

MC default_config() {
  return MC{};
}

py::dict record_dict(const seaic::ViolationRecord& r) {
  py::dict d;
  d["count"] = r.count;
  d["first_step"] = r.first_step;
  d["first_time"] = r.count ? py::object(py::float_(r.first_time)) : py::none();
  d["worst_excess"] = r.worst_excess;
  d["worst_time"] = r.count ? py::object(py::float_(r.worst_time)) : py::none();
  return d;
}

py::dict report_dict(const seaic::MonitorReport& r) {
  py::dict d;
  d["ok"] = r.ok();
  d["steps"] = r.steps;
  d["energy"] = record_dict(r.energy);
  d["power"] = record_dict(r.power);
  d["tank"] = record_dict(r.tank);
  d["max_kinetic_energy_J"] = r.max_kinetic_energy;
  d["max_total_energy_J"] = r.max_total_energy;
  d["max_delivered_power_W"] = r.max_delivered_power;
  d["min_tank_ledger_J"] = r.min_tank_ledger;
  d["delivered_energy_J"] = r.delivered_energy;
  return d;
}

}  // namespace

void bind_monitor(py::module_& m) {
  bind_fields<MC>(m, "MonitorConfig", monitor_fields(), "What the EnergyMonitor is told (keyword arguments only).",
                  &default_config)
      .def_static("from_params", &seaic::monitor_config, py::arg("params"),
                  "The configuration matching a controller's parameters.")
      .def_static(
          "from_params", [](const Snapshot<seaic::ControllerParams>& s) { return seaic::monitor_config(s.value); },
          py::arg("params"))
      .def("validate", &MC::validate, py::arg("dof"));

  using VR = seaic::ViolationRecord;
  py::class_<VR>(m, "ViolationRecord", "One kind of violation over a run.")
      .def_readonly("count", &VR::count, "samples in violation")
      .def_readonly("first_step", &VR::first_step, "sample index of the first (-1: none)")
      .def_readonly("first_time", &VR::first_time, "s")
      .def_readonly("worst_excess", &VR::worst_excess, "J or W over the limit")
      .def_readonly("worst_time", &VR::worst_time, "s");
  using R = seaic::MonitorReport;
  py::class_<R>(m, "MonitorReport", "What the EnergyMonitor saw since reset().")
      .def_readonly("steps", &R::steps)
      .def_readonly("energy", &R::energy)
      .def_readonly("power", &R::power)
      .def_readonly("tank", &R::tank)
      .def_readonly("max_kinetic_energy", &R::max_kinetic_energy)
      .def_readonly("max_total_energy", &R::max_total_energy)
      .def_readonly("max_delivered_power", &R::max_delivered_power)
      .def_readonly("min_tank_ledger", &R::min_tank_ledger)
      .def_readonly("delivered_energy", &R::delivered_energy)
      .def_property_readonly("ok", &R::ok)
      .def("as_dict", &report_dict);

  using E = seaic::EnergyMonitor;
  py::class_<E>(m, "EnergyMonitor", R"doc(
An independent energy monitor: from the measured q, qd, the torque actually sent, the model and the limits
(and the spring energy the controller reports), with its own code path (KDL's solvers), it counts each
violation with its time: energy above E_max, delivered power above P_max, energy delivered beyond the tanks'
initial energy plus what was returned to them. See docs/safety.md.)doc")
      .def(py::init([](const PyRobotModel& model, const MC& c) { return std::make_unique<E>(model.model, c); }),
           py::arg("model"), py::arg("config"))
      .def(
          "reset", [](E& e, ArrayLike q) { e.reset(Vector(q.obj, e.tank_ledger().size(), "q").map()); }, py::arg("q"))
      .def(
          "arm",
          [](E& e, Flag energy, Flag power) {
            e.arm(as_bool(energy.obj, "energy_limit"), as_bool(power.obj, "power_limit"));
          },
          py::arg("energy_limit"), py::arg("power_limit"))
      .def("mark_held", &E::mark_held,
           "The next update()'s torque is the drive's held command (a dropped cycle): its tau_o is the one computed "
           "when it was sent.")
      .def(
          "update",
          [](E& e, Real t, ArrayLike q, ArrayLike qd, ArrayLike torque, Real spring_energy) {
            const FloatArray qa = as_float_array(q.obj, "q"), qda = as_float_array(qd.obj, "qd"),
                             ta = as_float_array(torque.obj, "torque");
            auto view = [](const FloatArray& a) { return Eigen::Map<const Eigen::VectorXd>(a.data(), a.size()); };
            return e.update(as_real(t.obj, "t"), view(qa), view(qda), view(ta),
                            as_real(spring_energy.obj, "spring_energy"));
          },
          py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("torque"), py::arg("spring_energy"),
          "One sample; returns True if it violates nothing (a wrong size counts as a violation).")
      .def_property_readonly("report", [](const E& e) { return e.report(); })
      .def("report_dict", [](const E& e) { return report_dict(e.report()); })
      .def("set_payload", &E::set_payload, py::arg("payload"), "A payload at the tip beyond the model's, from now on.")
      .def_property_readonly("tank_ledger", [](const E& e) { return read_only(e.tank_ledger()); })
      .def_property_readonly("kinetic_energy", &E::kinetic_energy)
      .def_property_readonly("total_energy", &E::total_energy)
      .def_property_readonly("delivered_power", &E::delivered_power)
      .def_property_readonly("config", [](const E& e) { return e.config(); });
}

}  // namespace seaic_py
