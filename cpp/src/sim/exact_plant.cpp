#include "seaic/sim/exact_plant.hpp"

#include <cmath>
#include <limits>

#include "detail/small_dense.hpp"
#include "seaic/errors.hpp"

namespace seaic {

ExactPlant::ExactPlant(const RobotModel& model, bool gravity)
    : q(Eigen::VectorXd::Zero(model.dof())),
      qd(Eigen::VectorXd::Zero(model.dof())),
      data_(model),
      gravity_(gravity),
      factor_(Eigen::MatrixXd::Zero(model.dof(), model.dof())),
      inverse_diagonal_(Eigen::VectorXd::Zero(model.dof())),
      coulomb_(Eigen::VectorXd::Zero(model.dof())),
      viscous_(Eigen::VectorXd::Zero(model.dof())),
      rhs_(Eigen::VectorXd::Zero(model.dof())),
      qdd_(Eigen::VectorXd::Zero(model.dof())),
      q_saved_(Eigen::VectorXd::Zero(model.dof())),
      qd_saved_(Eigen::VectorXd::Zero(model.dof())),
      friction_(Eigen::VectorXd::Zero(model.dof())),
      slope_(Eigen::VectorXd::Zero(model.dof())) {}

void ExactPlant::set_friction(const Eigen::VectorXd& coulomb, const Eigen::VectorXd& viscous) {
  const Eigen::Index n = q.size();
  auto expand = [n](const Eigen::VectorXd& v) -> Eigen::VectorXd {
    if (v.size() == 1) return Eigen::VectorXd::Constant(n, v(0));
    if (v.size() != n) throw InvalidParameter("friction", "expected 1 or " + std::to_string(n) + " values");
    return v;
  };
  const Eigen::VectorXd c = expand(coulomb), v = expand(viscous);
  if (!c.allFinite() || !v.allFinite() || (c.array() < 0).any() || (v.array() < 0).any())
    throw InvalidParameter("friction", "every value must be finite and >= 0");
  coulomb_ = c;
  viscous_ = v;
}

bool ExactPlant::advance(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt, int substeps,
                         const Eigen::Ref<const Eigen::VectorXd>& tau_ext, const Eigen::Vector3d& tip_force) noexcept {
  const Eigen::Index n = factor_.rows();  // the model's joint count (q and qd are public: checked too)
  if (q.size() != n || qd.size() != n || tau.size() != n || tau_ext.size() != n || substeps < 1 || !(dt > 0.0) ||
      !tip_force.allFinite())
    return false;
  const bool pushed = !tip_force.isZero(0.0);
  q_saved_ = q;
  qd_saved_ = qd;
  const double h = dt / substeps;
  bool factored = true;
  for (int s = 0; s < substeps; ++s) {
    // compute_coriolis_torques runs on compute_all's link poses; both fail only on a wrong size (checked above).
    if (!(factored = data_.compute_all(q) && data_.compute_coriolis_torques(q, qd))) break;
    // Friction c·tanh(q̇/0.01) + b q̇, linearly implicit: its slope F' (up to c/0.01 at rest, 100 c) goes into the
    // matrix, (M + h F') q̈ = rhs(q̇). Explicit, a light joint with Coulomb friction chattered at rest (h F'/M > 2:
    // unstable) and fed energy a real friction never does.
    bool rubbing = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double t = coulomb_(i) != 0.0 ? std::tanh(qd(i) / 0.01) : 0.0;
      friction_(i) = coulomb_(i) * t + viscous_(i) * qd(i);
      slope_(i) = coulomb_(i) * (1.0 - t * t) / 0.01 + viscous_(i);
      rubbing |= slope_(i) != 0.0;
    }
    rhs_ = tau + tau_ext - data_.coriolis_torques - friction_;
    if (gravity_) rhs_ -= data_.gravity_torques;
    if (pushed) rhs_.noalias() += data_.jacobian.topRows<3>().transpose() * tip_force;
    if (rubbing) data_.mass_matrix.diagonal() += h * slope_;
    if (!(factored = solve_mass_matrix())) break;
    qd += h * qdd_;
    // The work of the friction applied: f(q̇) + F'·(q̇⁺ − q̇) = f(q̇) + h F' q̈, over the step at q̇⁺.
    for (Eigen::Index i = 0; i < n; ++i) friction_work_ += h * (friction_(i) + h * slope_(i) * qdd_(i)) * qd(i);
    q += h * qd;
  }
  if (!factored || !q.allFinite() || !qd.allFinite()) {
    q = q_saved_;
    qd = qd_saved_;
    return false;
  }
  return true;
}

bool ExactPlant::solve_mass_matrix() noexcept {
  const auto& M = data_.mass_matrix;
  const Eigen::Index n = q.size();
  return dense::with_dof(n, [&](auto size) {
    constexpr int N = decltype(size)::value;
    if (!dense::cholesky<N>(M.data(), M.outerStride(), n, factor_.data(), inverse_diagonal_.data())) return false;
    dense::cholesky_solve<N>(factor_.data(), inverse_diagonal_.data(), n, rhs_.data(), qdd_.data());
    return true;
  });
}

double ExactPlant::kinetic_energy() noexcept {
  if (qd.size() != factor_.rows() || !data_.compute_all(q)) return std::numeric_limits<double>::quiet_NaN();
  const auto& M = data_.mass_matrix;
  return 0.5 * dense::with_dof(q.size(), [&](auto size) {
           return dense::symmetric_quadratic_form<decltype(size)::value>(M.data(), M.outerStride(), q.size(),
                                                                         qd.data());
         });
}

}  // namespace seaic
