// The spatial spring: wrench = −gradient of the energy along body twists; energy zero at the set point.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "seaic/control/spatial_spring.hpp"
#include "seaic/errors.hpp"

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
    // The identity holds for any symmetric K (not only the ones a controller accepts): unchecked here.
    const SpatialSpring spring = SpatialSpring::prevalidated(K_o, K_t, K_c);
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

// The same rules as the controller's parameters: a spring that is not one is refused when it is made.
TEST(SpatialSpring, RefusesStiffnessesTheControllerRefuses) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity(), Z = Eigen::Matrix3d::Zero();
  auto parameter_of = [](const Eigen::Matrix3d& K_o, const Eigen::Matrix3d& K_t, const Eigen::Matrix3d& K_c) {
    try {
      SpatialSpring s(K_o, K_t, K_c);
      return std::string("accepted");
    } catch (const seaic::InvalidParameter& e) {
      return e.parameter();
    }
  };
  EXPECT_EQ(parameter_of(-I, 100 * I, Z), "K_o");                                      // not positive definite
  EXPECT_EQ(parameter_of(10 * I, -I, Z), "K_t");                                       // not positive definite
  EXPECT_EQ(parameter_of(Eigen::Vector3d(1, 1, 10).asDiagonal(), 100 * I, Z), "K_o");  // G_o not PSD
  Eigen::Matrix3d asym = 10 * I;
  asym(0, 1) = 1;
  EXPECT_EQ(parameter_of(asym, 100 * I, Z), "K_o");
  EXPECT_EQ(parameter_of(10 * I, 100 * I, 1e3 * I), "K_c");  // the 6x6 K indefinite
  Eigen::Matrix3d nan = I;
  nan(2, 2) = std::nan("");
  EXPECT_EQ(parameter_of(10 * I, 100 * I, nan), "K_c");
  EXPECT_EQ(parameter_of(10 * I, 100 * I, Z), "accepted");
}

// A pose that is not one gets no wrench and no energy (the step's rule: a status and a safe output).
TEST(SpatialSpring, NonRigidOrNonFinitePosesGiveZeroWrenchAndNaNEnergy) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const SpatialSpring s(10 * I, 100 * I, Eigen::Matrix3d::Zero());
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  H(0, 3) = 0.1;
  EXPECT_EQ(SpatialSpring::check_pose(H), SpatialSpring::Pose::ok);
  EXPECT_NEAR(s.energy(H), 0.5 * 100 * 0.01, 1e-12);
  const Eigen::Matrix4d twice = 2.0 * Eigen::Matrix4d::Identity();  // its energy was −1.5 J
  EXPECT_EQ(SpatialSpring::check_pose(twice), SpatialSpring::Pose::not_rigid);
  EXPECT_TRUE(std::isnan(s.energy(twice)));
  EXPECT_TRUE(s.wrench(twice).isZero(0.0));
  Eigen::Matrix4d bad = H;
  bad(1, 3) = std::nan("");
  EXPECT_EQ(SpatialSpring::check_pose(bad), SpatialSpring::Pose::nonfinite);
  EXPECT_TRUE(std::isnan(s.energy(bad)));
  EXPECT_TRUE(s.wrench(bad).isZero(0.0));
  Eigen::Matrix4d shear = Eigen::Matrix4d::Identity();
  shear(0, 1) = 0.1;
  EXPECT_EQ(SpatialSpring::check_pose(shear), SpatialSpring::Pose::not_rigid);
  Eigen::Matrix4d mirror = Eigen::Matrix4d::Identity();
  mirror(2, 2) = -1;  // orthonormal, det −1
  EXPECT_EQ(SpatialSpring::check_pose(mirror), SpatialSpring::Pose::not_rigid);
}

// π away about an eigen-axis of G_o: no moment, flagged; a little off π, or about another axis, not flagged.
TEST(SpatialSpring, TheFarEquilibriumIsFlagged) {
  const SpatialSpring iso(10 * Eigen::Matrix3d::Identity(), 100 * Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Zero());
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  H.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_LT(iso.wrench(H).head<3>().norm(), 1e-12);  // the saddle: no moment although 180° away
  EXPECT_TRUE(iso.at_rotational_saddle(H));
  H.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI - 1e-3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_FALSE(iso.at_rotational_saddle(H));
  EXPECT_GT(iso.wrench(H).head<3>().norm(), 1e-3);
  // Anisotropic K_o: π about its eigen-axis is a saddle, π about another axis has a moment (not flagged).
  const SpatialSpring aniso(Eigen::Vector3d(10, 12, 14).asDiagonal(), 100 * Eigen::Matrix3d::Identity(),
                            Eigen::Matrix3d::Zero());
  H.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_TRUE(aniso.at_rotational_saddle(H));
  H.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  EXPECT_GT(aniso.wrench(H).head<3>().norm(), 0.1);
  EXPECT_FALSE(aniso.at_rotational_saddle(H));
}
