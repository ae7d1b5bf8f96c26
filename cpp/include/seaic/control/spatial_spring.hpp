// seaic: the geometric spatial spring on SE(3) (paper eqs. 7-11, 16-17, corrected).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "seaic/types.hpp"

namespace seaic {

/// A spatial (6-DOF) spring between the tip frame t and a virtual frame v (Stramigioli's geometric
/// spring, paper §III-B), with stiffness K = [[K_o, K_c], [K_cᵀ, K_t]] at the set point.
///
/// Input: the relative pose H_t^v = (H_v^0)⁻¹ H_t^0 (tip in virtual-frame coordinates), R = R_t^v,
/// p = p_t^v. With the co-stiffnesses G_x = ½ tr(K_x) I − K_x (eq. 8) and as(A) = (A − Aᵀ)/2:
///
///   m̃ = −2 as(G_o R) − as(G_t Rᵀ p̃ p̃ R) − 2 as(G_c p̃ R)                      (10)
///   f̃ = −Rᵀ as(G_t p̃) R − as(G_t Rᵀ p̃ R) − 2 as(G_c R)                       (11)
///   V  = −¼ tr(p̃ G_t p̃) − ¼ tr(p̃ R G_t Rᵀ p̃) + tr(G_o) − tr(G_o R) + tr(G_c Rᵀ p̃)   (17, corrected)
///
/// The wrench W^t = [m; f] (moment first, the paper's order; N·m, N) acts on the manipulator and is
/// expressed in tip coordinates; it is minus the gradient of V along body twists [ω; v] of the tip:
/// W^t · ξ = −dV/dε for H_t^v exp(ξ̂ ε). V is in J, zero at H_t^v = I, and ≥ 0 near it when K is
/// positive definite (and everywhere when, in addition, G_o and G_t are positive semidefinite and K_c is small).
/// The corrections to the paper's (17) are explained in docs/controller.md.
///
/// Units: K_t in N/m, K_o in N·m/rad, K_c in N/rad (= N·m/m). No allocation; every function but the checked
/// constructor and validate() is noexcept.
class SpatialSpring {
 public:
  /// The spring of these stiffnesses, validated as ControllerParams validates them (see validate()).
  /// @throws InvalidParameter naming K_o, K_t or K_c.
  SpatialSpring(const Eigen::Matrix3d& K_o, const Eigen::Matrix3d& K_t, const Eigen::Matrix3d& K_c);
  /// The same without the checks, for stiffnesses that validate() already accepted (the controller's
  /// real-time parameter change). Precondition: validate(K_o, K_t, K_c) does not throw.
  static SpatialSpring prevalidated(const Eigen::Matrix3d& K_o, const Eigen::Matrix3d& K_t,
                                    const Eigen::Matrix3d& K_c) noexcept;
  /// The stiffness rules: K_t and K_o finite, symmetric, positive definite; G_o = ½ tr(K_o) I − K_o positive
  /// semidefinite (K_o's eigenvalues obey the triangle inequality, so that V_o ≥ 0 for every rotation);
  /// K_c finite and symmetric; the 6×6 K = [[K_o, K_c], [K_cᵀ, K_t]] positive definite.
  /// @throws InvalidParameter naming the first stiffness that breaks them.
  static void validate(const Eigen::Matrix3d& K_o, const Eigen::Matrix3d& K_t, const Eigen::Matrix3d& K_c);

  /// What a relative pose is: usable, or why not.
  enum class Pose : std::uint8_t {
    ok = 0,
    nonfinite,  ///< NaN or Inf in H_t^v
    not_rigid,  ///< R not orthonormal with det 1 (to 1e-6), or the last row not [0 0 0 1] (to 1e-9)
  };
  /// Checks H_t^v (no allocation).
  static Pose check_pose(const Eigen::Matrix4d& H_tv) noexcept;

  /// Wrench W^t = [m; f] on the manipulator, in tip coordinates; zero if check_pose(H_tv) != ok.
  Vector6d wrench(const Eigen::Matrix4d& H_tv) const noexcept;
  /// Potential energy V(H_t^v), J; NaN if check_pose(H_tv) != ok.
  double energy(const Eigen::Matrix4d& H_tv) const noexcept;
  /// Both at once (shares the products), unchecked. Precondition: check_pose(H_tv) == ok (the controller forms
  /// H_t^v from its kinematics and a reference it has checked; a non-rigid H gives numbers of no meaning).
  void evaluate(const Eigen::Matrix4d& H_tv, Vector6d& wrench, double& energy) const noexcept;
  /// True where the rotational spring has no moment to give although the rotation error is not zero: R_t^v a
  /// rotation by π about an eigenvector of G_o (the far equilibrium of the geometric spring, unstable: a
  /// disturbance turns the tip the shorter way round). `tolerance`: rad from π, and the moment relative to G_o.
  bool at_rotational_saddle(const Eigen::Matrix4d& H_tv, double tolerance = 1e-6) const noexcept;

  // The paper's symbols, kept as written.
  const Eigen::Matrix3d& G_o() const noexcept { return G_o_; }  // NOLINT(readability-identifier-naming)
  const Eigen::Matrix3d& G_t() const noexcept { return G_t_; }  // NOLINT(readability-identifier-naming)
  const Eigen::Matrix3d& G_c() const noexcept { return G_c_; }  // NOLINT(readability-identifier-naming)

  /// G = ½ tr(K) I − K (eq. 8).
  static Eigen::Matrix3d co_stiffness(const Eigen::Matrix3d& K) noexcept;

 private:
  struct Unchecked {};
  SpatialSpring(Unchecked, const Eigen::Matrix3d& K_o, const Eigen::Matrix3d& K_t, const Eigen::Matrix3d& K_c) noexcept;
  Eigen::Matrix3d G_o_, G_t_, G_c_, K_t_;
  bool coupled_;  // K_c ≠ 0: the coupling terms are evaluated
};

}  // namespace seaic
