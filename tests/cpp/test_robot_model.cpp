// RobotModel / RobotData: loading, kinematics and dynamics, against closed forms and finite differences.
// (The comparisons with PyBullet's independent implementation are in tests/python/test_model_vs_pybullet.py.)
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "../../cpp/src/detail/sin_cos.hpp"
#include "alloc_counter.hpp"
#include "seaic/errors.hpp"
#include "seaic/model/algorithms.hpp"
#include "seaic/model/kdl_dynamics.hpp"
#include "seaic/model/robot_data.hpp"
#include "seaic/model/robot_model.hpp"
#include "test_util.hpp"

using seaic::RobotData;
using seaic::RobotModel;
using seaic_test::lwr4;
using seaic_test::random_q;

TEST(RobotModel, LoadsTheLwr4Chain) {
  const RobotModel m = lwr4();
  EXPECT_EQ(m.dof(), 7);
  const std::vector<std::string> names = {"lwr_a1_joint", "lwr_a2_joint", "lwr_e1_joint", "lwr_a3_joint",
                                          "lwr_a4_joint", "lwr_a5_joint", "lwr_a6_joint"};
  EXPECT_EQ(m.joint_names(), names);
  EXPECT_NEAR(m.upper_limits()(0), 2.96706, 1e-12);
  EXPECT_NEAR(m.lower_limits()(1), -2.09440, 1e-12);
  EXPECT_NEAR(m.velocity_limits()(4), 3.56047, 1e-12);
  EXPECT_NEAR(m.effort_limits()(6), 38.0, 1e-12);
  EXPECT_EQ(m.base_link(), "lwr_base_link");
  EXPECT_EQ(m.tip_link(), "lwr_7_link");
}

TEST(RobotModel, ZeroConfigurationPointsStraightUp) {
  const RobotModel m = lwr4();
  RobotData d(m);
  const Eigen::Matrix4d H = seaic::forward_kinematics(m, d, Eigen::VectorXd::Zero(7));
  EXPECT_TRUE((H.topLeftCorner<3, 3>().isIdentity(1e-14)));
  EXPECT_NEAR(H(0, 3), 0.0, 1e-14);
  EXPECT_NEAR(H(1, 3), 0.0, 1e-14);
  EXPECT_NEAR(H(2, 3), 1.1785, 1e-14);  // 0.3105 + 0.40 + 0.39 + 0.078 (parameters.md)
}

TEST(RobotModel, ArmHorizontalClosedForm) {
  // A2 = +90 deg about -y turns the arm towards -x: the flange sits 0.868 m out at shoulder height.
  const RobotModel m = lwr4();
  RobotData d(m);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q(1) = M_PI / 2;
  const Eigen::Matrix4d H = seaic::forward_kinematics(m, d, q);
  EXPECT_NEAR(H(0, 3), -(0.2 + 0.2 + 0.2 + 0.19 + 0.078), 1e-12);
  EXPECT_NEAR(H(2, 3), 0.3105, 1e-12);
}

TEST(RobotModel, JacobianMatchesFiniteDifferencesOfThePose) {
  const RobotModel m = lwr4();
  RobotData d(m);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_q(m, rng);
    const Eigen::MatrixXd J = seaic::jacobian(m, d, q);
    const Eigen::Matrix4d H = seaic::forward_kinematics(m, d, q);
    const double h = 1e-6;
    for (int j = 0; j < 7; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      const Eigen::Matrix4d Hp = seaic::forward_kinematics(m, d, qp);
      const Eigen::Matrix4d Hm = seaic::forward_kinematics(m, d, qm);
      const Eigen::Vector3d v = (Hp.topRightCorner<3, 1>() - Hm.topRightCorner<3, 1>()) / (2 * h);
      // Angular velocity in the base frame: Ṙ Rᵀ = ω̃.
      const Eigen::Matrix3d W =
          (Hp.topLeftCorner<3, 3>() - Hm.topLeftCorner<3, 3>()) / (2 * h) * H.topLeftCorner<3, 3>().transpose();
      const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((J.col(j).head<3>() - v).norm(), 1e-8) << "joint " << j << " trial " << trial;
      EXPECT_LT((J.col(j).tail<3>() - w).norm(), 1e-8) << "joint " << j << " trial " << trial;
    }
  }
}

