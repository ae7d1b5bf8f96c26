// ISO/TS 15066 body regions, the limits derived from them, and the reflected mass (closed forms).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "seaic/model/algorithms.hpp"
#include "seaic/safety/iso15066.hpp"
#include "test_util.hpp"

namespace iso = seaic::iso15066;
using seaic::InvalidParameter;

TEST(Iso15066, TheTableHoldsAnnexAsFigures) {
  const auto names = iso::body_regions();
  ASSERT_EQ(names.size(), 12u);
  EXPECT_EQ(names.front(), "skull");
  EXPECT_EQ(names.back(), "lower_leg");
  const iso::BodyRegion& chest = iso::region("chest");
  EXPECT_EQ(chest.F_qs, 140.0);
  EXPECT_EQ(chest.k, 25.0);
  EXPECT_EQ(chest.m_H, 40.0);
  EXPECT_EQ(chest.p_qs, 120.0);
  const iso::BodyRegion& hand = iso::region("hand");
  EXPECT_EQ(hand.F_qs, 140.0);
  EXPECT_EQ(hand.k, 75.0);
  EXPECT_EQ(hand.m_H, 0.6);
  // E = F^2 / (2k): the chest's transient limit 280^2 / (2 * 25000) = 1.568 J; the hand's quasi-static 0.1307 J.
  EXPECT_NEAR(iso::transferred_energy_limit(chest, iso::ContactType::transient), 1.568, 1e-12);
  EXPECT_NEAR(iso::transferred_energy_limit(hand, iso::ContactType::quasi_static), 140.0 * 140.0 / 150000.0, 1e-15);
  // Transient contact with the skull and the face is not permitted: their transient force is the quasi-static one.
  EXPECT_EQ(iso::permissible_force(iso::region("face"), iso::ContactType::transient), 65.0);
  EXPECT_EQ(iso::permissible_force(chest, iso::ContactType::transient), 280.0);
  try {
    iso::region("elbow");
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.parameter(), "region");
    EXPECT_NE(std::string(e.what()).find("unknown body region 'elbow'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("upper_arm"), std::string::npos) << e.what();
  }
}

TEST(Iso15066, AUsersOwnTableReplacesTheDefault) {
  const std::vector<iso::BodyRegion> mine = {iso::BodyRegion::make("palm", 150, 120, 60, 0.7)};
  EXPECT_EQ(iso::body_regions(mine), std::vector<std::string>{"palm"});
  EXPECT_EQ(iso::region("palm", mine).k, 60.0);
  EXPECT_THROW(iso::region("chest", mine), InvalidParameter);
  EXPECT_THROW(iso::BodyRegion::make("Palm", 150, 120, 60, 0.7), InvalidParameter);  // not snake_case
  EXPECT_THROW(iso::BodyRegion::make(std::string(40, 'a'), 150, 120, 60, 0.7), InvalidParameter);
  for (double bad : {0.0, -1.0, std::nan("")}) {
    EXPECT_THROW(iso::BodyRegion::make("palm", bad, 120, 60, 0.7), InvalidParameter);
    EXPECT_THROW(iso::BodyRegion::make("palm", 150, 120, bad, 0.7), InvalidParameter);
  }
  EXPECT_THROW(iso::BodyRegion::make("palm", 150, 120, 60, 0.7, 0.5), InvalidParameter);
}

TEST(Iso15066, SpeedAndLimitsFollowTheTwoBodyModel) {
  const iso::BodyRegion& chest = iso::region("chest");
  const double m_R = 10.0, mu = 1.0 / (1.0 / 40.0 + 1.0 / m_R);
  EXPECT_NEAR(iso::reduced_mass(chest, m_R), mu, 1e-14);
  const double v = iso::max_relative_speed(chest, m_R);
  EXPECT_NEAR(v, 280.0 / std::sqrt(mu * 25000.0), 1e-12);
  EXPECT_NEAR(iso::contact_force(chest, 0.5 * mu * v * v), 280.0, 1e-9);  // that speed gives exactly F_t
  EXPECT_THROW(iso::max_relative_speed(chest, 0.0), InvalidParameter);

  const Eigen::Matrix3d K_t = Eigen::Vector3d(1000, 800, 500).asDiagonal();
  const iso::Limits l = iso::limits_for(chest, m_R, K_t, 0.5);
  EXPECT_NEAR(l.transient_energy_limit, 1.568, 1e-12);
  EXPECT_NEAR(l.clamping_energy_limit, 140.0 * 140.0 / 2000.0, 1e-12);
  EXPECT_NEAR(l.E_max, 0.5 * 1.568, 1e-12);
  EXPECT_NEAR(l.clamping_force_bound, std::sqrt(2.0 * 1000.0 * l.E_max), 1e-12);
  EXPECT_LE(l.clamping_force_bound, chest.F_qs);
  EXPECT_NEAR(l.P_max, 140.0 * std::sqrt(2.0 * l.E_max / m_R), 1e-12);
  EXPECT_NE(l.report.find("'chest'"), std::string::npos);
  EXPECT_NE(l.report.find("E_max = 0.5 x min(...) = 0.784 J"), std::string::npos) << l.report;
  // A stiff spring makes clamping the binding case; a contact area bounds the forces by the pressure.
  const iso::Limits stiff = iso::limits_for(chest, m_R, 20000.0 * Eigen::Matrix3d::Identity(), 1.0);
  EXPECT_NEAR(stiff.E_max, 140.0 * 140.0 / 40000.0, 1e-12);
  EXPECT_NEAR(stiff.clamping_force_bound, 140.0, 1e-9);
  const iso::Limits small = iso::limits_for(chest, m_R, K_t, 1.0, 0.5);  // 0.5 cm^2: p A = 60 N < F_qs
  EXPECT_EQ(small.permissible_quasi_static_force, 60.0);
  EXPECT_EQ(small.permissible_transient_force, 120.0);
  EXPECT_THROW(iso::limits_for(chest, m_R, K_t, 1.5), InvalidParameter);
  EXPECT_THROW(iso::limits_for(chest, m_R, Eigen::Matrix3d::Zero(), 0.5), InvalidParameter);
  EXPECT_THROW(iso::limits_for(iso::BodyRegion{}, m_R, K_t, 0.5), InvalidParameter);
}

TEST(Iso15066, ReflectedMassOfAPointMassOnAPrismaticJointIsThatMass) {
  const std::string xml =
      "<robot name=\"slider\"><link name=\"base\"/><link name=\"cart\"><inertial><mass value=\"3.5\"/>"
      "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>"
      "<joint name=\"slide\" type=\"prismatic\"><parent link=\"base\"/><child link=\"cart\"/><axis xyz=\"1 0 0\"/>"
      "<limit lower=\"-1\" upper=\"1\" effort=\"100\" velocity=\"1\"/></joint></robot>";
  const seaic::RobotModel m = seaic::RobotModel::from_urdf_string(xml, "base", "cart");
  seaic::RobotData d(m);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(1, 0.3);
  EXPECT_NEAR(seaic::reflected_mass(m, d, q, Eigen::Vector3d::UnitX()), 3.5, 1e-12);
  EXPECT_NEAR(seaic::reflected_mass(m, d, q, Eigen::Vector3d(-2, 0, 0)), 3.5, 1e-12);  // normalised
  // Along a diagonal only cos(45°) of the motion counts: m / cos² = 7 kg; across the rail it cannot move: 0.
  EXPECT_NEAR(seaic::reflected_mass(m, d, q, Eigen::Vector3d(1, 1, 0)), 7.0, 1e-12);
  EXPECT_EQ(seaic::reflected_mass(m, d, q, Eigen::Vector3d::UnitY()), 0.0);
  EXPECT_THROW(seaic::reflected_mass(m, d, q, Eigen::Vector3d::Zero()), InvalidParameter);
  EXPECT_THROW(seaic::reflected_mass(m, d, q, Eigen::Vector3d(NAN, 0, 0)), InvalidParameter);
}

TEST(Iso15066, ReflectedMassMatchesTheOperationalSpaceInertia) {
  // Against Λ_v = (J_v M⁻¹ J_vᵀ)⁻¹ by a full inverse (another algorithm): m_u = 1 / (uᵀ Λ_v⁻¹ u), and along
  // Λ_v's eigenvectors m_u is its eigenvalue.
  const seaic::RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  seaic::RobotData d(m);
  std::mt19937 rng(15066);
  std::normal_distribution<double> g;
  double worst = 0.0;
  for (int i = 0; i < 100; ++i) {
    const Eigen::VectorXd q = seaic_test::random_q(m, rng);
    const Eigen::Vector3d u = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double ours = seaic::reflected_mass(m, d, q, u);
    const Eigen::MatrixXd M = seaic::mass_matrix(m, d, q);
    const Eigen::MatrixXd Jv = seaic::jacobian(m, d, q).topRows<3>();
    const Eigen::Matrix3d inverse_lambda = Jv * M.inverse() * Jv.transpose();
    const double independent = 1.0 / u.dot(inverse_lambda * u);
    worst = std::max(worst, std::abs(ours - independent) / independent);
  }
  EXPECT_LT(worst, 1e-9);
  std::cout << "[iso15066] reflected mass against (J_v M^-1 J_v^T)^-1 at 100 configurations: " << worst
            << " relative\n";
}
