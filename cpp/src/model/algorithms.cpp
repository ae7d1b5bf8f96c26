#include "seaic/model/algorithms.hpp"

#include "seaic/model/reflected_mass.hpp"

#include <sstream>

namespace seaic {
namespace {

void check_data(const RobotModel& model, const RobotData& data) {
  if (!data.belongs_to(model))
    throw InvalidParameter("data", "this RobotData workspace was made for another RobotModel");
}

void check_vector(const Eigen::Ref<const Eigen::VectorXd>& v, int n, const char* name) {
  if (v.size() != n) {
    std::ostringstream os;
    os << "expected size " << n << ", got size " << v.size();
    throw InvalidParameter(name, os.str());
  }
  if (!v.allFinite()) throw InvalidParameter(name, "contains NaN or Inf");
}

template <typename Result>
const Result& finite_result(const Result& r, const char* input) {
  if (!r.allFinite()) throw InvalidParameter(input, "is so large that the result is not finite");
  return r;
}

void compute_all(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  check_data(model, data);
  check_vector(q, model.dof(), "q");
  data.compute_all(q);  // sizes checked above: cannot fail
}

}  // namespace

const Eigen::Matrix4d& forward_kinematics(const RobotModel& model, RobotData& data,
                                          const Eigen::Ref<const Eigen::VectorXd>& q) {
  check_data(model, data);
  check_vector(q, model.dof(), "q");
  data.compute_forward_kinematics(q);
  return finite_result(data.tip_pose, "q");
}

Eigen::Matrix4d link_pose(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                          const std::string& link) {
  const LinkFrame frame = model.link_frame(link);
  forward_kinematics(model, data, q);
  Eigen::Matrix4d H;
  data.frame_pose(frame.segment, frame.in_segment, H);  // the pass ran: cannot fail
  return finite_result(H, "q");
}

Matrix3Xd link_point_jacobian(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                              const std::string& link, const Eigen::Vector3d& offset) {
  if (!offset.allFinite()) throw InvalidParameter("offset", "contains NaN or Inf");
  const LinkFrame frame = model.link_frame(link);
  forward_kinematics(model, data, q);
  Eigen::Matrix4d H;
  data.frame_pose(frame.segment, frame.in_segment, H);
  const Eigen::Vector3d x = H.topRightCorner<3, 1>() + H.topLeftCorner<3, 3>() * offset;
  Matrix3Xd J(3, model.dof());
  data.point_jacobian(frame.segment, x, J);
  return finite_result(J, "q");
}

const Matrix6Xd& jacobian(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  compute_all(model, data, q);
  return finite_result(data.jacobian, "q");
}

const Eigen::MatrixXd& mass_matrix(const RobotModel& model, RobotData& data,
                                   const Eigen::Ref<const Eigen::VectorXd>& q) {
  compute_all(model, data, q);
  return finite_result(data.mass_matrix, "q");
}

double reflected_mass(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Vector3d& u) {
  if (!u.allFinite() || u.norm() == 0.0) throw InvalidParameter("u", "must be a finite, non-zero direction");
  compute_all(model, data, q);
  finite_result(data.mass_matrix, "q");
  ReflectedMass m(model.dof());
  return m.along(data.mass_matrix, data.jacobian.topRows<3>(), u.normalized());
}

const Eigen::VectorXd& gravity_torques(const RobotModel& model, RobotData& data,
                                       const Eigen::Ref<const Eigen::VectorXd>& q) {
  compute_all(model, data, q);
  return finite_result(data.gravity_torques, "q");
}

const Eigen::VectorXd& coriolis_torques(const RobotModel& model, RobotData& data,
                                        const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd) {
  check_data(model, data);
  check_vector(q, model.dof(), "q");
  check_vector(qd, model.dof(), "qd");
  data.compute_coriolis_torques(q, qd);
  finite_result(data.tip_pose, "q");
  return finite_result(data.coriolis_torques, "qd");
}

}  // namespace seaic
