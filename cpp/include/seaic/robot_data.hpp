// seaic: the preallocated workspace for a RobotModel's kinematics and dynamics.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "seaic/robot_model.hpp"

namespace seaic {

/// One workspace for the kinematics and dynamics of one RobotModel (Pinocchio's Model/Data split).
///
/// Everything is allocated in the constructor; the compute_* functions allocate nothing, take no
/// lock and never throw. Each writes its result into the public fields below and returns false
/// (leaving the field unspecified) if an input has the wrong size or KDL reports an error.
/// A workspace is not thread-safe: use one per thread. It keeps the model's chain alive.
class RobotData {
 public:
  /// @throws nothing but std::bad_alloc.
  explicit RobotData(const RobotModel& model);
  ~RobotData();
  RobotData(const RobotData&) = delete;
  RobotData& operator=(const RobotData&) = delete;

  int dof() const noexcept { return dof_; }
  /// True if this workspace was made for `model` (or a copy of it: copies share one chain).
  bool belongs_to(const RobotModel& model) const noexcept { return chain_.get() == &model.chain(); }

  /// Tip pose H_t^0 into `tip_pose`.
  bool compute_forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// Tip pose into `tip_pose` and Jacobian into `jacobian` (rows [v; ω], base frame, tip origin).
  bool compute_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// M(q) into `mass_matrix`.
  bool compute_mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// G(q) into `gravity_torques` (the torque that holds the arm still).
  bool compute_gravity_torques(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// C(q, q̇)q̇ into `coriolis_torques`.
  bool compute_coriolis_torques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept;

  /// Tip pose, Jacobian, M(q) and G(q) together, in one pass over the chain (what the controller needs).
  /// Same results as the separate KDL solvers (checked to 1e-12 in the tests) at a fraction of the cost:
  /// one forward pass gives every joint's axis and origin in the base frame; one backward pass
  /// accumulates the composite mass, first moment and inertia of the links beyond each joint, from
  /// which the Jacobian columns, the gravity torques and the mass matrix (composite-rigid-body
  /// algorithm, spatial inertias about the base origin) follow.
  bool compute_all(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

  Eigen::Matrix4d tip_pose = Eigen::Matrix4d::Identity();     ///< H_t^0
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian;          ///< [v; ω] in frame 0, at the tip origin
  Eigen::MatrixXd mass_matrix;                                ///< M(q)
  Eigen::VectorXd gravity_torques;                            ///< G(q)
  Eigen::VectorXd coriolis_torques;                           ///< C(q, q̇)q̇

 private:
  struct Solvers;
  struct Link;  // one chain segment, prepared for compute_all
  bool load_q(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

  int dof_;
  std::shared_ptr<const KDL::Chain> chain_;  // keeps the chain the solvers refer to alive
  std::unique_ptr<Solvers> solvers_;
  std::vector<Link> links_;
  Eigen::Vector3d gravity_;
};

}  // namespace seaic
