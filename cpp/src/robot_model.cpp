#include "seaic/robot_model.hpp"

#include <console_bridge/console.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <kdl/chain.hpp>
#include <mutex>
#include <regex>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

#include "seaic/errors.hpp"

namespace seaic {

struct RobotModel::Impl {
  std::shared_ptr<const KDL::Chain> chain;
  int dof = 0;
  std::vector<std::string> joint_names;
  Eigen::VectorXd lower, upper, velocity, effort, armature;
  std::string base_link, tip_link, urdf_xml;
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
};

namespace {

// Collects what urdfdom reports through console_bridge while one document is parsed, so that the
// exception can say what was wrong instead of leaving it on stderr.
class CapturingOutput : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;
};

std::mutex& parser_mutex() {
  static std::mutex m;  // console_bridge's output handler is process-global
  return m;
}

bool finite(double x) { return std::isfinite(x); }
bool finite(const urdf::Vector3& v) { return finite(v.x) && finite(v.y) && finite(v.z); }
bool finite(const urdf::Pose& p) {
  return finite(p.position) && finite(p.rotation.x) && finite(p.rotation.y) && finite(p.rotation.z) &&
         finite(p.rotation.w);
}

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

std::string link_list(const urdf::ModelInterface& model) {
  std::string s;
  for (const auto& kv : model.links_) {
    if (!s.empty()) s += ", ";
    s += kv.first;
  }
  return s;
}

// Validates a link's inertial and converts it to a KDL inertia expressed in the link frame.
KDL::RigidBodyInertia to_kdl_inertia(const urdf::Link& link, const std::string& source) {
  const std::string where = source + ": link '" + link.name + "'";
  if (!link.inertial) throw ModelError(where + " has no <inertial>; every link below the base needs mass and inertia");
  const urdf::Inertial& in = *link.inertial;
  if (!finite(in.mass) || !finite(in.origin) || !finite(in.ixx) || !finite(in.iyy) || !finite(in.izz) ||
      !finite(in.ixy) || !finite(in.ixz) || !finite(in.iyz))
    throw ModelError(where + ": <inertial> contains a value that is not finite (NaN or Inf)");
  if (!(in.mass > 0.0)) {
    std::ostringstream os;
    os << where << ": mass " << in.mass << " kg must be > 0";
    throw ModelError(os.str());
  }
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  const Eigen::Vector3d d = eig.eigenvalues();  // ascending
  const double tol = 1e-12 * std::max(1.0, d.cwiseAbs().maxCoeff());
  if (!(d(0) > 0.0)) {
    std::ostringstream os;
    os << where << ": inertia tensor is not positive definite (principal moments " << d.transpose() << " kg m^2)";
    throw ModelError(os.str());
  }
  if (d(0) + d(1) < d(2) - tol) {
    std::ostringstream os;
    os << where << ": inertia tensor breaks the triangle inequality (principal moments " << d.transpose()
       << " kg m^2: " << d(0) << " + " << d(1) << " < " << d(2) << ")";
    throw ModelError(os.str());
  }
  // The URDF tensor is about the CoM, in the frame of <inertial><origin>; KDL wants it in the link frame.
  const KDL::Frame origin = to_kdl(in.origin);
  const KDL::RotationalInertia Ic(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz);
  return origin * KDL::RigidBodyInertia(in.mass, KDL::Vector::Zero(), Ic);
}

// urdfdom reads some non-finite numbers as 0 without a word (a mass of "nan" becomes 0 kg), so the
// document is scanned first: any numeric attribute spelling NaN or Inf is reported with the element
// (link or joint) it belongs to.
void reject_non_finite_attributes(const std::string& xml, const std::string& source) {
  static const std::regex attribute(
      R"re(\b(xyz|rpy|value|ixx|ixy|ixz|iyy|iyz|izz|lower|upper|effort|velocity)\s*=\s*["']([^"']*)["'])re");
  static const std::regex non_finite(R"re((^|[\s,+-])(nan|inf|infinity)($|[\s,]))re", std::regex::icase);
  static const std::regex owner(R"re(<(link|joint)\s+name\s*=\s*["']([^"']*)["'])re");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), attribute); it != std::sregex_iterator(); ++it) {
    const std::string value = (*it)[2].str();
    if (!std::regex_search(value, non_finite)) continue;
    std::string where;
    const std::string before = xml.substr(0, static_cast<std::size_t>(it->position()));
    for (auto o = std::sregex_iterator(before.begin(), before.end(), owner); o != std::sregex_iterator(); ++o)
      where = " in " + (*o)[1].str() + " '" + (*o)[2].str() + "'";
    throw ModelError(source + where + ": attribute " + (*it)[1].str() + "=\"" + value + "\" is not finite (NaN or Inf)");
  }
}

}  // namespace

