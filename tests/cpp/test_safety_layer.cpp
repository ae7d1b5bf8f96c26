// The safety layer on its own: λ (19), β (22) on the damping a sampled loop can absorb, the delivered-power
// guard. Checked against closed forms, eigenvalues computed here, and a discrete-time simulation.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <random>

#include "../../cpp/src/detail/small_dense.hpp"
#include "alloc_counter.hpp"
#include "seaic/control/safety_layer.hpp"

using seaic::SampledDamping;

namespace {

Eigen::MatrixXd random_spd(std::mt19937& rng, int n, double lo, double hi) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = g(rng);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd Q = qr.householderQ();
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d(i) = std::exp(u(rng));  // eigenvalues spread over decades
  return Q * d.asDiagonal() * Q.transpose();
}

// B_a(β) as a matrix, column by column: the applied damping is linear in q̇ for fixed M, B̄ and β.
Eigen::MatrixXd applied_damping(SampledDamping& d, const Eigen::MatrixXd& M, const Eigen::MatrixXd& B, double beta,
                                double period, double bound) {
  const int n = static_cast<int>(M.rows());
  Eigen::MatrixXd Ba(n, n);
  Eigen::VectorXd col(n);
  for (int j = 0; j < n; ++j) {
    EXPECT_TRUE(d.prepare(M, B, Eigen::VectorXd::Unit(n, j), period, bound));
    d.torque(beta, col);
    Ba.col(j) = col;
  }
  return Ba;
}

// Eigenvalues of M⁻¹ A (A symmetric, M SPD), ascending.
Eigen::VectorXd generalized_eigenvalues(const Eigen::MatrixXd& A, const Eigen::MatrixXd& M) {
  return Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(A, M, Eigen::EigenvaluesOnly).eigenvalues();
}

}  // namespace

TEST(SafetyLayer, EnergyScaleIsEquation19Corrected) {
  EXPECT_EQ(seaic::energy_scale(0.2, 0.5, 1.0, true), 1.0);         // below E_max
  EXPECT_DOUBLE_EQ(seaic::energy_scale(0.2, 1.6, 1.0, true), 0.5);  // (1 − 0.2)/1.6
  EXPECT_EQ(seaic::energy_scale(1.5, 1.0, 1.0, true), 0.0);         // T_k > E_max: clamped, not negative
  EXPECT_EQ(seaic::energy_scale(0.0, -1.0, -2.0, true), 0.0);       // V_pi ≤ 0 above E_max: released
  EXPECT_EQ(seaic::energy_scale(5.0, 5.0, 1.0, false), 1.0);        // off
}

