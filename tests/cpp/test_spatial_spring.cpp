// The spatial spring: wrench = −gradient of the energy along body twists; energy zero at the set point.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "seaic/spatial_spring.hpp"

using seaic::SpatialSpring;
using seaic::Vector6d;

namespace {
Eigen::Matrix3d random_spd(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Matrix3d A;
  for (int i = 0; i < 9; ++i) A(i) = n(rng);
  return scale * (A * A.transpose() + 0.5 * Eigen::Matrix3d::Identity());
}
// Body twist ξ = [ω; v] → 4×4 se(3) matrix.
Eigen::Matrix4d hat(const Vector6d& xi) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Zero();
  T.topLeftCorner<3, 3>() << 0, -xi(2), xi(1), xi(2), 0, -xi(0), -xi(1), xi(0), 0;
  T.topRightCorner<3, 1>() = xi.tail<3>();
  return T;
}
Vector6d random_twist(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0, scale);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi(i) = n(rng);
  return xi;
}
}  // namespace

TEST(SpatialSpring, WrenchIsMinusTheEnergyGradientAlongBodyTwists) {
  std::mt19937 rng(42);
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d K_o = random_spd(rng, 20.0), K_t = random_spd(rng, 500.0);
    std::normal_distribution<double> n(0, 5.0);
    Eigen::Matrix3d K_c;
    for (int i = 0; i < 9; ++i) K_c(i) = n(rng);
    K_c = 0.5 * (K_c + K_c.transpose()).eval();
    const SpatialSpring spring(K_o, K_t, K_c);
    const Eigen::Matrix4d H = hat(random_twist(rng, 0.8)).exp();
    const Vector6d W = spring.wrench(H);
    for (int k = 0; k < 3; ++k) {
      const Vector6d xi = random_twist(rng, 1.0);
      // The fourth-order central difference: truncation ~h⁴ V⁽⁵⁾/30, rounding ~ε|V|/h, both far below the bound.
      const double h = 3e-4;
      auto V_at = [&](double e) { return spring.energy(H * hat(e * xi).exp()); };
      const double dV = (-V_at(2 * h) + 8 * V_at(h) - 8 * V_at(-h) + V_at(-2 * h)) / (12 * h);
      const double err = std::abs(W.dot(xi) + dV) / std::max(1.0, std::abs(dV));
      worst = std::max(worst, err);
    }
  }
  EXPECT_LT(worst, 1e-8);
  std::printf("worst |W·ξ + dV/dε| / max(1, |dV/dε|) = %.2e\n", worst);
}

TEST(SpatialSpring, ZeroAtTheSetPointAndPositiveAway) {
  std::mt19937 rng(1);
  const SpatialSpring spring(100.0 * Eigen::Matrix3d::Identity(), 1000.0 * Eigen::Matrix3d::Identity(),
                             Eigen::Matrix3d::Zero());
  EXPECT_EQ(spring.energy(Eigen::Matrix4d::Identity()), 0.0);
  EXPECT_EQ(spring.wrench(Eigen::Matrix4d::Identity()).norm(), 0.0);
  for (int i = 0; i < 100; ++i) EXPECT_GT(spring.energy(hat(random_twist(rng, 0.5)).exp()), 0.0);
}

TEST(SpatialSpring, ClosedFormsForIsotropicGains) {
  // K_t = k I, pure translation p: V = ½ k |p|², f = −k Rᵀ p = −k p (R = I): a linear spring.
  // K_o = c I, pure rotation by θ: V = c (1 − cos θ)·... with G_o = ½ c I: V = tr(G_o)(1) − tr(G_o R) = c(1 − cos θ).
  const double k = 1000.0, c = 100.0;
  const SpatialSpring spring(c * Eigen::Matrix3d::Identity(), k * Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Zero());
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  H.topRightCorner<3, 1>() << 0.01, -0.02, 0.03;
  EXPECT_NEAR(spring.energy(H), 0.5 * k * 0.0014, 1e-12);
  const Vector6d W = spring.wrench(H);
  EXPECT_LT((W.tail<3>() + k * Eigen::Vector3d(0.01, -0.02, 0.03)).norm(), 1e-12);
  EXPECT_LT(W.head<3>().norm(), 1e-12);
  const double theta = 0.28;  // simulation.md: 100 (1 − cos 0.28) ≈ 3.9 J
  H.setIdentity();
  H.topLeftCorner<3, 3>() = Eigen::AngleAxisd(theta, Eigen::Vector3d(1, 2, 2).normalized()).toRotationMatrix();
  EXPECT_NEAR(spring.energy(H), c * (1 - std::cos(theta)), 1e-12);
  // Moment: −c sin θ about the axis (restoring), in tip coordinates (the axis is the same in both frames).
  EXPECT_LT((spring.wrench(H).head<3>() + c * std::sin(theta) * Eigen::Vector3d(1, 2, 2).normalized()).norm(), 1e-12);
}
