// seaic: the robot model, loaded from URDF into a KDL chain. Immutable after loading.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "seaic/errors.hpp"

namespace KDL {
class Chain;
}

namespace seaic {

class RobotData;

/// A serial chain between a base link and a tip link of a URDF robot, with its joint limits and the
/// inertial data that the dynamics need.
///
/// Frames: every pose, Jacobian and wrench is expressed in the base link frame ("frame 0"); the tip
/// frame ("frame t") is the URDF frame of the tip link. Units: m, kg, rad, s, N, N·m.
///
/// The model is immutable once loaded and may be shared by any number of `RobotData` workspaces and
/// controllers (it is held through a shared pointer; the KDL chain has a stable address for the
/// whole life of the model, as KDL's solvers keep a reference to it).
///
/// Joints: revolute, continuous and prismatic joints are the degrees of freedom, in chain order from
/// the base; fixed joints are kept as rigid segments. Floating and planar joints are rejected.
/// Every link below the base link must carry a physical <inertial> (mass > 0; a finite, positive
/// definite tensor whose principal moments satisfy the triangle inequality). The base link's own
/// inertia does not enter the dynamics of a fixed-base chain and is not checked.
class RobotModel {
 public:
  /// Load the chain from `base_link` to `tip_link` of a URDF file.
  /// @param gravity gravity acceleration in the base frame, m/s² (default: 9.81 m/s² along −z).
  /// @throws FileNotFoundError if the file does not exist or cannot be read.
  /// @throws ModelError if the XML or URDF is malformed, a link is unknown, the tip is not below the
  ///         base, a joint type is unsupported, an inertial is missing or non-physical, a value is not
  ///         finite, or a lower limit exceeds its upper limit. The message names the file, link or joint.
  static RobotModel from_urdf_file(const std::string& path, const std::string& base_link,
                                   const std::string& tip_link,
                                   const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));

  /// Load the chain from `base_link` to `tip_link` of a URDF document held in a string.
  /// @throws ModelError as for from_urdf_file().
  static RobotModel from_urdf_string(const std::string& xml, const std::string& base_link,
                                     const std::string& tip_link,
                                     const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));

  /// Number of degrees of freedom n (movable joints between base and tip).
  int dof() const noexcept { return dof_; }
  /// Names of the n movable joints, base to tip.
  const std::vector<std::string>& joint_names() const noexcept { return joint_names_; }
  /// Position limits, rad (revolute) or m (prismatic); ∓infinity for continuous joints.
  const Eigen::VectorXd& lower_limits() const noexcept { return lower_; }
  const Eigen::VectorXd& upper_limits() const noexcept { return upper_; }
  /// Velocity limits, rad/s or m/s, as the URDF gives them (0 if it gives none).
  const Eigen::VectorXd& velocity_limits() const noexcept { return velocity_; }
  /// Effort limits, N·m or N, as the URDF gives them (0 if it gives none).
  const Eigen::VectorXd& effort_limits() const noexcept { return effort_; }
  const std::string& base_link() const noexcept { return base_link_; }
  const std::string& tip_link() const noexcept { return tip_link_; }
  /// Gravity acceleration in the base frame, m/s².
  const Eigen::Vector3d& gravity() const noexcept { return gravity_; }

  /// The KDL chain. Its address is stable for the life of every copy of this model.
  const KDL::Chain& chain() const noexcept { return *chain_; }
  std::shared_ptr<const KDL::Chain> shared_chain() const noexcept { return chain_; }

  // ---- Convenience calls that write into a workspace and throw on bad input. ----
  // The real-time path is RobotData's noexcept compute_* functions; these wrap them.

  /// Tip pose H_t^0 (4×4 homogeneous transform, base frame) at q.
  /// @throws InvalidParameter("q") if q.size() != dof() or q is not finite.
  const Eigen::Matrix4d& forward_kinematics(RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// Geometric Jacobian (6×n): rows [linear; angular], base frame, reference point at the tip origin.
  /// @throws InvalidParameter("q") on a wrong size or non-finite q.
  const Eigen::Matrix<double, 6, Eigen::Dynamic>& jacobian(RobotData& data,
                                                          const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// Joint-space mass matrix M(q) (n×n, symmetric positive definite), kg·m² / kg.
  /// @throws InvalidParameter("q") on a wrong size or non-finite q.
  const Eigen::MatrixXd& mass_matrix(RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// Gravity torques G(q) (n): the joint torques that hold the arm still against gravity, N·m / N.
  /// @throws InvalidParameter("q") on a wrong size or non-finite q.
  const Eigen::VectorXd& gravity_torques(RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// Coriolis and centrifugal torques C(q, q̇)q̇ (n), N·m / N.
  /// @throws InvalidParameter("q" or "qd") on a wrong size or non-finite input.
  const Eigen::VectorXd& coriolis_torques(RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                          const Eigen::Ref<const Eigen::VectorXd>& qd) const;

 private:
  RobotModel() = default;
  static RobotModel build(const std::string& xml, const std::string& source, const std::string& base_link,
                          const std::string& tip_link, const Eigen::Vector3d& gravity);

  std::shared_ptr<const KDL::Chain> chain_;
  int dof_ = 0;
  std::vector<std::string> joint_names_;
  Eigen::VectorXd lower_, upper_, velocity_, effort_;
  std::string base_link_, tip_link_;
  Eigen::Vector3d gravity_ = Eigen::Vector3d(0, 0, -9.81);
};

}  // namespace seaic
