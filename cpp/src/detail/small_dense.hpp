// seaic (internal): the small dense kernels of a step, over raw column-major storage.
//
// An arm's matrices are n×n with n ≈ 6-7: Eigen's dynamic-size paths (blocked, with run-time size checks) cost
// several times the arithmetic there. Each kernel takes its size as a template argument N: N > 0 fixes it at
// compile time (the loops unroll and vectorize), N = 0 reads it at run time. with_dof() picks the fixed path for
// the 7-joint arms the project is measured on (LWR 4+, iiwa, Panda) and the run-time one otherwise; both give the
// same results up to rounding.
//
// `#pragma GCC unroll 8` (GCC and Clang) before the loops: with N fixed, GCC still leaves the triangles' loops
// (trip counts that depend on an outer index) rolled, with their run-time bounds checks; unrolled, prepare() of the
// damping bound runs 1 460 instructions a step instead of 2 790 (callgrind, BM_ControllerStep).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <type_traits>

namespace seaic::dense {

/// The joint count that gets a compile-time-sized path.
constexpr int kFixedDof = 7;

/// Calls f(std::integral_constant<int, N>{}) with N = kFixedDof when n == kFixedDof, else N = 0.
template <typename F>
decltype(auto) with_dof(Eigen::Index n, F&& f) {
  if (n == kFixedDof) return f(std::integral_constant<int, kFixedDof>{});
  return f(std::integral_constant<int, 0>{});
}

/// M = L Lᵀ for a symmetric M (its lower triangle is read, leading dimension ldm): L (n×n, lower, the strict upper
/// triangle zeroed) and inv_diag[i] = 1/L_ii. @return false unless M is positive definite with finite pivots (L is
/// then partly written).
///
/// By way of M = L̃ D L̃ᵀ (L̃ unit lower, the pivots D_j), which keeps square roots off the chain from one column
/// to the next (a division and two products, where L's own recursion waits on a root and a division): W = L̃ D
/// in l's lower triangle, L̃ᵀ in its upper one, 1/D_j in inv_diag; then L = W D^(-1/2), 1/L_jj = √(1/D_j).
template <int N>
bool cholesky(const double* m, Eigen::Index ldm, Eigen::Index n_runtime, double* l, double* inv_diag) noexcept {
  const Eigen::Index n = N > 0 ? N : n_runtime;
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = m[j + j * ldm];
#pragma GCC unroll 8
    for (Eigen::Index k = 0; k < j; ++k) d -= l[k + j * n] * l[j + k * n];  // L̃_jk W_jk
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double r = 1.0 / d;
    inv_diag[j] = r;
#pragma GCC unroll 8
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double w = m[i + j * ldm];
#pragma GCC unroll 8
      for (Eigen::Index k = 0; k < j; ++k) w -= l[k + i * n] * l[j + k * n];  // L̃_ik W_jk
      l[i + j * n] = w;                                                       // W_ij
      l[j + i * n] = w * r;                                                   // L̃_ij, in the upper triangle
    }
  }
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j) {
    const double s = std::sqrt(inv_diag[j]);  // 1/√D_j
    inv_diag[j] = s;
    l[j + j * n] = 1.0 / s;
#pragma GCC unroll 8
    for (Eigen::Index i = j + 1; i < n; ++i) l[i + j * n] *= s;
#pragma GCC unroll 8
    for (Eigen::Index i = 0; i < j; ++i) l[i + j * n] = 0.0;
  }
  return true;
}

/// X = L⁻¹ (lower) by forward substitution, row by row, from cholesky()'s L and 1/L_ii (no division): row i is
/// X_ij = −(Σ_{j≤k<i} L_ik X_kj) / L_ii, whose entries are independent of one another (a column-by-column order
/// chains every entry of a column on the one above it).
template <int N>
void lower_inverse(const double* l, const double* inv_diag, Eigen::Index n_runtime, double* x) noexcept {
  const Eigen::Index n = N > 0 ? N : n_runtime;
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j)
#pragma GCC unroll 8
    for (Eigen::Index i = 0; i < j; ++i) x[i + j * n] = 0.0;
