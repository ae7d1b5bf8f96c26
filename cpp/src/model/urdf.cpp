#include "model/urdf.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

namespace seaic::detail {
namespace {

// ================================================================ numbers as written
// One number, fully parsed and finite. Locale-independent for the C locale (a decimal comma is an error).
bool parse_number(const std::string& text, std::size_t& pos, double& out) {
  while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
  if (pos >= text.size()) return false;
  const char* begin = text.c_str() + pos;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(begin, &end);
  if (end == begin || errno == ERANGE || !std::isfinite(out)) return false;
  pos += static_cast<std::size_t>(end - begin);
  return pos >= text.size() || std::isspace(static_cast<unsigned char>(text[pos]));
}

// `count` whitespace-separated numbers and nothing else.
bool parse_numbers(const std::string& text, int count, double* out) {
  std::size_t pos = 0;
  for (int i = 0; i < count; ++i)
    if (!parse_number(text, pos, out[i])) return false;
  while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
  return pos == text.size();
}

std::string quoted(const std::string& text) {
  const std::size_t limit = 40;
  return "\"" + (text.size() > limit ? text.substr(0, limit) + "..." : text) + "\"";
}

// The largest |x|, |y|, |z| of an <origin xyz>, m.
constexpr double max_origin_distance = 1e3;

// Checks an attribute of `el` (if present, or reports it missing when `required`).
void check_attribute(const TiXmlElement* el, const char* attribute, int count, const std::string& where,
                     Problems& problems, bool required = false,
                     double bound = std::numeric_limits<double>::infinity()) {
  const char* text = el->Attribute(attribute);
  if (!text) {
    if (required) problems.add(where + ": <" + el->ValueStr() + "> has no " + attribute + "=\"...\"");
    return;
  }
  double values[3];
  if (!parse_numbers(text, count, values))
    problems.add(where + ": <" + el->ValueStr() + " " + attribute + "=" + quoted(text) +
                 ">: " + (count == 1 ? "not a finite number" : "not " + std::to_string(count) + " finite numbers"));
  else
    for (int i = 0; i < count; ++i)
      if (!(std::abs(values[i]) <= bound)) {
        std::ostringstream os;
        os << where << ": <" << el->ValueStr() << " " << attribute << "=" << quoted(text) << ">: beyond +-" << bound
           << " (not an arm's geometry: m for xyz, rad for rpy)";
        problems.add(os.str());
        break;
      }
}

// ================================================================ the document as a tree
struct XmlJoint {
  const TiXmlElement* el;
  std::string name, type, parent, child;
};

struct XmlTree {
  std::string robot_name;
  std::map<std::string, const TiXmlElement*> links;
  std::vector<XmlJoint> joints;
  std::map<std::string, int> joint_of_child;         // child link -> the joint that holds it
  std::multimap<std::string, int> joints_of_parent;  // parent link -> its joints
};

std::string text_of(const TiXmlElement* el, const char* attribute) {
  const char* t = el ? el->Attribute(attribute) : nullptr;
  return t ? std::string(t) : std::string();
}

XmlTree read_tree(const TiXmlDocument& doc, Problems& problems) {
  const TiXmlElement* robot = doc.RootElement();
  if (!robot || robot->ValueStr() != "robot") {
    problems.add("the root element is not <robot>");
    problems.raise();
  }
  XmlTree t;
  t.robot_name = text_of(robot, "name");
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    const std::string name = text_of(e, "name");
    if (name.empty())
      problems.add("a <link> has no name");
    else if (!t.links.emplace(name, e).second)
      problems.add("link '" + name + "' is defined twice");
  }
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    XmlJoint j{e, text_of(e, "name"), text_of(e, "type"), text_of(e->FirstChildElement("parent"), "link"),
               text_of(e->FirstChildElement("child"), "link")};
    const int index = static_cast<int>(t.joints.size());
    if (j.name.empty()) problems.add("a <joint> has no name");
    if (!t.joint_of_child.emplace(j.child, index).second)
      problems.add("link '" + j.child + "' is the child of two joints");
    t.joints_of_parent.emplace(j.parent, index);
    t.joints.push_back(std::move(j));
  }
  problems.raise_if_any();
  return t;
}

std::string link_list(const XmlTree& t) {
  std::string s;
  for (const auto& kv : t.links) s += (s.empty() ? "" : ", ") + kv.first;
  return s;
}

