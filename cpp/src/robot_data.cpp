#include "seaic/robot_data.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <kdl/chain.hpp>

namespace seaic {

// A chain segment as the passes use it. Its pose at q is T(o) R(a, q) T(−o) F0 (revolute) or T(a q) F0
// (prismatic), with o, a, F0 = (R0, p0) in the parent's frame (KDL's Segment::pose semantics).
//
// The passes carry each segment in a frame of their own, rotated from the segment's (tip) frame by a constant Q
// whose z axis is the joint's axis there (a' = R0ᵀ a = Q e_z; Q = I for fixed and prismatic joints, and when a'
// already is z, as URDF axes usually are). Since R(a, q) R0 = R0 Q Rz(q) Qᵀ, the carried rotation R̃ = R Q obeys
//   R̃ = (R̃_parent A) Rz(q),  A = Q_parentᵀ R0 Q,
// so a revolute joint costs one constant 3×3 product and a plane rotation of two columns (Rodrigues' form cost
// four products); its axis in the base frame is the third column of R̃_parent A, its origin p_parent +
// R̃_parent (Q_parentᵀ o), and the segment's origin that plus (R̃_parent A) Rz(q) (Qᵀ R0ᵀ (p0 − o)). The CoM
// and inertia are kept in the carried frame too (Qᵀ c, Qᵀ I Q), so R̃ c and R̃ I R̃ᵀ are the base-frame values.
struct RobotData::Link {
  enum Type { fixed, revolute, prismatic } type = fixed;
  int joint = -1;                                    // index in q of the movable joint, -1 for fixed
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();   // segment frame -> carried frame
  bool rotated = false;                              // Q ≠ I
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();   // Q_parentᵀ R0 Q
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // Q_parentᵀ o
  Eigen::Vector3d arm = Eigen::Vector3d::Zero();     // revolute: Qᵀ R0ᵀ (p0 − o); otherwise Q_parentᵀ p0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // prismatic: Q_parentᵀ a
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // in the carried frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  // about the CoM, in the carried frame
  // Per call: the carried frame's rotation R̃ and the segment's origin in the base frame, its joint's axis and
  // origin in the base frame;
  // compute_all: the composite (this link and all beyond it) mass, first moment and inertia about the base
  // origin; Newton-Euler: the link's force and its moment about the base origin.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), z = Eigen::Vector3d::Zero(), o = Eigen::Vector3d::Zero();
  double M = 0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
  // compute_all: o × z of a revolute joint (its axis' linear part at the base origin).
  Eigen::Vector3d oz = Eigen::Vector3d::Zero();
  // compute_coriolis_transpose_torques: the rate of the joint's axis [ω; v at the base origin].
  Eigen::Vector3d axis_rate_w = Eigen::Vector3d::Zero(), axis_rate_v = Eigen::Vector3d::Zero();
};

namespace {
Eigen::Vector3d to_eigen(const KDL::Vector& v) {
  return {v.x(), v.y(), v.z()};
}
Eigen::Matrix3d to_eigen(const KDL::Rotation& R) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R(r, c);
  return m;
}
}  // namespace

RobotData::RobotData(const RobotModel& model)
    : dof_(model.dof()),
      model_identity_(model.identity()),
      chain_(model.shared_chain()),
      gravity_(model.gravity()),
      armature_(model.armature()) {
  jacobian.setZero(6, dof_);
  mass_matrix.setZero(dof_, dof_);
  gravity_torques.setZero(dof_);
  coriolis_torques.setZero(dof_);
  coriolis_transpose_torques.setZero(dof_);
  posed_q_.setZero(dof_);
  int joint = 0;
  Eigen::Matrix3d Q_parent = Eigen::Matrix3d::Identity();
  for (const KDL::Segment& seg : chain_->segments) {
    Link l;
    const KDL::Joint& j = seg.getJoint();
    Eigen::Vector3d origin = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitZ();
    if (j.getType() == KDL::Joint::RotAxis || j.getType() == KDL::Joint::TransAxis) {
      l.type = j.getType() == KDL::Joint::RotAxis ? Link::revolute : Link::prismatic;
      l.joint = joint++;
      origin = to_eigen(j.JointOrigin());
      axis = to_eigen(j.JointAxis()).normalized();
    }
    const KDL::Frame F0 = seg.pose(0.0);
    const Eigen::Matrix3d R0 = to_eigen(F0.M);
    const Eigen::Vector3d p0 = to_eigen(F0.p);
    if (l.type == Link::revolute) {
      const Eigen::Vector3d a = R0.transpose() * axis;  // the axis in the segment's frame
      if ((a - Eigen::Vector3d::UnitZ()).norm() > 1e-14) {
        l.Q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), a).toRotationMatrix();
        l.rotated = true;
      }
      l.arm = l.Q.transpose() * (R0.transpose() * (p0 - origin));
    } else {
      l.arm = Q_parent.transpose() * p0;
      l.axis = Q_parent.transpose() * axis;
    }
    l.A = Q_parent.transpose() * R0 * l.Q;
    l.origin = Q_parent.transpose() * origin;
    Q_parent = l.Q;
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
    tip_mass_ = l.mass;  // the last segment's, in its own frame (set_payload starts from them)
    tip_com_ = l.com;
    tip_inertia_ = l.inertia_com;
    l.com = l.Q.transpose() * l.com;
    l.inertia_com = l.Q.transpose() * l.inertia_com * l.Q;
    links_.push_back(l);
  }
}

