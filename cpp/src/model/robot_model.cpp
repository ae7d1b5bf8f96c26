#include "seaic/model/robot_model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <kdl/chain.hpp>
#include <limits>
#include <sstream>

#include "model/urdf.hpp"
#include "seaic/errors.hpp"
#include "seaic/model/robot_data.hpp"

namespace seaic {

struct RobotModel::Impl {
  std::shared_ptr<const KDL::Chain> chain;
  int dof = 0;
  std::vector<std::string> joint_names;
  Eigen::VectorXd lower, upper, velocity, effort, armature;
  std::string base_link, tip_link, urdf_xml;
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  std::vector<std::string> lumped_links, repairs;
  std::vector<std::pair<std::string, double>> locked_joints;
  std::vector<std::pair<std::string, LinkFrame>> link_frames;  // the chain's links, then the lumped ones
  LoadOptions options;
};

namespace {
using detail::JointRecord;
using detail::Problems;
using detail::UrdfChain;

void check_options(const LoadOptions& o) {
  o.payload.validate();
  if (!o.gravity.allFinite()) throw InvalidParameter("gravity", "must be finite");
  const Eigen::Matrix4d T = o.tool.matrix();
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if (!T.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
      std::abs(R.determinant() - 1.0) > 1e-9)
    throw InvalidParameter("tool", "must be a finite rigid transform");
  if (!o.armature.allFinite() || (o.armature.array() < 0.0).any())
    throw InvalidParameter("armature", "every value must be finite and >= 0 kg m^2");
  for (const auto& kv : o.locked_joints)
    if (!std::isfinite(kv.second))
      throw InvalidParameter("locked_joints", "the position of '" + kv.first + "' is not finite");
}

// M(q) positive definite at q = 0 (clamped into the limits) and at a few configurations across the limits.
void check_mass_matrix(const RobotModel& model, Problems& problems) {
  RobotData data(model);
  const int n = model.dof();
  for (int trial = 0; trial < 9; ++trial) {
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) {
      const double lo = std::isfinite(model.lower_limits()(i)) ? model.lower_limits()(i) : -M_PI;
      const double hi = std::isfinite(model.upper_limits()(i)) ? model.upper_limits()(i) : M_PI;
      const double u = trial == 0 ? 0.5 : std::fmod(0.618033988749895 * (trial * n + i + 1), 1.0);
      q(i) = trial == 0 ? std::clamp(0.0, lo, hi) : lo + u * (hi - lo);
    }
    data.compute_all(q);
    if (Eigen::LLT<Eigen::MatrixXd>(data.mass_matrix).info() == Eigen::Success) continue;
    Eigen::Index worst = 0;
    data.mass_matrix.diagonal().minCoeff(&worst);
    std::ostringstream os;
    os << "M(q) is not positive definite at q = [" << q.transpose() << "]: joint '"
       << model.joint_names()[static_cast<std::size_t>(worst)]
       << "' moves (almost) no inertia: the links it carries are massless (give them mass, or armature)";
    problems.add(os.str());
    return;
  }
}

}  // namespace

// ================================================================ RobotModel
void Payload::validate() const {
  if (!std::isfinite(mass) || mass < 0.0) throw InvalidParameter("payload", "mass must be finite and >= 0 kg");
  if (!com.allFinite()) throw InvalidParameter("payload", "the centre of mass must be finite");
  if (!inertia.allFinite() ||
      (inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, inertia.cwiseAbs().maxCoeff()))
    throw InvalidParameter("payload", "the inertia must be finite and symmetric");
  const Eigen::Vector3d d = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
  const double tol = 1e-12 * std::max(1.0, d.cwiseAbs().maxCoeff());
  if (d(0) < -tol || d(0) + d(1) < d(2) - tol)
    throw InvalidParameter("payload", "the inertia is not physical (positive semidefinite, triangle inequality)");
}

RobotModel RobotModel::from_urdf_file(const std::string& path, const std::string& base_link,
                                      const std::string& tip_link, const LoadOptions& options) {
  if (path.find('\0') != std::string::npos) throw InvalidParameter("path", "contains a NUL character");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw FileNotFoundError("'" + path + "' is a directory, not a URDF file");
  std::ifstream file(path, std::ios::in | std::ios::binary);
  if (!file) throw FileNotFoundError("URDF file not found or not readable: '" + path + "'");
  std::ostringstream content;
  content << file.rdbuf();
  if (file.bad()) throw FileNotFoundError("could not read URDF file '" + path + "'");
  return load(content.str(), "URDF file '" + path + "'", base_link, tip_link, options);
}

RobotModel RobotModel::from_urdf_file(const std::string& path, const std::string& base_link,
                                      const std::string& tip_link, const Eigen::Vector3d& gravity) {
  LoadOptions o;
  o.gravity = gravity;
  return from_urdf_file(path, base_link, tip_link, o);
}

RobotModel RobotModel::from_urdf_string(const std::string& xml, const std::string& base_link,
                                        const std::string& tip_link, const LoadOptions& options) {
  return load(xml, "URDF string", base_link, tip_link, options);
}

RobotModel RobotModel::from_urdf_string(const std::string& xml, const std::string& base_link,
                                        const std::string& tip_link, const Eigen::Vector3d& gravity) {
  LoadOptions o;
  o.gravity = gravity;
  return from_urdf_string(xml, base_link, tip_link, o);
}

