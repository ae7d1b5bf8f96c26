// seaic: Orocos KDL's own solvers over a RobotModel's chain: the independent reference engine.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "seaic/model/robot_model.hpp"
#include "seaic/types.hpp"

namespace seaic {

/// KDL's recursive solvers (ChainFkSolverPos_recursive, ChainJntToJacSolver, ChainDynParam) over the
/// model's chain, with the model's armature added to M. A code path of its own, independent of RobotData's
/// one-pass engine: the EnergyMonitor computes with it, and the tests check RobotData against it.
///
/// KDL's arrays and solvers are made once here (JntArray and Jacobian allocate on construction; the solvers
/// keep a reference to the chain, which this object keeps alive). The compute functions are noexcept,
/// allocation-free, check every KDL return code and return false on a wrong size or a KDL error.
class KdlDynamics {
 public:
  /// @throws std::bad_alloc only.
  explicit KdlDynamics(const RobotModel& model);
  ~KdlDynamics();
  KdlDynamics(const KdlDynamics&) = delete;
  KdlDynamics& operator=(const KdlDynamics&) = delete;

  int dof() const noexcept { return dof_; }
  bool compute_forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// Tip pose and Jacobian (rows [v; ω], base frame, tip origin).
  bool compute_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// Adds `payload` at the tip to M and G from now on (computed from KDL's tip Jacobian: J_cᵀ m J_c + J_ωᵀ I J_ω and
  /// −m J_cᵀ g; not to C). Precondition: payload.validate() passed. noexcept.
  void set_payload(const Payload& payload) noexcept;
  /// M(q) + diag(armature).
  bool compute_mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  bool compute_gravity_torques(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// The energy terms an energy monitor needs, in one pass over the chain with KDL's own types: `kinetic_energy`
  /// = ½ Σ_segments ⟨v_s, I_s v_s⟩ + ½ Σ armature_j q̇_j² (each segment's twist v_s in its own frame from
  /// KDL::Segment::twist, its KDL::RigidBodyInertia I_s, the payload on the tip segment), which equals ½ q̇ᵀ M(q) q̇;
  /// and `gravity_torques` G(q) = −Σ_j ⟨S_j, Σ_{s beyond j} w_s⟩ (S_j the joint's unit twist, w_s the segment's
  /// weight as a wrench about the base origin). No mass matrix, no Jacobian: O(n), about 8× faster than
  /// compute_mass_matrix() + compute_gravity_torques(), which the tests check it against.
  bool compute_energy_terms(const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept;
  /// C(q, q̇)q̇ (KDL's JntToCoriolis returns the vector, not the matrix).
  bool compute_coriolis_torques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept;

  Eigen::Matrix4d tip_pose = Eigen::Matrix4d::Identity();
  Matrix6Xd jacobian;
  Eigen::MatrixXd mass_matrix;
  Eigen::VectorXd gravity_torques;
  Eigen::VectorXd coriolis_torques;
  double kinetic_energy = 0.0;  ///< of compute_energy_terms(), J

 private:
  struct Solvers;
  bool load_q(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  int dof_;
  std::shared_ptr<const KDL::Chain> chain_;
  std::unique_ptr<Solvers> solvers_;
  Eigen::VectorXd armature_;
  Eigen::Vector3d gravity_;
  Payload payload_;
  bool has_payload_ = false;
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jc_, Jw_;  // the payload's CoM Jacobian, the angular rows
  Eigen::Matrix<double, Eigen::Dynamic, 3> JwI_;
  bool payload_jacobians(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
};

}  // namespace seaic
