#include "seaic/control/safety_layer.hpp"

#include "detail/small_dense.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace seaic {

double energy_scale(double kinetic_energy, double potential_energy, double E_max, bool on) noexcept {
  if (!on || kinetic_energy + potential_energy <= E_max) return 1.0;
  // V_pi ≤ 0 here only for a large K_c far from the set point: nothing to scale, the spring is released.
  if (!(potential_energy > 0.0)) return 0.0;
  return std::clamp((E_max - kinetic_energy) / potential_energy, 0.0, 1.0);
}

// ---------------------------------------------------------------- SampledDamping
SampledDamping::SampledDamping(int n)
    : n_(n),
      B_(Eigen::MatrixXd::Zero(n, n)),
      L_(Eigen::MatrixXd::Zero(n, n)),
      Linv_(Eigen::MatrixXd::Zero(n, n)),
      T_(Eigen::MatrixXd::Zero(n, n)),
      S_(Eigen::MatrixXd::Zero(n, n)),
      tridiagonal_(n),
      eig_(n),
      Q_(Eigen::MatrixXd::Identity(n, n)),
      V_(Eigen::MatrixXd::Identity(n, n)),
      diagonal_(Eigen::VectorXd::Zero(n)),
      subdiagonal_(Eigen::VectorXd::Zero(n > 1 ? n - 1 : 0)),
      workspace_(Eigen::VectorXd::Zero(n)),
      Bqd_(Eigen::VectorXd::Zero(n)),
      Ltqd_(Eigen::VectorXd::Zero(n)),
      y_(Eigen::VectorXd::Zero(n)),
      w_(Eigen::VectorXd::Zero(n)),
      phi_(Eigen::VectorXd::Zero(n)),
      tmp_(Eigen::VectorXd::Zero(n)),
      inverse_diagonal_(Eigen::VectorXd::Zero(n)),
      inverse_mass_diagonal_(Eigen::VectorXd::Zero(n)),
      saturated_(VectorXb::Constant(n, false)) {}

namespace {
// The per-step scalars of prepare(): B̄ q̇, Lᵀ q̇ and the squared column norms of L⁻¹ ((M⁻¹)_jj) into their
// vectors; ‖L⁻¹‖²_F = tr(M⁻¹), q̇ᵀ B̄ q̇ and ‖Lᵀ q̇‖². L and L⁻¹ are lower triangular: only i ≥ j is read.
struct PrepareSums {
  double inverse_trace = 0.0, requested_power = 0.0, momentum_norm = 0.0;
};
template <int N>
PrepareSums prepare_products(const double* b, const double* qd, const double* l, const double* x,
                             Eigen::Index n_runtime, double* bqd, double* ltqd,
                             double* inverse_mass_diagonal) noexcept {
  const Eigen::Index n = N > 0 ? N : n_runtime;
  PrepareSums s;
#pragma GCC unroll 8
  for (Eigen::Index i = 0; i < n; ++i) bqd[i] = 0.0;
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j) {
#pragma GCC unroll 8
    for (Eigen::Index i = 0; i < n; ++i) bqd[i] += b[i + j * n] * qd[j];
    double lt = 0.0, norm = 0.0;
#pragma GCC unroll 8
    for (Eigen::Index i = j; i < n; ++i) {
      norm += x[i + j * n] * x[i + j * n];
      lt += l[i + j * n] * qd[i];  // (Lᵀ q̇)_j
    }
    inverse_mass_diagonal[j] = norm;
    s.inverse_trace += norm;
    ltqd[j] = lt;
    s.momentum_norm += lt * lt;
  }
#pragma GCC unroll 8
  for (Eigen::Index i = 0; i < n; ++i) s.requested_power += qd[i] * bqd[i];
  return s;
}
}  // namespace

bool SampledDamping::set_damping(const Eigen::Ref<const Eigen::MatrixXd>& B) noexcept {
  if (B.rows() != n_ || B.cols() != n_) return false;
  B_ = B;
  // The Gershgorin bound of B̄ (its largest absolute row sum): λ_max(B̄) ≤ it.
  damping_gershgorin_ = 0.0;
  for (int i = 0; i < n_; ++i) damping_gershgorin_ = std::max(damping_gershgorin_, B_.row(i).cwiseAbs().sum());
  return true;
}