// The base→tip path (joint indices, base first) and the branches carried by its moving links: the tree below the
// tip, and anything else hanging off a chain link (joint indices, parents first). Branches off the base (and above
// it) do not move with the arm and are not read.
struct Selection {
  std::vector<int> path, below;
};

Selection select(const XmlTree& t, const std::string& base, const std::string& tip, Problems& problems) {
  if (!t.links.count(base)) problems.add("unknown base link '" + base + "'; links are: " + link_list(t));
  if (!t.links.count(tip)) problems.add("unknown tip link '" + tip + "'; links are: " + link_list(t));
  problems.raise_if_any();
  if (base == tip) {
    problems.add("tip link '" + tip + "' is the base link; the chain is empty");
    problems.raise();
  }
  Selection s;
  std::set<std::string> seen;
  for (std::string link = tip; link != base;) {
    const auto it = t.joint_of_child.find(link);
    if (it == t.joint_of_child.end() || !seen.insert(link).second) {
      problems.add("tip link '" + tip + "' is not below base link '" + base + "'");
      problems.raise();
    }
    s.path.push_back(it->second);
    link = t.joints[it->second].parent;
  }
  std::reverse(s.path.begin(), s.path.end());
  std::set<int> on_path(s.path.begin(), s.path.end());
  std::vector<std::string> frontier;
  for (int j : s.path) frontier.push_back(t.joints[j].child);
  for (std::size_t head = 0; head < frontier.size(); ++head) {  // breadth first: parents before children
    const auto range = t.joints_of_parent.equal_range(frontier[head]);
    for (auto it = range.first; it != range.second; ++it) {
      if (on_path.count(it->second)) continue;
      if (!seen.insert(t.joints[it->second].child).second) continue;  // (a cycle: urdfdom reports it)
      s.below.push_back(it->second);
      frontier.push_back(t.joints[it->second].child);
    }
  }
  return s;
}

// ================================================================ checks of the selected elements
void check_origin(const TiXmlElement* parent, const std::string& where, Problems& problems) {
  if (const TiXmlElement* o = parent->FirstChildElement("origin")) {
    // An origin beyond 1 km of its parent is no arm's (1e300 m loaded, then M(q) failed and blamed q).
    check_attribute(o, "xyz", 3, where, problems, false, max_origin_distance);
    check_attribute(o, "rpy", 3, where, problems, false, 1e3);
  }
}

void check_link(const std::string& name, const TiXmlElement* link, Problems& problems) {
  const TiXmlElement* inertial = link->FirstChildElement("inertial");
  if (!inertial) return;  // massless: allowed (the check is M(q))
  const std::string where = "link '" + name + "'";
  check_origin(inertial, where, problems);
  if (const TiXmlElement* m = inertial->FirstChildElement("mass"))
    check_attribute(m, "value", 1, where, problems, true);
  else
    problems.add(where + ": <inertial> has no <mass>");
  if (const TiXmlElement* i = inertial->FirstChildElement("inertia")) {
    for (const char* a : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) check_attribute(i, a, 1, where, problems, true);
  } else {
    problems.add(where + ": <inertial> has no <inertia>");
  }
}

void check_joint(const XmlJoint& j, bool in_chain, Problems& problems) {
  const std::string where = "joint '" + j.name + "'";
  static const std::set<std::string> supported{"revolute", "continuous", "prismatic", "fixed"};
  if (!supported.count(j.type)) {
    problems.add(where + " is of type '" + j.type +
                 "', which seaic cannot model (revolute, continuous, prismatic, fixed)");
    return;
  }
  if (in_chain && j.el->FirstChildElement("mimic"))
    problems.add(where + " mimics joint '" + text_of(j.el->FirstChildElement("mimic"), "joint") +
                 "': dependent joints in the base-tip chain are not supported (a mimic joint below the tip is locked)");
  check_origin(j.el, where, problems);
  if (const TiXmlElement* a = j.el->FirstChildElement("axis")) check_attribute(a, "xyz", 3, where, problems);
  const TiXmlElement* limit = j.el->FirstChildElement("limit");
  if (limit) {
    for (const char* a : {"lower", "upper", "effort", "velocity"}) check_attribute(limit, a, 1, where, problems);
  } else if (in_chain && (j.type == "revolute" || j.type == "prismatic")) {
    problems.add(where + " has no <limit>; revolute and prismatic joints need one");
  }
  if (const TiXmlElement* m = j.el->FirstChildElement("mimic")) {
    check_attribute(m, "multiplier", 1, where, problems);
    check_attribute(m, "offset", 1, where, problems);
  }
  if (const TiXmlElement* d = j.el->FirstChildElement("dynamics")) {
    check_attribute(d, "damping", 1, where, problems);
    check_attribute(d, "friction", 1, where, problems);
  }
}

