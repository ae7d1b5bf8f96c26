#include "seaic/model/robot_data.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <kdl/chain.hpp>

#include "detail/sin_cos.hpp"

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
  int joint = -1;                                   // index in q of the movable joint, -1 for fixed
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();  // segment frame -> carried frame
  bool rotated = false;                             // Q ≠ I
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();  // Q_parentᵀ R0 Q
  // A as a signed permutation, when it is one (see signed_permutation()): column c of R A is sign[c] times
  // column[c] of R.
  bool permutes = false;
  int column[3] = {0, 1, 2};
  double sign[3] = {1, 1, 1};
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
  // compute_coriolis_transpose_torques: the rate of the joint's axis [ω; v at the base origin].
  Eigen::Vector3d axis_rate_w = Eigen::Vector3d::Zero(), axis_rate_v = Eigen::Vector3d::Zero();
};

namespace {
// A 3-vector in three scalars for the passes: Eigen's Vector3d temporaries there were written as scalars and
// read back as packets, and the stalled store forwarding cost a large part of each pass.
struct V3 {
  double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline V3 operator-(V3 a, V3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline V3 operator*(double k, V3 a) {
  return {k * a.x, k * a.y, k * a.z};
}
inline V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double dot(V3 a, V3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline V3 v3(const Eigen::Vector3d& e) {
  return {e(0), e(1), e(2)};
}
inline void store(V3 a, Eigen::Vector3d& e) {
  e(0) = a.x, e(1) = a.y, e(2) = a.z;
}
inline V3 times(const Eigen::Matrix3d& R, V3 a) {  // R a
  return {R(0, 0) * a.x + R(0, 1) * a.y + R(0, 2) * a.z, R(1, 0) * a.x + R(1, 1) * a.y + R(1, 2) * a.z,
          R(2, 0) * a.x + R(2, 1) * a.y + R(2, 2) * a.z};
}
inline V3 transpose_times(const Eigen::Matrix3d& R, V3 a) {  // Rᵀ a
  return {R(0, 0) * a.x + R(1, 0) * a.y + R(2, 0) * a.z, R(0, 1) * a.x + R(1, 1) * a.y + R(2, 1) * a.z,
          R(0, 2) * a.x + R(1, 2) * a.y + R(2, 2) * a.z};
}

// URDF frames are mostly turned by multiples of 90° and joint axes laid along ±x, ±y or ±z, so A is usually a signed
// permutation up to rounding (cos(π/2) ≈ 6e-17, the carried frames' Q): then R A reorders and flips R's columns
// instead of taking 27 products, on the chain's critical path. Entries within 1e-12 of 0 or ±1 count as exact,
// and A is set to the exact matrix (a change of at most 1e-12 in a pose: the rounding of the URDF's own angles).
bool signed_permutation(Eigen::Matrix3d& A, int column[3], double sign[3]) {
  constexpr double tol = 1e-12;
  Eigen::Matrix3d exact = Eigen::Matrix3d::Zero();
  bool used[3] = {false, false, false};
  for (int c = 0; c < 3; ++c) {
    int row = -1;
    for (int r = 0; r < 3; ++r) {
      if (std::abs(std::abs(A(r, c)) - 1.0) <= tol) {
        if (row >= 0) return false;
        row = r;
      } else if (std::abs(A(r, c)) > tol) {
        return false;
      }
    }
    if (row < 0 || used[row]) return false;
    used[row] = true;
    column[c] = row;
    sign[c] = A(row, c) > 0 ? 1.0 : -1.0;
    exact(row, c) = sign[c];
  }
  A = exact;
  return true;
}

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
  motion_axes_.setZero(6, dof_);
  sin_q_.setZero(dof_);
  cos_q_.setZero(dof_);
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
    l.permutes = signed_permutation(l.A, l.column, l.sign);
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
  // In scalars, the parent's carried frame R and origin p in locals (as in compute_all: Eigen's 3-vector
  // temporaries stalled on store forwarding here).
  fast::sin_cos(q.data(), dof_, sin_q_.data(), cos_q_.data());
  double R[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, p[3] = {0, 0, 0};
  auto rotate = [&R](const Eigen::Vector3d& x, int r) { return R[r][0] * x(0) + R[r][1] * x(1) + R[r][2] * x(2); };
  for (Link& l : links_) {
    double B[3][3];  // R A: the segment's carried frame at q = 0
    if (l.permutes) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) B[r][c] = l.sign[c] * R[r][l.column[c]];
    } else {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) B[r][c] = R[r][0] * l.A(0, c) + R[r][1] * l.A(1, c) + R[r][2] * l.A(2, c);
    }
    double next[3];
    if (l.type == Link::revolute) {
      const double c = cos_q_(l.joint), sn = sin_q_(l.joint);
      // B Rz(q): the first two columns turn in their plane, the third (the axis) stays.
      const double ax = c * l.arm.x() - sn * l.arm.y(), ay = sn * l.arm.x() + c * l.arm.y(), az = l.arm.z();
      for (int r = 0; r < 3; ++r) {
        l.z(r) = B[r][2];
        l.o(r) = p[r] + rotate(l.origin, r);
        next[r] = l.o(r) + B[r][0] * ax + B[r][1] * ay + B[r][2] * az;
        const double b0 = B[r][0], b1 = B[r][1];
        B[r][0] = c * b0 + sn * b1;
        B[r][1] = c * b1 - sn * b0;
      }
    } else if (l.type == Link::prismatic) {
      const Eigen::Vector3d shift = l.arm + l.axis * q(l.joint);
      for (int r = 0; r < 3; ++r) {
        l.z(r) = rotate(l.axis, r);
        l.o(r) = p[r] + rotate(l.origin, r);
        next[r] = p[r] + rotate(shift, r);
      }
    } else {
      for (int r = 0; r < 3; ++r) next[r] = p[r] + rotate(l.arm, r);
    }
    for (int r = 0; r < 3; ++r) {
      p[r] = l.p(r) = next[r];
      for (int c = 0; c < 3; ++c) R[r][c] = l.R(r, c) = B[r][c];
    }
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

bool RobotData::frame_pose(int segment, const Eigen::Isometry3d& in_segment, Eigen::Matrix4d& pose) const noexcept {
  if (!poses_valid_ || segment < 0 || segment >= static_cast<int>(links_.size())) return false;
  const Link& l = links_[static_cast<std::size_t>(segment)];
  const Eigen::Matrix3d R = l.rotated ? Eigen::Matrix3d(l.R * l.Q.transpose()) : l.R;  // the segment's frame
  pose.setIdentity();
  pose.topLeftCorner<3, 3>().noalias() = R * in_segment.linear();
  pose.topRightCorner<3, 1>().noalias() = l.p + R * in_segment.translation();
  return true;
}

bool RobotData::point_jacobian(int segment, const Eigen::Vector3d& position,
                               Eigen::Ref<Matrix3Xd> point_jacobian) const noexcept {
  if (!poses_valid_ || segment < 0 || segment >= static_cast<int>(links_.size()) || point_jacobian.cols() != dof_)
    return false;
  point_jacobian.setZero();
  for (int i = 0; i <= segment; ++i) {
    const Link& l = links_[static_cast<std::size_t>(i)];
    if (l.type == Link::revolute)
      point_jacobian.col(l.joint) = l.z.cross(position - l.o);
    else if (l.type == Link::prismatic)
      point_jacobian.col(l.joint) = l.z;
  }
  return true;
}

bool RobotData::compute_forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  return forward_pass(q);
}

// Longer than 60 lines: the one pass over the chain; pose, J, M and G share each link's
// recursion state, which separate functions would have to hand from one to the next.
// NOLINTNEXTLINE(readability-function-size)
bool RobotData::compute_all(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!forward_pass(q)) return false;
  const int ns = static_cast<int>(links_.size());
  const V3 p{tip_pose(0, 3), tip_pose(1, 3), tip_pose(2, 3)};

