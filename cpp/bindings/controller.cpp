// seaic.SpatialSpring, seaic.Telemetry, seaic.Controller, seaic.OneDofController.
#include "seaic/control/controller.hpp"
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

py::dict telemetry_dict(const seaic::Telemetry& t) {
  py::dict d;
  d["kinetic_energy"] = t.kinetic_energy;
  d["initial_potential_energy"] = t.initial_potential_energy;
  d["potential_energy"] = t.potential_energy;
  d["posture_energy"] = t.posture_energy;
  d["total_energy"] = t.total_energy;
  d["energy_scale"] = t.energy_scale;
  d["controller_power"] = t.controller_power;
  d["damping_scale"] = t.damping_scale;
  d["damping_power"] = t.damping_power;
  d["damping_cap_ratio"] = t.damping_cap_ratio;
  d["delivered_power"] = t.delivered_power;
  d["delivered_energy"] = t.delivered_energy;
  d["total_tank_deficit"] = t.total_tank_deficit;
  d["unforeseen_work"] = t.unforeseen_work;
  d["payload_error_N"] = t.payload_error_N;
  d["inertia_mismatch_joint"] = t.inertia_mismatch_joint;
  d["overdraft_joint"] = t.overdraft_joint;
  d["total_tank_energy"] = t.total_tank_energy;
  d["task_energy_rate"] = t.task_energy_rate;
  d["budget_remaining"] = t.budget_remaining;
  d["refill_power"] = t.refill_power;
  d["position_error"] = t.position_error;
  d["orientation_error"] = t.orientation_error;
  d["tip_speed"] = t.tip_speed;
  d["reflected_mass"] = t.reflected_mass;
  d["collision_energy"] = t.collision_energy;
  d["collision_force"] = t.collision_force;
  d["barrier_energy"] = t.barrier_energy;
  d["speed_scale"] = t.speed_scale;
  d["stop_time_bound"] = t.stop_time_bound;
  d["stop_distance_bound"] = t.stop_distance_bound;
  d["tank_energy"] = read_only(t.tank_energy);
  d["tank_deficit"] = read_only(t.tank_deficit);
  d["damping_torque"] = read_only(t.damping_torque);
  d["torque_before_tanks"] = read_only(t.torque_before_tanks);
  d["gravity_torque"] = read_only(t.gravity_torque);
  d["torque"] = read_only(t.torque);
  d["spring_wrench"] = read_only(t.spring_wrench);
  d["tip_pose"] = read_only(t.tip_pose);
  d["external_torque"] = read_only(t.external_torque);
  d["external_wrench"] = read_only(t.external_wrench);
  d["contact_time"] = t.contact_time;
  const seaic::StepStatus& s = t.status;
  d["energy_limit_active"] = s.energy_limit_active;
  d["power_limit_active"] = s.power_limit_active;
  d["damping_capped"] = s.damping_capped;
  d["spring_power_limited"] = s.spring_power_limited;
  d["delivered_power_limited"] = s.delivered_power_limited;
  d["tank_guard_active"] = s.tank_guard_active;
  d["torque_limit_active"] = s.torque_limit_active;
  d["torque_rate_limit_active"] = s.torque_rate_limit_active;
  d["gravity_limited"] = s.gravity_limited;
  d["fault"] = s.fault;
  d["fault_code"] = s.fault_code;
  d["tank_depleted"] = read_only(s.tank_depleted);
  d["contact"] = s.contact;
  d["contact_reaction_active"] = s.contact_reaction_active;
  d["rotational_saddle"] = s.rotational_saddle;
  d["inertia_fallback"] = s.inertia_fallback;
  d["payload_mismatch"] = s.payload_mismatch;
  d["joint_limit_active"] = s.joint_limit_active;
  d["zone_active"] = s.zone_active;
  d["speed_limit_active"] = s.speed_limit_active;
  d["stopping"] = s.stopping;
  d["protective_stop"] = s.protective_stop;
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
  py::class_<SS>(m, "StepStatus", "Status flags of one step (see docs/controller.md).")
      .def_readonly("energy_limit_active", &SS::energy_limit_active)
      .def_readonly("power_limit_active", &SS::power_limit_active)
      .def_readonly("damping_capped", &SS::damping_capped)
      .def_readonly("spring_power_limited", &SS::spring_power_limited)
      .def_readonly("delivered_power_limited", &SS::delivered_power_limited)
      .def_readonly("tank_guard_active", &SS::tank_guard_active)
      .def_readonly("torque_limit_active", &SS::torque_limit_active)
      .def_readonly("torque_rate_limit_active", &SS::torque_rate_limit_active)
      .def_readonly("gravity_limited", &SS::gravity_limited)
      .def_readonly("fault", &SS::fault)
      .def_readonly("fault_code", &SS::fault_code)
      .def_readonly("contact", &SS::contact, "a contact is detected (with hysteresis)")
      .def_readonly("rotational_saddle", &SS::rotational_saddle,
                    "the rotation error is pi about an eigen-axis of G_o: the spring has no moment (unstable)")
      .def_readonly("contact_reaction_active", &SS::contact_reaction_active, "the configured reaction acts")
      .def_readonly("payload_mismatch", &SS::payload_mismatch,
                    "at rest, the observer's force along gravity exceeds contact.payload_threshold")
      .def_readonly("inertia_fallback", &SS::inertia_fallback,
                    "the step counts on the links only: a period proved the plant lighter than declared (to reset)")
      .def_readonly("joint_limit_active", &SS::joint_limit_active,
                    "a joint is inside params.joint_limit_margin of a limit: its barrier acts")
      .def_readonly("zone_active", &SS::zone_active, "the TCP or a listed point is inside a zone's margin")
      .def_readonly("speed_limit_active", &SS::speed_limit_active,
                    "the spring was scaled to keep the TCP within params.tcp_speed_limit")
      .def_readonly("stopping", &SS::stopping, "a protective stop is braking the arm, until it is at rest")
      .def_readonly("protective_stop", &SS::protective_stop, "a protective stop is in force (until resume())")
      .def_property_readonly("tank_depleted", [](const SS& s) { return read_only(s.tank_depleted); });

  using T = seaic::Telemetry;
  auto vec = [](Eigen::VectorXd T::*field) { return [field](const T& t) { return read_only(t.*field); }; };
  py::class_<T>(m, "Telemetry", "A snapshot of what one Controller step computed (J, W, N m, m, rad).")
      .def_readonly("kinetic_energy", &T::kinetic_energy)
      .def_readonly("initial_potential_energy", &T::initial_potential_energy)
      .def_readonly("potential_energy", &T::potential_energy)
      .def_readonly("posture_energy", &T::posture_energy)
      .def_readonly("total_energy", &T::total_energy)
      .def_readonly("energy_scale", &T::energy_scale)
      .def_readonly("controller_power", &T::controller_power)
      .def_readonly("damping_scale", &T::damping_scale)
      .def_readonly("damping_power", &T::damping_power)
      .def_readonly("damping_cap_ratio", &T::damping_cap_ratio)
      .def_readonly("delivered_power", &T::delivered_power)
      .def_readonly("delivered_energy", &T::delivered_energy)
      .def_readonly("total_tank_deficit", &T::total_tank_deficit)
      .def_readonly("payload_error_N", &T::payload_error_N,
                    "N: the observer's tip force along gravity, the weight carried beyond the declared payload")
      .def_readonly("unforeseen_work", &T::unforeseen_work,
                    "J: the last period's work beyond the most it could do on the declared plant (<= 0; NaN: none)")
      .def_readonly("inertia_mismatch_joint", &T::inertia_mismatch_joint,
                    "the joint that set off the inertia fallback, or -1")
      .def_readonly("overdraft_joint", &T::overdraft_joint, "the joint overdrawn when energy_overdraft latched, or -1")
      .def_readonly("total_tank_energy", &T::total_tank_energy, "J: the sum of the tanks (shared: the reservoir)")
      .def_readonly("task_energy_rate", &T::task_energy_rate,
                    "W: the energy rate the task draws, averaged over params.task_energy_window")
      .def_readonly("budget_remaining", &T::budget_remaining, "J: what is left of params.tank_budget (budgeted)")
      .def_readonly("refill_power", &T::refill_power, "W: this step's refill from the budget")
      .def_readonly("position_error", &T::position_error)
      .def_readonly("orientation_error", &T::orientation_error)
      .def_readonly("tip_speed", &T::tip_speed, "m/s")
      .def_readonly("reflected_mass", &T::reflected_mass, "kg, along the tip's velocity (or the spring's force)")
      .def_readonly("collision_energy", &T::collision_energy, "1/2 mu v^2 for params.body_region, J")
      .def_readonly("collision_force", &T::collision_force, "sqrt(2 k E): predicted transient contact force, N")
      .def_readonly("barrier_energy", &T::barrier_energy,
                    "J: the joint-range and zone barriers' stored energy (part of total_energy)")
      .def_readonly("speed_scale", &T::speed_scale, "sigma in [0, 1]: the share of the spring the speed limit passed")
      .def_readonly("stop_time_bound", &T::stop_time_bound,
                    "s: the most a protective stop started now needs until the TCP is below params.stop_rest_speed")
      .def_readonly("stop_distance_bound", &T::stop_distance_bound,
                    "m: the most the TCP travels in a protective stop started now")
      .def_property_readonly("spring_wrench", [](const T& t) { return read_only(t.spring_wrench); })
      .def_property_readonly("tip_pose", [](const T& t) { return read_only(t.tip_pose); })
      .def_property_readonly(
          "external_torque", [](const T& t) { return read_only(t.external_torque); },
          "The momentum observer's tau_ext estimate, N m (n,)")
      .def_property_readonly(
          "external_wrench", [](const T& t) { return read_only(t.external_wrench); },
          "The estimated external wrench [m; f] at the tip, tip coordinates (6,)")
      .def_readonly("contact_time", &T::contact_time, "s since reset when the contact in force was detected (NaN)")
      .def_property_readonly("tank_energy", vec(&T::tank_energy))
      .def_property_readonly("tank_deficit", vec(&T::tank_deficit))
      .def_property_readonly("damping_torque", vec(&T::damping_torque))
      .def_property_readonly("torque_before_tanks", vec(&T::torque_before_tanks))
      .def_property_readonly("gravity_torque", vec(&T::gravity_torque))
      .def_property_readonly("torque", vec(&T::torque))
      .def_readonly("status", &T::status)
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
