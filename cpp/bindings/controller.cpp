#include <pybind11/stl.h>

#include "bindings.hpp"
#include "seaic/controller.hpp"
#include "seaic/one_dof_controller.hpp"
#include "seaic/spatial_spring.hpp"

namespace seaic_py {

std::shared_ptr<const seaic::RobotModel> model_of(const py::object& obj);

namespace {

Eigen::Matrix3d matrix3(py::handle obj, const char* name) { return Matrix(obj, 3, 3, name).map(); }
Eigen::Matrix4d matrix4(py::handle obj, const char* name) { return Matrix(obj, 4, 4, name).map(); }

Eigen::MatrixXd any_matrix(py::handle obj, const char* name) {
  auto arr = as_float_array(obj, name);
  if (arr.ndim() != 2) throw seaic::InvalidParameter(name, "expected a 2-D array, got shape " + shape_of(arr));
  return Eigen::Map<const RowMatrix>(arr.data(), arr.shape(0), arr.shape(1));
}

// Sets attributes from keyword arguments, so that Params(K_t=..., E_max=...) works; unknown names are
// a TypeError, like any Python constructor.
void apply_kwargs(py::object self, const py::kwargs& kwargs) {
  for (auto item : kwargs) {
    const std::string key = py::str(item.first);
    if (!py::hasattr(self, key.c_str()) || key.rfind("_", 0) == 0)
      throw py::type_error("unexpected keyword argument '" + key + "'");
    self.attr(key.c_str()) = item.second;
  }
}

// Params(**fields): a default object, then each field set through its Python property (so that the
// same conversions and checks apply).
template <typename Params>
Params from_kwargs(const py::kwargs& kwargs) {
  py::object obj = py::cast(Params());
  apply_kwargs(obj, kwargs);
  return obj.cast<Params>();
}

py::dict telemetry_dict(const seaic::Telemetry& t) {
  py::dict d;
  d["kinetic_energy"] = t.kinetic_energy;
  d["initial_potential_energy"] = t.initial_potential_energy;
  d["potential_energy"] = t.potential_energy;
  d["total_energy"] = t.total_energy;
  d["energy_scale"] = t.energy_scale;
  d["controller_power"] = t.controller_power;
  d["damping_scale"] = t.damping_scale;
  d["delivered_power"] = t.delivered_power;
  d["position_error"] = t.position_error;
  d["orientation_error"] = t.orientation_error;
  d["tank_energy"] = Eigen::VectorXd(t.tank_energy);
  d["torque_before_tanks"] = Eigen::VectorXd(t.torque_before_tanks);
  d["gravity_torque"] = Eigen::VectorXd(t.gravity_torque);
  d["torque"] = Eigen::VectorXd(t.torque);
  d["spring_wrench"] = Eigen::VectorXd(t.spring_wrench);
  d["tip_pose"] = Eigen::Matrix4d(t.tip_pose);
  d["energy_limit_active"] = t.status.energy_limit_active;
  d["power_limit_active"] = t.status.power_limit_active;
  d["tank_guard_active"] = t.status.tank_guard_active;
  d["torque_limit_active"] = t.status.torque_limit_active;
  d["torque_rate_limit_active"] = t.status.torque_rate_limit_active;
  d["fault"] = t.status.fault;
  d["fault_code"] = std::string(seaic::to_string(t.status.fault_code));
  d["tank_depleted"] = Eigen::Array<bool, Eigen::Dynamic, 1>(t.status.tank_depleted);
  return d;
}

}  // namespace

void bind_controller(py::module_& m) {
  // ---------------------------------------------------------------- SpatialSpring
  py::class_<seaic::SpatialSpring>(m, "SpatialSpring", R"doc(
The geometric spatial spring on SE(3) (paper eqs. 7-11, 16-17 with the corrections of docs/controller.md).

SpatialSpring(K_o, K_t, K_c): rotational (N m/rad), translational (N/m) and coupling stiffness, 3x3.
wrench(H_tv) -> (6,) [moment; force] on the manipulator in tip coordinates (the paper's order);
energy(H_tv) -> float, J (0 at H_tv = I). H_tv = inv(H_v0) @ H_t0 is the tip in the virtual frame.)doc")
      .def(py::init([](py::handle K_o, py::handle K_t, py::handle K_c) {
             const Eigen::Matrix3d o = matrix3(K_o, "K_o"), t = matrix3(K_t, "K_t"), c = matrix3(K_c, "K_c");
             for (const auto& [K, name] : {std::pair<const Eigen::Matrix3d&, const char*>{o, "K_o"}, {t, "K_t"}, {c, "K_c"}}) {
               if (!K.allFinite()) throw seaic::InvalidParameter(name, "contains NaN or Inf");
               if ((K - K.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, K.cwiseAbs().maxCoeff()))
                 throw seaic::InvalidParameter(name, "must be symmetric");
             }
             return seaic::SpatialSpring(o, t, c);
           }),
           py::arg("K_o"), py::arg("K_t"), py::arg("K_c"))
      .def("wrench", [](const seaic::SpatialSpring& s, py::handle H) { return seaic::Vector6d(s.wrench(matrix4(H, "H_tv"))); },
           py::arg("H_tv"))
      .def("energy", [](const seaic::SpatialSpring& s, py::handle H) { return s.energy(matrix4(H, "H_tv")); }, py::arg("H_tv"))
      .def_property_readonly("G_o", [](const seaic::SpatialSpring& s) { return Eigen::Matrix3d(s.G_o()); })
      .def_property_readonly("G_t", [](const seaic::SpatialSpring& s) { return Eigen::Matrix3d(s.G_t()); })
      .def_property_readonly("G_c", [](const seaic::SpatialSpring& s) { return Eigen::Matrix3d(s.G_c()); });

  // ---------------------------------------------------------------- ControllerParams
  py::class_<seaic::ControllerParams> params(m, "ControllerParams", R"doc(
Gains, limits and tank settings of seaic.Controller. Defaults: the paper's Section V values (K_t = 1000 I N/m,
K_o = 100 I N m/rad, K_c = 0, E_max = 1 J, P_max = 2 W, tanks at 12 J), except B, which must be set
(n x n, N m s/rad), e.g. ControllerParams(B=50*np.eye(7)) or ControllerParams.paper(7).
Invalid values raise ValueError (seaic.InvalidParameterError, .parameter names the field) in validate()
and when a Controller is built or given them.)doc");
  params.def(py::init(&from_kwargs<seaic::ControllerParams>), "ControllerParams(**fields): defaults, then the given fields.")
      .def_static("paper", &seaic::ControllerParams::paper, py::arg("dof"), "The paper's Section V parameters, B = 50 I.")
      .def("validate", &seaic::ControllerParams::validate, py::arg("dof"))
      .def_property("K_t", [](const seaic::ControllerParams& p) { return p.K_t; },
                    [](seaic::ControllerParams& p, py::handle v) { p.K_t = matrix3(v, "K_t"); }, "N/m, 3x3")
      .def_property("K_o", [](const seaic::ControllerParams& p) { return p.K_o; },
                    [](seaic::ControllerParams& p, py::handle v) { p.K_o = matrix3(v, "K_o"); }, "N m/rad, 3x3")
      .def_property("K_c", [](const seaic::ControllerParams& p) { return p.K_c; },
                    [](seaic::ControllerParams& p, py::handle v) { p.K_c = matrix3(v, "K_c"); }, "N/rad, 3x3")
      .def_property("B", [](const seaic::ControllerParams& p) { return p.B; },
                    [](seaic::ControllerParams& p, py::handle v) { p.B = any_matrix(v, "B"); }, "N m s/rad, n x n")
      .def_readwrite("E_max", &seaic::ControllerParams::E_max, "J")
      .def_readwrite("P_max", &seaic::ControllerParams::P_max, "W")
      .def_readwrite("energy_limit", &seaic::ControllerParams::energy_limit)
      .def_readwrite("power_limit", &seaic::ControllerParams::power_limit)
      .def_readwrite("tanks", &seaic::ControllerParams::tanks)
      .def_readwrite("gravity_compensation", &seaic::ControllerParams::gravity_compensation)
      .def_property(
          "tank_initial_energy",
          [](const seaic::ControllerParams& p) -> py::object {
            if (p.tank_initial_energy.size() == 1) return py::float_(p.tank_initial_energy(0));
            return py::cast(p.tank_initial_energy);
          },
          [](seaic::ControllerParams& p, py::handle v) {
            auto arr = as_float_array(v, "tank_initial_energy");
            if (arr.ndim() > 1) throw seaic::InvalidParameter("tank_initial_energy", "expected a number or a 1-D array");
            p.tank_initial_energy = Eigen::Map<const Eigen::VectorXd>(arr.data(), arr.size());
          },
          "J: one value for all joints, or one per joint")
      .def_readwrite("tank_epsilon", &seaic::ControllerParams::tank_epsilon, "J")
      .def_readwrite("tank_max_energy", &seaic::ControllerParams::tank_max_energy, "J, or None for no bound")
      .def_readwrite("period", &seaic::ControllerParams::period, "s, nominal control period (tank guard, rate limit)")
      .def_property(
          "torque_limit",
          [](const seaic::ControllerParams& p) -> py::object {
            if (p.torque_limit.size() == 0) return py::none();
            return py::cast(p.torque_limit);
          },
          [](seaic::ControllerParams& p, py::handle v) {
            if (v.is_none()) {
              p.torque_limit.resize(0);
              return;
            }
            auto arr = as_float_array(v, "torque_limit");
            if (arr.ndim() != 1) throw seaic::InvalidParameter("torque_limit", "expected a 1-D array (or None)");
            p.torque_limit = Eigen::Map<const Eigen::VectorXd>(arr.data(), arr.size());
          },
          "N m per joint, or None for no limit")
      .def_readwrite("torque_rate_limit", &seaic::ControllerParams::torque_rate_limit, "N m/s, or None")
      .def("__copy__", [](const seaic::ControllerParams& p) { return seaic::ControllerParams(p); })
      .def("copy", [](const seaic::ControllerParams& p) { return seaic::ControllerParams(p); });

  // ---------------------------------------------------------------- Telemetry
  py::enum_<seaic::Fault>(m, "Fault")
      .value("none", seaic::Fault::none)
      .value("nonfinite_state", seaic::Fault::nonfinite_state)
      .value("nonfinite_reference", seaic::Fault::nonfinite_reference)
      .value("invalid_reference", seaic::Fault::invalid_reference)
      .value("wrong_size", seaic::Fault::wrong_size)
      .value("model_failure", seaic::Fault::model_failure)
      .value("nonfinite_output", seaic::Fault::nonfinite_output)
      .value("no_reference", seaic::Fault::no_reference);

  py::class_<seaic::StepStatus>(m, "StepStatus", "Status flags of one step.")
      .def_readonly("energy_limit_active", &seaic::StepStatus::energy_limit_active)
      .def_readonly("power_limit_active", &seaic::StepStatus::power_limit_active)
      .def_readonly("tank_guard_active", &seaic::StepStatus::tank_guard_active)
      .def_readonly("torque_limit_active", &seaic::StepStatus::torque_limit_active)
      .def_readonly("torque_rate_limit_active", &seaic::StepStatus::torque_rate_limit_active)
      .def_readonly("fault", &seaic::StepStatus::fault)
      .def_readonly("fault_code", &seaic::StepStatus::fault_code)
      .def_property_readonly("tank_depleted",
                             [](const seaic::StepStatus& s) { return Eigen::Array<bool, Eigen::Dynamic, 1>(s.tank_depleted); });

  auto vec = [](Eigen::VectorXd seaic::Telemetry::*field) {
    return [field](const seaic::Telemetry& t) { return Eigen::VectorXd(t.*field); };
  };
  py::class_<seaic::Telemetry>(m, "Telemetry", "A snapshot of what one Controller step computed (J, W, N m, m, rad).")
      .def_readonly("kinetic_energy", &seaic::Telemetry::kinetic_energy)
      .def_readonly("initial_potential_energy", &seaic::Telemetry::initial_potential_energy)
      .def_readonly("potential_energy", &seaic::Telemetry::potential_energy)
      .def_readonly("total_energy", &seaic::Telemetry::total_energy)
      .def_readonly("energy_scale", &seaic::Telemetry::energy_scale)
      .def_readonly("controller_power", &seaic::Telemetry::controller_power)
      .def_readonly("damping_scale", &seaic::Telemetry::damping_scale)
      .def_readonly("delivered_power", &seaic::Telemetry::delivered_power)
      .def_readonly("position_error", &seaic::Telemetry::position_error)
      .def_readonly("orientation_error", &seaic::Telemetry::orientation_error)
      .def_property_readonly("spring_wrench", [](const seaic::Telemetry& t) { return seaic::Vector6d(t.spring_wrench); })
      .def_property_readonly("tip_pose", [](const seaic::Telemetry& t) { return Eigen::Matrix4d(t.tip_pose); })
      .def_property_readonly("tank_energy", vec(&seaic::Telemetry::tank_energy))
      .def_property_readonly("torque_before_tanks", vec(&seaic::Telemetry::torque_before_tanks))
      .def_property_readonly("gravity_torque", vec(&seaic::Telemetry::gravity_torque))
      .def_property_readonly("torque", vec(&seaic::Telemetry::torque))
      .def_readonly("status", &seaic::Telemetry::status)
      .def("as_dict", &telemetry_dict, "Every field (and status flag) in a dict, for logging.");

  // ---------------------------------------------------------------- Controller
  py::class_<seaic::Controller>(m, "Controller", R"doc(
The Safety- and Energy-Aware Impedance Controller (see docs/controller.md for the control law).

Controller(model, params); set_reference(H_v0) (4x4, base frame; returns False if H is not a finite rigid
transform, and the next step faults); reset(q); step(q, qd) -> torque (n,), N m, gravity compensation
included when on. step never raises for NaN/Inf input: it reports a latched fault in telemetry.status and
returns gravity compensation only (or zeros). A wrong-size q or qd raises ValueError.)doc")
      .def(py::init([](const py::object& model, const seaic::ControllerParams& p) {
             return std::make_unique<seaic::Controller>(model_of(model), p);
           }),
           py::arg("model"), py::arg("params"))
      .def("set_reference", [](seaic::Controller& c, py::handle H) { return c.set_reference(matrix4(H, "H")); },
           py::arg("H"))
      .def_property_readonly("reference", [](const seaic::Controller& c) { return Eigen::Matrix4d(c.reference()); })
      .def("reset",
           [](seaic::Controller& c, py::handle q) {
             Vector qv(q, c.dof(), "q");
             c.reset(qv.map());
           },
           py::arg("q"))
      .def("step",
           [](seaic::Controller& c, py::handle q, py::handle qd) {
             Vector qv(q, c.dof(), "q");
             Vector qdv(qd, c.dof(), "qd");
             const Eigen::VectorXd& tau = c.step(qv.map(), qdv.map());
             py::array_t<double> out(tau.size());  // one plain numpy allocation, no Eigen temporary
             std::copy(tau.data(), tau.data() + tau.size(), out.mutable_data());
             return out;
           },
           py::arg("q"), py::arg("qd"), "One control step; returns the torque (n,), N m.")
      .def_property_readonly("telemetry", [](const seaic::Controller& c) { return seaic::Telemetry(c.telemetry()); },
                             "A snapshot of the last step.")
      .def("telemetry_dict", [](const seaic::Controller& c) { return telemetry_dict(c.telemetry()); },
           "The last step's telemetry as a dict.")
      .def_property_readonly("params", [](const seaic::Controller& c) { return seaic::ControllerParams(c.params()); },
                             "A copy of the parameters; change them with set_params().")
      .def("set_params", &seaic::Controller::set_params, py::arg("params"),
           "Replace every parameter from the next step on (raises ValueError and keeps the old ones if invalid).")
      .def("publish_params", &seaic::Controller::publish_params, py::arg("params"),
           "From another thread: validate and hand over parameters; the next step applies them whole.")
      .def("publish_reference", [](seaic::Controller& c, py::handle H) { c.publish_reference(matrix4(H, "H")); },
           py::arg("H"), "From another thread: hand over a reference; the next step takes it.")
      .def("set_energy_limit", &seaic::Controller::set_energy_limit, py::arg("on"))
      .def("set_power_limit", &seaic::Controller::set_power_limit, py::arg("on"))
      .def_property_readonly("dof", &seaic::Controller::dof)
      .def_property_readonly("tank_energy", [](const seaic::Controller& c) { return Eigen::VectorXd(c.tanks().energy()); })
      .def_property_readonly("tank_discarded", [](const seaic::Controller& c) { return Eigen::VectorXd(c.tanks().discarded()); })
      .def_property_readonly("tank_deficit", [](const seaic::Controller& c) { return Eigen::VectorXd(c.tanks().deficit()); });

  // ---------------------------------------------------------------- 1-DOF
  py::class_<seaic::OneDofParams>(m, "OneDofParams", "Parameters of OneDofController (kg, N/m, N s/m, J, W, s).")
      .def(py::init(&from_kwargs<seaic::OneDofParams>), "OneDofParams(**fields): defaults, then the given fields.")
      .def("validate", &seaic::OneDofParams::validate)
      .def_readwrite("mass", &seaic::OneDofParams::mass)
      .def_readwrite("stiffness", &seaic::OneDofParams::stiffness)
      .def_readwrite("damping", &seaic::OneDofParams::damping)
      .def_readwrite("E_max", &seaic::OneDofParams::E_max)
      .def_readwrite("P_max", &seaic::OneDofParams::P_max)
      .def_readwrite("energy_limit", &seaic::OneDofParams::energy_limit)
      .def_readwrite("power_limit", &seaic::OneDofParams::power_limit)
      .def_readwrite("tank", &seaic::OneDofParams::tank)
      .def_readwrite("tank_initial_energy", &seaic::OneDofParams::tank_initial_energy)
      .def_readwrite("tank_epsilon", &seaic::OneDofParams::tank_epsilon)
      .def_readwrite("tank_max_energy", &seaic::OneDofParams::tank_max_energy)
      .def_readwrite("period", &seaic::OneDofParams::period);

  py::class_<seaic::OneDofTelemetry>(m, "OneDofTelemetry")
#define SEAIC_FIELD(name) .def_readonly(#name, &seaic::OneDofTelemetry::name)
      SEAIC_FIELD(kinetic_energy) SEAIC_FIELD(initial_potential_energy) SEAIC_FIELD(potential_energy)
      SEAIC_FIELD(total_energy) SEAIC_FIELD(stiffness) SEAIC_FIELD(energy_scale) SEAIC_FIELD(damping)
      SEAIC_FIELD(damping_scale) SEAIC_FIELD(controller_power) SEAIC_FIELD(tank_energy)
      SEAIC_FIELD(force_before_tank) SEAIC_FIELD(force) SEAIC_FIELD(energy_limit_active)
      SEAIC_FIELD(power_limit_active) SEAIC_FIELD(tank_depleted) SEAIC_FIELD(tank_guard_active) SEAIC_FIELD(fault)
#undef SEAIC_FIELD
      ;

  py::class_<seaic::OneDofController>(m, "OneDofController", R"doc(
The 1-DOF safety- and energy-aware impedance controller for a mass on a line (paper eqs. 1-5, 24-26).
OneDofController(params); set_reference(x_d); reset(x); step(x, xd) -> force (N); telemetry.)doc")
      .def(py::init<const seaic::OneDofParams&>(), py::arg("params"))
      .def("set_reference", &seaic::OneDofController::set_reference, py::arg("x_d"))
      .def_property_readonly("reference", &seaic::OneDofController::reference)
      .def("reset", &seaic::OneDofController::reset, py::arg("x"))
      .def("step", &seaic::OneDofController::step, py::arg("x"), py::arg("xd"))
      .def_property_readonly("telemetry", [](const seaic::OneDofController& c) { return c.telemetry(); })
      .def_property_readonly("params", [](const seaic::OneDofController& c) { return c.params(); })
      .def("set_params", &seaic::OneDofController::set_params, py::arg("params"));
}

}  // namespace seaic_py
