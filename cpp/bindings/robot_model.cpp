// seaic.RobotModel: the immutable C++ model plus one workspace for the checked computations.
#include <memory>

#include "bindings.hpp"
#include "seaic/algorithms.hpp"
#include "seaic/robot_data.hpp"
#include "seaic/robot_model.hpp"

namespace seaic_py {

/// The Python RobotModel: the immutable C++ model (shared with controllers and monitors) plus one workspace
/// for the convenience calls. Not thread-safe (the GIL is held throughout).
struct PyRobotModel {
  explicit PyRobotModel(seaic::RobotModel m)
      : model(std::make_shared<const seaic::RobotModel>(std::move(m))), data(std::make_unique<seaic::RobotData>(*model)) {}
  std::shared_ptr<const seaic::RobotModel> model;
  std::unique_ptr<seaic::RobotData> data;
};

std::shared_ptr<const seaic::RobotModel> model_of(const py::handle& obj) {
  if (!py::isinstance<PyRobotModel>(obj))
    throw py::type_error("model: expected a seaic.RobotModel, got " +
                         std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  return obj.cast<PyRobotModel&>().model;
}

namespace {

std::string as_path(py::handle path) {
  py::object p = py::module_::import("os").attr("fspath")(path);  // str, pathlib.Path, any os.PathLike
  if (!py::isinstance<py::str>(p)) throw py::type_error("path: expected a str or os.PathLike of str");
  return p.cast<std::string>();
}

Eigen::Vector3d gravity_of(py::handle g) { return Vector(g, 3, "gravity").map(); }

std::shared_ptr<PyRobotModel> load_file(py::handle path, const std::string& base, const std::string& tip, py::handle g) {
  const std::string p = as_path(path);
  const Eigen::Vector3d gravity = gravity_of(g);
  return std::make_shared<PyRobotModel>(seaic::RobotModel::from_urdf_file(p, base, tip, gravity));
}

std::shared_ptr<PyRobotModel> load_string(const std::string& xml, const std::string& base, const std::string& tip,
                                          py::handle g) {
  return std::make_shared<PyRobotModel>(seaic::RobotModel::from_urdf_string(xml, base, tip, gravity_of(g)));
}

py::tuple state_of(const PyRobotModel& s) {
  const seaic::RobotModel& m = *s.model;
  return py::make_tuple(py::bytes(m.urdf_xml()), m.base_link(), m.tip_link(), Eigen::Vector3d(m.gravity()),
                        Eigen::VectorXd(m.armature()));
}

std::shared_ptr<PyRobotModel> from_state(const py::tuple& t) {
  if (t.size() != 5) throw py::value_error("RobotModel: bad pickle state");
  seaic::RobotModel m = seaic::RobotModel::from_urdf_string(t[0].cast<std::string>(), t[1].cast<std::string>(),
                                                            t[2].cast<std::string>(), t[3].cast<Eigen::Vector3d>());
  return std::make_shared<PyRobotModel>(m.with_armature(t[4].cast<Eigen::VectorXd>()));
}

void bind_loading(py::class_<PyRobotModel, std::shared_ptr<PyRobotModel>>& cls) {
  const auto g0 = Eigen::Vector3d(0, 0, -9.81);
  cls.def_static("from_urdf_file", &load_file, py::arg("path"), py::arg("base_link"), py::arg("tip_link"),
                 py::arg("gravity") = g0,
                 "Load the chain base_link -> tip_link from a URDF file (str or os.PathLike).\n\n"
                 "Raises seaic.FileNotFoundError (missing, unreadable or a directory), seaic.ModelError naming the "
                 "link or joint that is wrong, seaic.InvalidParameter for a path with a NUL character or a bad gravity.")
      .def_static("from_urdf_string", &load_string, py::arg("xml"), py::arg("base_link"), py::arg("tip_link"),
                  py::arg("gravity") = g0,
                  "Load the chain base_link -> tip_link from a URDF document in a string. Raises seaic.ModelError.")
      .def(
          "with_armature",
          [](const PyRobotModel& s, py::handle a) {
            return std::make_shared<PyRobotModel>(s.model->with_armature(any_vector(a, "armature")));
          },
          py::arg("armature"),
          "A copy whose joints carry the drives' reflected rotor inertia (n values, kg m^2, >= 0): M(q) gains "
          "diag(armature).")
      .def(py::pickle([](const PyRobotModel& s) { return state_of(s); }, &from_state))
      .def("__copy__", [](const std::shared_ptr<PyRobotModel>& s) { return std::make_shared<PyRobotModel>(*s->model); })
      .def("__deepcopy__", [](const std::shared_ptr<PyRobotModel>& s, py::dict) {
        return std::make_shared<PyRobotModel>(*s->model);  // immutable: a copy shares the description
      }, py::arg("memo"));
}

void bind_properties(py::class_<PyRobotModel, std::shared_ptr<PyRobotModel>>& cls) {
  using P = const PyRobotModel&;
  cls.def_property_readonly("dof", [](P s) { return s.model->dof(); }, "Number of movable joints n.")
      .def_property_readonly("joint_names", [](P s) { return s.model->joint_names(); }, "Movable joints, base to tip.")
      .def_property_readonly("lower_limits", [](P s) { return read_only(s.model->lower_limits()); }, "rad or m (n,)")
      .def_property_readonly("upper_limits", [](P s) { return read_only(s.model->upper_limits()); }, "rad or m (n,)")
      .def_property_readonly("velocity_limits", [](P s) { return read_only(s.model->velocity_limits()); },
                             "rad/s or m/s (n,), 0 where the URDF gives none")
      .def_property_readonly("effort_limits", [](P s) { return read_only(s.model->effort_limits()); },
                             "N m or N (n,), 0 where the URDF gives none")
      .def_property_readonly("armature", [](P s) { return read_only(s.model->armature()); },
                             "reflected rotor inertia per joint, kg m^2 (n,)")
      .def_property_readonly("base_link", [](P s) { return s.model->base_link(); })
      .def_property_readonly("tip_link", [](P s) { return s.model->tip_link(); })
      .def_property_readonly("gravity", [](P s) { return read_only(s.model->gravity()); }, "m/s^2, base frame (3,)")
      .def("__repr__", [](P s) {
        return "<seaic.RobotModel " + s.model->base_link() + " -> " + s.model->tip_link() +
               ", dof=" + std::to_string(s.model->dof()) + ">";
      });
}

void bind_computations(py::class_<PyRobotModel, std::shared_ptr<PyRobotModel>>& cls) {
  using S = PyRobotModel&;
  cls.def(
         "forward_kinematics",
         [](S s, py::handle q) {
           return Eigen::Matrix4d(seaic::forward_kinematics(*s.model, *s.data, Vector(q, s.model->dof(), "q").map()));
         },
         py::arg("q"), "Tip pose H_t^0 (4x4 homogeneous transform, base frame) at q (rad, m).")
      .def(
          "jacobian",
          [](S s, py::handle q) {
            return Eigen::MatrixXd(seaic::jacobian(*s.model, *s.data, Vector(q, s.model->dof(), "q").map()));
          },
          py::arg("q"), "Geometric Jacobian (6 x n): rows [linear; angular], base frame, reference point at the tip origin.")
      .def(
          "mass_matrix",
          [](S s, py::handle q) {
            return Eigen::MatrixXd(seaic::mass_matrix(*s.model, *s.data, Vector(q, s.model->dof(), "q").map()));
          },
          py::arg("q"), "Joint-space mass matrix M(q) + diag(armature) (n x n), kg m^2.")
      .def(
          "gravity_torques",
          [](S s, py::handle q) {
            return Eigen::VectorXd(seaic::gravity_torques(*s.model, *s.data, Vector(q, s.model->dof(), "q").map()));
          },
          py::arg("q"), "G(q): the joint torques that hold the arm still against gravity (n,), N m.")
      .def(
          "coriolis_torques",
          [](S s, py::handle q, py::handle qd) {
            const int n = s.model->dof();
            return Eigen::VectorXd(seaic::coriolis_torques(*s.model, *s.data, Vector(q, n, "q").map(), Vector(qd, n, "qd").map()));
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