void RobotData::set_payload(const Payload& payload) noexcept {
  Link& tip = links_.back();
  const double m = tip_mass_ + payload.mass;
  const Eigen::Vector3d c = m > 0.0 ? ((tip_mass_ * tip_com_ + payload.mass * payload.com) / m).eval() : tip_com_;
  auto shifted = [&c](double mass, const Eigen::Vector3d& com, const Eigen::Matrix3d& I) -> Eigen::Matrix3d {
    const Eigen::Vector3d d = com - c;
    return I + mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  tip.mass = m;
  tip.com = tip.Q.transpose() * c;  // into the carried frame
  tip.inertia_com = tip.Q.transpose() *
                    (shifted(tip_mass_, tip_com_, tip_inertia_) + shifted(payload.mass, payload.com, payload.inertia)) *
                    tip.Q;
}

RobotData::~RobotData() = default;

bool RobotData::forward_pass(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (q.size() != dof_) return false;
  // The link poses depend on q only: a second call at the same q (compute_all, then the velocity terms) reuses
  // them. NaN never compares equal, so a non-finite q is always recomputed.
  if (poses_valid_ && (q.array() == posed_q_.array()).all()) {
    set_tip_pose();
    return true;
  }
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // the parent's carried frame
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (Link& l : links_) {
    const Eigen::Matrix3d B = R * l.A;  // the segment's carried frame at q = 0
    if (l.type == Link::revolute) {
      l.z = B.col(2);
      l.o = p + R * l.origin;
      const double c = std::cos(q(l.joint)), sn = std::sin(q(l.joint));
      // B Rz(q): the first two columns turn in their plane, the third (the axis) stays.
      l.R.col(0) = c * B.col(0) + sn * B.col(1);
      l.R.col(1) = c * B.col(1) - sn * B.col(0);
      l.R.col(2) = B.col(2);
      const Eigen::Vector3d arm(c * l.arm.x() - sn * l.arm.y(), sn * l.arm.x() + c * l.arm.y(), l.arm.z());
      p = l.o + B * arm;
    } else if (l.type == Link::prismatic) {
      l.z = R * l.axis;
      l.o = p + R * l.origin;
      p = p + R * (l.arm + l.axis * q(l.joint));
      l.R = B;
    } else {
      p = p + R * l.arm;
      l.R = B;
    }
    l.p = p;
    R = l.R;
  }
  set_tip_pose();
  posed_q_ = q;
  poses_valid_ = true;
  return true;
}

void RobotData::set_tip_pose() noexcept {
  const Link& tip = links_.back();
  tip_pose.setIdentity();
  if (tip.rotated)
    tip_pose.topLeftCorner<3, 3>().noalias() = tip.R * tip.Q.transpose();
  else
    tip_pose.topLeftCorner<3, 3>() = tip.R;
  tip_pose.topRightCorner<3, 1>() = tip.p;
}

bool RobotData::compute_forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  return forward_pass(q);
}

bool RobotData::compute_all(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!forward_pass(q)) return false;
  const int ns = static_cast<int>(links_.size());
  const Eigen::Vector3d p = tip_pose.topRightCorner<3, 1>();

  // Backward pass: composite mass M, first moment h = Σ m c and inertia J about the base origin.
  double M = 0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  for (int s = ns - 1; s >= 0; --s) {
    Link& l = links_[s];
    const Eigen::Vector3d c = l.p + l.R * l.com;
    M += l.mass;
    h += l.mass * c;
    // R I_c Rᵀ + m (|c|² I − c cᵀ) (= − m c̃ c̃): the link's inertia about the base origin.
    const Eigen::Matrix3d RI = l.R * l.inertia_com;
    J.noalias() += RI * l.R.transpose();
    J.noalias() -= (l.mass * c) * c.transpose();
    J.diagonal().array() += l.mass * c.squaredNorm();
    l.M = M;
    l.h = h;
    l.J = J;
  }

  // Jacobian, gravity and the mass matrix from the composites of each joint's subtree.
  for (int s = 0; s < ns; ++s) {
    Link& k = links_[s];
    if (k.type == Link::fixed) continue;
    const int col = k.joint;
    Eigen::Vector3d w, v;  // spatial motion axis S_k = [w; v], v the velocity of the point at the base origin
    if (k.type == Link::revolute) {
      w = k.z;
      v = k.o.cross(k.z);
      k.oz = v;  // for the rows of M below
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
      const double m_jk = j.type == Link::revolute ? j.z.dot(Fw) + j.oz.dot(Fv) : j.z.dot(Fv);
      mass_matrix(j.joint, col) = m_jk;
      mass_matrix(col, j.joint) = m_jk;
    }
  }
  mass_matrix.diagonal() += armature_;
  return true;
}