// The document urdfdom reads: the selected links (their inertial only; the base's not even that) and joints.
std::string pruned_document(const XmlTree& t, const Selection& s, const std::string& base) {
  TiXmlDocument doc;
  TiXmlElement robot("robot");
  robot.SetAttribute("name", t.robot_name.empty() ? "robot" : t.robot_name);
  auto add_link = [&](const std::string& name) {
    TiXmlElement link("link");
    link.SetAttribute("name", name);
    if (name != base)
      if (const TiXmlElement* inertial = t.links.at(name)->FirstChildElement("inertial"))
        link.InsertEndChild(*inertial);
    robot.InsertEndChild(link);
  };
  add_link(base);
  for (const std::vector<int>* joints : {&s.path, &s.below})
    for (int j : *joints) {
      add_link(t.joints[j].child);
      robot.InsertEndChild(*t.joints[j].el);
    }
  doc.InsertEndChild(robot);
  TiXmlPrinter printer;
  doc.Accept(&printer);
  return printer.CStr();
}

// ================================================================ urdfdom
// Collects what urdfdom reports through console_bridge while one document is parsed, so that the exception can
// say what was wrong instead of leaving it on stderr.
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

urdf::ModelInterfaceSharedPtr parse_with_urdfdom(const std::string& xml, Problems& problems) {
  urdf::ModelInterfaceSharedPtr model;
  std::string messages;
  {
    std::lock_guard<std::mutex> lock(parser_mutex());
    CapturingOutput capture;
    console_bridge::useOutputHandler(&capture);
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      capture.messages += (capture.messages.empty() ? "" : "; ") + std::string(e.what());
      model.reset();
    }
    console_bridge::restorePreviousOutputHandler();
    messages = capture.messages;
  }
  if (!model || !messages.empty()) {
    problems.add("urdfdom refused the document" + (messages.empty() ? std::string() : " (" + messages + ")"));
    problems.raise();
  }
  return model;
}

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

KDL::Vector unit_axis(const urdf::Joint& joint, Problems& problems) {
  const KDL::Vector axis(joint.axis.x, joint.axis.y, joint.axis.z);
  if (!(axis.Norm() > 1e-9)) {
    problems.add("joint '" + joint.name + "': <axis> is the zero vector");
    return KDL::Vector(0, 0, 1);
  }
  return axis / axis.Norm();
}

