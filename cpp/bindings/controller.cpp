// seaic.SpatialSpring, seaic.Telemetry, seaic.Controller, seaic.OneDofController.
#include "seaic/control/controller.hpp"

#include <type_traits>

#include "fields.hpp"
#include "seaic/checks.hpp"
#include "seaic/control/one_dof_controller.hpp"
#include "seaic/control/spatial_spring.hpp"

namespace seaic_py {

namespace {

Eigen::Matrix3d symmetric3(py::handle obj, const char* name) {
  const Eigen::Matrix3d K = Matrix(obj, 3, 3, name).map();
  seaic::checks::finite(K, name);
  seaic::checks::symmetric(K, name);
  return K;
}

}  // namespace

// A relative pose the spring can take: rigid and finite, else InvalidParameter naming it.
Eigen::Matrix4d rigid_pose(ArrayLike H, const char* name) {
  const Eigen::Matrix4d pose = Matrix(H.obj, 4, 4, name).map();
  switch (seaic::SpatialSpring::check_pose(pose)) {
    case seaic::SpatialSpring::Pose::nonfinite: throw seaic::InvalidParameter(name, "contains NaN or Inf");
    case seaic::SpatialSpring::Pose::not_rigid:
      throw seaic::InvalidParameter(name,
                                    "is not a rigid transform (orthonormal rotation with det 1, last row [0 0 0 1])");
    case seaic::SpatialSpring::Pose::ok: break;
  }
  return pose;
}

void bind_spring(py::module_& m) {
  using S = seaic::SpatialSpring;
  py::class_<S>(m, "SpatialSpring", R"doc(
The geometric spatial spring on SE(3) (paper eqs. 7-11, 16-17 with the corrections of docs/controller.md).

H_tv = inv(H_v0) @ H_t0 is the tip in the virtual frame; wrench() is [moment; force] on the manipulator in tip
coordinates (the paper's order), energy() in J (0 at H_tv = I).)doc")
      .def(py::init([](ArrayLike K_o, ArrayLike K_t, ArrayLike K_c) {
             return S(symmetric3(K_o.obj, "K_o"), symmetric3(K_t.obj, "K_t"), symmetric3(K_c.obj, "K_c"));
           }),
           py::kw_only(), py::arg("K_o"), py::arg("K_t"), py::arg("K_c"),
           "Rotational (N m/rad), translational (N/m) and coupling stiffness, 3x3 symmetric.")
      .def(
          "wrench", [](const S& s, ArrayLike H) { return seaic::Vector6d(s.wrench(rigid_pose(H, "H_tv"))); },
          py::arg("H_tv"),
          "W^t = [m; f] (6,), N m and N, tip coordinates. Raises InvalidParameter for a non-rigid H_tv.")
      .def(
          "energy", [](const S& s, ArrayLike H) { return s.energy(rigid_pose(H, "H_tv")); }, py::arg("H_tv"),
          "V(H_tv), J. Raises InvalidParameter for a non-rigid H_tv.")
      .def(
          "at_rotational_saddle",
          [](const S& s, ArrayLike H, double tolerance) {
            return s.at_rotational_saddle(rigid_pose(H, "H_tv"), tolerance);
          },
          py::arg("H_tv"), py::arg("tolerance") = 1e-6,
          "True where the rotation error is pi about an eigenvector of G_o: no moment, an unstable equilibrium.")
      .def_property_readonly(
          "G_o", [](const S& s) { return read_only(s.G_o()); }, "co-stiffness tr(K_o)/2 I - K_o")
      .def_property_readonly(
          "G_t", [](const S& s) { return read_only(s.G_t()); }, "co-stiffness tr(K_t)/2 I - K_t")
      .def_property_readonly(
          "G_c", [](const S& s) { return read_only(s.G_c()); }, "co-stiffness tr(K_c)/2 I - K_c");
}

namespace {

// A telemetry value as Python sees it: numbers as they are, vectors and matrices as read-only arrays.
template <typename V>
auto python_value(const V& v) {
  if constexpr (std::is_base_of_v<Eigen::EigenBase<V>, V>)
    return read_only(v);
  else
    return v;
}

py::dict telemetry_dict(const seaic::Telemetry& t) {
  py::dict d;
  seaic::for_each_telemetry_field(
      [&](const char* name, auto member, const char*) { d[name] = python_value(t.*member); });
  seaic::for_each_status_flag(
      [&](const char* name, auto member, const char*) { d[name] = python_value(t.status.*member); });
  return d;
}

}  // namespace

void bind_telemetry(py::module_& m) {
  py::enum_<seaic::Fault>(m, "Fault", "Why a step is in its fault state (latched until reset, except no_reference).")
      .value("none", seaic::Fault::none)
      .value("nonfinite_state", seaic::Fault::nonfinite_state)
      .value("nonfinite_reference", seaic::Fault::nonfinite_reference)
      .value("invalid_reference", seaic::Fault::invalid_reference)
      .value("wrong_size", seaic::Fault::wrong_size)
      .value("model_failure", seaic::Fault::model_failure)
      .value("nonfinite_output", seaic::Fault::nonfinite_output)
      .value("no_reference", seaic::Fault::no_reference)
      .value("energy_overdraft", seaic::Fault::energy_overdraft);

  using SS = seaic::StepStatus;
  py::class_<SS> status(m, "StepStatus", "Status flags of one step (see docs/controller.md).");
  seaic::for_each_status_flag([&status](const char* name, auto member, const char* doc) {
    status.def_property_readonly(
        name, [member](const SS& s) { return python_value(s.*member); }, doc);
  });

  using T = seaic::Telemetry;
  py::class_<T> cls(m, "Telemetry", "A snapshot of what one Controller step computed (J, W, N m, m, rad).");
  seaic::for_each_telemetry_field([&cls](const char* name, auto member, const char* doc) {
    cls.def_property_readonly(
        name, [member](const T& t) { return python_value(t.*member); }, doc);
  });
  cls.def_readonly("status", &T::status)
      .def("as_dict", &telemetry_dict, "Every field (and status flag) in a dict, for logging.");
}

namespace {

void bind_controller_setup(py::class_<seaic::Controller>& cls) {
  using C = seaic::Controller;
  cls.def(py::init([](const PyRobotModel& model, const seaic::ControllerParams& p) {
            return std::make_unique<C>(model.model, p);
          }),
          py::arg("model"), py::arg("params"), "Raises seaic.InvalidParameter if params.validate(model.dof) fails.")
      .def_static(
          "check_reference", [](ArrayLike H) { return C::check_reference(Matrix(H.obj, 4, 4, "H_v0").map()); },
          py::arg("H_v0"), "Fault.none, or why the reference would fault.")
      .def(
          "set_reference", [](C& c, ArrayLike H) { return c.set_reference(Matrix(H.obj, 4, 4, "H_v0").map()); },
          py::arg("H_v0"),
          "Sets the reference H_v^0 (4x4, base frame). Returns False for a reference whose use would fault "
          "(not finite, not rigid, farther than 1e6 m); the next step then faults.")
      .def_property_readonly("reference", [](const C& c) { return read_only(c.reference()); })
      .def(
          "reset", [](C& c, ArrayLike q) { c.reset(Vector(q.obj, c.dof(), "q").map()); }, py::arg("q"),
          "Starts a run at q: tanks to their initial energy, fault cleared (the rate limit ramps from the last "
          "torque).")
      .def("set_params", &C::set_params, py::arg("params"),
           "Replaces every parameter from the next step on (raises seaic.InvalidParameter and keeps the old ones).")
      .def(
          "set_params", [](C& c, const Snapshot<seaic::ControllerParams>& s) { c.set_params(s.value); },
          py::arg("params"))
      .def("publish_params", &C::publish_params, py::arg("params"),
           "From another thread: validates and hands over parameters; the next step applies them whole.")
      .def(
          "publish_reference", [](C& c, ArrayLike H) { c.publish_reference(Matrix(H.obj, 4, 4, "H_v0").map()); },
          py::arg("H_v0"), "From another thread: validates (raises seaic.InvalidParameter) and hands over a reference.")
      .def(
          "set_energy_limit", [](C& c, Flag on) { c.set_energy_limit(as_bool(on.obj, "on")); }, py::arg("on"))
      .def(
          "set_power_limit", [](C& c, Flag on) { c.set_power_limit(as_bool(on.obj, "on")); }, py::arg("on"));
}

void bind_controller_step(py::class_<seaic::Controller>& cls) {
  using C = seaic::Controller;
  cls.def(
         "step",
         [](C& c, ArrayLike q, ArrayLike qd) {
           const Vector qv(q.obj, c.dof(), "q"), qdv(qd.obj, c.dof(), "qd");
           const Eigen::VectorXd& tau = c.step(qv.map(), qdv.map());
           return recycled_vector(tau.data(), tau.size());  // no Eigen temporary, no NumPy allocation in a loop
         },
         py::arg("q"), py::arg("qd"),
         "One control step at the measured q (rad), qd (rad/s); returns the torque to send (n,), N m, gravity "
         "compensation included when on. Never raises for NaN/Inf: the fault is in telemetry.status. The array is "
         "new or one this controller's module returned before and nothing references any more (no allocation in a "
         "loop); a weak reference to a dropped result may therefore see it change.")
      .def_property_readonly(
          "telemetry", [](const C& c) { return seaic::Telemetry(c.telemetry()); }, "A snapshot of the last step.")
      .def(
          "telemetry_dict", [](const C& c) { return telemetry_dict(c.telemetry()); },
          "The last step's telemetry as a dict.")
      .def_property_readonly(
          "params", [](const C& c) { return Snapshot<seaic::ControllerParams>{c.params()}; },
          "A read-only snapshot of the parameters in force; params.copy() is editable.")
      .def_property_readonly("dof", &C::dof)
      .def_property_readonly(
          "tank_energy", [](const C& c) { return read_only(c.tanks().energy()); }, "J (n,)")
      .def_property_readonly(
          "tank_discarded", [](const C& c) { return read_only(c.tanks().discarded()); }, "J (n,)")
      .def_property_readonly(
          "tank_deficit", [](const C& c) { return read_only(c.tanks().deficit()); }, "J (n,)")
      .def_property_readonly(
          "tank_refilled", [](const C& c) { return read_only(c.tanks().refilled()); },
          "J (n,): what the budget added to each tank since reset")
      .def_property_readonly(
          "total_tank_energy", [](const C& c) { return c.tanks().total_energy(); },
          "J: the sum of the tanks (shared: the reservoir)")
      .def_property_readonly("budget_spent", &C::budget_spent, "J: what the budgeted tanks received since reset")
      .def("release_contact", &C::release_contact,
           "Lets a latched contact reaction (retract, stop) go: the spring pulls to the set reference again.")
      .def(
          "protective_stop",
          [](C& c, py::handle category) {
            if (!py::isinstance<py::int_>(category) || py::isinstance<py::bool_>(category))
              throw py::type_error("protective_stop: category must be the int 1 or 2");
            const int k = category.cast<int>();
            if (k != 1 && k != 2)
              throw seaic::InvalidParameter(
                  "category",
                  "must be 1 (brake, then gravity compensation, damping and the barriers only) or 2 "
                  "(brake, then hold the stopped pose), got " +
                      std::to_string(k));
            c.protective_stop(k == 1 ? C::StopCategory::category_1 : C::StopCategory::category_2);
          },
          py::arg("category") = 2,
          "Starts a protective stop from the next step on (IEC 60204-1 category 1 or 2): the spring is dropped and "
          "the arm braked dissipatively to rest within telemetry.stop_time_bound / stop_distance_bound; then "
          "category 2 holds the stopped pose with the spring, category 1 sends gravity compensation only. In force "
          "until resume(), across reset(). Safe from any thread.")
      .def("resume", &C::resume,
           "Ends a protective stop from the next step on: the spring pulls to the reference again (under lambda).");
}

}  // namespace

void bind_controller(py::module_& m) {
  // module_local: a call finds the class in this module's own registry, without the global lookup pybind11 makes
  // for every `self` otherwise (about 50 ns of a step called from Python).
  py::class_<seaic::Controller> cls(m, "Controller", py::module_local(), R"doc(
The Safety- and Energy-Aware Impedance Controller (docs/controller.md has the control law).

Controller(model, params); set_reference(H_v0); reset(q); step(q, qd) -> torque. step never raises for NaN/Inf
input: it reports a latched fault in telemetry.status and returns the safe stop (gravity compensation plus
damping). A wrong-size q or qd raises seaic.InvalidParameter, a non-numeric one TypeError.)doc");
  bind_controller_setup(cls);
  bind_controller_step(cls);
}

void bind_one_dof(py::module_& m) {
  using T = seaic::OneDofTelemetry;
  py::class_<T>(m, "OneDofTelemetry", "What one OneDofController step computed (J, W, N, m).")
#define SEAIC_FIELD(name) .def_readonly(#name, &T::name)
      SEAIC_FIELD(kinetic_energy) SEAIC_FIELD(initial_potential_energy) SEAIC_FIELD(potential_energy)
          SEAIC_FIELD(total_energy) SEAIC_FIELD(stiffness) SEAIC_FIELD(energy_scale) SEAIC_FIELD(damping)
              SEAIC_FIELD(damping_scale) SEAIC_FIELD(controller_power) SEAIC_FIELD(tank_energy)
                  SEAIC_FIELD(tank_deficit) SEAIC_FIELD(delivered_energy) SEAIC_FIELD(force_before_tank)
                      SEAIC_FIELD(force) SEAIC_FIELD(energy_limit_active) SEAIC_FIELD(power_limit_active)
                          SEAIC_FIELD(tank_depleted) SEAIC_FIELD(tank_guard_active) SEAIC_FIELD(damping_capped)
                              SEAIC_FIELD(fault) SEAIC_FIELD(fault_code)
#undef SEAIC_FIELD
                                  ;
  using C = seaic::OneDofController;
  py::class_<C>(m, "OneDofController", R"doc(
The 1-DOF safety- and energy-aware impedance controller for a mass on a line (paper eqs. 1-5, 24-26), on the
arm's safety layer and tank core. set_reference(x_d); reset(x); step(x, xd) -> force (N).)doc")
      .def(py::init<const seaic::OneDofParams&>(), py::arg("params"))
      .def(
          "set_reference", [](C& c, Real x) { c.set_reference(as_real(x.obj, "x_d")); }, py::arg("x_d"), "m")
      .def_property_readonly("reference", &C::reference)
      .def(
          "reset", [](C& c, Real x) { c.reset(as_real(x.obj, "x")); }, py::arg("x"), "m")
      .def(
          "step", [](C& c, Real x, Real xd) { return c.step(as_real(x.obj, "x"), as_real(xd.obj, "xd")); },
          py::arg("x"), py::arg("xd"), "One step at x (m), xd (m/s); returns the force, N.")
      .def_property_readonly("telemetry", [](const C& c) { return c.telemetry(); })
      .def_property_readonly(
          "params", [](const C& c) { return Snapshot<seaic::OneDofParams>{c.params()}; },
          "A read-only snapshot; params.copy() is editable.")
      .def("set_params", &C::set_params, py::arg("params"));
}

}  // namespace seaic_py
