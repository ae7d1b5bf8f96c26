// seaic: the safety functions beyond energy and power (joint ranges, zones, a TCP speed limit, the protective stop's
// bounds), as functions over plain data so that Controller's stages stay short. docs/safety.md, "Safety functions".
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "seaic/types.hpp"

namespace seaic {

/// How much more than E_max a barrier stores at its margin's inner edge: ½ k d² = barrier_capacity·E_max. With the
/// energy bound T_k + V_barrier ≤ E_max a barrier is entered at most d/√barrier_capacity deep (0.71 d).
inline constexpr double barrier_capacity = 2.0;

/// A region of base coordinates the TCP (or the tip-frame points listed) and the origins of the links listed must
/// stay in, with a barrier of width `margin`
/// along its boundary (ControllerParams::zones). A half space allows (x − point)·normal ≥ 0; a box allows
/// lower ≤ x ≤ upper (each face a half space). Inside the margin a spring-damper along the face's inner normal
/// (damped only while the point moves toward the boundary, as the joint-range barrier),
/// stiff enough to store barrier_capacity·E_max at the margin's inner edge, pushes the point back; it is part of the
/// energy E_max bounds (λ never switches it off) and acts with empty tanks (see Controller).
struct Zone {
  enum class Shape { half_space, box };
  Shape shape = Shape::half_space;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< half space: the allowed side's normal (any length > 0)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< half space: a point on its boundary, m
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();    ///< box: the lower corner, m
  Eigen::Vector3d upper = Eigen::Vector3d::Zero();    ///< box: the upper corner, m
  double margin = 0.05;                               ///< width of the barrier inside the boundary, m (> 0)
  /// Points the zone applies to, as offsets in the tip frame (m); empty: the TCP (the tip frame's origin) alone.
  std::vector<Eigen::Vector3d> points;
  /// Links whose frame origins the zone applies to as well (RobotModel::link_frame: a link of the chain, or one
  /// lumped into it such as a hand or a finger): an elbow, a wrist, a gripper kept out of a table or a wall. Each
  /// gets the same barrier, its force applied through that point's own Jacobian. Checked against the model when
  /// the params are given to a Controller (ControllerParams::validate(const RobotModel&)).
  std::vector<std::string> frames;