RobotModel RobotModel::from_urdf_file(const std::string& path, const std::string& base_link,
                                      const std::string& tip_link, const Eigen::Vector3d& gravity) {
  if (path.find('\0') != std::string::npos) throw InvalidParameter("path", "contains a NUL character");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileNotFoundError("'" + path + "' is a directory, not a URDF file");
  std::ifstream file(path, std::ios::in | std::ios::binary);
  if (!file) throw FileNotFoundError("URDF file not found or not readable: '" + path + "'");
  std::ostringstream content;
  content << file.rdbuf();
  if (file.bad()) throw FileNotFoundError("could not read URDF file '" + path + "'");
  return build(content.str(), "URDF file '" + path + "'", base_link, tip_link, gravity);
}

RobotModel RobotModel::from_urdf_string(const std::string& xml, const std::string& base_link,
                                        const std::string& tip_link, const Eigen::Vector3d& gravity) {
  return build(xml, "URDF string", base_link, tip_link, gravity);
}

RobotModel RobotModel::build(const std::string& xml, const std::string& source, const std::string& base_link,
                             const std::string& tip_link, const Eigen::Vector3d& gravity) {
  if (!gravity.allFinite()) throw InvalidParameter("gravity", "must be finite");

  reject_non_finite_attributes(xml, source);
  urdf::ModelInterfaceSharedPtr urdf_model;
  std::string parser_messages;
  {
    std::lock_guard<std::mutex> lock(parser_mutex());
    CapturingOutput capture;
    console_bridge::useOutputHandler(&capture);
    try {
      urdf_model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      capture.messages += (capture.messages.empty() ? "" : "; ") + std::string(e.what());
      urdf_model.reset();
    }
    console_bridge::restorePreviousOutputHandler();
    parser_messages = capture.messages;
  }
  if (!urdf_model)
    throw ModelError(source + " is not a valid URDF document" +
                     (parser_messages.empty() ? std::string() : " (" + parser_messages + ")"));

  auto base = urdf_model->getLink(base_link);
  if (!base) throw ModelError(source + ": unknown base link '" + base_link + "'; links are: " + link_list(*urdf_model));
  auto tip = urdf_model->getLink(tip_link);
  if (!tip) throw ModelError(source + ": unknown tip link '" + tip_link + "'; links are: " + link_list(*urdf_model));
  if (base_link == tip_link) throw ModelError(source + ": tip link '" + tip_link + "' is the base link; the chain is empty");

  // Walk from the tip up to the base; the chain is that path, reversed.
  std::vector<urdf::LinkConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = tip; l && l->name != base_link; l = l->getParent()) path.push_back(l);
  if (path.empty() || !path.back()->getParent() || path.back()->getParent()->name != base_link)
    throw ModelError(source + ": tip link '" + tip_link + "' is not below base link '" + base_link + "'");

  auto chain = std::make_shared<KDL::Chain>();
  auto model = std::make_shared<RobotModel::Impl>();
  std::vector<double> lower, upper, velocity, effort;
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    const urdf::Link& link = **it;
    const urdf::Joint& joint = *link.parent_joint;
    const std::string jwhere = source + ": joint '" + joint.name + "'";
    if (!finite(joint.parent_to_joint_origin_transform))
      throw ModelError(jwhere + ": <origin> is not finite (NaN or Inf)");
    const KDL::Frame origin = to_kdl(joint.parent_to_joint_origin_transform);
    KDL::Joint::JointType kdl_type = KDL::Joint::Fixed;
    bool movable = true;
    switch (joint.type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS: kdl_type = KDL::Joint::RotAxis; break;
      case urdf::Joint::PRISMATIC: kdl_type = KDL::Joint::TransAxis; break;
      case urdf::Joint::FIXED: movable = false; break;
      case urdf::Joint::FLOATING:
        throw ModelError(jwhere + " is of type 'floating', which seaic cannot model (revolute, continuous, prismatic, fixed)");
      case urdf::Joint::PLANAR:
        throw ModelError(jwhere + " is of type 'planar', which seaic cannot model (revolute, continuous, prismatic, fixed)");
      default:
        throw ModelError(jwhere + " has an unknown type, which seaic cannot model (revolute, continuous, prismatic, fixed)");
    }
    KDL::Joint kdl_joint(joint.name, KDL::Joint::Fixed);
    if (movable) {
      if (!finite(joint.axis)) throw ModelError(jwhere + ": <axis> is not finite (NaN or Inf)");
      KDL::Vector axis(joint.axis.x, joint.axis.y, joint.axis.z);
      const double norm = axis.Norm();
      if (!(norm > 1e-9)) throw ModelError(jwhere + ": <axis> is the zero vector");
      axis = axis / norm;
      kdl_joint = KDL::Joint(joint.name, origin.p, origin.M * axis, kdl_type);

      double lo = -INFINITY, hi = INFINITY, vel = 0.0, eff = 0.0;
      if (joint.limits) {
        vel = joint.limits->velocity;
        eff = joint.limits->effort;
        if (joint.type != urdf::Joint::CONTINUOUS) {
          lo = joint.limits->lower;
          hi = joint.limits->upper;
        }
      } else if (joint.type != urdf::Joint::CONTINUOUS) {
        throw ModelError(jwhere + " has no <limit>; revolute and prismatic joints need one");
      }
      if (std::isnan(lo) || std::isnan(hi) || !finite(vel) || !finite(eff))
        throw ModelError(jwhere + ": <limit> contains a value that is not finite (NaN or Inf)");
      if (lo > hi) {
        std::ostringstream os;
        os << jwhere << ": lower limit " << lo << " > upper limit " << hi;
        throw ModelError(os.str());
      }
      if (vel < 0 || eff < 0) throw ModelError(jwhere + ": velocity and effort limits must be >= 0");
      model->joint_names.push_back(joint.name);
      lower.push_back(lo);
      upper.push_back(hi);
      velocity.push_back(vel);
      effort.push_back(eff);
    }
    chain->addSegment(KDL::Segment(link.name, kdl_joint, origin, to_kdl_inertia(link, source)));
  }

  model->chain = std::move(chain);
  model->dof = static_cast<int>(model->joint_names.size());
  if (model->dof == 0) throw ModelError(source + ": no movable joint between '" + base_link + "' and '" + tip_link + "'");
  auto to_vec = [](const std::vector<double>& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size()).eval(); };
  model->lower = to_vec(lower);
  model->upper = to_vec(upper);
  model->velocity = to_vec(velocity);
  model->effort = to_vec(effort);
  model->armature = Eigen::VectorXd::Zero(model->dof);
  model->base_link = base_link;
  model->tip_link = tip_link;
  model->gravity = gravity;
  model->urdf_xml = xml;
  return RobotModel(std::move(model));
}

