#include "seaic/controller_params.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <string>

#include "seaic/errors.hpp"
#include "seaic/spatial_spring.hpp"

namespace seaic {
namespace {

template <typename M>
void require_finite(const M& m, const char* name) {
  if (!m.allFinite()) throw InvalidParameter(name, "contains NaN or Inf");
}

void require_symmetric(const Eigen::MatrixXd& m, const char* name) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) throw InvalidParameter(name, "must be symmetric");
}

double min_eigenvalue(const Eigen::MatrixXd& m) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

void require_spd(const Eigen::MatrixXd& m, const char* name) {
  require_finite(m, name);
  require_symmetric(m, name);
  const double lmin = min_eigenvalue(m);
  if (!(lmin > 0.0)) {
    std::ostringstream os;
    os << "must be positive definite (smallest eigenvalue " << lmin << ")";
    throw InvalidParameter(name, os.str());
  }
}

void require_positive(double x, const char* name, const char* unit) {
  if (!std::isfinite(x) || !(x > 0.0)) {
    std::ostringstream os;
    os << "must be finite and > 0 " << unit << " (got " << x << ")";
    throw InvalidParameter(name, os.str());
  }
}

}  // namespace

ControllerParams ControllerParams::paper(int dof) {
  if (dof < 1) throw InvalidParameter("dof", "a controller needs at least one joint (got " + std::to_string(dof) + ")");
  ControllerParams p;
  p.B = 50.0 * Eigen::MatrixXd::Identity(dof, dof);
  return p;
}

void ControllerParams::validate(int dof) const {
  if (dof < 1) throw InvalidParameter("dof", "a controller needs at least one joint (got " + std::to_string(dof) + ")");
  require_spd(K_t, "K_t");
  require_spd(K_o, "K_o");
  {
    const double lmin = min_eigenvalue(SpatialSpring::co_stiffness(K_o));
    if (lmin < -1e-12 * K_o.trace()) {
      std::ostringstream os;
      os << "co-stiffness G_o = tr(K_o)/2 I - K_o must be positive semidefinite (its eigenvalues must obey the "
            "triangle inequality); smallest eigenvalue of G_o is "
         << lmin;
      throw InvalidParameter("K_o", os.str());
    }
  }
  require_finite(K_c, "K_c");
  require_symmetric(K_c, "K_c");
  {
    Eigen::Matrix<double, 6, 6> K;
    K << K_o, K_c, K_c.transpose(), K_t;
    const double lmin = min_eigenvalue(K);
    if (!(lmin > 0.0)) {
      std::ostringstream os;
      os << "too large: the stiffness [[K_o, K_c], [K_c^T, K_t]] must be positive definite (smallest eigenvalue "
         << lmin << ")";
      throw InvalidParameter("K_c", os.str());
    }
  }
  if (B.rows() != dof || B.cols() != dof) {
    std::ostringstream os;
    os << "expected shape (" << dof << ", " << dof << "), got shape (" << B.rows() << ", " << B.cols() << ")";
    throw InvalidParameter("B", os.str());
  }
  require_spd(B, "B");
  require_positive(E_max, "E_max", "J");
  require_positive(P_max, "P_max", "W");
  require_positive(period, "period", "s");
  if (tank_initial_energy.size() != 1 && tank_initial_energy.size() != dof) {
    std::ostringstream os;
    os << "expected size 1 or " << dof << ", got size " << tank_initial_energy.size();
    throw InvalidParameter("tank_initial_energy", os.str());
  }
  require_finite(tank_initial_energy, "tank_initial_energy");
  require_positive(tank_epsilon, "tank_epsilon", "J");
  const double lowest = tank_initial_energy.minCoeff();
  if (!(tank_epsilon < lowest)) {
    std::ostringstream os;
    os << "must be below the initial tank energy (epsilon " << tank_epsilon << " J, lowest initial energy " << lowest
       << " J)";
    throw InvalidParameter("tank_epsilon", os.str());
  }
  if (torque_limit.size() != 0) {
    if (torque_limit.size() != dof) {
      std::ostringstream os;
      os << "expected size " << dof << " (or empty for none), got size " << torque_limit.size();
      throw InvalidParameter("torque_limit", os.str());
    }
    if (!torque_limit.allFinite() || !(torque_limit.array() > 0.0).all())
      throw InvalidParameter("torque_limit", "every entry must be finite and > 0 N m");
  }
  if (torque_rate_limit) require_positive(*torque_rate_limit, "torque_rate_limit", "N m/s");
  if (!(damping_bound > 0.0 && damping_bound <= 2.0)) {
    std::ostringstream os;
    os << "must be in (0, 2] (got " << damping_bound << "): above 2 the held damping pumps energy into the arm";
    throw InvalidParameter("damping_bound", os.str());
  }
  if (!(std::isfinite(overdraft_tolerance) && overdraft_tolerance >= 0.0)) {
    std::ostringstream os;
    os << "must be finite and >= 0 J (got " << overdraft_tolerance << ")";
    throw InvalidParameter("overdraft_tolerance", os.str());
  }
  if (tank_max_energy) {
    if (!std::isfinite(*tank_max_energy)) throw InvalidParameter("tank_max_energy", "must be finite (or None for no bound)");
    const double highest = tank_initial_energy.maxCoeff();
    if (*tank_max_energy < highest) {
      std::ostringstream os;
      os << "must be >= the initial tank energy (" << *tank_max_energy << " J < " << highest << " J)";
      throw InvalidParameter("tank_max_energy", os.str());
    }
  }
}

void ControllerParams::initial_tank_energies(Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  if (tank_initial_energy.size() == 1)
    out.setConstant(tank_initial_energy(0));
  else
    out = tank_initial_energy;
}

}  // namespace seaic
