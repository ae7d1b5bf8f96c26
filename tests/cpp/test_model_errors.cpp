// Every bad robot description is rejected at load time with a message that names what is wrong.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "seaic/errors.hpp"
#include "seaic/robot_model.hpp"

using seaic::ModelError;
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
// Expects loading `xml` to throw ModelError whose message contains every one of `needles`.
void expect_model_error(const std::string& xml, std::initializer_list<const char*> needles,
                        const char* base = "lwr_base_link", const char* tip = "lwr_7_link") {
  try {
    RobotModel::from_urdf_string(xml, base, tip);
    ADD_FAILURE() << "no exception; expected one naming " << *needles.begin();
  } catch (const ModelError& e) {
    for (const char* n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(ModelErrors, MissingFile) {
  try {
    RobotModel::from_urdf_file("/nonexistent/robot.urdf", "a", "b");
    FAIL();
  } catch (const seaic::FileNotFoundError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
}

TEST(ModelErrors, MalformedXml) { expect_model_error("<robot name='x'><link name='a'></robot", {"not a valid URDF"}); }

TEST(ModelErrors, UnknownBaseAndTipLinks) {
  expect_model_error(lwr4_xml(), {"unknown base link 'nope'", "lwr_3_link"}, "nope", "lwr_7_link");
  expect_model_error(lwr4_xml(), {"unknown tip link 'tool0'"}, "lwr_base_link", "tool0");
}

TEST(ModelErrors, TipNotBelowBase) {
  expect_model_error(lwr4_xml(), {"'lwr_2_link' is not below base link 'lwr_5_link'"}, "lwr_5_link", "lwr_2_link");
  expect_model_error(lwr4_xml(), {"is the base link"}, "lwr_3_link", "lwr_3_link");
}

TEST(ModelErrors, UnsupportedJointTypes) {
  const std::string xml = lwr4_xml();
  const std::string rev = "<joint name=\"lwr_e1_joint\" type=\"revolute\">";
  expect_model_error(replace_once(xml, rev, "<joint name=\"lwr_e1_joint\" type=\"floating\">"), {"lwr_e1_joint", "floating"});
  expect_model_error(replace_once(xml, rev, "<joint name=\"lwr_e1_joint\" type=\"planar\">"), {"lwr_e1_joint", "planar"});
}

TEST(ModelErrors, LinkWithoutInertial) {
  std::string xml = lwr4_xml();
  const auto start = xml.find("<inertial>", xml.find("<link name=\"lwr_4_link\">"));
  const auto end = xml.find("</inertial>", start) + std::string("</inertial>").size();
  xml.erase(start, end - start);
  expect_model_error(xml, {"lwr_4_link", "no <inertial>"});
}

TEST(ModelErrors, NonPositiveMass) {
  expect_model_error(replace_once(lwr4_xml(), "<mass value=\"1.6006\"/>", "<mass value=\"0\"/>"), {"lwr_5_link", "mass"});
  expect_model_error(replace_once(lwr4_xml(), "<mass value=\"1.6006\"/>", "<mass value=\"-2\"/>"), {"lwr_5_link", "mass"});
}

TEST(ModelErrors, InertiaNotPositiveDefinite) {
  expect_model_error(replace_once(lwr4_xml(), "ixx=\"0.0088081\"", "ixx=\"-0.0088081\""),
                     {"lwr_5_link", "not positive definite"});
}

TEST(ModelErrors, InertiaBreaksTriangleInequality) {
  // Adding rotor inertia about the joint axis alone (what PyBullet silently zeroes, simulation.md).
  expect_model_error(replace_once(lwr4_xml(), "izz=\"0.0035971\"", "izz=\"0.39\""),
                     {"lwr_5_link", "triangle inequality"});
}

TEST(ModelErrors, NonFiniteValues) {
  // urdfdom itself reads "nan" as 0 for some attributes; seaic's pre-scan names the element.
  expect_model_error(replace_once(lwr4_xml(), "<mass value=\"1.6006\"/>", "<mass value=\"nan\"/>"),
                     {"link 'lwr_5_link'", "value=\"nan\"", "not finite"});
  expect_model_error(replace_once(lwr4_xml(), "<origin xyz=\"0 0 0.19\" rpy=\"0 0 0\"/>",
                                  "<origin xyz=\"0 0 inf\" rpy=\"0 0 0\"/>"),
                     {"joint 'lwr_a5_joint'", "xyz=\"0 0 inf\"", "not finite"});
  expect_model_error(replace_once(lwr4_xml(), "ixz=\"0\" iyy=\"0.0081352\"", "ixz=\"-Inf\" iyy=\"0.0081352\""),
                     {"link 'lwr_5_link'", "ixz=\"-Inf\""});
}

TEST(ModelErrors, LowerLimitAboveUpper) {
  expect_model_error(replace_once(lwr4_xml(), "lower=\"-2.0944\" upper=\"2.0944\"", "lower=\"1\" upper=\"-1\""),
                     {"lwr_a2_joint", "lower limit 1 > upper limit -1"});
}

TEST(ModelErrors, BadGravity) {
  EXPECT_THROW(RobotModel::from_urdf_string(lwr4_xml(), "lwr_base_link", "lwr_7_link", Eigen::Vector3d(0, NAN, 0)),
               seaic::InvalidParameter);
}