RobotModel RobotModel::with_armature(const Eigen::VectorXd& armature) const {
  if (armature.size() != dof()) {
    std::ostringstream os;
    os << "expected " << dof() << " values (one per joint), got " << armature.size();
    throw InvalidParameter("armature", os.str());
  }
  if (!armature.allFinite() || (armature.array() < 0.0).any())
    throw InvalidParameter("armature", "every value must be finite and >= 0 kg m^2");
  auto impl = std::make_shared<Impl>(*impl_);
  impl->armature = armature;
  return RobotModel(std::move(impl));
}

int RobotModel::dof() const noexcept { return impl_->dof; }
const std::vector<std::string>& RobotModel::joint_names() const noexcept { return impl_->joint_names; }
const Eigen::VectorXd& RobotModel::lower_limits() const noexcept { return impl_->lower; }
const Eigen::VectorXd& RobotModel::upper_limits() const noexcept { return impl_->upper; }
const Eigen::VectorXd& RobotModel::velocity_limits() const noexcept { return impl_->velocity; }
const Eigen::VectorXd& RobotModel::effort_limits() const noexcept { return impl_->effort; }
const Eigen::VectorXd& RobotModel::armature() const noexcept { return impl_->armature; }
const std::string& RobotModel::base_link() const noexcept { return impl_->base_link; }
const std::string& RobotModel::tip_link() const noexcept { return impl_->tip_link; }
const Eigen::Vector3d& RobotModel::gravity() const noexcept { return impl_->gravity; }
const std::string& RobotModel::urdf_xml() const noexcept { return impl_->urdf_xml; }
const KDL::Chain& RobotModel::chain() const noexcept { return *impl_->chain; }
std::shared_ptr<const KDL::Chain> RobotModel::shared_chain() const noexcept { return impl_->chain; }

}  // namespace seaic