bool SampledDamping::prepare(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::Ref<const Eigen::MatrixXd>& B,
                             const Eigen::Ref<const Eigen::VectorXd>& qd, double period, double bound) noexcept {
  modes_valid_ = false;
  s_valid_ = false;
  return set_damping(B) && prepare(M, qd, period, bound);
}

bool SampledDamping::prepare(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::Ref<const Eigen::VectorXd>& qd,
                             double period, double bound) noexcept {
  modes_valid_ = false;
  s_valid_ = false;
  period_ = period;
  bound_ = bound;
  if (M.rows() != n_ || M.cols() != n_ || qd.size() != n_) return false;
  PrepareSums sums;
  const bool factored = dense::with_dof(n_, [&](auto size) {
    constexpr int N = decltype(size)::value;
    if (!dense::cholesky<N>(M.data(), M.outerStride(), n_, L_.data(), inverse_diagonal_.data())) return false;
    dense::lower_inverse<N>(L_.data(), inverse_diagonal_.data(), n_, Linv_.data());
    sums = prepare_products<N>(B_.data(), qd.data(), L_.data(), Linv_.data(), n_, Bqd_.data(), Ltqd_.data(),
                               inverse_mass_diagonal_.data());
    return true;
  });
  if (!factored) return false;
  // A cheap bound on every modal rate first: λ_max(M⁻¹B̄) ≤ λ_max(B̄) λ_max(M⁻¹) ≤ gersh(B̄) tr(M⁻¹), with
  // tr(M⁻¹) = ‖L⁻¹‖²_F. S is formed only if that bound may reach the cap (compute_s()).
  rate_bound_ = damping_gershgorin_ * sums.inverse_trace;
  requested_power_ = sums.requested_power;
  momentum_norm_ = sums.momentum_norm;  // q̇ᵀ M q̇
  return std::isfinite(rate_bound_) && std::isfinite(requested_power_) && std::isfinite(momentum_norm_);
}

void SampledDamping::compute_s() noexcept {
  if (s_valid_) return;
  // S = L⁻¹ B̄ L⁻ᵀ: similar to M⁻¹B̄, symmetric positive definite for an SPD B̄; its Gershgorin bound is tighter.
  T_.noalias() = Linv_.lazyProduct(B_);
  S_.noalias() = T_.lazyProduct(Linv_.transpose());
  rate_bound_ = std::min(rate_bound_, S_.cwiseAbs().rowwise().sum().maxCoeff());
  s_valid_ = true;
}

bool SampledDamping::may_cap(double beta) noexcept {
  if (beta * period_ * rate_bound_ <= bound_) return false;
  compute_s();  // the cheap bound may reach the cap: try the tighter one
  return beta * period_ * rate_bound_ > bound_;
}

void SampledDamping::compute_modes() noexcept {
  if (modes_valid_) return;
  compute_s();
  tridiagonal_.compute(S_);
  diagonal_ = tridiagonal_.diagonal();
  subdiagonal_ = tridiagonal_.subDiagonal();
  tridiagonal_.matrixQ().evalTo(Q_, workspace_);
  eig_.computeFromTridiagonal(diagonal_, subdiagonal_, Eigen::ComputeEigenvectors);
  V_.noalias() = Q_ * eig_.eigenvectors();  // S = V Λ Vᵀ
  y_.noalias() = V_.transpose() * Ltqd_;
  w_ = y_.cwiseAbs2();
  modes_valid_ = true;
}

double SampledDamping::modal_rate(int i, double beta) const noexcept {
  const double lambda = std::max(eig_.eigenvalues()(i), 0.0);
  return std::min(beta * lambda, bound_ / period_);
}

double SampledDamping::power(double beta) noexcept {
  if (!may_cap(beta)) return beta * requested_power_;
  compute_modes();
  double p = 0.0;
  for (int i = 0; i < n_; ++i) p += w_(i) * modal_rate(i, beta);
  return p;
}

