// seaic: ISO/TS 15066 body regions and the limits derived from them (see iso15066.hpp for the sources).
#include "seaic/safety/iso15066.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "seaic/checks.hpp"
#include "seaic/errors.hpp"

namespace seaic {
namespace iso15066 {

namespace {

BodyRegion entry(const char* name, double p_qs, double F_qs, double k, double m_H, double factor) {
  BodyRegion r;
  std::copy(name, name + std::char_traits<char>::length(name), r.name.begin());
  r.p_qs = p_qs;
  r.F_qs = F_qs;
  r.k = k;
  r.m_H = m_H;
  r.transient_factor = factor;
  return r;
}

bool snake_case(std::string_view s) {
  if (s.empty() || !(s[0] >= 'a' && s[0] <= 'z')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

}  // namespace

BodyRegion BodyRegion::make(std::string_view name, double p_qs, double F_qs, double k, double m_H,
                            double transient_factor) {
  if (name.size() > 31 || !snake_case(name))
    throw InvalidParameter("name", "'" + std::string(name) + "' must be snake_case and at most 31 characters");
  BodyRegion r;
  std::copy(name.begin(), name.end(), r.name.begin());
  r.p_qs = p_qs;
  r.F_qs = F_qs;
  r.k = k;
  r.m_H = m_H;
  r.transient_factor = transient_factor;
  r.validate();
  return r;
}

std::string_view BodyRegion::name_view() const noexcept {
  return std::string_view(name.data(), std::char_traits<char>::length(name.data()));
}

void BodyRegion::validate() const {
  if (name.back() != '\0') throw InvalidParameter("name", "is not terminated");
  if (empty()) return;
  checks::positive(p_qs, "p_qs", "N/cm^2");
  checks::positive(F_qs, "F_qs", "N");
  checks::positive(k, "k", "N/mm");
  checks::positive(m_H, "m_H", "kg");
  if (!std::isfinite(transient_factor) || transient_factor < 1.0)
    throw InvalidParameter("transient_factor", "must be finite and >= 1");
}

const std::vector<BodyRegion>& table() noexcept {
  // ISO/TS 15066:2016, Annex A, Table A.2 (p_qs: the lower end of each range, F_qs) and Table A.3 (k, m_H).
  // Transient contact: 2 × the quasi-static values, not permitted for the skull and the face (factor 1).
  static const std::vector<BodyRegion> regions = {
      entry("skull", 110, 130, 150, 4.4, 1),  entry("face", 110, 65, 75, 4.4, 1),
      entry("neck", 140, 150, 50, 1.2, 2),    entry("back", 160, 210, 35, 40, 2),
      entry("chest", 120, 140, 25, 40, 2),    entry("abdomen", 140, 110, 10, 40, 2),
      entry("pelvis", 210, 180, 25, 40, 2),   entry("upper_arm", 190, 150, 30, 3, 2),
      entry("lower_arm", 180, 160, 40, 2, 2), entry("hand", 200, 140, 75, 0.6, 2),
      entry("thigh", 220, 220, 50, 75, 2),    entry("lower_leg", 210, 130, 60, 75, 2),
  };
  return regions;
}

std::vector<std::string> body_regions(const std::vector<BodyRegion>& regions) {
  std::vector<std::string> names;
  names.reserve(regions.size());
  for (const BodyRegion& r : regions) names.emplace_back(r.name_view());
  return names;
}

const BodyRegion& region(std::string_view name, const std::vector<BodyRegion>& regions) {
  for (const BodyRegion& r : regions)
    if (r.name_view() == name) return r;
  std::string known;
  for (const BodyRegion& r : regions) known += (known.empty() ? "" : ", ") + std::string(r.name_view());
  throw InvalidParameter("region", "unknown body region '" + std::string(name) + "' (the table has: " + known + ")");
}

double permissible_force(const BodyRegion& r, ContactType contact) noexcept {
  return contact == ContactType::transient ? r.transient_factor * r.F_qs : r.F_qs;
}

double transferred_energy_limit(const BodyRegion& r, ContactType contact) noexcept {
  const double F = permissible_force(r, contact);
  return F * F / (2.0 * r.k * 1e3);  // k in N/mm
}

double reduced_mass(const BodyRegion& r, double robot_effective_mass) noexcept {
  if (!(robot_effective_mass > 0.0) || !(r.m_H > 0.0)) return 0.0;
  return 1.0 / (1.0 / r.m_H + 1.0 / robot_effective_mass);
}

double max_relative_speed(const BodyRegion& r, double robot_effective_mass) {
  checks::positive(robot_effective_mass, "robot_effective_mass", "kg");
  return permissible_force(r, ContactType::transient) / std::sqrt(reduced_mass(r, robot_effective_mass) * r.k * 1e3);
}

double contact_force(const BodyRegion& r, double energy) noexcept {
  return energy > 0.0 && r.k > 0.0 ? std::sqrt(2.0 * r.k * 1e3 * energy) : 0.0;
}

Limits limits_for(const BodyRegion& r, double robot_effective_mass, const Eigen::Matrix3d& K_t, double safety_factor,
                  double contact_area_cm2) {
  r.validate();
  if (r.empty()) throw InvalidParameter("region", "is empty (no body region given)");
  checks::positive(robot_effective_mass, "robot_effective_mass", "kg");
  checks::finite(K_t, "K_t");
  checks::symmetric(K_t, "K_t");
  const Eigen::Vector3d stiffness = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(K_t).eigenvalues();
  if (!(stiffness(0) > 0.0)) throw InvalidParameter("K_t", "must be positive definite for a clamping bound");
  if (!std::isfinite(safety_factor) || !(safety_factor > 0.0) || safety_factor > 1.0)
    throw InvalidParameter("safety_factor", "must be in (0, 1]");
  checks::non_negative(contact_area_cm2, "contact_area_cm2", "cm^2");

  Limits l;
  const double k = r.k * 1e3, k_max = stiffness(2);
  l.permissible_quasi_static_force = r.F_qs;
  l.permissible_transient_force = r.transient_factor * r.F_qs;
  if (contact_area_cm2 > 0.0) {
    l.permissible_quasi_static_force = std::min(l.permissible_quasi_static_force, r.p_qs * contact_area_cm2);
    l.permissible_transient_force =
        std::min(l.permissible_transient_force, r.transient_factor * r.p_qs * contact_area_cm2);
  }
  const double F_t = l.permissible_transient_force, F_q = l.permissible_quasi_static_force;
  l.transient_energy_limit = F_t * F_t / (2.0 * k);
  l.clamping_energy_limit = F_q * F_q / (2.0 * k_max);
  l.E_max = safety_factor * std::min(l.transient_energy_limit, l.clamping_energy_limit);
  l.clamping_force_bound = std::sqrt(2.0 * k_max * l.E_max);
  l.robot_effective_mass = robot_effective_mass;
  l.max_relative_speed = F_t / std::sqrt(reduced_mass(r, robot_effective_mass) * k);
  l.speed_at_E_max = std::sqrt(2.0 * l.E_max / robot_effective_mass);
  l.P_max = F_q * l.speed_at_E_max;

  std::ostringstream os;
  os << std::setprecision(4);
  os << "ISO/TS 15066 limits for body region '" << r.name_view() << "' (k = " << r.k << " N/mm, m_H = " << r.m_H
     << " kg, F_qs = " << r.F_qs << " N, p_qs = " << r.p_qs << " N/cm^2)\n";
  if (contact_area_cm2 > 0.0) os << "  contact area " << contact_area_cm2 << " cm^2: forces also bounded by p A\n";
  os << "  permissible transient force   F_t = " << F_t << " N"
     << (r.transient_factor == 1.0 ? " (transient contact not permitted: the quasi-static value)\n" : "\n");
  os << "  permissible quasi-static force F_qs = " << F_q << " N\n";
  os << "  transient energy   F_t^2 / (2k)       = " << l.transient_energy_limit << " J\n";
  os << "  clamping energy    F_qs^2 / (2 k_max) = " << l.clamping_energy_limit << " J (k_max(K_t) = " << k_max
     << " N/m)\n";
  os << "  E_max = " << safety_factor << " x min(...) = " << l.E_max << " J\n";
  os << "    a transient contact transfers at most the arm's kinetic energy (mu <= m_R), so <= E_max;\n";
  os << "    clamped, the spatial spring pushes with at most sqrt(2 k_max E_max) = " << l.clamping_force_bound
     << " N <= F_qs\n";
  os << "  robot effective mass m_R = " << robot_effective_mass
     << " kg: v_rel,max = F_t / sqrt(mu k) = " << l.max_relative_speed << " m/s; E_max allows " << l.speed_at_E_max
     << " m/s\n";
  os << "  P_max = F_qs x sqrt(2 E_max / m_R) = " << l.P_max
     << " W (at that speed the controller's force along the motion stays within F_qs)\n";
  os << "  not covered: the rotational spring, gravity-compensation errors, the drives' inertia if the controller's\n"
        "  kinetic energy leaves it out (kinetic_energy_includes_armature), a preliminary table (Behrens et al. 2022)";
  l.report = os.str();
  return l;
}

}  // namespace iso15066
}  // namespace seaic
