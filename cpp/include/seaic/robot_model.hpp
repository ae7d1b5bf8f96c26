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

/// A serial chain between a base link and a tip link of a URDF robot, with its joint limits, the inertial
/// data that the dynamics need, and the drives' reflected rotor inertia (armature).
///
/// Frames: every pose, Jacobian and wrench is expressed in the base link frame ("frame 0"); the tip
/// frame ("frame t") is the URDF frame of the tip link. Units: m, kg, rad, s, N, N·m.
///
/// The model is immutable once loaded and knows nothing of any workspace: the computations are RobotData's
/// (and the throwing free functions of seaic/algorithms.hpp). Copies share one immutable description (the
/// KDL chain has a stable address for the life of every copy, as KDL's solvers keep a reference to it).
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
  /// @throws FileNotFoundError if the file does not exist, cannot be read or is a directory.
  /// @throws InvalidParameter("path") if the path contains a NUL character.
  /// @throws ModelError if the XML or URDF is malformed, a link is unknown, the tip is not below the
  ///         base, a joint type is unsupported, an inertial is missing or non-physical, a value is not
  ///         finite, or a lower limit exceeds its upper limit. The message names the file, link or joint.
  /// @throws InvalidParameter("gravity") if gravity is not finite.
  static RobotModel from_urdf_file(const std::string& path, const std::string& base_link,
                                   const std::string& tip_link,
                                   const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));

  /// Load the chain from `base_link` to `tip_link` of a URDF document held in a string.
  /// @throws ModelError, InvalidParameter as for from_urdf_file().
  static RobotModel from_urdf_string(const std::string& xml, const std::string& base_link,
                                     const std::string& tip_link,
                                     const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));

  /// A copy of this model whose joints carry the drives' reflected rotor inertia `armature` (n values, kg·m²
  /// or kg, ≥ 0): M(q) gains diag(armature). URDF has no armature; a robot with large reflected rotor inertia
  /// (the LWR 4+: about 2 kg·m² at A1-E1) moves far more inertia than its links.
  /// @throws InvalidParameter("armature") on a wrong size, a negative or a non-finite value.
  RobotModel with_armature(const Eigen::VectorXd& armature) const;

  /// Number of degrees of freedom n (movable joints between base and tip).
  int dof() const noexcept;
  /// Names of the n movable joints, base to tip.
  const std::vector<std::string>& joint_names() const noexcept;
  /// Position limits, rad (revolute) or m (prismatic); ∓infinity for continuous joints.
  const Eigen::VectorXd& lower_limits() const noexcept;
  const Eigen::VectorXd& upper_limits() const noexcept;
  /// Velocity limits, rad/s or m/s, as the URDF gives them (0 if it gives none).
  const Eigen::VectorXd& velocity_limits() const noexcept;
  /// Effort limits, N·m or N, as the URDF gives them (0 if it gives none).
  const Eigen::VectorXd& effort_limits() const noexcept;
  /// Reflected rotor inertia per joint, kg·m² (zeros unless given with with_armature()).
  const Eigen::VectorXd& armature() const noexcept;
  const std::string& base_link() const noexcept;
  const std::string& tip_link() const noexcept;
  /// Gravity acceleration in the base frame, m/s².
  const Eigen::Vector3d& gravity() const noexcept;
  /// The URDF document the model was loaded from (with base_link(), tip_link(), gravity() and armature() it
  /// rebuilds the model: pickling).
  const std::string& urdf_xml() const noexcept;

  /// The KDL chain (links only; the armature is not part of it). Stable for the life of every copy.
  const KDL::Chain& chain() const noexcept;
  std::shared_ptr<const KDL::Chain> shared_chain() const noexcept;

  /// An identity shared by copies of one model and by nothing else (RobotData::belongs_to).
  const void* identity() const noexcept { return impl_.get(); }

  struct Impl;

 private:
  explicit RobotModel(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  static RobotModel build(const std::string& xml, const std::string& source, const std::string& base_link,
                          const std::string& tip_link, const Eigen::Vector3d& gravity);
  std::shared_ptr<const Impl> impl_;
};

}  // namespace seaic
