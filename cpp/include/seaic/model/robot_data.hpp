// seaic: the preallocated workspace for a RobotModel's kinematics and dynamics.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "seaic/model/robot_model.hpp"
#include "seaic/types.hpp"

namespace seaic {

/// One workspace for the kinematics and dynamics of one RobotModel (Pinocchio's Model/Data split): seaic's
/// own dynamics engine over the model's chain.
///
/// compute_all() makes one pass over the chain for the tip pose, the geometric Jacobian, M(q) (composite
/// rigid bodies, plus the model's armature on the diagonal) and G(q); compute_coriolis_torques() runs the
/// recursive Newton-Euler algorithm with q̈ = 0 and no gravity. Both are checked against KDL's solvers
/// (KdlDynamics) to 1e-12 in the tests.
///
/// The link poses are kept from one call to the next: a call at the same q (bit for bit) as the last reuses them
/// instead of redoing the forward pass (compute_all, then compute_coriolis_torques at that q: one pass).
///
/// Everything is allocated in the constructor; the compute functions allocate nothing, take no lock and
/// never throw. Each writes its results into the public fields below and returns false (leaving them
/// unspecified) if an input has the wrong size. A workspace is not thread-safe: use one per thread. It
/// keeps the model's chain alive.
class RobotData {
 public:
  /// @throws std::bad_alloc only.
  explicit RobotData(const RobotModel& model);
  ~RobotData();
  RobotData(const RobotData&) = delete;
  RobotData& operator=(const RobotData&) = delete;

  int dof() const noexcept { return dof_; }
  /// True if this workspace was made for `model` (or a copy of it).
  bool belongs_to(const RobotModel& model) const noexcept { return model_identity_ == model.identity(); }

  /// Tip pose H_t^0 into `tip_pose` (the forward pass only).
  bool compute_forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// Tip pose, Jacobian, M(q) and G(q) in one pass.
  bool compute_all(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// Carries `payload` at the tip from now on (in addition to the model's tip body; Payload() removes it).
  /// Precondition: payload.validate() passed. noexcept, allocation-free.
  void set_payload(const Payload& payload) noexcept;

  /// C(q, q̇)q̇ into `coriolis_torques` (the vector, not the matrix C); also updates `tip_pose`.
  bool compute_coriolis_torques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept;

  /// C(q, q̇)ᵀq̇ = Ṁ(q, q̇)q̇ − C(q, q̇)q̇ into `coriolis_transpose_torques` (what a momentum observer needs; it does not
  /// depend on how C is factored), exactly and in O(n): component j is ⟨Ṡ_j, h_j⟩, with Ṡ_j = v_λ(j) × S_j the rate
  /// of joint j's axis (moved by its parent's spatial velocity) and h_j the spatial momentum of the links beyond
  /// it, all in frame 0 about its origin. Also updates `tip_pose`.
  bool compute_coriolis_transpose_torques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                          const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept;

  /// The pose in frame 0 of a frame fixed on chain segment `segment` (RobotModel::link_frame: its index and the
  /// frame's pose in it), at the q of the last compute function. False if no pass ran or `segment` is out of range.
  bool frame_pose(int segment, const Eigen::Isometry3d& in_segment, Eigen::Matrix4d& pose) const noexcept;
  /// The translational Jacobian ∂x/∂q (3×n, frame 0) of the point at `position` (frame 0) carried by chain segment
  /// `segment`, at the q of the last compute function: column j is z_j × (x − o_j) for a revolute joint j at or
  /// before that segment (z_j, o_j its axis and a point on it), z_j for a prismatic one, 0 for joints beyond it.
  /// False if no pass ran, `segment` is out of range or `point_jacobian` is not 3×n.
  bool point_jacobian(int segment, const Eigen::Vector3d& position,
                      Eigen::Ref<Matrix3Xd> point_jacobian) const noexcept;

  Eigen::Matrix4d tip_pose = Eigen::Matrix4d::Identity();  ///< H_t^0
  Matrix6Xd jacobian;                                      ///< rows [v; ω], frame 0, reference point at the tip origin
  Eigen::MatrixXd mass_matrix;                             ///< M(q) + diag(armature), kg·m² / kg
  Eigen::VectorXd gravity_torques;                         ///< G(q), the torque that holds the arm, N·m / N
  Eigen::VectorXd coriolis_torques;                        ///< C(q, q̇)q̇, N·m / N
  Eigen::VectorXd coriolis_transpose_torques;              ///< C(q, q̇)ᵀq̇, N·m / N

 private:
  struct Link;                   // one chain segment, prepared for the passes
  void set_tip_pose() noexcept;  // tip_pose from the last segment's carried frame
  bool forward_pass(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

  int dof_;
  const void* model_identity_;
  std::shared_ptr<const KDL::Chain> chain_;  // keeps the chain alive for the model's other workspaces
  std::vector<Link> links_;
  Matrix6Xd motion_axes_;          // compute_all: each joint's motion axis [w; v] (v at the base origin), by joint
  Eigen::VectorXd sin_q_, cos_q_;  // forward_pass: sin and cos of each joint's angle
  Eigen::VectorXd posed_q_;        // the q of the link poses in links_ (valid once a forward pass ran)
  bool poses_valid_ = false;
  Eigen::Vector3d gravity_;
  Eigen::VectorXd armature_;
  double tip_mass_ = 0;  // the model's own tip body, before any payload
  Eigen::Vector3d tip_com_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d tip_inertia_ = Eigen::Matrix3d::Zero();
};

}  // namespace seaic
