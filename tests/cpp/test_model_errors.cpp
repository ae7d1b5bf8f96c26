// Loading URDFs as users have them: every bad description is rejected at load time with one message that names
// every problem (element, attribute, text); what is not part of the chain or the tree below the tip is ignored;
// massless links are fine while M(q) stays positive definite; the tree below the tip is lumped into the tip.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <fstream>
#include <kdl/chain.hpp>
#include <random>
#include <sstream>

#include "seaic/errors.hpp"
#include "seaic/model/algorithms.hpp"
#include "seaic/model/kdl_dynamics.hpp"
#include "seaic/model/robot_data.hpp"
#include "seaic/model/robot_model.hpp"
#include "test_util.hpp"

using seaic::LoadOptions;
using seaic::ModelError;
using seaic::RobotData;
using seaic::RobotModel;

namespace {
std::string lwr4_xml() {
  std::ifstream f(SEAIC_LWR4_URDF);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << "test fixture: '" << from << "' not in the URDF";
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}
std::string before_end(const std::string& xml, const std::string& extra) {
  return replace_once(xml, "</robot>", extra + "</robot>");
}
// Expects loading `xml` to throw ModelError whose message contains every one of `needles`.
std::string expect_model_error(const std::string& xml, std::initializer_list<const char*> needles,
                               const char* base = "lwr_base_link", const char* tip = "lwr_7_link",
                               const LoadOptions& options = LoadOptions()) {
  try {
    RobotModel::from_urdf_string(xml, base, tip, options);
    ADD_FAILURE() << "no exception; expected one naming " << *needles.begin();
  } catch (const ModelError& e) {
    for (const char* n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ModelErrors, MissingFileAndDirectoryAndNul) {
  EXPECT_THROW(RobotModel::from_urdf_file("/nonexistent/robot.urdf", "a", "b"), seaic::FileNotFoundError);
  try {
    RobotModel::from_urdf_file("/tmp", "a", "b");
    FAIL();
  } catch (const seaic::FileNotFoundError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RobotModel::from_urdf_file(std::string(SEAIC_LWR4_URDF) + std::string(1, '\0') + "x", "a", "b"),
               seaic::InvalidParameter);
}

TEST(ModelErrors, MalformedXml) {
  expect_model_error("<robot name='x'><link name='a'></robot", {"not well-formed XML", "line 1"});
  expect_model_error("<notrobot/>", {"root element is not <robot>"});
}

TEST(ModelErrors, UnknownBaseAndTipLinks) {
  expect_model_error(lwr4_xml(), {"unknown base link 'nope'", "lwr_3_link"}, "nope", "lwr_7_link");
  expect_model_error(lwr4_xml(), {"unknown tip link 'tool0'"}, "lwr_base_link", "tool0");
}

TEST(ModelErrors, TipNotBelowBase) {
  expect_model_error(lwr4_xml(), {"'lwr_2_link' is not below base link 'lwr_5_link'"}, "lwr_5_link", "lwr_2_link");
  expect_model_error(lwr4_xml(), {"is the base link"}, "lwr_3_link", "lwr_3_link");
}

TEST(ModelErrors, UnsupportedAndMimicJointsInTheChain) {
  const std::string xml = lwr4_xml();
  expect_model_error(
      replace_once(xml, "name=\"lwr_a4_joint\" type=\"revolute\"", "name=\"lwr_a4_joint\" type=\"floating\""),
      {"joint 'lwr_a4_joint' is of type 'floating'"});
  expect_model_error(
      replace_once(xml, "name=\"lwr_a4_joint\" type=\"revolute\"", "name=\"lwr_a4_joint\" type=\"planar\""),
      {"'planar'"});
  expect_model_error(
      replace_once(xml, "<child link=\"lwr_5_link\"/>", "<child link=\"lwr_5_link\"/><mimic joint=\"lwr_a3_joint\"/>"),
      {"joint 'lwr_a4_joint' mimics joint 'lwr_a3_joint'", "not supported"});
}

TEST(ModelErrors, NumbersAreCheckedAsWrittenAndEveryProblemIsNamed) {
  const std::string xml = lwr4_xml();
  struct Case {
    std::string from, to;
    std::vector<const char*> needles;
  };
  const std::vector<Case> cases = {
      {"<mass value=\"1.6006\"/>",
       "<mass value=\"nan\"/>",
       {"link 'lwr_5_link'", "<mass value=\"nan\">", "not a finite number"}},
      {"<mass value=\"1.6006\"/>", "<mass value=\"2kg\"/>", {"link 'lwr_5_link'", "\"2kg\""}},
      {"<mass value=\"1.6006\"/>", "<mass value=\"1,5\"/>", {"\"1,5\""}},
      {"<mass value=\"1.6006\"/>", "<mass value=\"1e400\"/>", {"\"1e400\""}},
      {"ixx=\"0.0088081\" ixy=\"0\"", "ixx=\"0.0088081\" ixy=\"abc\"", {"link 'lwr_5_link'", "<inertia ixy=\"abc\">"}},
      {"<origin xyz=\"0 0.020775 0.077705\" rpy=\"0 0 0\"/>",
       "<origin xyz=\"0 0 abc\" rpy=\"0 0 0\"/>",
       {"link 'lwr_5_link'", "<origin xyz=\"0 0 abc\">", "not 3 finite numbers"}},
      {"<origin xyz=\"0 0 0.19\" rpy=\"0 0 0\"/>",
       "<origin xyz=\"0 0 inf\" rpy=\"0 0 0\"/>",
       {"joint 'lwr_a5_joint'", "\"0 0 inf\""}},
      {"<axis xyz=\"0 -1 0\"/>\n    <limit lower=\"-2.0944\" upper=\"2.0944\" velocity=\"3.21141\" effort=\"38\"/>",
       "<axis xyz=\"0 -1\"/>\n    <limit lower=\"-2.0944\" upper=\"2.0944\" velocity=\"3.21141\" effort=\"38\"/>",
       {"joint 'lwr_a5_joint'", "<axis xyz=\"0 -1\">"}},
      {"effort=\"38\"", "effort=\"NaN\"", {"joint 'lwr_a5_joint'", "<limit effort=\"NaN\">"}},
      // Finite but no arm's geometry: named at load (it used to load, and M(q) then blamed q).
      {"<origin xyz=\"0 0 0.19\" rpy=\"0 0 0\"/>",
       "<origin xyz=\"0 0 1e300\" rpy=\"0 0 0\"/>",
       {"joint 'lwr_a5_joint'", "\"0 0 1e300\"", "beyond +-1000"}},
  };
  for (const Case& c : cases) {
    std::string bad = replace_once(xml, c.from, c.to);
    try {
      RobotModel::from_urdf_string(bad, "lwr_base_link", "lwr_7_link");
      ADD_FAILURE() << "accepted " << c.to;
    } catch (const ModelError& e) {
      for (const char* n : c.needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
    }
  }
  // Several problems: all of them, in one error.
  std::string bad = replace_once(xml, "<mass value=\"1.6006\"/>", "<mass value=\"nan\"/>");
  bad = replace_once(bad, "<mass value=\"2.30344\"/>", "<mass value=\"x\"/>");
  bad = replace_once(bad, "effort=\"38\"", "effort=\"-\"");
  expect_model_error(bad, {"3 problems", "link 'lwr_2_link'", "link 'lwr_5_link'", "joint 'lwr_a5_joint'"});
}

TEST(ModelErrors, WhatIsNotPartOfTheModelIsIgnored) {
  const std::string xml = lwr4_xml();
  // A comment, a branch off the fixed base (it never moves with the chain), a <gazebo> plugin and a <transmission> with
  // numbers that are not numbers.
  std::string extra = replace_once(xml, "<robot name=", "<!-- <origin xyz=\"nan\"/> --><robot name=");
  extra = before_end(
      extra,
      "<link name=\"camera\"><inertial><mass value=\"nan\"/><inertia ixx=\"abc\" ixy=\"0\" ixz=\"0\" "
      "iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>"
      "<joint name=\"camera_joint\" type=\"revolute\"><parent link=\"lwr_base_link\"/><child link=\"camera\"/>"
      "<origin xyz=\"inf 0 0\"/><axis xyz=\"0 0 1\"/></joint>"
      "<gazebo><plugin name=\"p\"><value value=\"inf\"/></plugin></gazebo>"
      "<transmission name=\"t\"><mechanicalReduction>abc</mechanicalReduction></transmission>");
  const RobotModel m = RobotModel::from_urdf_string(extra, "lwr_base_link", "lwr_7_link");
  EXPECT_EQ(m.dof(), 7);
  EXPECT_TRUE(m.lumped_links().empty());
  // A 10^6-character attribute is read without recursion or backtracking: here it is rejected by name.
  const std::string huge =
      replace_once(xml, "<mass value=\"1.6006\"/>", "<mass value=\"" + std::string(1000000, '1') + "x\"/>");
  expect_model_error(huge, {"link 'lwr_5_link'", "<mass value=\"1111"});
}

TEST(ModelErrors, ABranchCarriedByTheChainIsLumpedAndItsNumbersChecked) {
  const std::string xml = lwr4_xml();
  const std::string camera =
      "<link name=\"camera\"><inertial><origin xyz=\"0 0 0.05\"/><mass value=\"0.5\"/><inertia ixx=\"1e-4\" "
      "ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial></link>"
      "<joint name=\"camera_joint\" type=\"fixed\"><parent link=\"lwr_2_link\"/><child link=\"camera\"/>"
      "<origin xyz=\"0.1 0 0\"/></joint>";
  const RobotModel plain = RobotModel::from_urdf_string(xml, "lwr_base_link", "lwr_7_link");
  const RobotModel m = RobotModel::from_urdf_string(before_end(xml, camera), "lwr_base_link", "lwr_7_link");
  ASSERT_EQ(m.lumped_links().size(), 1u);
  EXPECT_EQ(m.lumped_links()[0], "camera");
  double added = -1.0;
  for (std::size_t i = 0; i < m.chain().segments.size(); ++i)
    if (m.chain().segments[i].getName() == "lwr_2_link")
      added = m.chain().segments[i].getInertia().getMass() - plain.chain().segments[i].getInertia().getMass();
  EXPECT_NEAR(added, 0.5, 1e-12);
  // The same branch with a number that is not a number is named, not lumped silently.
  expect_model_error(before_end(xml, replace_once(camera, "<mass value=\"0.5\"/>", "<mass value=\"nan\"/>")),
                     {"link 'camera'", "nan"});
}

TEST(ModelErrors, NonPhysicalInertiasAreAllNamedOrRepaired) {
  std::string xml = replace_once(lwr4_xml(), "ixx=\"0.0088081\"", "ixx=\"-0.0088081\"");  // link 5: not PSD
  xml = replace_once(xml, "izz=\"0.0042482\"", "izz=\"0.042482\"");  // link 4: breaks the triangle inequality
  expect_model_error(xml, {"2 problems", "link 'lwr_4_link'", "triangle inequality", "link 'lwr_5_link'",
                           "not positive semidefinite", "repair_inertia option"});
  LoadOptions o;
  o.repair_inertia = true;
  const RobotModel m = RobotModel::from_urdf_string(xml, "lwr_base_link", "lwr_7_link", o);
  ASSERT_EQ(m.repairs().size(), 2u);
  EXPECT_NE(m.repairs()[0].find("lwr_4_link"), std::string::npos) << m.repairs()[0];
  EXPECT_NE(m.repairs()[1].find("lwr_5_link"), std::string::npos) << m.repairs()[1];
  // Repaired tensors are physical: M(q) is SPD and every link's repaired moments obey the triangle inequality.
  for (const KDL::Segment& seg : m.chain().segments) {
    const KDL::RotationalInertia Io = seg.getInertia().getRotationalInertia();
    Eigen::Matrix3d I;
    for (int c = 0; c < 3; ++c) {
      KDL::Vector e = KDL::Vector::Zero();
      e(c) = 1.0;
      const KDL::Vector col = Io * e;
      I.col(c) << col.x(), col.y(), col.z();
    }
    const Eigen::Vector3d d = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    EXPECT_GE(d(0), -1e-12);
    EXPECT_GE(d(0) + d(1), d(2) - 1e-12);
  }
  expect_model_error(replace_once(lwr4_xml(), "<mass value=\"1.6006\"/>", "<mass value=\"-1\"/>"),
                     {"link 'lwr_5_link': mass -1 kg is negative"});
}

TEST(ModelErrors, MasslessLinksAreFineWhileTheMassMatrixIsPositiveDefinite) {
  const std::string xml = lwr4_xml();
  // lwr_4_link without <inertial>: joints 4-7 still move the links beyond it, M(q) stays SPD.
  const std::string no_inertial = replace_once(
      xml,
      "<inertial>\n      <origin xyz=\"0 0.032744 0.073659\" rpy=\"0 0 0\"/>\n      <mass value=\"2.30344\"/>\n      "
      "<inertia ixx=\"0.0142337\" ixy=\"0\" ixz=\"0\" iyy=\"0.0141316\" iyz=\"-0.0022806\" izz=\"0.0042482\"/>\n    "
      "</inertial>",
      "");
  EXPECT_EQ(RobotModel::from_urdf_string(no_inertial, "lwr_base_link", "lwr_7_link").dof(), 7);
  // The last link massless: joint 7 moves nothing, M(q) is singular: named.
  const std::string massless_tip = replace_once(xml, "<mass value=\"0.10869\"/>", "<mass value=\"0\"/>");
  const std::string last =
      replace_once(massless_tip, "ixx=\"4.179e-05\" ixy=\"0\" ixz=\"0\" iyy=\"4.179e-05\" iyz=\"0\" izz=\"7.008e-05\"",
                   "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"");
  expect_model_error(last, {"M(q) is not positive definite", "joint 'lwr_a6_joint'"});
  // ... unless the drive's armature gives the joint inertia.
  LoadOptions o;
  o.armature = seaic_test::lwr4_drive_inertia();
  EXPECT_EQ(RobotModel::from_urdf_string(last, "lwr_base_link", "lwr_7_link", o).dof(), 7);
}

TEST(ModelErrors, LimitsAndAxes) {
  const std::string xml = lwr4_xml();
  expect_model_error(replace_once(xml, "lower=\"-2.0944\" upper=\"2.0944\" velocity=\"3.21141\"",
                                  "lower=\"1\" upper=\"0.5\" velocity=\"3.21141\""),
                     {"joint 'lwr_a5_joint': lower limit 1 > upper limit 0.5"});
  expect_model_error(
      replace_once(xml, "<limit lower=\"-2.0944\" upper=\"2.0944\" velocity=\"3.21141\" effort=\"38\"/>", ""),
      {"joint 'lwr_a5_joint' has no <limit>"});
  expect_model_error(
      replace_once(xml, "<axis xyz=\"0 -1 0\"/>\n    <limit lower=\"-2.0944\" upper=\"2.0944\" velocity=\"3.21141\"",
                   "<axis xyz=\"0 0 0\"/>\n    <limit lower=\"-2.0944\" upper=\"2.0944\" velocity=\"3.21141\""),
      {"joint 'lwr_a5_joint'", "zero vector"});
}

TEST(ModelErrors, BadOptions) {
  LoadOptions o;
  o.gravity = Eigen::Vector3d(0, 0, NAN);
  EXPECT_THROW(RobotModel::from_urdf_string(lwr4_xml(), "lwr_base_link", "lwr_7_link", o), seaic::InvalidParameter);
  o = LoadOptions();
  o.tool.linear() *= 2.0;
  EXPECT_THROW(RobotModel::from_urdf_string(lwr4_xml(), "lwr_base_link", "lwr_7_link", o), seaic::InvalidParameter);
  o = LoadOptions();
  o.armature = Eigen::VectorXd::Ones(6);
  EXPECT_THROW(RobotModel::from_urdf_string(lwr4_xml(), "lwr_base_link", "lwr_7_link", o), seaic::InvalidParameter);
  o = LoadOptions();
  o.locked_joints["lwr_a3_joint"] = 0.1;  // in the chain, not below the tip
  EXPECT_THROW(RobotModel::from_urdf_string(lwr4_xml(), "lwr_base_link", "lwr_7_link", o), seaic::InvalidParameter);
}

// A hand below the flange (fixed), two fingers on prismatic joints (one mimicking the other), a massless TCP
// frame below the hand: with tip = the flange, all of it is lumped into the flange, the fingers locked.
std::string with_hand(const std::string& xml) {
  return before_end(
      xml,
      "<link name=\"hand\"><inertial><origin xyz=\"0 0.01 0.03\" rpy=\"0.1 0 0\"/><mass value=\"0.8\"/>"
      "<inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.0025\" iyz=\"0\" izz=\"0.0017\"/></inertial></link>"
      "<joint name=\"hand_joint\" type=\"fixed\"><parent link=\"lwr_7_link\"/><child link=\"hand\"/>"
      "<origin xyz=\"0 0 0.02\" rpy=\"0 0 -0.785\"/></joint>"
      "<link name=\"finger_a\"><inertial><mass value=\"0.05\"/><inertia ixx=\"2e-5\" ixy=\"0\" ixz=\"0\" iyy=\"2e-5\" "
      "iyz=\"0\" izz=\"1e-5\"/></inertial></link>"
      "<joint name=\"finger_a_joint\" type=\"prismatic\"><parent link=\"hand\"/><child link=\"finger_a\"/>"
      "<origin xyz=\"0 0 0.06\"/><axis xyz=\"0 1 0\"/><limit lower=\"0.01\" upper=\"0.04\" effort=\"20\" "
      "velocity=\"0.2\"/></joint>"
      "<link name=\"finger_b\"><inertial><mass value=\"0.05\"/><inertia ixx=\"2e-5\" ixy=\"0\" ixz=\"0\" iyy=\"2e-5\" "
      "iyz=\"0\" izz=\"1e-5\"/></inertial></link>"
      "<joint name=\"finger_b_joint\" type=\"prismatic\"><parent link=\"hand\"/><child link=\"finger_b\"/>"
      "<origin xyz=\"0 0 0.06\"/><axis xyz=\"0 -1 0\"/><limit lower=\"0\" upper=\"0.04\" effort=\"20\" "
      "velocity=\"0.2\"/>"
      "<mimic joint=\"finger_a_joint\"/></joint>"
      "<link name=\"tcp_frame\"/><joint name=\"tcp_joint\" type=\"fixed\"><parent link=\"hand\"/><child "
      "link=\"tcp_frame\"/>"
      "<origin xyz=\"0 0 0.1\"/></joint>");
}

TEST(ModelTree, TheTreeBelowTheTipIsLumpedWithItsJointsLocked) {
  const std::string xml = with_hand(lwr4_xml());
  LoadOptions o;
  o.locked_joints["finger_b_joint"] = 0.03;
  const RobotModel m = RobotModel::from_urdf_string(xml, "lwr_base_link", "lwr_7_link", o);
  EXPECT_EQ(m.dof(), 7);
  EXPECT_EQ(m.lumped_links(), (std::vector<std::string>{"hand", "finger_a", "finger_b", "tcp_frame"}));
  ASSERT_EQ(m.locked_joints().size(), 2u);
  EXPECT_EQ(m.locked_joints()[0].first, "finger_a_joint");
  EXPECT_EQ(m.locked_joints()[0].second, 0.01);  // 0 clamped into [0.01, 0.04]
  EXPECT_EQ(m.locked_joints()[1].second, 0.03);  // as given
  // The same robot with the hand and fingers written as one chain down to each finger, joints held: the lumped
  // model's M and G equal the full tree's with the fingers fixed at those positions.
  std::string fixed =
      replace_once(xml, "name=\"finger_a_joint\" type=\"prismatic\"", "name=\"finger_a_joint\" type=\"fixed\"");
  fixed = replace_once(fixed, "name=\"finger_b_joint\" type=\"prismatic\"", "name=\"finger_b_joint\" type=\"fixed\"");
  fixed = replace_once(fixed, "<origin xyz=\"0 0 0.06\"/><axis xyz=\"0 1 0\"/>",
                       "<origin xyz=\"0 0.01 0.06\"/><axis xyz=\"0 1 0\"/>");
  fixed = replace_once(fixed, "<origin xyz=\"0 0 0.06\"/><axis xyz=\"0 -1 0\"/>",
                       "<origin xyz=\"0 -0.03 0.06\"/><axis xyz=\"0 -1 0\"/>");
  const RobotModel reference = RobotModel::from_urdf_string(fixed, "lwr_base_link", "lwr_7_link");
  RobotData d(m), dr(reference);
  std::mt19937 rng(2);
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = seaic_test::random_q(m, rng);
    d.compute_all(q);
    dr.compute_all(q);
    EXPECT_LT((d.mass_matrix - dr.mass_matrix).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((d.gravity_torques - dr.gravity_torques).cwiseAbs().maxCoeff(), 1e-12);
  }
  // And the lumped tree is really there: M and G differ from the bare arm's.
  RobotData bare(seaic_test::lwr4());
  bare.compute_all(seaic_test::elbow_low());
  d.compute_all(seaic_test::elbow_low());
  EXPECT_GT((d.gravity_torques - bare.gravity_torques).norm(), 0.5);
}

TEST(ModelTree, AToolFrameMovesTheTipAndItsJacobian) {
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.translate(Eigen::Vector3d(0.01, -0.02, 0.15));
  tool.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  const RobotModel flange = seaic_test::lwr4(), tcp = flange.with_tool(tool);
  EXPECT_EQ(tcp.tool().matrix(), tool.matrix());
  RobotData df(flange), dt(tcp);
  std::mt19937 rng(5);
  for (int k = 0; k < 10; ++k) {
    const Eigen::VectorXd q = seaic_test::random_q(flange, rng);
    df.compute_all(q);
    dt.compute_all(q);
    EXPECT_LT((dt.tip_pose - df.tip_pose * tool.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    // The TCP's linear velocity: v_tcp = v_flange + ω × (p_tcp − p_flange).
    const Eigen::Vector3d r = dt.tip_pose.topRightCorner<3, 1>() - df.tip_pose.topRightCorner<3, 1>();
    for (int j = 0; j < 7; ++j) {
      const Eigen::Vector3d w = df.jacobian.col(j).tail<3>();
      EXPECT_LT((dt.jacobian.col(j).head<3>() - (df.jacobian.col(j).head<3>() + w.cross(r))).norm(), 1e-12);
    }
    EXPECT_LT((dt.mass_matrix - df.mass_matrix).cwiseAbs().maxCoeff(), 1e-12);  // a massless frame
  }
}
