#include "seaic/model/kdl_dynamics.hpp"

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>

#include <cmath>
#include <vector>

namespace seaic {

struct KdlDynamics::Solvers {
  Solvers(const KDL::Chain& chain, const Eigen::Vector3d& g, int n)
      : fk(chain), jac(chain), dyn(chain, KDL::Vector(g.x(), g.y(), g.z())), q(n), qd(n), out(n), J(n), M(n) {}
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::ChainDynParam dyn;
  KDL::JntArray q, qd, out;
  KDL::Jacobian J;
  KDL::JntSpaceInertiaMatrix M;
  KDL::Frame frame;
  // compute_energy_terms(): each segment's inertia (the tip's with the payload), and per call its weight as a
  // wrench about the base origin and (movable joints) its joint's unit twist about the base origin.
  std::vector<KDL::RigidBodyInertia> inertias;
  std::vector<KDL::Wrench> weights;
  std::vector<KDL::Twist> axes;
};

KdlDynamics::KdlDynamics(const RobotModel& model)
    : dof_(model.dof()),
      chain_(model.shared_chain()),
      solvers_(std::make_unique<Solvers>(*chain_, model.gravity(), model.dof())),
      armature_(model.armature()),
      gravity_(model.gravity()) {
  jacobian.setZero(6, dof_);
  mass_matrix.setZero(dof_, dof_);
  gravity_torques.setZero(dof_);
  coriolis_torques.setZero(dof_);
  Jc_.setZero(3, dof_);
  Jw_.setZero(3, dof_);
  JwI_.setZero(dof_, 3);
  for (const KDL::Segment& seg : chain_->segments) solvers_->inertias.push_back(seg.getInertia());
  solvers_->weights.resize(chain_->segments.size());
  solvers_->axes.resize(chain_->segments.size());
}

void KdlDynamics::set_payload(const Payload& payload) noexcept {
  payload_ = payload;
  has_payload_ = payload.mass > 0.0 || !payload.inertia.isZero(0.0);
  const Eigen::Matrix3d& I = payload.inertia;
  const KDL::RotationalInertia Ic(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
  const KDL::RigidBodyInertia carried(payload.mass, KDL::Vector(payload.com.x(), payload.com.y(), payload.com.z()), Ic);
  solvers_->inertias.back() = chain_->segments.back().getInertia() + carried;
}

bool KdlDynamics::payload_jacobians(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!compute_jacobian(q)) return false;
  const Eigen::Vector3d r = tip_pose.topLeftCorner<3, 3>() * payload_.com;  // tip origin -> payload CoM, base axes
  Jw_ = jacobian.bottomRows<3>();
  Jc_ = jacobian.topRows<3>();
  for (int j = 0; j < dof_; ++j) Jc_.col(j) += Jw_.col(j).cross(r);  // v_c = v_tip + ω × r
  return true;
}

KdlDynamics::~KdlDynamics() = default;

bool KdlDynamics::load_q(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (q.size() != dof_) return false;
  solvers_->q.data = q;
  return true;
}

bool KdlDynamics::compute_forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!load_q(q) || solvers_->fk.JntToCart(solvers_->q, solvers_->frame) < 0) return false;
  const KDL::Frame& f = solvers_->frame;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) tip_pose(r, c) = f.M(r, c);
    tip_pose(r, 3) = f.p(r);
  }
  tip_pose.row(3) << 0, 0, 0, 1;
  return true;
}

bool KdlDynamics::compute_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!compute_forward_kinematics(q) || solvers_->jac.JntToJac(solvers_->q, solvers_->J) < 0) return false;
  jacobian = solvers_->J.data;
  return true;
}

