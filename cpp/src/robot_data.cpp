#include "seaic/robot_data.hpp"

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>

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

RobotData::RobotData(const RobotModel& model)
    : dof_(model.dof()),
      chain_(model.shared_chain()),
      solvers_(std::make_unique<Solvers>(*chain_, model.gravity(), model.dof())) {
  jacobian.setZero(6, dof_);
  mass_matrix.setZero(dof_, dof_);
  gravity_torques.setZero(dof_);
  coriolis_torques.setZero(dof_);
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

}  // namespace seaic
