// A test plant: the arm's own rigid-body model M(q) q̈ + C(q, q̇) q̇ + G(q) = τ + τ_ext, with M including the
// model's armature (give the plant the model with the drives' rotor inertia), integrated with semi-implicit
// Euler sub-steps over each held control period. Gravity is included when `gravity` is set.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "seaic/robot_data.hpp"
#include "seaic/robot_model.hpp"

namespace seaic_test {

class ExactPlant {
 public:
  explicit ExactPlant(const seaic::RobotModel& model, bool gravity = false) : data_(model), gravity_(gravity) {}

  /// Advances by dt with the torque held, in `substeps` steps.
  void advance(const Eigen::VectorXd& tau, double dt, int substeps, const Eigen::VectorXd& tau_ext) {
    const double h = dt / substeps;
    for (int s = 0; s < substeps; ++s) {
      data_.compute_all(q);
      data_.compute_coriolis_torques(q, qd);
      Eigen::VectorXd rhs = tau + tau_ext - data_.coriolis_torques;
      if (gravity_) rhs -= data_.gravity_torques;
      const Eigen::VectorXd qdd = data_.mass_matrix.llt().solve(rhs);
      qd += h * qdd;
      q += h * qd;
    }
  }
  /// ½ q̇ᵀ M q̇ (M with armature).
  double kinetic_energy() {
    data_.compute_all(q);
    return 0.5 * qd.dot(data_.mass_matrix * qd);
  }

  Eigen::VectorXd q, qd;

 private:
  seaic::RobotData data_;
  bool gravity_;
};

}  // namespace seaic_test
