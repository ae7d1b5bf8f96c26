#include "seaic/control/safety_functions.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>

#include "seaic/errors.hpp"

namespace seaic {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

void check_margin(double margin, const std::string& field) {
  if (!(margin > 0.0) || !std::isfinite(margin))
    throw InvalidParameter(field + ".margin", "must be a finite width > 0 m, got " + std::to_string(margin));
}
}  // namespace

Zone Zone::half_space(const Eigen::Vector3d& normal, const Eigen::Vector3d& point, double margin,
                      std::vector<Eigen::Vector3d> points, std::vector<std::string> frames) {
  Zone z;
  z.shape = Shape::half_space;
  z.normal = normal;
  z.point = point;
  z.margin = margin;
  z.points = std::move(points);
  z.frames = std::move(frames);
  z.validate("zone");
  return z;
}

Zone Zone::box(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double margin,
               std::vector<Eigen::Vector3d> points, std::vector<std::string> frames) {
  Zone z;
  z.shape = Shape::box;
  z.lower = lower;
  z.upper = upper;
  z.margin = margin;
  z.points = std::move(points);
  z.frames = std::move(frames);
  z.validate("zone");
  return z;
}

void Zone::validate(const char* field) const {
  const std::string f = field;
  check_margin(margin, f);
  if (shape == Shape::half_space) {
    if (!normal.allFinite() || !(normal.norm() > 1e-12))
      throw InvalidParameter(f + ".normal", "must be a finite non-zero vector");
    if (!point.allFinite() || !(point.norm() <= 1e6))
      throw InvalidParameter(f + ".point", "must be finite, within 1e6 m of the base");
  } else {
    if (!lower.allFinite() || !upper.allFinite() || !(lower.norm() <= 1e6) || !(upper.norm() <= 1e6))
      throw InvalidParameter(f + ".box", "corners must be finite, within 1e6 m of the base");
    for (int i = 0; i < 3; ++i)
      if (!(upper(i) - lower(i) > 2.0 * margin))
        throw InvalidParameter(f + ".box", "upper - lower must exceed twice the margin on every axis (axis " +
                                               std::to_string(i) + ": " + std::to_string(upper(i) - lower(i)) +
                                               " m against 2 x " + std::to_string(margin) + " m)");
  }
  for (const Eigen::Vector3d& p : points)
    if (!p.allFinite() || !(p.norm() <= 1e3))
      throw InvalidParameter(f + ".points", "each offset must be finite, within 1000 m of the tip");
  for (const std::string& name : frames)
    if (name.empty()) throw InvalidParameter(f + ".frames", "each entry must name a link, got an empty name");
}

void Zone::face(int i, Eigen::Vector3d& unit_normal, Eigen::Vector3d& boundary_point) const noexcept {
  if (shape == Shape::half_space) {
    unit_normal = normal.normalized();
    boundary_point = point;
    return;
  }
  const int axis = i / 2;
  unit_normal = Eigen::Vector3d::Zero();
  unit_normal(axis) = (i % 2 == 0) ? 1.0 : -1.0;  // the lower face's inner normal is +e, the upper's −e
  boundary_point = (i % 2 == 0) ? lower : upper;
}

double barrier_peak_effort(double E_max, double margin) noexcept {
  return 2.0 * std::sqrt(barrier_capacity) * E_max / margin;
}

void joint_barrier_stiffness(double E_max, double margin, const Eigen::VectorXd& torque_limit,
                             Eigen::Ref<Eigen::VectorXd> out) noexcept {
  const double least = barrier_stiffness(E_max, margin);
  for (Eigen::Index n = 0; n < out.size(); ++n)
    out(n) = torque_limit.size() == out.size() ? std::max(least, 0.5 * torque_limit(n) / margin) : least;
}

double joint_limit_barrier(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                           const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, double margin,
                           const Eigen::VectorXd& stiffness, double period, Eigen::Ref<Eigen::VectorXd> torque,
                           bool& active) noexcept {
  double V = 0.0;
  active = false;
  for (Eigen::Index n = 0; n < q.size(); ++n) {
    torque(n) = 0.0;
    // Penetration toward the lower (+) or upper (−) limit, and the inward direction.
    const double below = std::isfinite(lower(n)) ? lower(n) + margin - q(n) : -kInf;
    const double above = std::isfinite(upper(n)) ? q(n) - (upper(n) - margin) : -kInf;
    double p = 0.0, inward = 0.0;
    if (below > 0.0 && below >= above) {
      p = below, inward = 1.0;
    } else if (above > 0.0) {
      p = above, inward = -1.0;
    } else {
      continue;
    }
    active = true;
    const double k = stiffness(n), b = 2.0 * k * period;
    V += 0.5 * k * p * p;
    const double toward = std::min(0.0, inward * qd(n));  // the speed toward the limit (≤ 0), else 0
    torque(n) = inward * (k * p - b * toward);
  }
  return V;
}

