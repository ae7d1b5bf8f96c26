// seaic: the robot model, loaded from URDF into a KDL chain. Immutable after loading.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "seaic/errors.hpp"

namespace KDL {  // NOLINT(readability-identifier-naming): KDL's own name
class Chain;
}

namespace seaic {

/// A rigid payload carried at the tip: its mass, its centre of mass in the tip frame (the TCP when a tool is
/// set), and its inertia about that centre in the tip frame's axes. SI units.
struct Payload {
  double mass = 0.0;                              ///< kg (≥ 0)
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< m, tip frame
  Eigen::Matrix3d inertia =
      Eigen::Matrix3d::Zero();  ///< kg·m², about the CoM (positive semidefinite, triangle inequality)
  /// @throws InvalidParameter("payload") naming what is wrong.
  void validate() const;
};

/// How a URDF becomes a model (RobotModel::from_urdf_file/from_urdf_string).
struct LoadOptions {
  /// Gravity acceleration in the base frame, m/s².
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
  /// Positions of the movable joints below the tip (gripper fingers, other branches), by name, rad or m. The
  /// others are locked at 0 clamped into their limits. Every link below the tip is lumped into the tip body.
  std::map<std::string, double> locked_joints;
  /// Replace each non-physical inertia tensor (not positive semidefinite, or breaking the triangle inequality)
  /// by the nearest physical one, and list what changed in RobotModel::repairs(). Off: such a tensor is an error.
  bool repair_inertia = false;
  /// The tool centre point (TCP) as a fixed transform from the tip link's frame: the tip frame of the model,
  /// where the spring acts and to which the Jacobian and the errors refer. Identity: the tip link itself.
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  /// Reflected rotor inertia per joint (n values, kg·m², ≥ 0), or empty for none (see with_armature()).
  Eigen::VectorXd armature;
  /// A payload at the tip, lumped into the tip body (a payload that changes at run time: ControllerParams::payload).
  Payload payload;
};

/// Where a link's frame sits on the model's chain (RobotModel::link_frame): the chain segment that carries it (its
/// index in chain().segments, which RobotData's frame_pose and point_jacobian take) and the link's frame in that
/// segment's frame (the identity for a link of the chain; a fixed transform for a link lumped into one, its
/// movable joints at their locked positions).
struct LinkFrame {
  int segment = -1;
  Eigen::Isometry3d in_segment = Eigen::Isometry3d::Identity();
};

/// A serial chain between a base link and a tip link of a URDF robot, with its joint limits, the inertial
/// data that the dynamics need, and the drives' reflected rotor inertia (armature).
///
/// Frames: every pose, Jacobian and wrench is expressed in the base link frame ("frame 0"); the tip
/// frame ("frame t") is the URDF frame of the tip link, moved by LoadOptions::tool. Units: m, kg, rad, s, N, N·m.
///
/// The model is immutable once loaded and knows nothing of any workspace: the computations are RobotData's
/// (and the throwing free functions of seaic/model/algorithms.hpp). Copies share one immutable description (the
/// KDL chain has a stable address for the life of every copy, as KDL's solvers keep a reference to it).
///
/// Loading: only the base→tip chain and the tree below the tip are read; other branches, comments and non-URDF
/// extensions (<gazebo>, <transmission>) are ignored. Every number there is checked as written (finite, fully
/// parsed) and every problem is reported at once, naming the element, attribute and text. Joints: revolute,
/// continuous and prismatic joints of the chain are the degrees of freedom, in chain order from the base; fixed
/// joints are rigid segments; floating, planar and mimic joints in the chain are rejected. The tree below the
/// tip (a flange, a hand, fingers, a tool link), and any other branch a chain link carries, is lumped into that
/// link, its movable joints locked (see
/// lumped_links(), locked_joints()). Links may be massless (ROS-style frames such as tool0 or a flange); the
/// check is that M(q) is positive definite, tried at load. A link with mass must have a physical inertia tensor
/// (or LoadOptions::repair_inertia). The base link's own inertia does not enter a fixed-base chain's dynamics.
class RobotModel {
 public:
  /// Load the chain from `base_link` to `tip_link` of a URDF file.
  /// @throws FileNotFoundError if the file does not exist, cannot be read or is a directory.
  /// @throws InvalidParameter("path") if the path contains a NUL character; ("gravity", "tool", "armature",
  ///         "locked_joints") for bad options.
  /// @throws ModelError listing every problem of the document: malformed XML, an unknown link, a tip not below
  ///         the base, an unsupported or mimic joint in the chain, a number that is not one (or not finite), a
  ///         missing <limit>, a lower limit above its upper limit, a non-physical inertia, an M(q) that is not
  ///         positive definite. The message names the file, link, joint and attribute.
  static RobotModel from_urdf_file(const std::string& path, const std::string& base_link, const std::string& tip_link,
                                   const LoadOptions& options);
  /// As above with default options and the given gravity, m/s².
  static RobotModel from_urdf_file(const std::string& path, const std::string& base_link, const std::string& tip_link,
                                   const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));

