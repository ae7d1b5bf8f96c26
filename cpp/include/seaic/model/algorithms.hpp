// seaic: checked model computations (free functions over a model and its workspace, as in Pinocchio).
// They validate their inputs and throw; the real-time path is RobotData's noexcept compute functions.
#pragma once

#include <Eigen/Core>
#include <string>

#include "seaic/model/robot_data.hpp"
#include "seaic/model/robot_model.hpp"

namespace seaic {

/// Tip pose H_t^0 (4×4 homogeneous transform, base frame) at q.
/// @throws InvalidParameter("data") if `data` was made for another model; InvalidParameter("q") on a wrong
///         size, a non-finite q, or a q so large that the result is not finite.
const Eigen::Matrix4d& forward_kinematics(const RobotModel& model, RobotData& data,
                                          const Eigen::Ref<const Eigen::VectorXd>& q);
/// Geometric Jacobian (6×n): rows [linear; angular], base frame, reference point at the tip origin.
/// @throws as forward_kinematics().
const Matrix6Xd& jacobian(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q);
/// The pose H_l^0 (4×4, base frame) of `link`'s frame at q (RobotModel::link_frame: a link of the chain, one lumped
/// into it, or "tcp" with a tool).
/// @throws as forward_kinematics(), and InvalidParameter("link") for a link the model does not have (or its base).
Eigen::Matrix4d link_pose(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                          const std::string& link);
/// The translational Jacobian ∂x/∂q (3×n, base frame) at q of the point at `offset` (m, in `link`'s frame) carried
/// by `link`: the Jacobian a force on that point acts through (τ = J_pᵀ f).
/// @throws as link_pose(), and InvalidParameter("offset") if it is not finite.
Matrix3Xd link_point_jacobian(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                              const std::string& link, const Eigen::Vector3d& offset);
/// Joint-space mass matrix M(q) + diag(armature) (n×n, symmetric positive definite), kg·m² / kg.
/// @throws as forward_kinematics().
const Eigen::MatrixXd& mass_matrix(const RobotModel& model, RobotData& data,
                                   const Eigen::Ref<const Eigen::VectorXd>& q);
/// Gravity torques G(q) (n): the joint torques that hold the arm still against gravity, N·m / N.
/// @throws as forward_kinematics().
const Eigen::VectorXd& gravity_torques(const RobotModel& model, RobotData& data,
                                       const Eigen::Ref<const Eigen::VectorXd>& q);
/// Reflected (effective) mass of the arm at the tip origin along a direction u (base frame; normalised here),
/// m_u(q) = 1 / (uᵀ J_v M⁻¹ J_vᵀ u) with M = M(q) + diag(armature), kg (Khatib 1995). 0 if the arm cannot move
/// along u at q (J_vᵀ u = 0). ISO/TS 15066's robot effective mass for a contact moving along u.
/// @throws as forward_kinematics(), and InvalidParameter("u") if u is not finite or is zero.
double reflected_mass(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Vector3d& u);
/// Coriolis and centrifugal torques C(q, q̇)q̇ (n), N·m / N.
/// @throws as forward_kinematics(), and InvalidParameter("qd") for q̇.
const Eigen::VectorXd& coriolis_torques(const RobotModel& model, RobotData& data,
                                        const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd);

}  // namespace seaic