double SampledDamping::scale_for_power(double target) noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (!(requested_power_ > 0.0)) return target <= 0.0 ? 1.0 : inf;
  const double linear = std::max(1.0, target / requested_power_);
  if (!may_cap(linear)) return linear;
  compute_modes();
  const double cap = bound_ / period_;
  // p(β) = Σ w_i min(β λ_i, cap): piecewise linear, increasing, concave. Walk its breakpoints from β = 1.
  double beta = 1.0, slope = 0.0, constant = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double lambda = std::max(eig_.eigenvalues()(i), 0.0);
    saturated_(i) = lambda * beta >= cap;
    if (saturated_(i))
      constant += w_(i) * cap;
    else
      slope += w_(i) * lambda;
  }
  for (;;) {
    int next = -1;
    double breakpoint = inf;
    for (int i = 0; i < n_; ++i) {
      const double lambda = eig_.eigenvalues()(i);
      if (saturated_(i) || !(lambda > 0.0)) continue;
      const double b = cap / lambda;
      if (b < breakpoint) breakpoint = b, next = i;
    }
    if (next < 0) return constant >= target ? beta : inf;
    if (breakpoint * slope + constant >= target)
      return slope > 0.0 ? std::max(beta, (target - constant) / slope) : beta;
    saturated_(next) = true;
    slope -= w_(next) * eig_.eigenvalues()(next);
    constant += w_(next) * cap;
    beta = breakpoint;
  }
}

double SampledDamping::saturation_scale() noexcept {
  compute_modes();
  double beta = 1.0;
  for (int i = 0; i < n_; ++i) {
    const double lambda = eig_.eigenvalues()(i);
    if (lambda > 0.0) beta = std::max(beta, (bound_ / period_) / lambda);
  }
  return beta;
}

void SampledDamping::torque(double beta, Eigen::Ref<Eigen::VectorXd> out) noexcept {
  if (!may_cap(beta)) {
    out = beta * Bqd_;
    return;
  }
  compute_modes();
  for (int i = 0; i < n_; ++i) phi_(i) = modal_rate(i, beta) * y_(i);
  tmp_.noalias() = V_.lazyProduct(phi_);
  out.noalias() = L_.lazyProduct(tmp_);
}

bool SampledDamping::capped(double beta) noexcept {
  if (!may_cap(beta)) return false;
  compute_modes();
  for (int i = 0; i < n_; ++i)
    if (beta * eig_.eigenvalues()(i) > bound_ / period_) return true;
  return false;
}

void SampledDamping::effective_inertia(Eigen::Ref<Eigen::VectorXd> out) noexcept {
  // (M⁻¹)_nn = Σ_k (L⁻¹)_kn², since M⁻¹ = L⁻ᵀ L⁻¹ (summed by prepare()).
  for (int j = 0; j < n_; ++j) out(j) = 1.0 / inverse_mass_diagonal_(j);
}

// ---------------------------------------------------------------- power limits
PowerScaling limit_power(double spring_power, SampledDamping& damping, double P_max, bool on) noexcept {
  PowerScaling out;
  if (!on || spring_power - damping.power(1.0) <= P_max) return out;
  const double beta = damping.scale_for_power(spring_power - P_max);
  if (std::isfinite(beta)) {
    out.damping_scale = beta;
    return out;
  }
  out.damping_scale = damping.saturation_scale();
  out.spring_scale = (P_max + damping.power(out.damping_scale)) / spring_power;  // in (0, 1): P_s > P_max + p_sat
  return out;
}

PowerGuard limit_delivered_power(Eigen::Ref<Eigen::VectorXd> tau, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const Eigen::Ref<const Eigen::VectorXd>& lo,
                                 const Eigen::Ref<const Eigen::VectorXd>& hi, double cap) noexcept {
  PowerGuard g;
  if (tau.dot(qd) <= cap) return g;
  const Eigen::Index n = tau.size();
  auto scaled = [&](Eigen::Index i, double s) {
    return tau(i) * qd(i) > 0.0 ? std::clamp(s * tau(i), lo(i), hi(i)) : tau(i);
  };
  auto power = [&](double s) {
    double p = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) p += scaled(i, s) * qd(i);
    return p;
  };
  double feasible = 0.0, infeasible = 1.0;
  if (power(0.0) > cap) {
    g.within_cap = false;
  } else {
    for (int it = 0; it < 64 && infeasible - feasible > 0.0; ++it) {
      const double mid = 0.5 * (feasible + infeasible);
      if (mid == feasible || mid == infeasible) break;
      (power(mid) <= cap ? feasible : infeasible) = mid;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) tau(i) = scaled(i, feasible);
  g.acted = true;
  return g;
}

}  // namespace seaic