  /// Load the chain from `base_link` to `tip_link` of a URDF document held in a string.
  /// @throws ModelError, InvalidParameter as for from_urdf_file().
  static RobotModel from_urdf_string(const std::string& xml, const std::string& base_link, const std::string& tip_link,
                                     const LoadOptions& options);
  static RobotModel from_urdf_string(const std::string& xml, const std::string& base_link, const std::string& tip_link,
                                     const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));

  /// A copy of this model whose joints carry the drives' reflected rotor inertia `armature` (n values, kg·m²
  /// or kg, ≥ 0): M(q) gains diag(armature). URDF has no armature; a robot with large reflected rotor inertia
  /// (the LWR 4+: about 2 kg·m² at A1-E1) moves far more inertia than its links.
  /// @throws InvalidParameter("armature") on a wrong size, a negative or a non-finite value.
  RobotModel with_armature(const Eigen::VectorXd& armature) const;
  /// A copy of this model with its tool centre point at `tool` from the tip link (LoadOptions::tool).
  /// @throws InvalidParameter("tool") if `tool` is not a finite rigid transform.
  RobotModel with_tool(const Eigen::Isometry3d& tool) const;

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
  /// Reflected rotor inertia per joint, kg·m² (zeros unless given).
  const Eigen::VectorXd& armature() const noexcept;
  const std::string& base_link() const noexcept;
  const std::string& tip_link() const noexcept;
  /// Gravity acceleration in the base frame, m/s².
  const Eigen::Vector3d& gravity() const noexcept;
  /// The tool centre point from the tip link's frame.
  const Eigen::Isometry3d& tool() const noexcept;
  /// Links below the tip lumped into the tip body (the tree of fixed and locked joints), in document order.
  const std::vector<std::string>& lumped_links() const noexcept;
  /// Where the frame of `link` sits on the chain: a link of the chain below the base, a link lumped into one (a
  /// hand, a finger, a flange below the tip; LinkFrame::in_segment is then its fixed pose), or "tcp" for the TCP
  /// when the model has a tool.
  /// @throws InvalidParameter("link") naming the link and listing those it could be (the base link is refused: its
  ///         frame does not move with the joints).
  LinkFrame link_frame(const std::string& link) const;
  /// Every name link_frame() finds: the chain's links below the base, base to tip, the lumped links in document
  /// order, then "tcp" if the model has a tool.
  std::vector<std::string> frame_names() const;
  /// Movable joints below the tip, locked, with the position each was locked at (rad or m).
  const std::vector<std::pair<std::string, double>>& locked_joints() const noexcept;
  /// What LoadOptions::repair_inertia changed, one line per link (empty if nothing).
  const std::vector<std::string>& repairs() const noexcept;
  /// The options the model was loaded with (armature and tool as they are now).
  const LoadOptions& options() const noexcept;
  /// The URDF document the model was loaded from (with base_link(), tip_link() and options() it rebuilds the
  /// model: pickling).
  const std::string& urdf_xml() const noexcept;

  /// The KDL chain (links, the lumped tree and the tool; the armature is not part of it).
  const KDL::Chain& chain() const noexcept;
  std::shared_ptr<const KDL::Chain> shared_chain() const noexcept;

  /// An identity shared by copies of one model and by nothing else (RobotData::belongs_to).
  const void* identity() const noexcept { return impl_.get(); }

  struct Impl;

 private:
  explicit RobotModel(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  static RobotModel load(const std::string& xml, const std::string& source, const std::string& base_link,
                         const std::string& tip_link, const LoadOptions& options);
  std::shared_ptr<const Impl> impl_;
};

}  // namespace seaic
