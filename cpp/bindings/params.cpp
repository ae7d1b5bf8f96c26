// seaic.ControllerParams and seaic.OneDofParams (and their read-only snapshots).
#include "fields.hpp"
#include "seaic/control/controller_params.hpp"
#include "seaic/control/one_dof_controller.hpp"

namespace seaic_py {
namespace {

using CP = seaic::ControllerParams;
using OP = seaic::OneDofParams;

py::object optional_real(const std::optional<double>& v) {
  return v ? py::object(py::float_(*v)) : py::none();
}
std::optional<double> to_optional_real(py::handle v, const char* name) {
  if (v.is_none()) return std::nullopt;
  return as_real(v, name);
}

#define SEAIC_REAL(S, field, doc)                                                                                   \
  Field<S> {                                                                                                        \
#field, "float",                                                                                                \
        [](const S& p)                                                                                              \
             -> py::object { return py::float_(p.field); }, [](S & p,                                               \
                                                               py::handle v) { p.field = as_real(v, #field); }, doc \
  }
#define SEAIC_FLAG(S, field, doc)                                                                                      \
  Field<S> {                                                                                                           \
#field, "bool",                                                                                                    \
        [](const S& p) -> py::object { return py::bool_(p.field); },                                                   \
                                                                  [](S & p,                                            \
                                                                     py::handle v) { p.field = as_bool(v, #field); },  \
                                                                                                                   doc \
  }
#define SEAIC_OPTIONAL_REAL(S, field, doc)                                                                            \
  Field<S> {                                                                                                          \
#field, "float | None",                                                                                           \
        [](const S& p)                                                                                                \
             -> py::object { return optional_real(p.field); }, [](S & p,                                              \
                                                                  py::handle                                          \
                                                                      v) { p.field = to_optional_real(v, #field); },  \
                                                                                                                  doc \
  }
#define SEAIC_MATRIX3(field, doc)                                                                                      \
  Field<CP> {                                                                                                          \
#field, "numpy.typing.ArrayLike",                                                                                  \
        [](const CP& p)                                                                                                \
             -> py::object { return read_only(p.field); }, [](CP & p,                                                  \
                                                              py::handle                                               \
                                                                  v) { p.field = Matrix(v, 3, 3, #field).map(); }, doc \
  }

py::object tank_energy_get(const CP& p) {
  if (p.tank_initial_energy.size() == 1) return py::float_(p.tank_initial_energy(0));
  return read_only(p.tank_initial_energy);
}
void tank_energy_set(CP& p, py::handle v) {
  FloatArray a = as_float_array(v, "tank_initial_energy");
  if (a.ndim() > 1) throw seaic::InvalidParameter("tank_initial_energy", "expected a number or a 1-D array");
  p.tank_initial_energy = Eigen::Map<const Eigen::VectorXd>(a.data(), a.size());
}
py::object torque_limit_get(const CP& p) {
  return p.torque_limit.size() == 0 ? py::none() : py::object(read_only(p.torque_limit));
}
void torque_limit_set(CP& p, py::handle v) {
  if (v.is_none())
    p.torque_limit.resize(0);
  else
    p.torque_limit = any_vector(v, "torque_limit");
}

py::object optional_matrix_get(const Eigen::MatrixXd& m) {
  return m.size() == 0 ? py::none() : py::object(read_only(m));
}
py::object optional_vector_get(const Eigen::VectorXd& v) {
  return v.size() == 0 ? py::none() : py::object(read_only(v));
}

Field<CP> contact_field();

Field<CP> tank_policy_field() {
  return Field<CP>{"tank_policy", "TankPolicy", [](const CP& p) -> py::object { return py::cast(p.tank_policy); },
                   [](CP& p, py::handle v) { p.tank_policy = as_tank_policy(v, "tank_policy"); },
                   "How the tanks are organised: TankPolicy.per_joint (the paper), shared (one reservoir for the "
                   "arm) or budgeted (per-joint tanks topped up from tank_budget); a name string is accepted."};
}

std::vector<Field<CP>> controller_fields() {
  return {
      SEAIC_MATRIX3(K_t, "Translational stiffness K_t at the set point, N/m (3x3, symmetric positive definite)."),
      SEAIC_MATRIX3(K_o, "Rotational stiffness K_o, N m/rad (3x3, SPD; its eigenvalues obey the triangle inequality)."),
      SEAIC_MATRIX3(K_c,
                    "Coupling stiffness K_c, N/rad (3x3, symmetric; [[K_o, K_c], [K_c^T, K_t]] positive definite)."),
      Field<CP>{"B", "numpy.typing.ArrayLike", [](const CP& p) -> py::object { return read_only(p.B); },
                [](CP& p, py::handle v) { p.B = any_matrix(v, "B"); },
                "Initial joint damping B, N m s/rad (n x n, SPD); beta scales it up (eq. 23)."},
      SEAIC_REAL(CP, E_max, "Energy limit, J (> 0): kinetic plus spring energy is capped here by lambda (eq. 19)."),
      SEAIC_REAL(CP, P_max, "Power limit, W (> 0): the power of spring plus damping is capped here by beta (eq. 22)."),
      SEAIC_FLAG(CP, energy_limit, "Scale the spring with lambda."),
      SEAIC_FLAG(CP, power_limit, "Scale the damping with beta."),
      SEAIC_FLAG(CP, tanks, "Pass the torque through the energy tanks (eqs. 27-29)."),
      SEAIC_FLAG(CP, gravity_compensation, "Add G(q) to the output (not paid from the tanks)."),
      Field<CP>{"tank_initial_energy", "numpy.typing.ArrayLike", &tank_energy_get, &tank_energy_set,
                "Initial energy of each tank, J: one value for every joint, or one per joint."},
      SEAIC_REAL(CP, tank_epsilon, "Depletion threshold epsilon, J: 0 < epsilon < every initial energy (eq. 28)."),
      SEAIC_OPTIONAL_REAL(CP, tank_max_energy,
                          "Upper bound of every tank, J (>= initial energy), or None (shared: n times it)."),
      tank_policy_field(),
      SEAIC_REAL(CP, tank_budget,
                 "Energy budget of a run under TankPolicy.budgeted, J (>= 0): what the tanks may be topped up with."),
      SEAIC_REAL(CP, tank_refill_power,
                 "Largest refill power under TankPolicy.budgeted, W (0 < power <= P_max when budgeted)."),
      SEAIC_REAL(CP, task_energy_window, "Window of Telemetry.task_energy_rate, s (> 0): e.g. the task's period."),
      SEAIC_REAL(CP, period, "Nominal control period, s (> 0): tank guard, rate limit, sampled-data damping bound."),
      Field<CP>{"torque_limit", "numpy.typing.ArrayLike | None", &torque_limit_get, &torque_limit_set,
                "Per-joint limit on the torque sent, N m (n values, > 0), or None."},
      SEAIC_OPTIONAL_REAL(CP, torque_rate_limit,
                          "Limit on the rate of change of tau_o (gravity excluded), N m/s, or None."),
      SEAIC_REAL(CP, damping_bound, "Sampled-data damping bound, (0, 2]: no damping mode beyond bound/period on M(q)."),
      SEAIC_REAL(CP, armature_certainty,
                 "Share of the model's armature the damping bound and tank guard count on, [0, 1] (1: trust it)."),
      SEAIC_REAL(CP, inertia_mismatch_tolerance,
                 "Work beyond the declared plant's most in one period before the links-only fallback, J (>= 0)."),
      SEAIC_REAL(CP, overdraft_tolerance, "Largest total tank deficit tolerated before the energy_overdraft fault, J."),
      SEAIC_REAL(CP, position_noise,
                 "Largest error of a measured joint position, rad (0..1): the tank guard's margin for noise."),
      SEAIC_REAL(CP, velocity_noise,
                 "Largest error of a measured joint velocity, rad/s (0..1000): the inertia check's margin for noise."),
      SEAIC_FLAG(CP, kinetic_energy_includes_armature,
                 "T_k with the model's armature (True) or the links only (False)."),
      Field<CP>{"K_q", "numpy.typing.ArrayLike | None", [](const CP& p) { return optional_matrix_get(p.K_q); },
                [](CP& p, py::handle v) { p.K_q = v.is_none() ? Eigen::MatrixXd() : any_matrix(v, "K_q"); },
                "Posture stiffness K_q, N m/rad (n x n, symmetric PSD), or None: part of the spring energy, scaled by "
                "lambda, paid from the tanks; holds a redundant arm's null space."},
      Field<CP>{"q_rest", "numpy.typing.ArrayLike | None", [](const CP& p) { return optional_vector_get(p.q_rest); },
                [](CP& p, py::handle v) { p.q_rest = v.is_none() ? Eigen::VectorXd() : any_vector(v, "q_rest"); },
                "The posture's rest configuration, rad (n,), or None: the q given to reset()."},
      Field<CP>{"payload", "Payload", [](const CP& p) -> py::object { return py::cast(p.payload); },
                [](CP& p, py::handle v) {
                  if (!py::isinstance<seaic::Payload>(v)) throw py::type_error("payload: expected a seaic.Payload");
                  p.payload = v.cast<seaic::Payload>();
                },
                "A payload at the tip beyond the model's (seaic.Payload), applied through the same lock-free path."},
      Field<CP>{"body_region", "BodyRegion | None",
                [](const CP& p) -> py::object { return p.body_region.empty() ? py::none() : py::cast(p.body_region); },
                [](CP& p, py::handle v) {
                  if (v.is_none()) {
                    p.body_region = seaic::iso15066::BodyRegion{};
                  } else {
                    if (!py::isinstance<seaic::iso15066::BodyRegion>(v))
                      throw py::type_error("body_region: expected a seaic.BodyRegion or None");
                    p.body_region = v.cast<seaic::iso15066::BodyRegion>();
                  }
                },
                "The ISO/TS 15066 body region the collision telemetry is computed for (seaic.iso15066.region), or "
                "None: the robot alone."},
      contact_field(),
      Field<CP>{"wrench_feedforward", "numpy.typing.ArrayLike",
                [](const CP& p) -> py::object { return read_only(p.wrench_feedforward); },
                [](CP& p, py::handle v) { p.wrench_feedforward = Vector(v, 6, "wrench_feedforward").map(); },
                "Wrench feedforward [m; f] at the tip, tip coordinates (N m, N): paid from the tanks, limited "
                "with the rest."},
      SEAIC_REAL(CP, joint_limit_margin,
                 "Joint ranges: a barrier this wide (rad or m) inside each finite limit of the model, 0: off. Its "
                 "energy is part of what E_max bounds; it acts with empty tanks and never pushes a joint outward."),
      Field<CP>{"zones", "list[Zone]",
                [](const CP& p) -> py::object {
                  py::list l;
                  for (const seaic::Zone& z : p.zones) l.append(py::cast(z));
                  return py::tuple(l);
                },
                [](CP& p, py::handle v) {
                  if (py::isinstance<py::str>(v) || !py::isinstance<py::sequence>(v))
                    throw py::type_error("zones: expected a list of seaic.Zone");
                  std::vector<seaic::Zone> zones;
                  for (py::handle z : v.cast<py::sequence>()) {
                    if (!py::isinstance<seaic::Zone>(z))
                      throw py::type_error("zones: every entry must be a seaic.Zone");
                    zones.push_back(z.cast<seaic::Zone>());
                  }
                  p.zones = std::move(zones);
                },
                "Zones the TCP (and each zone's points) must stay in (seaic.Zone.half_space, Zone.box), base "
                "coordinates; reads back as a tuple."},
      SEAIC_OPTIONAL_REAL(CP, tcp_speed_limit,
                          "TCP speed limit, m/s (> 0), or None: the spring and feedforward are scaled to keep to it "
                          "(ISO 10218-1's reduced speed: 0.25 m/s); damping is never reduced."),
      SEAIC_REAL(CP, stop_rest_speed, "TCP speed below which a protective stop counts the arm at rest, m/s (> 0)."),
  };
}

std::vector<Field<OP>> one_dof_fields() {
  return {
      SEAIC_REAL(OP, mass, "Moving mass m, kg (> 0)."),
      SEAIC_REAL(OP, stiffness, "k0, N/m (> 0)."),
      SEAIC_REAL(OP, damping, "b0, N s/m (> 0)."),
      SEAIC_REAL(OP, E_max, "J (> 0)."),
      SEAIC_REAL(OP, P_max, "W (> 0)."),
      SEAIC_FLAG(OP, energy_limit, "Scale k (eq. 2)."),
      SEAIC_FLAG(OP, power_limit, "Scale b (eq. 4)."),
      SEAIC_FLAG(OP, tank, "Pass the force through the tank (eq. 26)."),
      SEAIC_REAL(OP, tank_initial_energy, "J (> epsilon)."),
      SEAIC_REAL(OP, tank_epsilon, "J (> 0)."),
      SEAIC_OPTIONAL_REAL(OP, tank_max_energy, "J (>= initial), or None."),
      SEAIC_REAL(OP, period, "Nominal control period, s."),
      SEAIC_REAL(OP, damping_bound, "Sampled-data bound on b period / m, (0, 2]."),
      SEAIC_REAL(OP, overdraft_tolerance, "J (>= 0)."),
  };
}

using KP = seaic::ContactParams;

seaic::ContactReaction as_reaction(py::handle v) {
  if (py::isinstance<seaic::ContactReaction>(v)) return v.cast<seaic::ContactReaction>();
  if (!py::isinstance<py::str>(v))
    throw py::type_error("reaction: expected a seaic.ContactReaction or its name, got " +
                         std::string(py::str(py::type::of(v).attr("__name__"))));
  const std::string s = v.cast<std::string>();
  for (auto r : {seaic::ContactReaction::none, seaic::ContactReaction::lower_limits, seaic::ContactReaction::retract,
                 seaic::ContactReaction::stop})
    if (s == seaic::to_string(r)) return r;
  throw seaic::InvalidParameter("contact.reaction",
                                "unknown reaction '" + s + "' (expected none, lower_limits, retract or stop)");
}

std::vector<Field<KP>> contact_fields() {
  return {
      SEAIC_REAL(KP, observer_gain,
                 "Momentum observer gain K_O, 1/s (>= 0; 0: no estimation; K_O period <= 1): time constant 1/K_O."),
      SEAIC_REAL(KP, wrench_damping, "Damping mu of the TCP wrench's pseudo-inverse (J J^T + mu^2 I)^-1 J (> 0)."),
      Field<KP>{"torque_threshold", "numpy.typing.ArrayLike | None",
                [](const KP& c) { return optional_vector_get(c.torque_threshold); },
                [](KP& c, py::handle v) {
                  c.torque_threshold = v.is_none() ? Eigen::VectorXd() : any_vector(v, "torque_threshold");
                },
                "Detection on |tau_ext| per joint, N m (n values, > 0), or None."},
      SEAIC_OPTIONAL_REAL(KP, force_threshold, "Detection on the estimated TCP force |f_ext|, N (> 0), or None."),
      SEAIC_REAL(KP, release_ratio, "Hysteresis: released below this fraction of every threshold, (0, 1)."),
      Field<KP>{"reaction", "ContactReaction", [](const KP& c) -> py::object { return py::cast(c.reaction); },
                [](KP& c, py::handle v) { c.reaction = as_reaction(v); },
                "ContactReaction.none, lower_limits, retract or stop (or its name)."},
      SEAIC_REAL(KP, contact_E_max, "lower_limits: E_max while in contact, J (0 < it <= E_max)."),
      SEAIC_REAL(KP, contact_P_max, "lower_limits: P_max while in contact, W (0 < it <= P_max)."),
      SEAIC_REAL(KP, retract_distance, "retract: how far the reference backs off along the estimated force, m (> 0)."),
      SEAIC_OPTIONAL_REAL(
          KP, payload_threshold,
          "Payload check: |payload_error_N| at rest beyond this, N (> 0), sets payload_mismatch; None."),
      SEAIC_REAL(KP, rest_speed, "The tip counts as at rest below this speed, m/s (> 0)."),
      SEAIC_REAL(KP, payload_settle_time, "How long at rest before the payload check reports, s (>= 0)."),
  };
}

KP default_contact_params() {
  return KP{};
}

Field<CP> contact_field() {
  return Field<CP>{"contact", "ContactParams | ContactParamsSnapshot",
                   [](const CP& p) -> py::object { return py::cast(Snapshot<KP>{p.contact}); },
                   [](CP& p, py::handle v) {
                     if (py::isinstance<KP>(v))
                       p.contact = v.cast<KP>();
                     else if (py::isinstance<Snapshot<KP>>(v))
                       p.contact = v.cast<Snapshot<KP>>().value;
                     else
                       throw py::type_error("contact: expected a seaic.ContactParams");
                   },
                   "Contact awareness (seaic.ContactParams): the observer, detection and reaction. Reads back "
                   "read-only: assign a new ContactParams (p.contact = seaic.ContactParams(...)) to change it."};
}

CP default_controller_params() {
  return CP{};
}
OP default_one_dof_params() {
  return OP{};
}

}  // namespace

void bind_payload(py::module_& m) {
  using PL = seaic::Payload;
  py::class_<PL>(m, "Payload",
                 "A rigid payload at the tip: mass (kg), centre of mass in the tip frame (m), inertia about "
                 "it in the tip frame's axes (kg m^2).")
      .def(py::init([](Real mass, std::optional<ArrayLike> com, std::optional<ArrayLike> inertia) {
             PL p;
             p.mass = as_real(mass.obj, "mass");
             if (com) p.com = Vector(com->obj, 3, "com").map();
             if (inertia) p.inertia = Matrix(inertia->obj, 3, 3, "inertia").map();
             p.validate();
             return p;
           }),
           py::kw_only(), py::arg("mass") = py::float_(0.0), py::arg("com") = py::none(),
           py::arg("inertia") = py::none())
      .def_readonly("mass", &PL::mass, "kg")
      .def_property_readonly(
          "com", [](const PL& p) { return read_only(p.com); }, "m, tip frame (3,)")
      .def_property_readonly(
          "inertia", [](const PL& p) { return read_only(p.inertia); }, "kg m^2 about the CoM (3x3)")
      .def(py::pickle(
          [](const PL& p) { return py::make_tuple(p.mass, Eigen::Vector3d(p.com), Eigen::Matrix3d(p.inertia)); },
          [](const py::tuple& t) {
            PL p;
            p.mass = t[0].cast<double>();
            p.com = t[1].cast<Eigen::Vector3d>();
            p.inertia = t[2].cast<Eigen::Matrix3d>();
            return p;
          }))
      .def("__repr__", [](const PL& p) { return "<seaic.Payload " + std::to_string(p.mass) + " kg>"; });
}

seaic::TankPolicy as_tank_policy(py::handle v, const char* name) {
  if (py::isinstance<seaic::TankPolicy>(v)) return v.cast<seaic::TankPolicy>();
  if (!py::isinstance<py::str>(v))
    throw py::type_error(std::string(name) + ": expected a seaic.TankPolicy or its name, got " +
                         std::string(py::str(py::type::of(v).attr("__name__"))));
  const std::string s = v.cast<std::string>();
  for (auto policy : {seaic::TankPolicy::per_joint, seaic::TankPolicy::shared, seaic::TankPolicy::budgeted})
    if (s == seaic::to_string(policy)) return policy;
  throw seaic::InvalidParameter(name, "unknown policy '" + s + "' (expected per_joint, shared or budgeted)");
}

std::vector<Eigen::Vector3d> zone_points(const std::optional<py::object>& points) {
  std::vector<Eigen::Vector3d> out;
  if (!points || points->is_none()) return out;
  for (py::handle p : points->cast<py::sequence>()) out.push_back(Vector(p, 3, "points").map());
  return out;
}

// A zone's frames: a sequence of link names (a lone string is refused, not read as its characters).
std::vector<std::string> zone_frames(const std::optional<py::object>& frames) {
  std::vector<std::string> out;
  if (!frames || frames->is_none()) return out;
  if (py::isinstance<py::str>(*frames))
    throw seaic::InvalidParameter("frames", "expected a list of link names, got the string '" +
                                                frames->cast<std::string>() + "' (write ['" +
                                                frames->cast<std::string>() + "'])");
  if (!py::isinstance<py::sequence>(*frames))
    throw seaic::InvalidParameter(
        "frames", "expected a list of link names, got " + std::string(py::str(py::type::of(*frames).attr("__name__"))));
  for (py::handle f : frames->cast<py::sequence>()) {
    if (!py::isinstance<py::str>(f)) throw seaic::InvalidParameter("frames", "every entry must be a link name (str)");
    out.push_back(f.cast<std::string>());
  }
  return out;
}

void bind_zone(py::module_& m) {
  using Z = seaic::Zone;
  py::class_<Z> zone(m, "Zone", R"doc(
A region of base coordinates the TCP (or the points listed instead, offsets in the tip frame, m) and the origins of
the links listed in frames (RobotModel.frame_names(): a link of the chain or one lumped into it, such as a hand or
a finger) must stay in, with a barrier of width margin (m) inside its boundary: Zone.half_space(normal, point)
allows (x - point) . normal >= 0, Zone.box(lower, upper) allows lower <= x <= upper. Give them to
ControllerParams(zones=[...]); the frames are checked against the model when a Controller takes the params.)doc");
  py::enum_<Z::Shape>(zone, "Shape").value("half_space", Z::Shape::half_space).value("box", Z::Shape::box);
  zone.def_static(
          "half_space",
          [](ArrayLike normal, ArrayLike point, Real margin, std::optional<py::object> points,
             std::optional<py::object> frames) {
            return Z::half_space(Vector(normal.obj, 3, "normal").map(), Vector(point.obj, 3, "point").map(),
                                 as_real(margin.obj, "margin"), zone_points(points), zone_frames(frames));
          },
          py::arg("normal"), py::arg("point"), py::arg("margin") = py::float_(0.05), py::arg("points") = py::none(),
          py::arg("frames") = py::none(),
          "The half space (x - point) . normal >= 0 (base coordinates, m); points: tip-frame offsets that replace the "
          "TCP; frames: link names whose frame origins it holds as well. Raises seaic.InvalidParameter.")
      .def_static(
          "box",
          [](ArrayLike lower, ArrayLike upper, Real margin, std::optional<py::object> points,
             std::optional<py::object> frames) {
            return Z::box(Vector(lower.obj, 3, "lower").map(), Vector(upper.obj, 3, "upper").map(),
                          as_real(margin.obj, "margin"), zone_points(points), zone_frames(frames));
          },
          py::arg("lower"), py::arg("upper"), py::arg("margin") = py::float_(0.05), py::arg("points") = py::none(),
          py::arg("frames") = py::none(),
          "The box lower <= x <= upper (base coordinates, m; wider than 2 margin on every axis); points and frames as "
          "for half_space.")
      .def_readonly("shape", &Z::shape)
      .def_property_readonly("normal", [](const Z& z) { return read_only(z.normal); })
      .def_property_readonly("point", [](const Z& z) { return read_only(z.point); })
      .def_property_readonly("lower", [](const Z& z) { return read_only(z.lower); })
      .def_property_readonly("upper", [](const Z& z) { return read_only(z.upper); })
      .def_readonly("margin", &Z::margin, "m")
      .def_property_readonly("points",
                             [](const Z& z) {
                               py::list l;
                               for (const Eigen::Vector3d& p : z.points) l.append(read_only(Eigen::Vector3d(p)));
                               return py::tuple(l);
                             })
      .def_property_readonly(
          "frames", [](const Z& z) { return py::tuple(py::cast(z.frames)); },
          "the links whose frame origins the zone holds as well (names)")
      .def(py::pickle(
          [](const Z& z) {
            py::list points;
            for (const Eigen::Vector3d& p : z.points) points.append(Eigen::Vector3d(p));
            return py::make_tuple(static_cast<int>(z.shape), Eigen::Vector3d(z.normal), Eigen::Vector3d(z.point),
                                  Eigen::Vector3d(z.lower), Eigen::Vector3d(z.upper), z.margin, points,
                                  py::cast(z.frames));
          },
          [](const py::tuple& t) {
            Z z;
            z.shape = static_cast<Z::Shape>(t[0].cast<int>());
            z.normal = t[1].cast<Eigen::Vector3d>();
            z.point = t[2].cast<Eigen::Vector3d>();
            z.lower = t[3].cast<Eigen::Vector3d>();
            z.upper = t[4].cast<Eigen::Vector3d>();
            z.margin = t[5].cast<double>();
            for (py::handle p : t[6].cast<py::list>()) z.points.push_back(p.cast<Eigen::Vector3d>());
            if (t.size() > 7) z.frames = t[7].cast<std::vector<std::string>>();  // pickles before frames have 7
            z.validate("zone");
            return z;
          }))
      .def("__repr__", [](const Z& z) {
        return std::string("<seaic.Zone ") + (z.shape == Z::Shape::box ? "box" : "half_space") + ", margin " +
               std::to_string(z.margin) + " m" +
               (z.frames.empty() ? std::string() : ", " + std::to_string(z.frames.size()) + " link frame(s)") + ">";
      });
}

void bind_params(py::module_& m) {
  bind_payload(m);
  bind_zone(m);
  py::enum_<seaic::TankPolicy>(m, "TankPolicy",
                               "How the arm's energy tanks are organised (ControllerParams.tank_policy).")
      .value("per_joint", seaic::TankPolicy::per_joint, "One tank per joint, law (28) (the paper).")
      .value("shared", seaic::TankPolicy::shared, "One reservoir for the arm: no energy stranded in a still joint.")
      .value("budgeted", seaic::TankPolicy::budgeted,
             "Per-joint tanks topped up from tank_budget at tank_refill_power at most.");
  py::enum_<seaic::ContactReaction>(m, "ContactReaction", "What the controller does on a detected contact.")
      .value("none", seaic::ContactReaction::none, "Report only.")
      .value("lower_limits", seaic::ContactReaction::lower_limits, "contact_E_max, contact_P_max while in contact.")
      .value("retract", seaic::ContactReaction::retract, "Back off by retract_distance along the estimated force.")
      .value("stop", seaic::ContactReaction::stop, "Reference frozen, spring released: damping only.");
  bind_fields<KP>(m, "ContactParams", contact_fields(),
                  "Contact estimation, detection and reaction (ControllerParams.contact), keyword arguments only.",
                  &default_contact_params)
      .def(
          "validate",
          [](const KP& c, int dof, double E_max, double P_max, double period) {
            c.validate(dof, E_max, P_max, period);
          },
          py::arg("dof"), py::arg("E_max") = 1.0, py::arg("P_max") = 2.0, py::arg("period") = 1e-3,
          "Checks every field.");
  bind_fields<CP>(m, "ControllerParams", controller_fields(), R"doc(
Gains, limits and tank settings of seaic.Controller (keyword arguments only). Defaults: the paper's Section V
values (K_t = 1000 I N/m, K_o = 100 I N m/rad, K_c = 0, E_max = 1 J, P_max = 2 W, tanks at 12 J), except B,
which must be set (n x n, N m s/rad), e.g. ControllerParams(B=50*np.eye(7)) or ControllerParams.paper(7).
Array fields read back as read-only arrays: assign a new array to change one. Invalid values raise
seaic.InvalidParameter (a ValueError; .parameter names the field) in validate() and when a Controller is built or
given them; a wrong type (a bool for a number, a complex array) raises TypeError at once.)doc",
                  &default_controller_params)
      .def_static("paper", &CP::paper, py::arg("dof"), "The paper's Section V parameters for dof joints, B = 50 I.")
      .def("validate", static_cast<void (CP::*)(int) const>(&CP::validate), py::arg("dof"),
           "Checks every field for a robot with dof joints.")
      .def(
          "validate", [](const CP& p, const PyRobotModel& model) { p.validate(*model.model); }, py::arg("model"),
          "Checks every field for this robot model, joint_limit_margin against its ranges and torque limits too.");
  bind_fields<OP>(m, "OneDofParams", one_dof_fields(),
                  "Parameters of OneDofController (kg, N/m, N s/m, J, W, s), keyword arguments only.",
                  &default_one_dof_params)
      .def("validate", &OP::validate, "Checks every field.");
}

}  // namespace seaic_py