// ================================================================ inertia
// The link's inertia in its own frame (zero if it has none). A tensor that is not positive semidefinite or
// breaks the triangle inequality is a problem, or, with `repair`, replaced by the nearest physical one.
KDL::RigidBodyInertia inertia_of(const urdf::Link& link, bool repair, Problems& problems,
                                 std::vector<std::string>& repairs) {
  if (!link.inertial) return KDL::RigidBodyInertia::Zero();
  const urdf::Inertial& in = *link.inertial;
  const std::string where = "link '" + link.name + "'";
  if (in.mass < 0.0) {
    std::ostringstream os;
    os << where << ": mass " << in.mass << " kg is negative";
    problems.add(os.str());
    return KDL::RigidBodyInertia::Zero();
  }
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  Eigen::Vector3d d = eig.eigenvalues();  // ascending
  const double tol = 1e-12 * std::max(1.0, d.cwiseAbs().maxCoeff());
  const bool psd = d(0) >= -tol, triangle = d(0) + d(1) >= d(2) - tol;
  if (!psd || !triangle) {
    std::ostringstream os;
    os << where << ": inertia tensor " << (psd ? "breaks the triangle inequality" : "is not positive semidefinite")
       << " (principal moments " << d(0) << " " << d(1) << " " << d(2) << " kg m^2";
    if (!repair) {
      os << (psd ? ": " + std::to_string(d(0)) + " + " + std::to_string(d(1)) + " < " + std::to_string(d(2)) : "")
         << "; the repair_inertia option replaces it by the nearest physical tensor)";
      problems.add(os.str());
      return KDL::RigidBodyInertia::Zero();
    }
    // Nearest physical moments: clamp at 0, then project onto d2 ≤ d0 + d1 (move all three by t = excess/3).
    for (int it = 0; it < 3; ++it) {
      d = d.cwiseMax(0.0);
      const double excess = d(2) - d(0) - d(1);
      if (excess > 0.0) d += Eigen::Vector3d(1, 1, -1) * (excess / 3.0);
      std::sort(d.data(), d.data() + 3);
    }
    I = eig.eigenvectors() * d.asDiagonal() * eig.eigenvectors().transpose();
    os << " -> " << d(0) << " " << d(1) << " " << d(2) << ")";
    repairs.push_back(os.str());
  }
  const KDL::RotationalInertia Ic(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
  // The URDF tensor is about the CoM, in the frame of <inertial><origin>; KDL wants it in the link frame.
  return to_kdl(in.origin) * KDL::RigidBodyInertia(in.mass, KDL::Vector::Zero(), Ic);
}

// ================================================================ joints

JointRecord record_of(const urdf::Joint& joint, Problems& problems) {
  JointRecord r{joint.name};
  if (joint.limits) {
    r.velocity = joint.limits->velocity;
    r.effort = joint.limits->effort;
    if (joint.type != urdf::Joint::CONTINUOUS) {
      r.lower = joint.limits->lower;
      r.upper = joint.limits->upper;
    }
  }
  const std::string where = "joint '" + joint.name + "'";
  if (r.lower > r.upper) {
    std::ostringstream os;
    os << where << ": lower limit " << r.lower << " > upper limit " << r.upper;
    problems.add(os.str());
  }
  if (r.velocity < 0 || r.effort < 0) problems.add(where + ": velocity and effort limits must be >= 0");
  return r;
}

// The motion of a joint at q, as KDL's Segment::pose does: T(origin) · motion(q).
KDL::Frame joint_frame(const urdf::Joint& joint, double q, Problems& problems) {
  const KDL::Frame origin = to_kdl(joint.parent_to_joint_origin_transform);
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS: return origin * KDL::Frame(KDL::Rotation::Rot2(unit_axis(joint, problems), q));
    case urdf::Joint::PRISMATIC: return origin * KDL::Frame(unit_axis(joint, problems) * q);
    default: return origin;
  }
}

// ================================================================ the chain

Eigen::Isometry3d to_isometry(const KDL::Frame& F) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = F.M(r, c);
    T.translation()(r) = F.p(r);
  }
  return T;
}

// The tree below the tip, lumped into one inertia in the tip link's frame, its movable joints locked.
// The branches carried by the chain's links, each lumped into the link that carries it (in that link's frame),
// their movable joints locked. Returns the extra inertia per chain link, by name.
std::map<std::string, KDL::RigidBodyInertia> lump_branches(const urdf::ModelInterface& urdf, const XmlTree& t,
                                                           const Selection& s, const LoadOptions& options, UrdfChain& b,
                                                           Problems& problems) {
  std::map<std::string, KDL::Frame> pose;   // each branch link in the frame of the chain link that carries it
  std::map<std::string, std::string> host;  // ... and that chain link
  std::map<std::string, KDL::RigidBodyInertia> extra;
  std::map<std::string, int> segment;  // each chain link's segment index
  for (int j : s.path) {
    const std::string& link = t.joints[j].child;
    pose[link] = KDL::Frame::Identity();
    host[link] = link;
    extra[link] = KDL::RigidBodyInertia::Zero();
    segment[link] = static_cast<int>(b.frames.size());
    b.frames.emplace_back(link, LinkFrame{segment[link], Eigen::Isometry3d::Identity()});
  }
  std::set<std::string> lockable;
  for (int index : s.below) {
    const urdf::JointConstSharedPtr joint = urdf.getJoint(t.joints[index].name);
    double q = 0.0;
    if (joint->type != urdf::Joint::FIXED) {
      lockable.insert(joint->name);
      const JointRecord r = record_of(*joint, problems);
      const auto given = options.locked_joints.find(joint->name);
      q = given != options.locked_joints.end() ? given->second : std::clamp(0.0, r.lower, r.upper);
      b.locked.emplace_back(joint->name, q);
    }
    const KDL::Frame T = pose.at(joint->parent_link_name) * joint_frame(*joint, q, problems);
    const std::string& carrier = host.at(joint->parent_link_name);
    pose[joint->child_link_name] = T;
    host[joint->child_link_name] = carrier;
    KDL::RigidBodyInertia& into = extra[carrier];
    into = into + T * inertia_of(*urdf.getLink(joint->child_link_name), options.repair_inertia, problems, b.repairs);
    b.lumped.push_back(joint->child_link_name);
    b.frames.emplace_back(joint->child_link_name, LinkFrame{segment.at(carrier), to_isometry(T)});
  }
  for (const auto& kv : options.locked_joints)
    if (!lockable.count(kv.first))
      throw InvalidParameter("locked_joints", "'" + kv.first + "' is not a movable joint outside the base-tip chain");
  return extra;
}