  /// @throws InvalidParameter("zone.normal") if `normal` is zero or not finite, ("zone.margin") if margin ≤ 0,
  ///         ("zone.frames") for an empty name.
  static Zone half_space(const Eigen::Vector3d& normal, const Eigen::Vector3d& point, double margin = 0.05,
                         std::vector<Eigen::Vector3d> points = {}, std::vector<std::string> frames = {});
  /// @throws InvalidParameter("zone.box") unless upper − lower > 2·margin on every axis (finite corners), and as
  ///         half_space() for the margin, points and frames.
  static Zone box(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double margin = 0.05,
                  std::vector<Eigen::Vector3d> points = {}, std::vector<std::string> frames = {});
  /// @throws InvalidParameter naming `field` and what is wrong.
  void validate(const char* field) const;
  /// Number of half spaces that make it up (1 or 6); face(i, n, p) writes face i's unit normal and a boundary point.
  int faces() const noexcept { return shape == Shape::box ? 6 : 1; }
  void face(int i, Eigen::Vector3d& unit_normal, Eigen::Vector3d& boundary_point) const noexcept;
};

/// Stiffness of a barrier of width d that stores barrier_capacity·E_max at its inner edge: 2·capacity·E_max/d².
inline double barrier_stiffness(double E_max, double margin) noexcept {
  return 2.0 * barrier_capacity * E_max / (margin * margin);
}
/// The largest barrier torque or force while T_k + V_barrier ≤ E_max: k·d/√capacity = 2√capacity·E_max/d.
double barrier_peak_effort(double E_max, double margin) noexcept;

/// The joint-range barrier: for each joint with finite limits, inside `margin` of a limit (penetration p = margin −
/// distance to the limit > 0) the potential ½ k_n p² (k_n = stiffness(n), at least barrier_stiffness) and the torque
/// k_n p + b·(speed toward the limit), b = 2k_n·period (the held spring's sampled-data surplus, ½ k Δp² a period in and
/// out, is dissipated on the way in), pointing back into the range: never outward, whatever the motion. Torque into
/// `torque` (size n), @return the potential, J; `active` whether any joint is inside.
double joint_limit_barrier(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                           const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, double margin,
                           const Eigen::VectorXd& stiffness, double period, Eigen::Ref<Eigen::VectorXd> torque,
                           bool& active) noexcept;
/// Each joint's barrier stiffness, N·m/rad: max(barrier_stiffness(E_max, margin), ½ torque_limit_n/margin), so that
/// the barrier also uses half a joint's torque at the margin's inner edge against a push (torque_limit empty: the
/// first alone). Into `out` (size n).
void joint_barrier_stiffness(double E_max, double margin, const Eigen::VectorXd& torque_limit,
                             Eigen::Ref<Eigen::VectorXd> out) noexcept;

/// The zones' barrier on the tip and its listed points (Zone::points; the frames are zone_point_barrier's): the
/// wrench at the tip origin [f; m] (base coordinates, KDL's row order) into `wrench`; @return the potential, J;
/// `active` whether any point is inside a margin. tip_pose H_t^0, tip_twist [v; ω] at the tip origin, base
/// coordinates.
double zone_barrier(const std::vector<Zone>& zones, const Eigen::Matrix4d& tip_pose, const Vector6d& tip_twist,
                    double E_max, double period, Vector6d& wrench, bool& active) noexcept;
/// One zone's barrier on one point at x with velocity ẋ (base coordinates): for each face whose margin it is in,
/// the force f = (k p − b·min(0, n·ẋ)) n (k = barrier_stiffness, b = 2k·period, p the depth into the margin) is
/// added to `force`, and `lever` × f to `moment` (the moment about a reference point, `lever` = x − that point).
/// @return the potential ½ k p² summed over the faces, J; `active` is set if the point is inside a margin.
double zone_point_barrier(const Zone& zone, const Eigen::Vector3d& x, const Eigen::Vector3d& xd,
                          const Eigen::Vector3d& lever, double E_max, double period, Eigen::Vector3d& force,
                          Eigen::Vector3d& moment, bool& active) noexcept;

/// The largest σ ∈ [0, 1] with ‖c + σ d‖ ≤ limit (c: the TCP velocity foreseen a period ahead without the spring, d:
/// the spring's share); 0 if even c is beyond the limit.
double speed_scale(const Eigen::Vector3d& c, const Eigen::Vector3d& d, double limit) noexcept;

/// What a protective stop started now would need at most (Controller::protective_stop, docs/safety.md).
struct StopBound {
  double time = std::numeric_limits<double>::infinity();      ///< s until the TCP is below the rest speed
  double distance = std::numeric_limits<double>::infinity();  ///< m the TCP travels until then
  double rest_energy = 0.0;  ///< J: a kinetic energy ≤ this guarantees a TCP speed ≤ the rest speed
};

/// The bound of the stop law τ = −κ M_lo q̇, κ = min(r/Δt, the largest value within the torque limits, √(rate/
/// max_n |(M_lo q̇)_n|)), on any plant between M_lo and M (exact gravity compensation, no outside force), started one
/// period from now. With W = q̇ᵀM_lo q̇ ≥ 2ρT (ρ ≥ 1/(1 + Σ_n D_n (M_lo⁻¹)_nn), D = diag(M − M_lo)) and
/// |(M_lo q̇)_n| ≤ √(M_lo)_nn √W:  dT/dt = −κW ≤ −min(c1 T, c2 √T, c3 T^¾) with c1 = 2rρ/Δt (deadbeat),
/// c2 = a√(2ρ), a = min_n τ̄_n/√(M_lo)_nn (τ̄_n: the torque limit less |Ĝ_n|), c3 = b (2ρ)^¾, b = √(rate/max_n
/// √(M_lo)_nn) (the torque rate limit: a law whose torque falls with the speed at κ|τ| ≤ rate); each regime
/// integrates in closed form, from T (+ P_max·ramp_time, the ramp from the torque last sent) down to the rest energy
/// v_rest²/(2Φ), Φ = tr(J_v M_lo⁻¹ J_vᵀ), below which the TCP speed √(2ΦT) is under v_rest; the distance is
/// ∫√(2ΦT) dt over the same path. Φ, ρ, a and b are taken at the current q (the arm moves millimetres in a stop).
/// @param kinetic_energy ½ q̇ᵀMq̇ on the model's whole M, J.  @param a, b +infinity for no torque, rate limit.
/// @param ramp_time the rate limit's ramp to the law, s (0: none).
StopBound stop_bound(double kinetic_energy, double Phi, double rho, double a, double b, double r, double period,
                     double rest_speed, double ramp_time, double P_max) noexcept;

}  // namespace seaic