TEST(RobotModel, MassMatrixIsSymmetricPositiveDefinite) {
  const RobotModel m = lwr4();
  RobotData d(m);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::MatrixXd M = seaic::mass_matrix(m, d, random_q(m, rng));
    EXPECT_LT((M - M.transpose()).norm(), 1e-14 * M.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  }
}

TEST(RobotModel, CoriolisMatchesLagrangeFiniteDifferences) {
  // Lagrange: C(q, q̇)q̇ = Ṁ q̇ − ½ ∂(q̇ᵀ M(q) q̇)/∂q, with Ṁ = dM/dq · q̇. Both by central differences.
  const RobotModel m = lwr4();
  RobotData d(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(m, rng);
    Eigen::VectorXd qd(7);
    for (int i = 0; i < 7; ++i) qd(i) = u(rng);
    const double h = 1e-6;
    const Eigen::MatrixXd Mp = seaic::mass_matrix(m, d, q + h * qd);
    const Eigen::MatrixXd Mm = seaic::mass_matrix(m, d, q - h * qd);
    Eigen::VectorXd expected = (Mp - Mm) / (2 * h) * qd;
    for (int j = 0; j < 7; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      const double Tp = qd.dot(seaic::mass_matrix(m, d, qp) * qd);
      const double Tm = qd.dot(seaic::mass_matrix(m, d, qm) * qd);
      expected(j) -= 0.5 * (Tp - Tm) / (2 * h);
    }
    const Eigen::VectorXd c = seaic::coriolis_torques(m, d, q, qd);
    EXPECT_LT((c - expected).norm(), 1e-7 * std::max(1.0, expected.norm())) << "trial " << trial;
  }
}

TEST(RobotModel, GravityTorquesAreTheGradientOfPotentialEnergy) {
  // G(q) = ∂U/∂q with U = −Σ m_i g·c_i; U from the link CoMs, which the test gets from the pose of
  // each sub-chain (model loaded with every link as tip).
  const RobotModel m = lwr4();
  RobotData d(m);
  const char* links[] = {"lwr_1_link", "lwr_2_link", "lwr_3_link", "lwr_4_link",
                         "lwr_5_link", "lwr_6_link", "lwr_7_link"};
  const double mass[] = {2.30340, 2.30344, 2.30342, 2.30344, 1.60060, 1.49302, 0.10869};
  const Eigen::Vector3d com[] = {{0, 0.023327, 0.110146}, {0, -0.032746, 0.073656}, {0, -0.023330, 0.109650},
                                 {0, 0.032744, 0.073659}, {0, 0.020775, 0.077705},  {0, -0.004518, -0.002953},
                                 {0, 0, -0.015815}};
  std::vector<RobotModel> sub;
  for (const char* l : links) sub.push_back(RobotModel::from_urdf_file(SEAIC_LWR4_URDF, "lwr_base_link", l));
  auto potential = [&](const Eigen::VectorXd& q) {
    double U = 0;
    for (int i = 0; i < 7; ++i) {
      RobotData ds(sub[i]);
      const Eigen::Matrix4d H = seaic::forward_kinematics(sub[i], ds, q.head(i + 1));
      const Eigen::Vector3d c = H.topLeftCorner<3, 3>() * com[i] + H.topRightCorner<3, 1>();
      U += mass[i] * 9.81 * c.z();
    }
    return U;
  };
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(m, rng);
    const Eigen::VectorXd G = seaic::gravity_torques(m, d, q);
    for (int j = 0; j < 7; ++j) {
      const double h = 1e-6;
      Eigen::VectorXd qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      EXPECT_NEAR(G(j), (potential(qp) - potential(qm)) / (2 * h), 1e-7) << "joint " << j;
    }
  }
}

TEST(RobotModel, ComputeCallsAllocateNothing) {
  if (!seaic_test::allocation_counting_available())
    GTEST_SKIP() << "malloc interposition unavailable (sanitizer build)";
  const RobotModel m = lwr4();
  RobotData d(m);
  seaic::KdlDynamics kdl(m);
  std::mt19937 rng(1);
  const Eigen::VectorXd q = random_q(m, rng);
  const Eigen::VectorXd qd = Eigen::VectorXd::Constant(7, 0.3);
  bool ok = true;
  seaic_test::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    ok &= d.compute_forward_kinematics(q);
    ok &= d.compute_coriolis_torques(q, qd);
    ok &= d.compute_all(q);
    ok &= kdl.compute_jacobian(q) && kdl.compute_mass_matrix(q) && kdl.compute_gravity_torques(q);
    ok &= kdl.compute_coriolis_torques(q, qd);
    ok &= d.compute_coriolis_transpose_torques(q, qd) && kdl.compute_energy_terms(q, qd);
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(ok);
}