KDL::RigidBodyInertia payload_inertia(const Payload& p) {
  const KDL::RotationalInertia Ic(p.inertia(0, 0), p.inertia(1, 1), p.inertia(2, 2), p.inertia(0, 1), p.inertia(0, 2),
                                  p.inertia(1, 2));
  return KDL::Frame(KDL::Vector(p.com.x(), p.com.y(), p.com.z())) *
         KDL::RigidBodyInertia(p.mass, KDL::Vector::Zero(), Ic);
}

UrdfChain build_chain(const urdf::ModelInterface& urdf, const XmlTree& t, const Selection& s,
                      const LoadOptions& options, Problems& problems) {
  UrdfChain b;
  const std::map<std::string, KDL::RigidBodyInertia> extra = lump_branches(urdf, t, s, options, b, problems);
  for (std::size_t i = 0; i < s.path.size(); ++i) {
    const urdf::Joint& joint = *urdf.getJoint(t.joints[s.path[i]].name);
    const KDL::Frame origin = to_kdl(joint.parent_to_joint_origin_transform);
    KDL::Joint kdl_joint(joint.name, KDL::Joint::Fixed);
    if (joint.type != urdf::Joint::FIXED) {
      const KDL::Joint::JointType type =
          joint.type == urdf::Joint::PRISMATIC ? KDL::Joint::TransAxis : KDL::Joint::RotAxis;
      kdl_joint = KDL::Joint(joint.name, origin.p, origin.M * unit_axis(joint, problems), type);
      b.joints.push_back(record_of(joint, problems));
    }
    KDL::RigidBodyInertia inertia =
        inertia_of(*urdf.getLink(joint.child_link_name), options.repair_inertia, problems, b.repairs);
    inertia = inertia + extra.at(joint.child_link_name);
    b.chain.addSegment(KDL::Segment(joint.child_link_name, kdl_joint, origin, inertia));
  }
  if (!options.tool.isApprox(Eigen::Isometry3d::Identity(), 0.0)) {
    const Eigen::Matrix4d T = options.tool.matrix();
    KDL::Frame F;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) F.M(r, c) = T(r, c);
      F.p(r) = T(r, 3);
    }
    b.chain.addSegment(
        KDL::Segment("tcp", KDL::Joint("tcp_joint", KDL::Joint::Fixed), F, payload_inertia(options.payload)));
  } else if (options.payload.mass > 0.0 || !options.payload.inertia.isZero(0.0)) {
    KDL::Segment& tip = b.chain.segments.back();
    tip = KDL::Segment(tip.getName(), tip.getJoint(), tip.getFrameToTip(),
                       tip.getInertia() + payload_inertia(options.payload));
  }
  return b;
}

}  // namespace

UrdfChain read_urdf_chain(const std::string& xml, const std::string& base, const std::string& tip,
                          const LoadOptions& options, Problems& problems) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    problems.add(std::string("is not well-formed XML (") + doc.ErrorDesc() + " at line " +
                 std::to_string(doc.ErrorRow()) + ", column " + std::to_string(doc.ErrorCol()) + ")");
    problems.raise();
  }
  const XmlTree tree = read_tree(doc, problems);
  const Selection sel = select(tree, base, tip, problems);
  for (int j : sel.path) check_joint(tree.joints[j], true, problems);
  for (int j : sel.below) check_joint(tree.joints[j], false, problems);
  for (const std::vector<int>* joints : {&sel.path, &sel.below})
    for (int j : *joints) check_link(tree.joints[j].child, tree.links.at(tree.joints[j].child), problems);
  problems.raise_if_any();

  const urdf::ModelInterfaceSharedPtr urdf = parse_with_urdfdom(pruned_document(tree, sel, base), problems);
  UrdfChain built = build_chain(*urdf, tree, sel, options, problems);
  problems.raise_if_any();
  return built;
}

}  // namespace seaic::detail
