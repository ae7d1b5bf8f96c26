// A test plant: the arm's own rigid-body model M(q) q̈ + C(q, q̇) q̇ = τ + τ_ext, plus drive (rotor)
// inertia on the diagonal, integrated with semi-implicit Euler sub-steps over each held control period.
// Gravity (the model's own G(q)) is included when `gravity` is set.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "seaic/robot_data.hpp"
#include "seaic/robot_model.hpp"

namespace seaic_test {

/// Reflected rotor inertia of the LWR 4+ drives, kg·m² (parameters.md, S4; A1 and A2 taken as 2.0).
inline Eigen::VectorXd lwr4_drive_inertia() {
  Eigen::VectorXd a(7);
  a << 2.0, 2.0, 2.01, 1.92, 0.776, 0.391, 0.399;
  return a;
}

class ExactPlant {
 public:
  ExactPlant(const seaic::RobotModel& model, Eigen::VectorXd drive_inertia, bool gravity = false)
      : model_(model), data_(model), armature_(std::move(drive_inertia)), gravity_(gravity) {}

  /// Advances by dt with the torque held, in `substeps` steps.
  void advance(const Eigen::VectorXd& tau, double dt, int substeps, const Eigen::VectorXd& tau_ext) {
    const double h = dt / substeps;
    for (int s = 0; s < substeps; ++s) {
      data_.compute_mass_matrix(q);
      data_.compute_coriolis_torques(q, qd);
      Eigen::MatrixXd M = data_.mass_matrix;
      M.diagonal() += armature_;
      Eigen::VectorXd rhs = tau + tau_ext - data_.coriolis_torques;
      if (gravity_) {
        data_.compute_gravity_torques(q);
        rhs -= data_.gravity_torques;
      }
      const Eigen::VectorXd qdd = M.llt().solve(rhs);
      qd += h * qdd;
      q += h * qd;
    }
  }
  /// ½ q̇ᵀ (M + diag(armature)) q̇.
  double kinetic_energy() {
    data_.compute_mass_matrix(q);
    return 0.5 * qd.dot(data_.mass_matrix * qd) + 0.5 * qd.dot(armature_.cwiseProduct(qd));
  }

  Eigen::VectorXd q, qd;

 private:
  const seaic::RobotModel& model_;
  seaic::RobotData data_;
  Eigen::VectorXd armature_;
  bool gravity_;
};

}  // namespace seaic_test