bool KdlDynamics::compute_mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!load_q(q) || solvers_->dyn.JntToMass(solvers_->q, solvers_->M) < 0) return false;
  mass_matrix = solvers_->M.data;
  mass_matrix.diagonal() += armature_;
  if (has_payload_) {
    if (!payload_jacobians(q)) return false;
    const Eigen::Matrix3d R = tip_pose.topLeftCorner<3, 3>();
    const Eigen::Matrix3d I = R * payload_.inertia * R.transpose();
    mass_matrix.noalias() += payload_.mass * Jc_.transpose() * Jc_;
    JwI_.noalias() = Jw_.transpose() * I;  // into the workspace: a nested product would allocate a temporary
    mass_matrix.noalias() += JwI_ * Jw_;
  }
  return true;
}

bool KdlDynamics::compute_gravity_torques(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (!load_q(q) || solvers_->dyn.JntToGravity(solvers_->q, solvers_->out) < 0) return false;
  gravity_torques = solvers_->out.data;
  if (has_payload_) {
    if (!payload_jacobians(q)) return false;
    gravity_torques.noalias() -= payload_.mass * Jc_.transpose() * gravity_;
  }
  return true;
}

bool KdlDynamics::compute_energy_terms(const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  if (!load_q(q) || qd.size() != dof_) return false;
  const KDL::Vector g(gravity_.x(), gravity_.y(), gravity_.z());
  KDL::Frame F = KDL::Frame::Identity();  // base -> the current segment's tip frame
  KDL::Twist v = KDL::Twist::Zero();      // its twist: base axes, reference point at the base origin
  double T = 0.0;
  const std::size_t ns = chain_->segments.size();
  // Forward: frames and twists, each segment's kinetic energy in its own frame, its weight about the base origin.
  for (std::size_t s = 0, j = 0; s < ns; ++s) {
    const KDL::Segment& seg = chain_->segments[s];
    const bool moves = seg.getJoint().getType() != KDL::Joint::Fixed;
    const double qj = moves ? q(static_cast<Eigen::Index>(j)) : 0.0;
    if (moves) {
      // The joint's unit twist about the base origin, from its axis and origin in the parent's frame (RobotModel's
      // joints have KDL's scale 1 and offset 0): rotational [o × z; z], translational [z; 0].
      const KDL::Joint& joint = seg.getJoint();
      const KDL::Vector z = F.M * joint.JointAxis();
      const bool rotational = joint.getType() <= KDL::Joint::RotZ;
      solvers_->axes[s] =
          rotational ? KDL::Twist((F * joint.JointOrigin()) * z, z) : KDL::Twist(z, KDL::Vector::Zero());
      v += solvers_->axes[s] * qd(static_cast<Eigen::Index>(j));
      ++j;
    }
    F = F * seg.pose(qj);
    const KDL::RigidBodyInertia& I = solvers_->inertias[s];
    const KDL::Twist v_local = F.Inverse(v);
    T += 0.5 * KDL::dot(v_local, I * v_local);
    const KDL::Vector c = F * (I.getMass() > 0.0 ? I.getCOG() : KDL::Vector::Zero());
    const KDL::Vector weight = I.getMass() * g;
    solvers_->weights[s] = KDL::Wrench(weight, c * weight);
  }
  // Backward: the weight beyond each joint, projected on its axis.
  KDL::Wrench W = KDL::Wrench::Zero();
  for (std::size_t s = ns, j = static_cast<std::size_t>(dof_); s-- > 0;) {
    W += solvers_->weights[s];
    if (chain_->segments[s].getJoint().getType() != KDL::Joint::Fixed)
      gravity_torques(static_cast<Eigen::Index>(--j)) = -KDL::dot(solvers_->axes[s], W);
  }
  kinetic_energy = T + 0.5 * qd.cwiseAbs2().dot(armature_);
  return std::isfinite(kinetic_energy) && gravity_torques.allFinite();
}

bool KdlDynamics::compute_coriolis_torques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                           const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  if (!load_q(q) || qd.size() != dof_) return false;
  solvers_->qd.data = qd;
  if (solvers_->dyn.JntToCoriolis(solvers_->q, solvers_->qd, solvers_->out) < 0) return false;
  coriolis_torques = solvers_->out.data;
  return true;
}

}  // namespace seaic