bool RobotData::compute_coriolis_torques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  if (qd.size() != dof_ || !forward_pass(q)) return false;
  // Forward: angular velocity ω and acceleration α of each link, and the acceleration a of its frame origin,
  // with q̈ = 0 and no gravity; then each link's Newton-Euler force and moment (about the base origin).
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), alpha = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_prev = Eigen::Vector3d::Zero();
  auto carried = [&](const Eigen::Vector3d& r) -> Eigen::Vector3d { return a + alpha.cross(r) + w.cross(w.cross(r)); };
  for (Link& l : links_) {
    if (l.type == Link::revolute) {
      const Eigen::Vector3d a_o = carried(l.o - p_prev);  // the joint origin moves with the parent
      const Eigen::Vector3d wz = l.z * qd(l.joint);
      alpha = alpha + w.cross(wz);
      w = w + wz;
      const Eigen::Vector3d r = l.p - l.o;
      a = a_o + alpha.cross(r) + w.cross(w.cross(r));
    } else if (l.type == Link::prismatic) {
      a = carried(l.p - p_prev) + 2.0 * w.cross(l.z * qd(l.joint));
    } else {
      a = carried(l.p - p_prev);
    }
    p_prev = l.p;
    const Eigen::Vector3d rc = l.R * l.com;
    const Eigen::Vector3d a_c = a + alpha.cross(rc) + w.cross(w.cross(rc));
    const Eigen::Matrix3d I = l.R * l.inertia_com * l.R.transpose();
    l.f = l.mass * a_c;
    l.n = I * alpha + w.cross(I * w) + (l.p + rc).cross(l.f);
  }
  // Backward: the force and moment each joint transmits to the links beyond it.
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), N = Eigen::Vector3d::Zero();
  for (int s = static_cast<int>(links_.size()) - 1; s >= 0; --s) {
    const Link& l = links_[s];
    F += l.f;
    N += l.n;
    if (l.type == Link::revolute)
      coriolis_torques(l.joint) = l.z.dot(N - l.o.cross(F));
    else if (l.type == Link::prismatic)
      coriolis_torques(l.joint) = l.z.dot(F);
  }
  return true;
}

bool RobotData::compute_coriolis_transpose_torques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                   const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  if (qd.size() != dof_ || !forward_pass(q)) return false;
  // Forward: the spatial velocity [ω; v0] (v0: the velocity of the point at the base origin), each joint's axis
  // rate Ṡ = [ω; v0] × S before the joint adds its own motion, each link's momentum [n; f] = I [ω; v0].
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), v0 = Eigen::Vector3d::Zero();
  for (Link& l : links_) {
    if (l.type != Link::fixed) {
      const Eigen::Vector3d Sw = l.type == Link::revolute ? l.z : Eigen::Vector3d::Zero();
      const Eigen::Vector3d Sv = l.type == Link::revolute ? l.o.cross(l.z) : l.z;
      l.axis_rate_w = w.cross(Sw);
      l.axis_rate_v = w.cross(Sv) + v0.cross(Sw);
      w += Sw * qd(l.joint);
      v0 += Sv * qd(l.joint);
    }
    const Eigen::Vector3d c = l.p + l.R * l.com;
    const Eigen::Vector3d mc = l.mass * c;
    const Eigen::Vector3d wc = w.cross(c);
    // About the base origin: n = R I_c Rᵀ ω + m c × (v0 + ω × c), f = m (v0 + ω × c).
    l.f = l.mass * (v0 + wc);
    l.n = l.R * (l.inertia_com * (l.R.transpose() * w)) + mc.cross(v0 + wc);
  }
  // Backward: the momentum beyond each joint against its axis rate.
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), N = Eigen::Vector3d::Zero();
  for (int s = static_cast<int>(links_.size()) - 1; s >= 0; --s) {
    const Link& l = links_[s];
    F += l.f;
    N += l.n;
    if (l.type != Link::fixed) coriolis_transpose_torques(l.joint) = l.axis_rate_w.dot(N) + l.axis_rate_v.dot(F);
  }
  return true;
}

}  // namespace seaic
