// seaic.RobotModel: the immutable C++ model plus one workspace for the checked computations.
#include <memory>

#include "bindings.hpp"
#include "seaic/model/algorithms.hpp"
#include "seaic/model/robot_data.hpp"
#include "seaic/model/robot_model.hpp"

namespace seaic_py {

PyRobotModel::PyRobotModel(seaic::RobotModel m)
    : model(std::make_shared<const seaic::RobotModel>(std::move(m))),
      data(std::make_shared<seaic::RobotData>(*model)) {}

namespace {

std::string as_path(py::handle path) {
  py::object p;
  try {
    p = py::module_::import("os").attr("fspath")(path);  // str, pathlib.Path, any os.PathLike
  } catch (py::error_already_set&) {
    throw py::type_error("path: expected a str or os.PathLike of str");
  }
  if (!py::isinstance<py::str>(p)) throw py::type_error("path: expected a str or os.PathLike of str");
  return p.cast<std::string>();
}

Eigen::Isometry3d isometry_of(py::handle H, const char* name) {
  const Eigen::Matrix4d T = Matrix(H, 4, 4, name).map();
  if (!(T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).isZero(0.0))
    throw seaic::InvalidParameter(name, "the last row of a homogeneous transform must be [0, 0, 0, 1]");
  Eigen::Isometry3d I;
  I.matrix() = T;
  return I;
}

seaic::LoadOptions options_of(py::handle gravity, py::handle locked_joints, py::handle repair_inertia, py::handle tool,
                              py::handle armature) {
  seaic::LoadOptions o;
  o.gravity = Vector(gravity, 3, "gravity").map();
  if (!locked_joints.is_none()) {
    if (!py::isinstance<py::dict>(locked_joints))
      throw py::type_error("locked_joints: expected a dict {joint name: position}");
    for (auto item : py::reinterpret_borrow<py::dict>(locked_joints))
      o.locked_joints[py::cast<std::string>(item.first)] = as_real(item.second, "locked_joints");
  }
  o.repair_inertia = as_bool(repair_inertia, "repair_inertia");
  if (!tool.is_none()) o.tool = isometry_of(tool, "tool");
  if (!armature.is_none()) o.armature = any_vector(armature, "armature");
  return o;
}

py::dict options_dict(const seaic::LoadOptions& o) {
  py::dict locked;
  for (const auto& kv : o.locked_joints) locked[py::str(kv.first)] = kv.second;
  py::dict d;
  d["gravity"] = Eigen::Vector3d(o.gravity);
  d["locked_joints"] = locked;
  d["repair_inertia"] = o.repair_inertia;
  d["tool"] = Eigen::Matrix4d(o.tool.matrix());
  d["armature"] = Eigen::VectorXd(o.armature);
  return d;
}

// Python warns once (per call site) that the tree below the tip was lumped into the tip body.
std::shared_ptr<PyRobotModel> loaded(seaic::RobotModel m) {
  if (!m.lumped_links().empty()) {
    std::string what = "seaic.RobotModel: lumped into the tip link '" + m.tip_link() + "':";
    for (const std::string& l : m.lumped_links()) what += " " + l;
    if (!m.locked_joints().empty()) {
      what += "; locked:";
      for (const auto& [name, q] : m.locked_joints()) what += " " + name + "=" + std::to_string(q);
    }
    py::module_::import("warnings").attr("warn")(what, py::module_::import("builtins").attr("UserWarning"), 3);
  }
  return std::make_shared<PyRobotModel>(std::move(m));
}

py::handle or_none(const std::optional<ArrayLike>& a) {
  return a ? a->obj : py::none();
}
py::handle or_none(const std::optional<JointPositions>& a) {
  return a ? a->obj : py::none();
}

std::shared_ptr<PyRobotModel> load_file(const PathLike& path, const std::string& base, const std::string& tip,
                                        const ArrayLike& g, const std::optional<JointPositions>& locked,
                                        const Flag& repair, const std::optional<ArrayLike>& tool,
                                        const std::optional<ArrayLike>& armature) {
  const std::string p = as_path(path.obj);
  return loaded(seaic::RobotModel::from_urdf_file(
      p, base, tip, options_of(g.obj, or_none(locked), repair.obj, or_none(tool), or_none(armature))));
}

std::shared_ptr<PyRobotModel> load_string(const std::string& xml, const std::string& base, const std::string& tip,
                                          const ArrayLike& g, const std::optional<JointPositions>& locked,
                                          const Flag& repair, const std::optional<ArrayLike>& tool,
                                          const std::optional<ArrayLike>& armature) {
  return loaded(seaic::RobotModel::from_urdf_string(
      xml, base, tip, options_of(g.obj, or_none(locked), repair.obj, or_none(tool), or_none(armature))));
}

py::tuple state_of(const PyRobotModel& s) {
  const seaic::RobotModel& m = *s.model;
  return py::make_tuple(py::bytes(m.urdf_xml()), m.base_link(), m.tip_link(), options_dict(m.options()));
}

std::shared_ptr<PyRobotModel> from_state(const py::tuple& t) {
  if (t.size() != 4) throw py::value_error("RobotModel: bad pickle state");
  const py::dict o = t[3].cast<py::dict>();
  return std::make_shared<PyRobotModel>(seaic::RobotModel::from_urdf_string(
      t[0].cast<std::string>(), t[1].cast<std::string>(), t[2].cast<std::string>(),
      options_of(o["gravity"], o["locked_joints"], o["repair_inertia"], o["tool"], o["armature"])));
}

void bind_loading(py::class_<PyRobotModel, std::shared_ptr<PyRobotModel>>& cls) {
  const py::tuple g0 = py::make_tuple(0.0, 0.0, -9.81);
  const char* options_doc =
      "\n\ngravity: m/s^2 in the base frame. locked_joints: {name: position} for movable joints below the tip "
      "(others are locked at 0 clamped into their limits); the tree below the tip is lumped into the tip body "
      "(lumped_links, locked_joints; a UserWarning says so). repair_inertia: replace non-physical tensors by the "
      "nearest physical ones (listed in repairs). tool: 4x4 transform of the tool centre point from the tip link. "
      "armature: the drives' reflected rotor inertia per joint, kg m^2.";
  cls.def_static("from_urdf_file", &load_file, py::arg("path"), py::arg("base_link"), py::arg("tip_link"),
                 py::arg("gravity") = g0, py::kw_only(), py::arg("locked_joints") = py::none(),
                 py::arg("repair_inertia") = py::bool_(false), py::arg("tool") = py::none(),
                 py::arg("armature") = py::none(),
                 (std::string("Load the chain base_link -> tip_link from a URDF file (str or os.PathLike).\n\n"
                              "Raises seaic.FileNotFoundError (missing, unreadable or a directory), seaic.ModelError "
                              "listing every problem (element, attribute, text), seaic.InvalidParameter for a path "
                              "with a NUL character or a bad option.") +
                  options_doc)
                     .c_str())
      .def_static("from_urdf_string", &load_string, py::arg("xml"), py::arg("base_link"), py::arg("tip_link"),
                  py::arg("gravity") = g0, py::kw_only(), py::arg("locked_joints") = py::none(),
                  py::arg("repair_inertia") = py::bool_(false), py::arg("tool") = py::none(),
                  py::arg("armature") = py::none(),
                  (std::string("Load the chain base_link -> tip_link from a URDF document in a string. Raises "
                               "seaic.ModelError, seaic.InvalidParameter.") +
                   options_doc)
                      .c_str())
      .def(
          "with_tool",
          [](const PyRobotModel& s, const ArrayLike& T) {
            return std::make_shared<PyRobotModel>(s.model->with_tool(isometry_of(T.obj, "tool")));
          },
          py::arg("tool"), "A copy whose tool centre point is at `tool` (4x4) from the tip link.")
      .def(
          "with_armature",
          [](const PyRobotModel& s, const ArrayLike& a) {
            return std::make_shared<PyRobotModel>(s.model->with_armature(any_vector(a.obj, "armature")));
          },
          py::arg("armature"),
          "A copy whose joints carry the drives' reflected rotor inertia (n values, kg m^2, >= 0): M(q) gains "
          "diag(armature).")
      .def(py::pickle([](const PyRobotModel& s) { return state_of(s); }, &from_state))
      .def("__copy__", [](const std::shared_ptr<PyRobotModel>& s) { return std::make_shared<PyRobotModel>(*s->model); })
      .def(
          "__deepcopy__",
          [](const std::shared_ptr<PyRobotModel>& s, py::dict) {
            return std::make_shared<PyRobotModel>(*s->model);  // immutable: a copy shares the description
          },
          py::arg("memo"));
}

void bind_properties(py::class_<PyRobotModel, std::shared_ptr<PyRobotModel>>& cls) {
  using P = const PyRobotModel&;
  cls.def_property_readonly(
         "dof", [](P s) { return s.model->dof(); }, "Number of movable joints n.")
      .def_property_readonly(
          "joint_names", [](P s) { return s.model->joint_names(); }, "Movable joints, base to tip.")
      .def_property_readonly(
          "lower_limits", [](P s) { return read_only(s.model->lower_limits()); }, "rad or m (n,)")
      .def_property_readonly(
          "upper_limits", [](P s) { return read_only(s.model->upper_limits()); }, "rad or m (n,)")
      .def_property_readonly(
          "velocity_limits", [](P s) { return read_only(s.model->velocity_limits()); },
          "rad/s or m/s (n,), 0 where the URDF gives none")
      .def_property_readonly(
          "effort_limits", [](P s) { return read_only(s.model->effort_limits()); },
          "N m or N (n,), 0 where the URDF gives none")
      .def_property_readonly(
          "armature", [](P s) { return read_only(s.model->armature()); },
          "reflected rotor inertia per joint, kg m^2 (n,)")
      .def_property_readonly("base_link", [](P s) { return s.model->base_link(); })
      .def_property_readonly("tip_link", [](P s) { return s.model->tip_link(); })
      .def_property_readonly(
          "gravity", [](P s) { return read_only(s.model->gravity()); }, "m/s^2, base frame (3,)")
      .def_property_readonly(
          "tool", [](P s) { return read_only(s.model->tool().matrix()); },
          "the tool centre point from the tip link (4x4)")
      .def_property_readonly(
          "lumped_links", [](P s) { return s.model->lumped_links(); }, "links below the tip lumped into the tip body")
      .def(
          "frame_names", [](P s) { return s.model->frame_names(); },
          "The links link_pose() and a Zone's frames can name: the chain's links below the base, base to tip, the "
          "lumped links, then 'tcp' if the model has a tool.")
      .def_property_readonly(
          "locked_joints", [](P s) { return s.model->locked_joints(); },
          "movable joints below the tip, locked: (name, position) pairs")
      .def_property_readonly(
          "repairs", [](P s) { return s.model->repairs(); }, "what repair_inertia changed")
      .def("__repr__", [](P s) {
        return "<seaic.RobotModel " + s.model->base_link() + " -> " + s.model->tip_link() +
               ", dof=" + std::to_string(s.model->dof()) + ">";
      });
}

void bind_computations(py::class_<PyRobotModel, std::shared_ptr<PyRobotModel>>& cls) {
  using S = PyRobotModel&;
  cls.def(
         "forward_kinematics",
         [](S s, const ArrayLike& q) {
           return Eigen::Matrix4d(
               seaic::forward_kinematics(*s.model, *s.data, Vector(q.obj, s.model->dof(), "q").map()));
         },
         py::arg("q"), "Tip pose H_t^0 (4x4 homogeneous transform, base frame) at q (rad, m).")
      .def(
          "jacobian",
          [](S s, const ArrayLike& q) {
            return Eigen::MatrixXd(seaic::jacobian(*s.model, *s.data, Vector(q.obj, s.model->dof(), "q").map()));
          },
          py::arg("q"),
          "Geometric Jacobian (6 x n): rows [linear; angular], base frame, reference point at the tip origin.")
      .def(
          "link_pose",
          [](S s, const ArrayLike& q, const std::string& link) {
            return seaic::link_pose(*s.model, *s.data, Vector(q.obj, s.model->dof(), "q").map(), link);
          },
          py::arg("q"), py::arg("link"),
          "Pose of a link's frame (4x4, base frame) at q; link: one of frame_names(). Raises seaic.InvalidParameter "
          "naming an unknown link (or the base) and listing the known ones.")
      .def(
          "link_point_jacobian",
          [](S s, const ArrayLike& q, const std::string& link, const py::object& offset) {
            const Eigen::Vector3d o =
                offset.is_none() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(Vector(offset, 3, "offset").map());
            return Eigen::MatrixXd(
                seaic::link_point_jacobian(*s.model, *s.data, Vector(q.obj, s.model->dof(), "q").map(), link, o));
          },
          py::arg("q"), py::arg("link"), py::arg("offset") = py::none(),
          "Translational Jacobian (3 x n, base frame) of the point at offset (m, in the link's frame; default its "
          "origin) carried by link, at q.")
      .def(
          "mass_matrix",
          [](S s, const ArrayLike& q) {
            return Eigen::MatrixXd(seaic::mass_matrix(*s.model, *s.data, Vector(q.obj, s.model->dof(), "q").map()));
          },
          py::arg("q"), "Joint-space mass matrix M(q) + diag(armature) (n x n), kg m^2.")
      .def(
          "reflected_mass",
          [](S s, const ArrayLike& q, const ArrayLike& u) {
            return seaic::reflected_mass(*s.model, *s.data, Vector(q.obj, s.model->dof(), "q").map(),
                                         Vector(u.obj, 3, "u").map());
          },
          py::arg("q"), py::arg("u"),
          "Reflected mass at the tip origin along u (base frame, normalised), 1 / (u^T J_v M^-1 J_v^T u), kg "
          "(M with the armature); 0 if the arm cannot move along u.")
      .def(
          "gravity_torques",
          [](S s, const ArrayLike& q) {
            return Eigen::VectorXd(seaic::gravity_torques(*s.model, *s.data, Vector(q.obj, s.model->dof(), "q").map()));
          },
          py::arg("q"), "G(q): the joint torques that hold the arm still against gravity (n,), N m.")
      .def(
          "coriolis_torques",
          [](S s, const ArrayLike& q, const ArrayLike& qd) {
            const int n = s.model->dof();
            return Eigen::VectorXd(
                seaic::coriolis_torques(*s.model, *s.data, Vector(q.obj, n, "q").map(), Vector(qd.obj, n, "qd").map()));
          },
          py::arg("q"), py::arg("qd"), "C(q, qd) qd: Coriolis and centrifugal torques (n,), N m (the vector, not C).");
}

}  // namespace

void bind_robot_model(py::module_& m) {
  py::class_<PyRobotModel, std::shared_ptr<PyRobotModel>> cls(m, "RobotModel", R"doc(
A serial chain of a URDF robot between a base link and a tip link (KDL chain loaded through urdfdom).

Immutable once loaded. Frames: poses, Jacobians and wrenches are in the base link frame; the tip frame is
the URDF frame of the tip link. Units: m, kg, rad, s, N, N m. Every array argument must have the size
`dof`; a wrong size raises seaic.InvalidParameter (a ValueError) naming the argument and both sizes, a
non-numeric array raises TypeError. Picklable.)doc");
  bind_loading(cls);
  bind_properties(cls);
  bind_computations(cls);
}

}  // namespace seaic_py
