// seaic: limits from ISO/TS 15066 (power and force limiting): body regions, transferred energy, reflected mass.
//
// The body-region figures are ISO/TS 15066:2016, Annex A, Tables A.2 (permissible quasi-static force and
// pressure) and A.3 (effective spring constant k, effective mass m_H), as collected in
// shared/design/iso15066.md (k cross-checked against an independent public body-region table, m_H against an
// independent ISO-based effective-mass list). The standard calls them preliminary and Behrens et al. 2022
// (Front. Robot. AI 8:667818) measured others: every function takes the table as an argument, so a user's own
// (vetted) table replaces this one.
//
// Relations (Annex A): a body region is a linear spring k; at the permissible force F it holds
// E = F² / (2k). Transient contact (the body can recoil) is permitted up to transient_factor × F_qs (2, the
// standard's factor; 1 where transient contact is not permitted: skull and face). Two-body model:
// E = ½ μ v², μ = (1/m_H + 1/m_R)⁻¹. The arm's reflected mass at the tool along a unit direction u is
// m_u(q) = 1 / (uᵀ J_v M(q)⁻¹ J_vᵀ u) (Khatib 1995, IJRR 14(1), eq. 17).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "seaic/model/reflected_mass.hpp"

namespace seaic {
namespace iso15066 {

/// One body region. Plain data (the name is a fixed array) so that ControllerParams copy it without allocating.
struct BodyRegion {
  std::array<char, 32> name{};  ///< snake_case, e.g. "chest"; empty: no region
  double p_qs = 0;              ///< permissible quasi-static pressure, N/cm² (the lower end of the table's range)
  double F_qs = 0;              ///< permissible quasi-static force, N
  double k = 0;                 ///< effective spring constant, N/mm
  double m_H = 0;               ///< effective mass of the body region, kg
  double transient_factor = 2;  ///< permissible transient force = transient_factor · F_qs (1: not permitted)

  /// @throws InvalidParameter("name") if longer than 31 characters or not snake_case; InvalidParameter naming
  ///         the field for a value that is not finite and > 0 (transient_factor ≥ 1).
  static BodyRegion make(std::string_view name, double p_qs, double F_qs, double k, double m_H,
                         double transient_factor = 2.0);
  std::string_view name_view() const noexcept;
  bool empty() const noexcept { return name[0] == '\0'; }
  /// @throws InvalidParameter naming what is wrong (as make()). An empty region is valid (no region).
  void validate() const;
};

/// How the body meets the robot: transient (free to recoil, < 0.5 s) or quasi-static (clamped).
enum class ContactType { transient, quasi_static };

/// The table of ISO/TS 15066:2016 Annex A, 12 regions (skull, face, neck, back, chest, abdomen, pelvis,
/// upper_arm, lower_arm, hand, thigh, lower_leg).
const std::vector<BodyRegion>& table() noexcept;
/// The names in a table, in its order.
/// @throws std::bad_alloc only.
std::vector<std::string> body_regions(const std::vector<BodyRegion>& regions = table());
/// @throws InvalidParameter("region") naming the unknown name and listing the table's.
const BodyRegion& region(std::string_view name, const std::vector<BodyRegion>& regions = table());

/// Permissible force for the contact type, N.
double permissible_force(const BodyRegion& r, ContactType contact) noexcept;
/// E = F² / (2k) at the permissible force, J.
double transferred_energy_limit(const BodyRegion& r, ContactType contact) noexcept;
/// μ = (1/m_H + 1/m_R)⁻¹, kg (m_R: the robot's effective mass; ≤ 0 gives 0).
double reduced_mass(const BodyRegion& r, double robot_effective_mass) noexcept;
/// v_rel,max = F_transient / √(μ k): the highest relative speed whose transient contact stays permissible, m/s.
/// @throws InvalidParameter("robot_effective_mass") unless finite and > 0.
double max_relative_speed(const BodyRegion& r, double robot_effective_mass);
/// The transient force a contact transferring `energy` J produces on the region's spring, √(2 k E), N.
double contact_force(const BodyRegion& r, double energy) noexcept;

/// Suggested E_max and P_max for a body region, and why (limits_for()).
struct Limits {
  double E_max = 0;                        ///< J
  double P_max = 0;                        ///< W
  double transient_energy_limit = 0;       ///< F_t² / (2k), J
  double clamping_energy_limit = 0;        ///< F_qs² / (2 k_max(K_t)): the spring's energy at which it pushes F_qs, J
  double clamping_force_bound = 0;         ///< √(2 k_max(K_t) E_max): what the spring can push with at E_max, N
  double permissible_transient_force = 0;  ///< N
  double permissible_quasi_static_force = 0;  ///< N (min(F_qs, p_qs·A) with a contact area)
  double robot_effective_mass = 0;            ///< m_R used, kg
  double max_relative_speed = 0;              ///< v_rel,max for that m_R, m/s
  double speed_at_E_max = 0;                  ///< √(2 E_max / m_R): the fastest the energy limit lets m_R move, m/s
  std::string report;                         ///< the reasoning, printable
};

/// E_max and P_max for contacts with one body region.
///
/// E_max = safety_factor · min(F_t² / (2k), F_qs² / (2 k_max(K_t))): the kinetic energy a transient contact can
/// transfer is at most the arm's (μ ≤ m_R, ½ μ v² ≤ ½ m_u v² ≤ T ≤ E_tot ≤ E_max), and a clamped spatial spring
/// holding V ≤ E_max pushes with at most √(2 k_max V). P_max = F_qs · √(2 E_max / m_R): at the fastest speed the
/// energy limit allows, the controller's force along the motion stays within F_qs. With contact_area_cm2 > 0
/// the permissible forces are also bounded by the pressure: min(F, p · A) (transient: factor · p_qs · A).
/// Rotational stiffness and gravity-compensation errors are not in these bounds (docs/safety.md).
/// @throws InvalidParameter naming the argument: robot_effective_mass (finite, > 0), K_t (finite, symmetric
///         positive definite), safety_factor (in (0, 1]), contact_area_cm2 (finite, ≥ 0), the region (as validate()).
Limits limits_for(const BodyRegion& r, double robot_effective_mass, const Eigen::Matrix3d& K_t,
                  double safety_factor = 0.5, double contact_area_cm2 = 0.0);

/// The reflected mass (model/reflected_mass.hpp), under the name this namespace has always given it.
using ReflectedMass = seaic::ReflectedMass;

}  // namespace iso15066
}  // namespace seaic