double zone_point_barrier(const Zone& zone, const Eigen::Vector3d& x, const Eigen::Vector3d& xd,
                          const Eigen::Vector3d& lever, double E_max, double period, Eigen::Vector3d& force,
                          Eigen::Vector3d& moment, bool& active) noexcept {
  const double k = barrier_stiffness(E_max, zone.margin), b = 2.0 * k * period;
  double V = 0.0;
  for (int i = 0; i < zone.faces(); ++i) {
    Eigen::Vector3d n, p0;
    zone.face(i, n, p0);
    const double p = zone.margin - (x - p0).dot(n);  // penetration into the margin
    if (!(p > 0.0)) continue;
    active = true;
    V += 0.5 * k * p * p;
    const Eigen::Vector3d f = (k * p - b * std::min(0.0, n.dot(xd))) * n;  // damped only toward the boundary
    force += f;
    moment += lever.cross(f);
  }
  return V;
}

double zone_barrier(const std::vector<Zone>& zones, const Eigen::Matrix4d& tip_pose, const Vector6d& tip_twist,
                    double E_max, double period, Vector6d& wrench, bool& active) noexcept {
  wrench.setZero();
  active = false;
  double V = 0.0;
  const Eigen::Matrix3d R = tip_pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d origin = tip_pose.topRightCorner<3, 1>(), v = tip_twist.head<3>(), w = tip_twist.tail<3>();
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  for (const Zone& zone : zones) {
    const std::size_t count = zone.points.empty() ? 1 : zone.points.size();
    for (std::size_t j = 0; j < count; ++j) {
      const Eigen::Vector3d r = zone.points.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(R * zone.points[j]);
      V += zone_point_barrier(zone, origin + r, v + w.cross(r), r, E_max, period, force, moment, active);
    }
  }
  wrench.head<3>() = force;
  wrench.tail<3>() = moment;
  return V;
}

double speed_scale(const Eigen::Vector3d& c, const Eigen::Vector3d& d, double limit) noexcept {
  const double cc = c.squaredNorm(), L2 = limit * limit;
  if (!(cc < L2)) return 0.0;
  const double dd = d.squaredNorm(), cd = c.dot(d);
  if (!(dd > 0.0)) return 1.0;
  // ‖c + σd‖² = dd σ² + 2 cd σ + cc ≤ L²: the larger root (the smaller is negative since cc < L²).
  const double root = (-cd + std::sqrt(cd * cd + dd * (L2 - cc))) / dd;
  return std::clamp(root, 0.0, 1.0);
}

StopBound stop_bound(double kinetic_energy, double Phi, double rho, double a, double b, double r, double period,
                     double rest_speed, double ramp_time, double P_max) noexcept {
  StopBound out;
  if (!(kinetic_energy >= 0.0) || !(Phi >= 0.0) || !(rho > 0.0) || !(a > 0.0) || !(b > 0.0) || !(r > 0.0)) return out;
  out.rest_energy = Phi > 0.0 ? rest_speed * rest_speed / (2.0 * Phi) : kInf;
  const double T0 = kinetic_energy + P_max * ramp_time;  // the energy the ramp may add at most
  const double lead = period + ramp_time;                // the stop acts from the next step, after any ramp
  out.time = lead;
  out.distance = std::sqrt(2.0 * Phi * T0) * lead;
  if (!(T0 > out.rest_energy)) return out;
  // dT/dt ≤ −f(T), f = min(c1 T, c2 √T, c3 T^¾): the deadbeat rate, the torque limits, the rate limit.
  const double c1 = 2.0 * r * rho / period, c2 = a * std::sqrt(2.0 * rho), c3 = b * std::pow(2.0 * rho, 0.75);
  // Where two of them cross: c1 T = c2 √T, c1 T = c3 T^¾, c3 T^¾ = c2 √T; the regime in force between breakpoints.
  double cuts[5] = {out.rest_energy, T0, kInf, kInf, kInf};
  int count = 2;
  auto add = [&](double T) {
    if (T > out.rest_energy && T < T0) cuts[count++] = T;
  };
  if (std::isfinite(c2)) add((c2 / c1) * (c2 / c1));
  if (std::isfinite(c3)) add(std::pow(c3 / c1, 4.0));
  if (std::isfinite(c2) && std::isfinite(c3)) add(std::pow(c2 / c3, 4.0));
  for (int i = 1; i < count; ++i)  // insertion sort of at most five (std::sort here trips GCC 12's -Warray-bounds)
    for (int j = i; j > 0 && cuts[j] < cuts[j - 1]; --j) std::swap(cuts[j], cuts[j - 1]);
  const double root = std::sqrt(2.0 * Phi);
  for (int i = 0; i + 1 < count; ++i) {
    const double lo = cuts[i], hi = cuts[i + 1], mid = std::sqrt(lo * hi);
    const double f1 = c1 * mid, f2 = c2 * std::sqrt(mid), f3 = c3 * std::pow(mid, 0.75);
    if (f1 <= f2 && f1 <= f3) {  // T falls exponentially
      out.time += std::log(hi / lo) / c1;
      out.distance += root * 2.0 * (std::sqrt(hi) - std::sqrt(lo)) / c1;
    } else if (f2 <= f3) {  // √T falls linearly
      out.time += 2.0 * (std::sqrt(hi) - std::sqrt(lo)) / c2;
      out.distance += root * (hi - lo) / c2;
    } else {  // T^¼ falls linearly
      out.time += 4.0 * (std::pow(hi, 0.25) - std::pow(lo, 0.25)) / c3;
      out.distance += root * (4.0 / 3.0) * (std::pow(hi, 0.75) - std::pow(lo, 0.75)) / c3;
    }
  }
  return out;
}

}  // namespace seaic