RobotModel RobotModel::load(const std::string& xml, const std::string& source, const std::string& base,
                            const std::string& tip, const LoadOptions& options) {
  check_options(options);
  Problems problems(source);
  UrdfChain built = detail::read_urdf_chain(xml, base, tip, options, problems);

  auto impl = std::make_shared<RobotModel::Impl>();
  impl->dof = static_cast<int>(built.joints.size());
  if (impl->dof == 0) {
    problems.add("no movable joint between '" + base + "' and '" + tip + "'");
    problems.raise();
  }
  const auto n = static_cast<Eigen::Index>(impl->dof);
  impl->lower.resize(n);
  impl->upper.resize(n);
  impl->velocity.resize(n);
  impl->effort.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const JointRecord& r = built.joints[static_cast<std::size_t>(i)];
    impl->joint_names.push_back(r.name);
    impl->lower(i) = r.lower;
    impl->upper(i) = r.upper;
    impl->velocity(i) = r.velocity;
    impl->effort(i) = r.effort;
  }
  if (options.armature.size() != 0 && options.armature.size() != n)
    throw InvalidParameter("armature", "expected " + std::to_string(n) + " values (one per joint), got " +
                                           std::to_string(options.armature.size()));
  impl->armature = options.armature.size() ? options.armature : Eigen::VectorXd::Zero(n);
  impl->chain = std::make_shared<const KDL::Chain>(std::move(built.chain));
  impl->base_link = base;
  impl->tip_link = tip;
  impl->gravity = options.gravity;
  impl->tool = options.tool;
  impl->urdf_xml = xml;
  impl->lumped_links = std::move(built.lumped);
  impl->locked_joints = std::move(built.locked);
  impl->repairs = std::move(built.repairs);
  impl->link_frames = std::move(built.frames);
  const int last_segment = static_cast<int>(impl->chain->getNrOfSegments()) - 1;
  if (!options.tool.isApprox(Eigen::Isometry3d::Identity(), 0.0))  // the tool has its own segment (build_chain)
    impl->link_frames.emplace_back("tcp", LinkFrame{last_segment, Eigen::Isometry3d::Identity()});
  impl->options = options;
  impl->options.armature = impl->armature;
  RobotModel model(std::move(impl));
  check_mass_matrix(model, problems);
  problems.raise_if_any();
  return model;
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
  impl->options.armature = armature;
  return RobotModel(std::move(impl));
}

RobotModel RobotModel::with_tool(const Eigen::Isometry3d& tool) const {
  LoadOptions o = impl_->options;
  o.tool = tool;
  return load(impl_->urdf_xml, "URDF of " + impl_->base_link + " -> " + impl_->tip_link, impl_->base_link,
              impl_->tip_link, o);
}

int RobotModel::dof() const noexcept {
  return impl_->dof;
}
const std::vector<std::string>& RobotModel::joint_names() const noexcept {
  return impl_->joint_names;
}
const Eigen::VectorXd& RobotModel::lower_limits() const noexcept {
  return impl_->lower;
}
const Eigen::VectorXd& RobotModel::upper_limits() const noexcept {
  return impl_->upper;
}
const Eigen::VectorXd& RobotModel::velocity_limits() const noexcept {
  return impl_->velocity;
}
const Eigen::VectorXd& RobotModel::effort_limits() const noexcept {
  return impl_->effort;
}
const Eigen::VectorXd& RobotModel::armature() const noexcept {
  return impl_->armature;
}
const std::string& RobotModel::base_link() const noexcept {
  return impl_->base_link;
}
const std::string& RobotModel::tip_link() const noexcept {
  return impl_->tip_link;
}
const Eigen::Vector3d& RobotModel::gravity() const noexcept {
  return impl_->gravity;
}
const Eigen::Isometry3d& RobotModel::tool() const noexcept {
  return impl_->tool;
}
LinkFrame RobotModel::link_frame(const std::string& link) const {
  for (const auto& named : impl_->link_frames)
    if (named.first == link) return named.second;
  std::string known;
  for (const auto& named : impl_->link_frames) known += (known.empty() ? "" : ", ") + named.first;
  if (link == impl_->base_link)
    throw InvalidParameter("link", "'" + link +
                                       "' is the base link: its frame does not move with the joints; links "
                                       "of the chain: " +
                                       known);
  throw InvalidParameter("link", "'" + link + "' is not a link of the chain " + impl_->base_link + " -> " +
                                     impl_->tip_link + " or lumped into one; links: " + known);
}

std::vector<std::string> RobotModel::frame_names() const {
  std::vector<std::string> out;
  out.reserve(impl_->link_frames.size());
  for (const auto& named : impl_->link_frames) out.push_back(named.first);
  return out;
}

const std::vector<std::string>& RobotModel::lumped_links() const noexcept {
  return impl_->lumped_links;
}
const std::vector<std::pair<std::string, double>>& RobotModel::locked_joints() const noexcept {
  return impl_->locked_joints;
}
const std::vector<std::string>& RobotModel::repairs() const noexcept {
  return impl_->repairs;
}
const LoadOptions& RobotModel::options() const noexcept {
  return impl_->options;
}
const std::string& RobotModel::urdf_xml() const noexcept {
  return impl_->urdf_xml;
}
const KDL::Chain& RobotModel::chain() const noexcept {
  return *impl_->chain;
}
std::shared_ptr<const KDL::Chain> RobotModel::shared_chain() const noexcept {
  return impl_->chain;
}

}  // namespace seaic