TEST(SafetyLayer, DiagonalCaseIsTheClosedForm) {
  // Decoupled joints: B_a = diag(min(β b_i, bound m_i / Δt)).
  const double dt = 1e-3, bound = 1.0;
  Eigen::VectorXd m(4), b(4);
  m << 2.0, 0.05, 1e-3, 1e-4;
  b << 50, 50, 50, 0.05;
  SampledDamping d(4);
  for (double beta : {1.0, 3.0}) {
    const Eigen::MatrixXd Ba = applied_damping(d, m.asDiagonal(), b.asDiagonal(), beta, dt, bound);
    for (int i = 0; i < 4; ++i) {
      const double expected = std::min(beta * b(i), bound * m(i) / dt);
      EXPECT_NEAR(Ba(i, i), expected, 1e-12 * std::max(1.0, expected)) << "joint " << i << " beta " << beta;
    }
    EXPECT_LT((Ba - Eigen::MatrixXd(Ba.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(SafetyLayer, AppliedDampingNeverExceedsTheBoundAndEqualsBetaBBelowIt) {
  std::mt19937 rng(3);
  const double dt = 1e-3;
  SampledDamping d(7);
  int capped = 0, uncapped = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::MatrixXd M = random_spd(rng, 7, trial % 4 < 2 ? 1e-4 : 0.5, 3.0), B = random_spd(rng, 7, 0.1, 100.0);
    const double beta = std::uniform_real_distribution<double>(1.0, 10.0)(rng);
    const double bound = trial % 2 ? 1.0 : 2.0;
    const Eigen::MatrixXd Ba = applied_damping(d, M, B, beta, dt, bound);
    EXPECT_LT((Ba - Ba.transpose()).cwiseAbs().maxCoeff(), 1e-9 * Ba.cwiseAbs().maxCoeff());
    const Eigen::VectorXd rates = generalized_eigenvalues(0.5 * (Ba + Ba.transpose()), M);
    EXPECT_GE(rates.minCoeff(), -1e-9 * rates.maxCoeff());  // positive semidefinite
    EXPECT_LE(rates.maxCoeff() * dt, bound * (1 + 1e-9));   // the sampled-data bound
    // Every mode of M⁻¹B̄ below the bound keeps its rate β λ: the applied rates are min(β λ_i, bound/Δt).
    const Eigen::VectorXd requested = generalized_eigenvalues(B, M);
    for (int i = 0; i < 7; ++i) {
      const double expected = std::min(beta * requested(i), bound / dt);
      EXPECT_NEAR(rates(i), expected, 1e-7 * std::max(1.0, expected)) << "trial " << trial << " mode " << i;
    }
    (beta * requested.maxCoeff() * dt > bound ? capped : uncapped)++;
  }
  EXPECT_GT(capped, 20);
  EXPECT_GT(uncapped, 20);
  // Far from the bound the result is β B̄ itself, not an approximation.
  const Eigen::MatrixXd M = 2.0 * Eigen::MatrixXd::Identity(7, 7), B = random_spd(rng, 7, 1.0, 10.0);
  EXPECT_EQ((applied_damping(d, M, B, 1.5, dt, 1.0) - 1.5 * B).cwiseAbs().maxCoeff(), 0.0);
}

TEST(SafetyLayer, HeldDampingRemovesEnergyInDiscreteTime) {
  // q̇ ← (I − Δt M⁻¹ B) q̇ with the damping held over each period: with B = B̄ on light links it pumps energy,
  // with B_a it removes it at every step, in every mode, without reversing any.
  std::mt19937 rng(9);
  const double dt = 1e-3;
  SampledDamping d(7);
  Eigen::VectorXd tau(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::MatrixXd M = random_spd(rng, 7, 1e-4, 3.0), B = random_spd(rng, 7, 10.0, 100.0);
    const Eigen::LLT<Eigen::MatrixXd> llt(M);
    Eigen::VectorXd qd_raw = Eigen::VectorXd::Random(7), qd = qd_raw;
    double T_raw = 0.5 * qd_raw.dot(M * qd_raw), T = T_raw;
    for (int k = 0; k < 200; ++k) {
      qd_raw -= dt * llt.solve(B * qd_raw);
      ASSERT_TRUE(d.prepare(M, B, qd, dt, 1.0));
      d.torque(1.0, tau);
      qd -= dt * llt.solve(tau);
      const double T_next = 0.5 * qd.dot(M * qd);
      EXPECT_LE(T_next, T * (1 + 1e-12) + 1e-300) << "trial " << trial << " step " << k;
      T = T_next;
    }
    T_raw = 0.5 * qd_raw.dot(M * qd_raw);
    if (trial == 0) EXPECT_FALSE(T_raw < 1e6);  // the unbounded damping really pumps energy (here to overflow)
  }
}

TEST(SafetyLayer, DampingSetOnceServesEveryStep) {
  // set_damping(B̄) once, then prepare(M, q̇) per step: the same powers, torques and caps as prepare(M, B̄, q̇)
  // each step (the 7-joint and the run-time paths); a B̄ of the wrong size is refused and the last one kept.
  std::mt19937 rng(12);
  for (int n : {7, 4}) {
    SampledDamping once(n), each(n);
    const Eigen::MatrixXd B = random_spd(rng, n, 5.0, 500.0);
    ASSERT_TRUE(once.set_damping(B));
    EXPECT_FALSE(once.set_damping(Eigen::MatrixXd::Identity(n + 1, n + 1)));
    Eigen::VectorXd a(n), b(n);
    for (int k = 0; k < 20; ++k) {
      const Eigen::MatrixXd M = random_spd(rng, n, 1e-4, 3.0);
      const Eigen::VectorXd qd = Eigen::VectorXd::Random(n);
      ASSERT_TRUE(once.prepare(M, qd, 1e-3, 1.0));
      ASSERT_TRUE(each.prepare(M, B, qd, 1e-3, 1.0));
      for (double beta : {1.0, 3.0, 50.0}) {
        EXPECT_EQ(once.power(beta), each.power(beta));
        EXPECT_EQ(once.capped(beta), each.capped(beta));
        once.torque(beta, a);
        each.torque(beta, b);
        EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0);
      }
      EXPECT_EQ(once.requested_power(), each.requested_power());
      EXPECT_NEAR(once.requested_power(), qd.dot(B * qd), 1e-12 * qd.dot(B * qd));
    }
  }
  SampledDamping unset(3);  // no B̄ yet: zero damping
  ASSERT_TRUE(unset.prepare(Eigen::MatrixXd::Identity(3, 3), Eigen::Vector3d(1, 2, 3), 1e-3, 1.0));
  EXPECT_EQ(unset.requested_power(), 0.0);
}

TEST(SafetyLayer, PowerLimitIsExactOnTheAppliedDamping) {
  std::mt19937 rng(5);
  const double dt = 1e-3, P_max = 2.0;
  SampledDamping d(7);
  int saturated = 0, scaled = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::MatrixXd M = random_spd(rng, 7, 1e-4, 3.0), B = random_spd(rng, 7, 1.0, 100.0);
    const Eigen::VectorXd qd = 0.3 * Eigen::VectorXd::Random(7);
    ASSERT_TRUE(d.prepare(M, B, qd, dt, 1.0));
    const double P_s = std::uniform_real_distribution<double>(0.0, 3.0)(rng) * (d.power(1.0) + P_max) +
                       (trial % 3 == 0 ? 2.0 * d.saturation_power() : 0.0);
    const seaic::PowerScaling s = seaic::limit_power(P_s, d, P_max, true);
    EXPECT_GE(s.damping_scale, 1.0);
    const double P_c = s.spring_scale * P_s - d.power(s.damping_scale);
    if (P_s - d.power(1.0) <= P_max) {
      EXPECT_EQ(s.damping_scale, 1.0);
      EXPECT_EQ(s.spring_scale, 1.0);
    } else {
      EXPECT_NEAR(P_c, P_max, 1e-12 * std::max(1.0, P_s)) << "trial " << trial;
      (s.spring_scale < 1.0 ? saturated : scaled)++;
    }
    EXPECT_LE(d.power(s.damping_scale), d.saturation_power() * (1 + 1e-12));
  }
  EXPECT_GT(saturated, 10);
  EXPECT_GT(scaled, 10);
  EXPECT_EQ(seaic::limit_power(1e9, d, P_max, false).damping_scale, 1.0);  // off
}

TEST(SafetyLayer, DeliveredPowerGuardLowersOnlyTheJointsThatDeliver) {
  Eigen::VectorXd tau(4), qd(4), lo = Eigen::VectorXd::Constant(4, -1e9), hi = Eigen::VectorXd::Constant(4, 1e9);
  tau << 10, -5, 4, 2;
  qd << 1, 1, -1, 0.5;  // powers 10, −5, −4, 1: total 2
  Eigen::VectorXd out = tau;
  seaic::PowerGuard g = seaic::limit_delivered_power(out, qd, lo, hi, 0.5);
  EXPECT_TRUE(g.acted && g.within_cap);
  EXPECT_NEAR(out.dot(qd), 0.5, 1e-12);
  EXPECT_EQ(out(1), -5.0);
  EXPECT_EQ(out(2), 4.0);                           // the joints that absorb power are kept
  EXPECT_NEAR(out(0) / 10.0, out(3) / 2.0, 1e-15);  // one common factor
  // A box that forbids lowering enough: reported, kept inside the box.
  lo(0) = 9.0;
  out = tau;
  g = seaic::limit_delivered_power(out, qd, lo, hi, -100.0);
  EXPECT_FALSE(g.within_cap);
  EXPECT_EQ(out(0), 9.0);
  EXPECT_EQ(out(3), 0.0);
  out = tau;
  EXPECT_FALSE(seaic::limit_delivered_power(out, qd, lo, hi, 5.0).acted);  // already within the cap
}

TEST(SafetyLayer, AllocatesNothing) {
  if (!seaic_test::allocation_counting_available()) GTEST_SKIP() << "malloc interposition unavailable";
  std::mt19937 rng(1);
  const Eigen::MatrixXd M = random_spd(rng, 7, 1e-4, 3.0), B = random_spd(rng, 7, 10.0, 100.0);
  const Eigen::VectorXd qd = Eigen::VectorXd::Random(7);
  Eigen::VectorXd out(7), lo = Eigen::VectorXd::Constant(7, -1e3), hi = Eigen::VectorXd::Constant(7, 1e3);
  SampledDamping d(7);
  seaic_test::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    d.prepare(M, B, qd, 1e-3, 1.0);
    const seaic::PowerScaling s = seaic::limit_power(1e3, d, 2.0, true);
    d.torque(s.damping_scale, out);
    seaic::limit_delivered_power(out, qd, lo, hi, 2.0);
  }
  EXPECT_EQ(counter.count(), 0u);
}

// The small dense kernels (cpp/src/detail/small_dense.hpp) against Eigen's own factorization and products, at the
// compile-time size 7 and at run-time sizes 1-9 (7 included), on matrices stored with a leading dimension larger
// than n (a block of a bigger matrix, as an Eigen::Ref may hand them over).
template <int N>
void check_dense_kernels(int n, std::mt19937& rng) {
  namespace dense = seaic::dense;
  const Eigen::MatrixXd M = random_spd(rng, n, 1e-3, 1e2);
  Eigen::MatrixXd big = Eigen::MatrixXd::Constant(n + 3, n + 2, std::nan(""));  // padding that must not be read
  big.topLeftCorner(n, n) = M;
  big.topLeftCorner(n, n).triangularView<Eigen::StrictlyUpper>().setConstant(std::nan(""));  // lower read only
  const Eigen::Index ld = big.outerStride();
  Eigen::MatrixXd L = Eigen::MatrixXd::Constant(n, n, 7.0), X(n, n);
  Eigen::VectorXd inv(n), b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0), x(n), y(n);
  ASSERT_TRUE(dense::cholesky<N>(big.data(), ld, n, L.data(), inv.data()));
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  const Eigen::MatrixXd L_eigen = llt.matrixL();
  // The eigenvalues span five decades: two correct factorizations agree to about κ·ε, L Lᵀ = M to rounding.
  EXPECT_LT((L * L.transpose() - M).cwiseAbs().maxCoeff(), 1e-13 * M.cwiseAbs().maxCoeff()) << "n = " << n;
  EXPECT_LT((L - L_eigen).cwiseAbs().maxCoeff(), 1e-9 * L_eigen.cwiseAbs().maxCoeff()) << "n = " << n;
  EXPECT_LT((inv.cwiseProduct(L.diagonal()).array() - 1.0).abs().maxCoeff(), 1e-15);
  dense::lower_inverse<N>(L.data(), inv.data(), n, X.data());
  EXPECT_LT((X * L_eigen - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff(), 1e-9) << "n = " << n;
  EXPECT_EQ(X.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().cwiseAbs().maxCoeff(), 0.0);
  dense::cholesky_solve<N>(L.data(), inv.data(), n, b.data(), x.data());
  const Eigen::VectorXd x_eigen = llt.solve(b);
  EXPECT_LT((x - x_eigen).norm(), 1e-9 * x_eigen.norm()) << "n = " << n;
  y = b;
  dense::cholesky_solve<N>(L.data(), inv.data(), n, y.data(), y.data());  // in place
  EXPECT_LT((y - x_eigen).norm(), 1e-9 * x_eigen.norm());
  big.topLeftCorner(n, n) = M;
  dense::square_product<N>(big.data(), ld, n, b.data(), y.data());
  EXPECT_LT((y - M * b).norm(), 1e-13 * (M * b).norm() + 1e-300) << "n = " << n;
  big.topLeftCorner(n, n).triangularView<Eigen::StrictlyUpper>().setConstant(std::nan(""));
  EXPECT_NEAR(dense::symmetric_quadratic_form<N>(big.data(), ld, n, b.data()), b.dot(M * b),
              1e-12 * std::abs(b.dot(M * b)))
      << "n = " << n;
  dense::lower_product<N>(big.data(), ld, n, b.data(), y.data());
  const Eigen::VectorXd lower_b = M.triangularView<Eigen::Lower>() * b;
  EXPECT_LT((y - lower_b).norm(), 1e-13 * lower_b.norm() + 1e-300) << "n = " << n;
  // A Jacobian's products, on the first R rows of a padded block: Jᵀ w (R = 6, 3) and J x (R = 3).
  Eigen::MatrixXd J = Eigen::MatrixXd::Constant(8, n, std::nan(""));
  J.topRows<6>() = Eigen::MatrixXd::Random(6, n);
  Eigen::Matrix<double, 6, 1> w;
  w << 0.3, -1.2, 2.0, 0.7, -0.1, 1.5;
  dense::transpose_product<6, N>(J.data(), J.outerStride(), n, w.data(), y.data());
  EXPECT_LT((y - J.topRows<6>().transpose() * w).norm(), 1e-14 * (1.0 + y.norm())) << "n = " << n;
  dense::transpose_product<3, N>(J.data(), J.outerStride(), n, w.data(), y.data());
  EXPECT_LT((y - J.topRows<3>().transpose() * w.head<3>()).norm(), 1e-14 * (1.0 + y.norm())) << "n = " << n;
  Eigen::Vector3d v;
  dense::rows_product<3, N>(J.data(), J.outerStride(), n, b.data(), v.data());
  EXPECT_LT((v - J.topRows<3>() * b).norm(), 1e-14 * (1.0 + v.norm())) << "n = " << n;
  // Not positive definite, or not finite: refused.
  Eigen::MatrixXd bad = M;
  bad(n - 1, n - 1) = -1.0;
  EXPECT_FALSE(dense::cholesky<N>(bad.data(), n, n, L.data(), inv.data()));
  bad = M;
  bad(n - 1, 0) = bad(0, n - 1) = n > 1 ? std::nan("") : bad(0, 0);
  if (n > 1) EXPECT_FALSE(dense::cholesky<N>(bad.data(), n, n, L.data(), inv.data()));
  bad = M;
  bad(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(dense::cholesky<N>(bad.data(), n, n, L.data(), inv.data()));
}

TEST(SmallDense, KernelsAgreeWithEigenAtFixedAndRunTimeSizes) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    check_dense_kernels<7>(7, rng);
    for (int n = 1; n <= 9; ++n) check_dense_kernels<0>(n, rng);
  }
  int picked = -1;
  seaic::dense::with_dof(7, [&](auto size) { picked = decltype(size)::value; });
  EXPECT_EQ(picked, 7);
  seaic::dense::with_dof(6, [&](auto size) { picked = decltype(size)::value; });
  EXPECT_EQ(picked, 0);
}
