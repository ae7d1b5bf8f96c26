// seaic: the argument checks shared by every setup-time validation (each throws InvalidParameter naming the field).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <string>

#include "seaic/errors.hpp"

namespace seaic {
namespace checks {

template <typename M>
void finite(const M& m, const char* name) {
  if (!m.allFinite()) throw InvalidParameter(name, "contains NaN or Inf");
}

/// Symmetric to 1e-12 relative.
template <typename M>
void symmetric(const M& m, const char* name) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) throw InvalidParameter(name, "must be symmetric");
}

/// The smallest eigenvalue of a symmetric matrix.
template <typename M>
double min_eigenvalue(const M& m) {
  using Plain = typename M::PlainObject;
  return Eigen::SelfAdjointEigenSolver<Plain>(m, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

/// Finite, symmetric and positive definite.
template <typename M>
void positive_definite(const M& m, const char* name) {
  finite(m, name);
  symmetric(m, name);
  const double lmin = min_eigenvalue(m);
  if (!(lmin > 0.0)) {
    std::ostringstream os;
    os << "must be positive definite (smallest eigenvalue " << lmin << ")";
    throw InvalidParameter(name, os.str());
  }
}

/// Finite and > 0 (`unit` for the message, e.g. "J").
inline void positive(double x, const char* name, const char* unit = "") {
  if (!std::isfinite(x) || !(x > 0.0)) {
    std::ostringstream os;
    os << "must be finite and > 0" << (*unit ? " " : "") << unit << " (got " << x << ")";
    throw InvalidParameter(name, os.str());
  }
}

/// Finite and >= 0.
inline void non_negative(double x, const char* name, const char* unit = "") {
  if (!std::isfinite(x) || !(x >= 0.0)) {
    std::ostringstream os;
    os << "must be finite and >= 0" << (*unit ? " " : "") << unit << " (got " << x << ")";
    throw InvalidParameter(name, os.str());
  }
}

}  // namespace checks
}  // namespace seaic