#pragma GCC unroll 8
  for (Eigen::Index i = 0; i < n; ++i) {
    x[i + i * n] = inv_diag[i];
#pragma GCC unroll 8
    for (Eigen::Index j = 0; j < i; ++j) {
      double v = 0.0;
#pragma GCC unroll 8
      for (Eigen::Index k = j; k < i; ++k) v += l[i + k * n] * x[k + j * n];
      x[i + j * n] = -v * inv_diag[i];
    }
  }
}

/// x = (L Lᵀ)⁻¹ b from cholesky()'s L and 1/L_ii (x may alias b).
template <int N>
void cholesky_solve(const double* l, const double* inv_diag, Eigen::Index n_runtime, const double* b,
                    double* x) noexcept {
  const Eigen::Index n = N > 0 ? N : n_runtime;
#pragma GCC unroll 8
  for (Eigen::Index i = 0; i < n; ++i) {  // L y = b
    double v = b[i];
#pragma GCC unroll 8
    for (Eigen::Index k = 0; k < i; ++k) v -= l[i + k * n] * x[k];
    x[i] = v * inv_diag[i];
  }
#pragma GCC unroll 8
  for (Eigen::Index i = n - 1; i >= 0; --i) {  // Lᵀ x = y
    double v = x[i];
#pragma GCC unroll 8
    for (Eigen::Index k = i + 1; k < n; ++k) v -= l[k + i * n] * x[k];
    x[i] = v * inv_diag[i];
  }
}

/// y = A x for a square A (n×n, leading dimension lda); y must not alias x.
template <int N>
void square_product(const double* a, Eigen::Index lda, Eigen::Index n_runtime, const double* x, double* y) noexcept {
  const Eigen::Index n = N > 0 ? N : n_runtime;
#pragma GCC unroll 8
  for (Eigen::Index i = 0; i < n; ++i) y[i] = 0.0;
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j)
#pragma GCC unroll 8
    for (Eigen::Index i = 0; i < n; ++i) y[i] += a[i + j * lda] * x[j];
}

/// y = A x for a lower-triangular A (n×n, leading dimension lda; its strict upper triangle is not read); y must not
/// alias x.
template <int N>
void lower_product(const double* a, Eigen::Index lda, Eigen::Index n_runtime, const double* x, double* y) noexcept {
  const Eigen::Index n = N > 0 ? N : n_runtime;
#pragma GCC unroll 8
  for (Eigen::Index i = 0; i < n; ++i) y[i] = 0.0;
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j)
#pragma GCC unroll 8
    for (Eigen::Index i = j; i < n; ++i) y[i] += a[i + j * lda] * x[j];
}

/// y = Aᵀ x for an R×n A (leading dimension lda; R fixed: a Jacobian's rows), x of R, y of n.
template <int R, int N>
void transpose_product(const double* a, Eigen::Index lda, Eigen::Index n_runtime, const double* x, double* y) noexcept {
  const Eigen::Index n = N > 0 ? N : n_runtime;
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j) {
    double v = 0.0;
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) v += a[r + j * lda] * x[r];
    y[j] = v;
  }
}

/// y = A x for an R×n A (leading dimension lda; R fixed), x of n, y of R.
template <int R, int N>
void rows_product(const double* a, Eigen::Index lda, Eigen::Index n_runtime, const double* x, double* y) noexcept {
  const Eigen::Index n = N > 0 ? N : n_runtime;
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r) y[r] = 0.0;
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j)
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) y[r] += a[r + j * lda] * x[j];
}

/// xᵀ A x for a symmetric A (n×n, leading dimension lda): only its lower triangle is read.
template <int N>
double symmetric_quadratic_form(const double* a, Eigen::Index lda, Eigen::Index n_runtime, const double* x) noexcept {
  const Eigen::Index n = N > 0 ? N : n_runtime;
  double s = 0.0;
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j) {
    double below = 0.0;  // Σ_{i>j} A_ij x_i
#pragma GCC unroll 8
    for (Eigen::Index i = j + 1; i < n; ++i) below += a[i + j * lda] * x[i];
    s += x[j] * (a[j + j * lda] * x[j] + 2.0 * below);
  }
  return s;
}

}  // namespace seaic::dense