  // Backward pass: composite mass M, first moment h = Σ m c and inertia J about the base origin. Written out in
  // scalars (J symmetric: six sums): Eigen's 3-vector temporaries mixed scalar stores with packet loads of the
  // same words here, and the stalled store forwarding cost about a third of the pass.
  double M = 0, hx = 0, hy = 0, hz = 0, J00 = 0, J01 = 0, J02 = 0, J11 = 0, J12 = 0, J22 = 0;
  for (int s = ns - 1; s >= 0; --s) {
    Link& l = links_[s];
    const Eigen::Matrix3d& R = l.R;
    const Eigen::Matrix3d& I = l.inertia_com;
    const double m = l.mass;
    const V3 com = v3(l.p) + times(R, v3(l.com));
    const double c[3] = {com.x, com.y, com.z};
    double RI[3][3];  // R I_c
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) RI[r][k] = R(r, 0) * I(0, k) + R(r, 1) * I(1, k) + R(r, 2) * I(2, k);
    // R I_c Rᵀ + m (|c|² I − c cᵀ): the link's inertia about the base origin.
    auto entry = [&](int a, int b) {
      return RI[a][0] * R(b, 0) + RI[a][1] * R(b, 1) + RI[a][2] * R(b, 2) - m * c[a] * c[b];
    };
    const double mcc = m * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    M += m;
    hx += m * c[0];
    hy += m * c[1];
    hz += m * c[2];
    J00 += entry(0, 0) + mcc;
    J11 += entry(1, 1) + mcc;
    J22 += entry(2, 2) + mcc;
    J01 += entry(0, 1);
    J02 += entry(0, 2);
    J12 += entry(1, 2);
    l.M = M;
    l.h = Eigen::Vector3d(hx, hy, hz);
    l.J << J00, J01, J02, J01, J11, J12, J02, J12, J22;
  }

