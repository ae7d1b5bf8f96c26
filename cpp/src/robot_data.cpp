#include "seaic/robot_data.hpp"

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>

#include <Eigen/Geometry>

namespace seaic {

// KDL's solvers and arrays, each made once (JntArray and Jacobian allocate on construction).
// The solvers keep a reference to the chain, which RobotData keeps alive through its shared pointer.
struct RobotData::Solvers {
  Solvers(const KDL::Chain& chain, const Eigen::Vector3d& g, int n)
      : fk(chain), jac(chain), dyn(chain, KDL::Vector(g.x(), g.y(), g.z())), q(n), qd(n), out(n), J(n), M(n) {}
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::ChainDynParam dyn;
  KDL::JntArray q, qd, out;
  KDL::Jacobian J;
  KDL::JntSpaceInertiaMatrix M;
  KDL::Frame frame;
};

// A chain segment as compute_all uses it: its pose at q is T(o) R(a, q) T(−o) F0 (revolute) or
// T(a q) F0 (prismatic), with o, a, F0 in the parent's frame (KDL's Segment::pose semantics).
struct RobotData::Link {
  enum Type { fixed, revolute, prismatic } type = fixed;
  int joint = -1;  // index in q of the movable joint, -1 for fixed
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();             // in the segment's (tip) frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();     // about the CoM, in the segment's frame
  // Per call: the segment's pose in the base frame, its joint's axis and origin in the base frame,
  // and the composite (this link and all beyond it) mass, first moment and inertia about the base origin.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), z = Eigen::Vector3d::Zero(), o = Eigen::Vector3d::Zero();
  double M = 0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
};

namespace {
Eigen::Vector3d to_eigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Matrix3d to_eigen(const KDL::Rotation& R) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R(r, c);
  return m;
}
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}
}  // namespace

RobotData::RobotData(const RobotModel& model)
    : dof_(model.dof()),
      chain_(model.shared_chain()),
      solvers_(std::make_unique<Solvers>(*chain_, model.gravity(), model.dof())),
      gravity_(model.gravity()) {
  jacobian.setZero(6, dof_);
  mass_matrix.setZero(dof_, dof_);
  gravity_torques.setZero(dof_);
  coriolis_torques.setZero(dof_);
  int joint = 0;
  for (const KDL::Segment& seg : chain_->segments) {
    Link l;
    const KDL::Joint& j = seg.getJoint();
    if (j.getType() == KDL::Joint::RotAxis || j.getType() == KDL::Joint::TransAxis) {
      l.type = j.getType() == KDL::Joint::RotAxis ? Link::revolute : Link::prismatic;
      l.joint = joint++;
      l.origin = to_eigen(j.JointOrigin());
      l.axis = to_eigen(j.JointAxis()).normalized();
    }
    const KDL::Frame F0 = seg.pose(0.0);
    l.R0 = to_eigen(F0.M);
    l.p0 = to_eigen(F0.p);
    const KDL::RigidBodyInertia& I = seg.getInertia();
    l.mass = I.getMass();
    l.com = to_eigen(I.getCOG());
    // KDL keeps the rotational inertia about the segment frame's origin; move it to the CoM.
    const KDL::RotationalInertia Io = I.getRotationalInertia();
    Eigen::Matrix3d I_origin;
    for (int c = 0; c < 3; ++c) {
      KDL::Vector e = KDL::Vector::Zero();
      e(c) = 1.0;
      I_origin.col(c) = to_eigen(Io * e);
    }
    l.inertia_com = I_origin - l.mass * (l.com.squaredNorm() * Eigen::Matrix3d::Identity() - l.com * l.com.transpose());
    links_.push_back(l);
  }
}

RobotData::~RobotData() = default;

bool RobotData::load_q(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (q.size() != dof_) return false;
  solvers_->q.data = q;
  return true;
}

namespace {
void frame_to_matrix(const KDL::Frame& f, Eigen::Matrix4d& H) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) H(r, c) = f.M(r, c);
    H(r, 3) = f.p(r);
  }
  H.row(3) << 0, 0, 0, 1;
}
}  // namespace

bool RobotData::compute_forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!load_q(q)) return false;
  if (solvers_->fk.JntToCart(solvers_->q, solvers_->frame) < 0) return false;
  frame_to_matrix(solvers_->frame, tip_pose);
  return true;
}