TEST(RobotModel, AllocationCounterSeesAllocations) {
  // The counter itself must be able to fail: an Eigen vector of dynamic size allocates.
  if (!seaic_test::allocation_counting_available()) GTEST_SKIP() << "malloc interposition unavailable";
  seaic_test::AllocationCounter counter;
  Eigen::VectorXd v(100);
  v.setOnes();
  EXPECT_GE(counter.count(), 1u);
  EXPECT_EQ(v.sum(), 100.0);
}

TEST(RobotModel, WrongSizeInputsAreRejected) {
  const RobotModel m = lwr4();
  RobotData d(m);
  try {
    seaic::mass_matrix(m, d, Eigen::VectorXd::Zero(3));
    FAIL() << "no exception";
  } catch (const seaic::InvalidParameter& e) {
    EXPECT_EQ(e.parameter(), "q");
    EXPECT_NE(std::string(e.what()).find("expected size 7, got size 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(seaic::coriolis_torques(m, d, Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(6)),
               seaic::InvalidParameter);
  EXPECT_FALSE(d.compute_all(Eigen::VectorXd::Zero(8)));
  Eigen::VectorXd nan_q = Eigen::VectorXd::Zero(7);
  nan_q(2) = NAN;
  EXPECT_THROW(seaic::gravity_torques(m, d, nan_q), seaic::InvalidParameter);
  const RobotModel other = lwr4();
  EXPECT_THROW(seaic::forward_kinematics(other, d, Eigen::VectorXd::Zero(7)), seaic::InvalidParameter);
}

TEST(RobotModel, OnePassMatchesKdlSolvers) {
  const RobotModel m = lwr4();
  RobotData fused(m);
  seaic::KdlDynamics kdl(m);
  std::mt19937 rng(21);
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = random_q(m, rng);
    ASSERT_TRUE(fused.compute_all(q));
    ASSERT_TRUE(kdl.compute_jacobian(q) && kdl.compute_mass_matrix(q) && kdl.compute_gravity_torques(q));
    Eigen::VectorXd qd(7);
    for (int i = 0; i < 7; ++i) qd(i) = std::uniform_real_distribution<double>(-2, 2)(rng);
    ASSERT_TRUE(fused.compute_coriolis_torques(q, qd) && kdl.compute_coriolis_torques(q, qd));
    auto rel = [](const auto& a, const auto& b) {
      return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
    };
    worst = std::max({worst, rel(fused.tip_pose, kdl.tip_pose), rel(fused.jacobian, kdl.jacobian),
                      rel(fused.mass_matrix, kdl.mass_matrix), rel(fused.gravity_torques, kdl.gravity_torques),
                      rel(fused.coriolis_torques, kdl.coriolis_torques)});
  }
  EXPECT_LT(worst, 1e-12);
}

// ∂T/∂q_j at fixed q̇, T = ½ q̇ᵀ M(q) q̇ from KDL's M, by a central difference of 1e-6 (NaN if KDL fails).
static double kinetic_energy_gradient(seaic::KdlDynamics& kdl, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                      int j) {
  const double h = 1e-6;
  double T[2];
  for (int side = 0; side < 2; ++side) {
    Eigen::VectorXd qs = q;
    qs(j) += side == 0 ? h : -h;
    if (!kdl.compute_mass_matrix(qs)) return NAN;
    T[side] = 0.5 * qd.dot(kdl.mass_matrix * qd);
  }
  return (T[0] - T[1]) / (2 * h);
}

TEST(RobotModel, OnePassHandlesFixedAndPrismaticJoints) {
  // A chain with a prismatic joint and fixed segments (a tool): the one pass against KDL's solvers, with the
  // revolute axes along z, against it, along x and oblique (the pass carries each segment in a frame whose z is
  // its joint's axis), with and without a payload at the tip.
  const std::string urdf = R"(<robot name="r">
    <link name="base"/>
    <link name="a"><inertial><origin xyz="0.1 0 0.2" rpy="0.1 0.2 0.3"/><mass value="2"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0.002" izz="0.04"/></inertial></link>
    <link name="b"><inertial><origin xyz="0 0.05 0.1" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.008"/></inertial></link>
    <link name="c"><inertial><origin xyz="0.02 0 0" rpy="0 0 0"/><mass value="0.7"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.004"/></inertial></link>
    <link name="tool"><inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
    <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.3" rpy="0.2 0 0"/>
      <axis xyz="AXIS1"/><limit lower="-3" upper="3" velocity="1" effort="10"/></joint>
    <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0.2 0 0.1" rpy="0 0.3 0"/>
      <axis xyz="1 1 0"/><limit lower="-0.5" upper="0.5" velocity="1" effort="10"/></joint>
    <joint name="f" type="fixed"><parent link="b"/><child link="c"/><origin xyz="0 0.1 0" rpy="0 0 0.4"/></joint>
    <joint name="j3" type="continuous"><parent link="c"/><child link="tool"/><origin xyz="0.05 0 0.02" rpy="0 0 0"/>
      <axis xyz="AXIS3"/></joint>
  </robot>)";
  const std::pair<const char*, const char*> axes[] = {
      {"0 0 1", "0 1 0"}, {"0 0 -1", "-1 0 0"}, {"1 0 0", "0.3 -0.5 0.8"}, {"0 0 1", "0 0 -1"}};
  for (int variant = 0; variant < 8; ++variant) {
    std::string xml = urdf;
    xml.replace(xml.find("AXIS1"), 5, axes[variant % 4].first);
    xml.replace(xml.find("AXIS3"), 5, axes[variant % 4].second);
    SCOPED_TRACE(std::string("axes ") + axes[variant % 4].first + " / " + axes[variant % 4].second +
                 (variant >= 4 ? ", payload" : ""));
    const RobotModel m = RobotModel::from_urdf_string(xml, "base", "tool");
    ASSERT_EQ(m.dof(), 3);
    RobotData fused(m);
    seaic::KdlDynamics kdl(m);
    const bool payload = variant >= 4;
    seaic::Payload load;
    if (payload) {
      load.mass = 0.8;
      load.com = Eigen::Vector3d(0.03, -0.02, 0.07);
      load.inertia << 0.004, 0.0005, 0.0, 0.0005, 0.003, -0.0004, 0.0, -0.0004, 0.002;
      fused.set_payload(load);
      kdl.set_payload(load);
    }
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int trial = 0; trial < 50; ++trial) {
      Eigen::VectorXd q(3);
      q << 3 * u(rng), 0.5 * u(rng), 3 * u(rng);
      ASSERT_TRUE(fused.compute_all(q));
      ASSERT_TRUE(kdl.compute_jacobian(q) && kdl.compute_mass_matrix(q) && kdl.compute_gravity_torques(q));
      EXPECT_LT((fused.tip_pose - kdl.tip_pose).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((fused.jacobian - kdl.jacobian).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((fused.mass_matrix - kdl.mass_matrix).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((fused.gravity_torques - kdl.gravity_torques).cwiseAbs().maxCoeff(), 1e-12);
      Eigen::Vector3d qd(2 * u(rng), 0.5 * u(rng), 2 * u(rng));
      ASSERT_TRUE(fused.compute_coriolis_torques(q, qd) && kdl.compute_coriolis_torques(q, qd));
      if (!payload)  // KdlDynamics adds a payload to M and G only
        EXPECT_LT((fused.coriolis_torques - kdl.coriolis_torques).cwiseAbs().maxCoeff(), 1e-12);
      // The monitor's link-by-link energy terms and the O(n) Cᵀq̇ on fixed and prismatic joints too.
      ASSERT_TRUE(kdl.compute_energy_terms(q, qd));
      EXPECT_NEAR(kdl.kinetic_energy, 0.5 * qd.dot(kdl.mass_matrix * qd), 1e-12);
      EXPECT_NEAR(kdl.kinetic_energy, 0.5 * qd.dot(fused.mass_matrix * qd), 1e-12);
      EXPECT_LT((kdl.gravity_torques - fused.gravity_torques).cwiseAbs().maxCoeff(), 1e-12);
      ASSERT_TRUE(fused.compute_coriolis_transpose_torques(q, qd));
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(fused.coriolis_transpose_torques(j), kinetic_energy_gradient(kdl, q, qd, j), 1e-7) << "joint " << j;
      // The velocity passes on compute_all's cached link poses and on a forward pass of their own agree.
      RobotData alone(m);
      alone.set_payload(load);
      ASSERT_TRUE(alone.compute_coriolis_torques(q, qd) && alone.compute_coriolis_transpose_torques(q, qd));
      EXPECT_LT((alone.coriolis_torques - fused.coriolis_torques).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((alone.coriolis_transpose_torques - fused.coriolis_transpose_torques).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// Cᵀq̇ = ∂T/∂q at fixed q̇ (T = ½ q̇ᵀ M(q) q̇; Lagrange: Cq̇ = Ṁq̇ − ∂T/∂q), by central differences of KDL's M, on
// the LWR 4+ with a payload; and the monitor's energy terms against KDL's M and G with the same payload.
TEST(RobotModel, CoriolisTransposeAndEnergyTermsMatchKdl) {
  const RobotModel m = lwr4();
  RobotData fused(m);
  seaic::KdlDynamics kdl(m);
  seaic::Payload load;
  load.mass = 1.3;
  load.com = Eigen::Vector3d(0.02, -0.01, 0.08);
  load.inertia = Eigen::Vector3d(0.004, 0.005, 0.003).asDiagonal();
  load.inertia(0, 1) = load.inertia(1, 0) = 0.0005;
  fused.set_payload(load);
  kdl.set_payload(load);
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> u(-2, 2);
  double worst_ct = 0, worst_T = 0, worst_G = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_q(m, rng);
    Eigen::VectorXd qd(7);
    for (int i = 0; i < 7; ++i) qd(i) = u(rng);
    ASSERT_TRUE(fused.compute_coriolis_transpose_torques(q, qd));
    ASSERT_TRUE(kdl.compute_mass_matrix(q) && kdl.compute_gravity_torques(q) && kdl.compute_energy_terms(q, qd));
    const double T = 0.5 * qd.dot(kdl.mass_matrix * qd);
    worst_T = std::max(worst_T, std::abs(kdl.kinetic_energy - T) / T);
    ASSERT_TRUE(kdl.compute_gravity_torques(q));
    Eigen::VectorXd G = kdl.gravity_torques;
    ASSERT_TRUE(kdl.compute_energy_terms(q, qd));
    worst_G = std::max(worst_G, (kdl.gravity_torques - G).cwiseAbs().maxCoeff());
    for (int j = 0; j < 7; ++j)
      worst_ct =
          std::max(worst_ct, std::abs(fused.coriolis_transpose_torques(j) - kinetic_energy_gradient(kdl, q, qd, j)));
  }
  std::printf("[energy terms] |T - q̇ᵀMq̇/2|/T %.2g, |G - G_kdl| %.2g N·m, |Cᵀq̇ - ∂T/∂q| %.2g N·m\n", worst_T, worst_G,
              worst_ct);
  EXPECT_LT(worst_T, 1e-12);
  EXPECT_LT(worst_G, 1e-11);
  EXPECT_LT(worst_ct, 1e-6);
}

// The passes' sin/cos (cpp/src/detail/sin_cos.hpp) against libm's, which is within an ulp: on random angles over three
// ranges, next to the multiples of π/4 where the quadrant changes, and on the inputs it hands to libm.
TEST(SinCos, AgreesWithLibmToAFewUlp) {
  std::mt19937_64 rng(7);
  double worst = 0.0;
  for (double range : {4.0, 100.0, seaic::fast::kSinCosRange}) {
    std::uniform_real_distribution<double> u(-range, range);
    for (int t = 0; t < 200000; ++t) {
      double x[7], s[7], c[7];
      for (double& v : x) v = u(rng);
      x[0] = std::nextafter(0.25 * M_PI * (t % 41 - 20), t % 2 ? 1e9 : -1e9);
      seaic::fast::sin_cos(x, 7, s, c);
      for (int i = 0; i < 7; ++i)
        worst = std::max({worst, std::abs(s[i] - std::sin(x[i])), std::abs(c[i] - std::cos(x[i]))});
    }
  }
  std::printf("sin_cos: worst |error| vs libm %.3g\n", worst);
  EXPECT_LE(worst, 4.5e-16);  // measured 1.9e-16 against long double (2.4 ulp at 1e5 rad, 1.5 ulp within 100 rad)
  EXPECT_GT(worst, 0.0);      // the series path ran (libm's own values would agree exactly)
  // Out of range, NaN and ±∞: every angle of the call goes to libm.
  double x[4] = {0.5, 1e300, std::nan(""), INFINITY}, s[4], c[4];
  seaic::fast::sin_cos(x, 4, s, c);
  EXPECT_EQ(s[0], std::sin(0.5));
  EXPECT_EQ(c[1], std::cos(1e300));
  EXPECT_TRUE(std::isnan(s[2]) && std::isnan(c[2]) && std::isnan(s[3]) && std::isnan(c[3]));
  double zero[1] = {0.0};
  seaic::fast::sin_cos(zero, 1, s, c);
  EXPECT_EQ(s[0], 0.0);
  EXPECT_EQ(c[0], 1.0);
}

TEST(RobotModel, LinkFramesAreKdlsSegmentFramesAndTheirPointJacobiansItsOwn) {
  // Every chain link's frame and the Jacobian of a point it carries, against KDL's recursive solvers (to a segment)
  // and finite differences of the frame's own position.
  const RobotModel m = lwr4();
  RobotData d(m);
  const KDL::Chain& chain = m.chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::JntArray qk(chain.getNrOfJoints());
  KDL::Jacobian J(chain.getNrOfJoints());
  std::mt19937 rng(5);
  const std::vector<std::string> names = m.frame_names();
  ASSERT_EQ(names.size(), chain.getNrOfSegments());  // no lumped links, no tool
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(m, rng);
    for (int i = 0; i < 7; ++i) qk(i) = q(i);
    ASSERT_TRUE(d.compute_all(q));
    for (std::size_t s = 0; s < names.size(); ++s) {
      const seaic::LinkFrame f = m.link_frame(names[s]);
      ASSERT_EQ(f.segment, static_cast<int>(s)) << names[s];
      ASSERT_EQ(names[s], chain.getSegment(static_cast<unsigned>(s)).getName());
      Eigen::Matrix4d H;
      ASSERT_TRUE(d.frame_pose(f.segment, f.in_segment, H));
      KDL::Frame F;
      ASSERT_GE(fk.JntToCart(qk, F, static_cast<int>(s) + 1), 0);
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(H(r, 3), F.p(r), 1e-12) << names[s];
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(H(r, c), F.M(r, c), 1e-12) << names[s];
      }
      // A point 5 cm off the frame's origin, carried by the segment: v = v_o + ω × (x − o).
      const Eigen::Vector3d o = H.topRightCorner<3, 1>();
      const Eigen::Vector3d x = o + H.topLeftCorner<3, 3>() * Eigen::Vector3d(0.03, -0.04, 0.0);
      seaic::Matrix3Xd Jp(3, 7);
      ASSERT_TRUE(d.point_jacobian(f.segment, x, Jp));
      ASSERT_GE(jac.JntToJac(qk, J, static_cast<int>(s) + 1), 0);
      for (int j = 0; j < 7; ++j) {
        const Eigen::Vector3d v(J(0, j), J(1, j), J(2, j)), w(J(3, j), J(4, j), J(5, j));
        const Eigen::Vector3d expected = v + w.cross(x - o);
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(Jp(r, j), expected(r), 1e-12) << names[s] << " joint " << j;
      }
    }
    // The tip's: the first three rows of the geometric Jacobian.
    seaic::Matrix3Xd Jt(3, 7);
    ASSERT_TRUE(d.point_jacobian(6, d.tip_pose.topRightCorner<3, 1>(), Jt));
    EXPECT_LT((Jt - d.jacobian.topRows<3>()).cwiseAbs().maxCoeff(), 1e-14);
  }
  // Finite differences of the elbow's origin (lwr_4_link) at one q.
  const Eigen::VectorXd q = seaic_test::elbow_low();
  const seaic::LinkFrame elbow = m.link_frame("lwr_4_link");
  auto origin = [&](const Eigen::VectorXd& at) {
    Eigen::Matrix4d H;
    d.compute_forward_kinematics(at);
    d.frame_pose(elbow.segment, elbow.in_segment, H);
    return Eigen::Vector3d(H.topRightCorner<3, 1>());
  };
  const Eigen::Vector3d x = origin(q);
  seaic::Matrix3Xd Jp(3, 7);
  ASSERT_TRUE(d.point_jacobian(elbow.segment, x, Jp));
  for (int j = 0; j < 7; ++j) {
    Eigen::VectorXd a = q, b = q;
    a(j) += 1e-6;
    b(j) -= 1e-6;
    const Eigen::Vector3d fd = (origin(a) - origin(b)) / 2e-6;
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(Jp(r, j), fd(r), 1e-8) << "joint " << j;
  }
  EXPECT_TRUE(Jp.rightCols<3>().isZero(0.0)) << "joints beyond the elbow do not move it";
  EXPECT_FALSE(d.point_jacobian(7, x, Jp)) << "a segment out of range";
  seaic::Matrix3Xd wrong(3, 6);
  EXPECT_FALSE(d.point_jacobian(3, x, wrong)) << "a Jacobian of the wrong size";
}

TEST(RobotModel, ALumpedLinksFrameIsWhereTheChainThatEndsThereHasItsTip) {
  // The Panda cut at panda_link8: its hand and fingers are lumped into link8, each with a fixed pose. The same URDF
  // cut at the hand (and at a finger, its prismatic joint at 0, where the lumped finger is locked) puts that link at
  // the tip: two different paths through the loader to one frame.
  const std::string urdf = SEAIC_PANDA_URDF;
  const RobotModel m = RobotModel::from_urdf_file(urdf, "panda_link0", "panda_link8");
  const RobotModel to_hand = RobotModel::from_urdf_file(urdf, "panda_link0", "panda_hand");
  const RobotModel to_finger = RobotModel::from_urdf_file(urdf, "panda_link0", "panda_leftfinger");
  ASSERT_EQ(to_finger.dof(), 8);
  RobotData d(m), dh(to_hand), df(to_finger);
  std::mt19937 rng(9);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_q(m, rng);
    Eigen::VectorXd q8 = Eigen::VectorXd::Zero(8);
    q8.head<7>() = q;
    ASSERT_TRUE(d.compute_all(q) && dh.compute_forward_kinematics(q) && df.compute_forward_kinematics(q8));
    for (const auto& [link, tip] : {std::pair<std::string, const Eigen::Matrix4d*>{"panda_hand", &dh.tip_pose},
                                    {"panda_leftfinger", &df.tip_pose}}) {
      const seaic::LinkFrame f = m.link_frame(link);
      EXPECT_EQ(f.segment, m.link_frame("panda_link8").segment) << link;
      Eigen::Matrix4d H;
      ASSERT_TRUE(d.frame_pose(f.segment, f.in_segment, H));
      EXPECT_LT((H - *tip).cwiseAbs().maxCoeff(), 1e-12) << link;
    }
  }
  const std::vector<std::string> names = m.frame_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "panda_rightfinger"), names.end());
  // The base does not move; an unknown name is named, with the links there are.
  for (const std::string bad : {"panda_link0", "panda_elbow"}) {
    try {
      (void)m.link_frame(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const seaic::InvalidParameter& e) {
      EXPECT_EQ(e.parameter(), "link");
      const std::string what = e.what();
      EXPECT_NE(what.find("'" + bad + "'"), std::string::npos) << what;
      EXPECT_NE(what.find("panda_leftfinger"), std::string::npos) << what;
    }
  }
  // With a tool, "tcp" is its frame.
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.translation() = Eigen::Vector3d(0, 0, 0.1);
  const RobotModel with_tool = m.with_tool(tool);
  RobotData dt(with_tool);
  ASSERT_TRUE(dt.compute_forward_kinematics(random_q(m, rng)));
  const seaic::LinkFrame tcp = with_tool.link_frame("tcp");
  Eigen::Matrix4d H;
  ASSERT_TRUE(dt.frame_pose(tcp.segment, tcp.in_segment, H));
  EXPECT_LT((H - dt.tip_pose).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_THROW((void)m.link_frame("tcp"), seaic::InvalidParameter) << "no tool, no tcp segment";
}