  // Jacobian, gravity and the mass matrix from the composites of each joint's subtree. Every joint's motion axis
  // S = [w; v] (v: the velocity of the point at the base origin) is [z; o × z] (revolute) or [0; z] (prismatic);
  // with the composite's spatial inertia [[J, h×], [h×ᵀ, M]] and momentum F = I_c S_k,
  //   J_k = [v + w × p; w],  G_k = −(w·(h × g) + M v·g),  M_jk = S_j · F (j ≤ k).
  double* axes = motion_axes_.data();  // column j: S_j
  const V3 g = v3(gravity_);
  for (int s = 0; s < ns; ++s) {
    Link& k = links_[s];
    if (k.type == Link::fixed) continue;
    const int col = k.joint;
    const V3 z = v3(k.z);
    const V3 w = k.type == Link::revolute ? z : V3{};
    const V3 v = k.type == Link::revolute ? cross(v3(k.o), z) : z;
    double* S = axes + 6 * col;
    S[0] = w.x, S[1] = w.y, S[2] = w.z, S[3] = v.x, S[4] = v.y, S[5] = v.z;
    const V3 v_tip = v + cross(w, p);
    double* Jc = jacobian.data() + 6 * col;
    Jc[0] = v_tip.x, Jc[1] = v_tip.y, Jc[2] = v_tip.z, Jc[3] = w.x, Jc[4] = w.y, Jc[5] = w.z;
    const V3 h = v3(k.h);
    gravity_torques(col) = -(dot(w, cross(h, g)) + k.M * dot(v, g));
    const V3 Fw = times(k.J, w) + cross(h, v), Fv = k.M * v - cross(h, w);
    const double F[6] = {Fw.x, Fw.y, Fw.z, Fv.x, Fv.y, Fv.z};
    double* Mcol = mass_matrix.data() + static_cast<Eigen::Index>(col) * dof_;
    for (int j = 0; j <= col; ++j) {
      const double* Sj = axes + 6 * j;
      const double m_jk = Sj[0] * F[0] + Sj[1] * F[1] + Sj[2] * F[2] + Sj[3] * F[3] + Sj[4] * F[4] + Sj[5] * F[5];
      Mcol[j] = m_jk;
      mass_matrix(col, j) = m_jk;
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
  V3 w{}, alpha{}, a{}, p_prev{};
  auto carried = [&](V3 r) { return a + cross(alpha, r) + cross(w, cross(w, r)); };
  for (Link& l : links_) {
    const V3 p = v3(l.p), z = v3(l.z), o = v3(l.o);
    if (l.type == Link::revolute) {
      const V3 a_o = carried(o - p_prev);  // the joint origin moves with the parent
      const V3 wz = qd(l.joint) * z;
      alpha = alpha + cross(w, wz);
      w = w + wz;
      const V3 r = p - o;
      a = a_o + cross(alpha, r) + cross(w, cross(w, r));
    } else if (l.type == Link::prismatic) {
      a = carried(p - p_prev) + 2.0 * cross(w, qd(l.joint) * z);
    } else {
      a = carried(p - p_prev);
    }
    p_prev = p;
    const V3 rc = times(l.R, v3(l.com));
    const V3 a_c = a + cross(alpha, rc) + cross(w, cross(w, rc));
    // R I_c Rᵀ x without forming it.
    auto inertia = [&l](V3 x) { return times(l.R, times(l.inertia_com, transpose_times(l.R, x))); };
    const V3 f = l.mass * a_c;
    const V3 n = inertia(alpha) + cross(w, inertia(w)) + cross(p + rc, f);
    store(f, l.f);
    store(n, l.n);
  }
  // Backward: the force and moment each joint transmits to the links beyond it.
  V3 F{}, N{};
  for (int s = static_cast<int>(links_.size()) - 1; s >= 0; --s) {
    const Link& l = links_[s];
    F = F + v3(l.f);
    N = N + v3(l.n);
    if (l.type == Link::revolute)
      coriolis_torques(l.joint) = dot(v3(l.z), N - cross(v3(l.o), F));
    else if (l.type == Link::prismatic)
      coriolis_torques(l.joint) = dot(v3(l.z), F);
  }
  return true;
}

bool RobotData::compute_coriolis_transpose_torques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                   const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  if (qd.size() != dof_ || !forward_pass(q)) return false;
  // Forward: the spatial velocity [ω; v0] (v0: the velocity of the point at the base origin), each joint's axis
  // rate Ṡ = [ω; v0] × S before the joint adds its own motion, each link's momentum [n; f] = I [ω; v0].
  V3 w{}, v0{};
  for (Link& l : links_) {
    if (l.type != Link::fixed) {
      const V3 z = v3(l.z);
      const V3 Sw = l.type == Link::revolute ? z : V3{};
      const V3 Sv = l.type == Link::revolute ? cross(v3(l.o), z) : z;
      store(cross(w, Sw), l.axis_rate_w);
      store(cross(w, Sv) + cross(v0, Sw), l.axis_rate_v);
      w = w + qd(l.joint) * Sw;
      v0 = v0 + qd(l.joint) * Sv;
    }
    const V3 c = v3(l.p) + times(l.R, v3(l.com));
    const V3 u = v0 + cross(w, c);  // the velocity of the CoM
    // About the base origin: n = R I_c Rᵀ ω + m c × (v0 + ω × c), f = m (v0 + ω × c).
    const V3 f = l.mass * u;
    store(f, l.f);
    store(times(l.R, times(l.inertia_com, transpose_times(l.R, w))) + cross(c, f), l.n);
  }
  // Backward: the momentum beyond each joint against its axis rate.
  V3 F{}, N{};
  for (int s = static_cast<int>(links_.size()) - 1; s >= 0; --s) {
    const Link& l = links_[s];
    F = F + v3(l.f);
    N = N + v3(l.n);
    if (l.type != Link::fixed)
      coriolis_transpose_torques(l.joint) = dot(v3(l.axis_rate_w), N) + dot(v3(l.axis_rate_v), F);
  }
  return true;
}

}  // namespace seaic