bool RobotData::compute_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!compute_forward_kinematics(q)) return false;
  // KDL's JntToJac gives the Jacobian in the base frame with its reference point at the tip origin.
  if (solvers_->jac.JntToJac(solvers_->q, solvers_->J) < 0) return false;
  jacobian = solvers_->J.data;
  return true;
}

bool RobotData::compute_mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!load_q(q)) return false;
  if (solvers_->dyn.JntToMass(solvers_->q, solvers_->M) < 0) return false;
  mass_matrix = solvers_->M.data;
  return true;
}

bool RobotData::compute_gravity_torques(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!load_q(q)) return false;
  if (solvers_->dyn.JntToGravity(solvers_->q, solvers_->out) < 0) return false;
  gravity_torques = solvers_->out.data;
  return true;
}

bool RobotData::compute_coriolis_torques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  if (!load_q(q) || qd.size() != dof_) return false;
  solvers_->qd.data = qd;
  // KDL's JntToCoriolis returns the vector C(q, q̇)q̇, not the matrix C.
  if (solvers_->dyn.JntToCoriolis(solvers_->q, solvers_->qd, solvers_->out) < 0) return false;
  coriolis_torques = solvers_->out.data;
  return true;
}

bool RobotData::compute_all(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (q.size() != dof_) return false;
  const int ns = static_cast<int>(links_.size());
  // Forward pass: segment poses, joint axes and origins in the base frame.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (Link& l : links_) {
    if (l.type == Link::revolute) {
      l.z = R * l.axis;
      l.o = p + R * l.origin;
      const Eigen::Matrix3d Rq = Eigen::AngleAxisd(q(l.joint), l.axis).toRotationMatrix();
      p = p + R * (l.origin + Rq * (l.p0 - l.origin));
      R = R * (Rq * l.R0);
    } else if (l.type == Link::prismatic) {
      l.z = R * l.axis;
      l.o = p + R * l.origin;
      p = p + R * (l.p0 + l.axis * q(l.joint));
      R = R * l.R0;
    } else {
      p = p + R * l.p0;
      R = R * l.R0;
    }
    l.R = R;
    l.p = p;
  }
  tip_pose.setIdentity();
  tip_pose.topLeftCorner<3, 3>() = R;
  tip_pose.topRightCorner<3, 1>() = p;

  // Backward pass: composite mass M, first moment h = Σ m c and inertia J about the base origin.
  double M = 0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  for (int s = ns - 1; s >= 0; --s) {
    Link& l = links_[s];
    const Eigen::Vector3d c = l.p + l.R * l.com;
    const Eigen::Matrix3d C = skew(c);
    M += l.mass;
    h += l.mass * c;
    J += l.R * l.inertia_com * l.R.transpose() - l.mass * C * C;
    l.M = M;
    l.h = h;
    l.J = J;
  }

  // Jacobian, gravity and the mass matrix from the composites of each joint's subtree.
  for (int s = 0; s < ns; ++s) {
    const Link& k = links_[s];
    if (k.type == Link::fixed) continue;
    const int col = k.joint;
    Eigen::Vector3d w, v;  // spatial motion axis S_k = [w; v], v the velocity of the point at the base origin
    if (k.type == Link::revolute) {
      w = k.z;
      v = k.o.cross(k.z);
      jacobian.col(col).head<3>() = k.z.cross(p - k.o);
      jacobian.col(col).tail<3>() = k.z;
      gravity_torques(col) = -gravity_.dot(k.z.cross(k.h - k.M * k.o));
    } else {
      w.setZero();
      v = k.z;
      jacobian.col(col).head<3>() = k.z;
      jacobian.col(col).tail<3>().setZero();
      gravity_torques(col) = -k.M * gravity_.dot(k.z);
    }
    // F = I_c S_k with I_c = [[J, h×], [h×ᵀ, M]]: the composite's momentum when only joint k moves.
    const Eigen::Vector3d Fw = k.J * w + k.h.cross(v);
    const Eigen::Vector3d Fv = k.M * v - k.h.cross(w);
    for (int r = 0; r <= s; ++r) {
      const Link& j = links_[r];
      if (j.type == Link::fixed) continue;
      const double m_jk = j.type == Link::revolute ? j.z.dot(Fw) + j.o.cross(j.z).dot(Fv) : j.z.dot(Fv);
      mass_matrix(j.joint, col) = m_jk;
      mass_matrix(col, j.joint) = m_jk;
    }
  }
  return true;
}

}  // namespace seaic
