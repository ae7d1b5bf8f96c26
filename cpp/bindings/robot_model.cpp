#include <pybind11/stl.h>

#include <memory>

#include "bindings.hpp"
#include "seaic/robot_data.hpp"
#include "seaic/robot_model.hpp"

namespace seaic_py {

/// The Python RobotModel: the immutable C++ model (shared with controllers) plus one workspace for the
/// convenience calls. Not thread-safe (the GIL is held throughout).
struct PyRobotModel {
  explicit PyRobotModel(seaic::RobotModel m)
      : model(std::make_shared<const seaic::RobotModel>(std::move(m))), data(std::make_unique<seaic::RobotData>(*model)) {}
  std::shared_ptr<const seaic::RobotModel> model;
  std::unique_ptr<seaic::RobotData> data;
};

std::shared_ptr<const seaic::RobotModel> model_of(const py::object& obj) { return obj.cast<PyRobotModel&>().model; }

void bind_robot_model(py::module_& m) {
  py::class_<PyRobotModel, std::shared_ptr<PyRobotModel>> cls(m, "RobotModel", R"doc(
A serial chain of a URDF robot between a base link and a tip link (KDL chain loaded through urdfdom).

Immutable once loaded. Frames: poses, Jacobians and wrenches are in the base link frame; the tip frame is
the URDF frame of the tip link. Units: m, kg, rad, s, N, N m. Every array argument must have the size
`dof`; a wrong size raises ValueError naming the argument and both sizes.)doc");

  cls.def_static(
         "from_urdf_file",
         [](const std::string& path, const std::string& base, const std::string& tip, const Eigen::Vector3d& g) {
           return std::make_shared<PyRobotModel>(seaic::RobotModel::from_urdf_file(path, base, tip, g));
         },
         py::arg("path"), py::arg("base_link"), py::arg("tip_link"), py::arg("gravity") = Eigen::Vector3d(0, 0, -9.81),
         "Load the chain base_link -> tip_link from a URDF file. Raises FileNotFoundError, or ValueError "
         "(seaic.ModelError) naming the link or joint that is wrong.")
      .def_static(
          "from_urdf_string",
          [](const std::string& xml, const std::string& base, const std::string& tip, const Eigen::Vector3d& g) {
            return std::make_shared<PyRobotModel>(seaic::RobotModel::from_urdf_string(xml, base, tip, g));
          },
          py::arg("xml"), py::arg("base_link"), py::arg("tip_link"), py::arg("gravity") = Eigen::Vector3d(0, 0, -9.81),
          "Load the chain base_link -> tip_link from a URDF document in a string. Raises ValueError.")
      .def_property_readonly("dof", [](const PyRobotModel& s) { return s.model->dof(); }, "Number of movable joints n.")
      .def_property_readonly("joint_names", [](const PyRobotModel& s) { return s.model->joint_names(); })
      .def_property_readonly("lower_limits", [](const PyRobotModel& s) { return s.model->lower_limits(); }, "rad or m")
      .def_property_readonly("upper_limits", [](const PyRobotModel& s) { return s.model->upper_limits(); }, "rad or m")
      .def_property_readonly("velocity_limits", [](const PyRobotModel& s) { return s.model->velocity_limits(); }, "rad/s or m/s")
      .def_property_readonly("effort_limits", [](const PyRobotModel& s) { return s.model->effort_limits(); }, "N m or N")
      .def_property_readonly("base_link", [](const PyRobotModel& s) { return s.model->base_link(); })
      .def_property_readonly("tip_link", [](const PyRobotModel& s) { return s.model->tip_link(); })
      .def_property_readonly("gravity", [](const PyRobotModel& s) { return s.model->gravity(); }, "m/s^2, base frame")
      .def(
          "forward_kinematics",
          [](PyRobotModel& s, py::handle q) {
            Vector qv(q, s.model->dof(), "q");
            return Eigen::Matrix4d(s.model->forward_kinematics(*s.data, qv.map()));
          },
          py::arg("q"), "Tip pose H_t^0 (4x4 homogeneous transform, base frame).")
      .def(
          "jacobian",
          [](PyRobotModel& s, py::handle q) {
            Vector qv(q, s.model->dof(), "q");
            return Eigen::MatrixXd(s.model->jacobian(*s.data, qv.map()));
          },
          py::arg("q"), "Geometric Jacobian (6 x n): rows [linear; angular], base frame, reference point at the tip origin.")
      .def(
          "mass_matrix",
          [](PyRobotModel& s, py::handle q) {
            Vector qv(q, s.model->dof(), "q");
            return Eigen::MatrixXd(s.model->mass_matrix(*s.data, qv.map()));
          },
          py::arg("q"), "Joint-space mass matrix M(q) (n x n).")
      .def(
          "gravity_torques",
          [](PyRobotModel& s, py::handle q) {
            Vector qv(q, s.model->dof(), "q");
            return Eigen::VectorXd(s.model->gravity_torques(*s.data, qv.map()));
          },
          py::arg("q"), "G(q): the joint torques that hold the arm still against gravity (n).")
      .def(
          "coriolis_torques",
          [](PyRobotModel& s, py::handle q, py::handle qd) {
            Vector qv(q, s.model->dof(), "q");
            Vector qdv(qd, s.model->dof(), "qd");
            return Eigen::VectorXd(s.model->coriolis_torques(*s.data, qv.map(), qdv.map()));
          },
          py::arg("q"), py::arg("qd"), "C(q, qd) qd: Coriolis and centrifugal torques (n), not the matrix C.")
      .def("__repr__", [](const PyRobotModel& s) {
        return "<seaic.RobotModel " + s.model->base_link() + " -> " + s.model->tip_link() + ", dof=" +
               std::to_string(s.model->dof()) + ">";
      });
}

}  // namespace seaic_py
