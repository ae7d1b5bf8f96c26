// Model error (issue 25): a plant whose drives carry less inertia than the controller's model. The stop is bounded
// on the links alone and removes energy from any such plant; ControllerParams::armature_certainty declares the
// lightest plant the step counts on; a period whose work exceeds the most it could do on that plant is caught at
// once and the links take over; an overdraft names its joint.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "plant.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/errors.hpp"
#include "seaic/model/algorithms.hpp"
#include "test_util.hpp"

using seaic::Controller;
using seaic::ControllerParams;
using seaic::RobotData;
using seaic::RobotModel;
using seaic_test::elbow_low;

namespace {

constexpr double kDt = 1e-3;

// The LWR 4+ as the controller models it: the links plus the drives' reflected inertia.
RobotModel modelled() {
  return seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
}
// The plant: the same links with `ratio` times the drives.
RobotModel plant_with(double ratio) {
  return seaic_test::lwr4().with_armature(ratio * seaic_test::lwr4_drive_inertia());
}

Eigen::Matrix4d tip_pose(const RobotModel& m, const Eigen::VectorXd& q) {
  RobotData d(m);
  return seaic::forward_kinematics(m, d, q);
}

struct Outcome {
  double max_kinetic = 0, kinetic_at_fault = std::numeric_limits<double>::quiet_NaN(), max_after_fault = 0;
  double kinetic_2s_after_fault = std::numeric_limits<double>::quiet_NaN(), max_unforeseen = -1e300;
  int fault_step = -1, fallback_step = -1, mismatch_joint = -1;
  seaic::Fault fault = seaic::Fault::none;
};

// The paper's gains on the modelled LWR, tracking a 0.1 m sine in y from the elbow-low pose, on a plant with
// `ratio` times the drives; `latch_at` (s) sends a NaN reference there (a latched fault: the stop).
Outcome track(double ratio, const ControllerParams& p, double duration, double latch_at = -1.0) {
  const RobotModel m = modelled();
  Controller c(m, p);
  seaic_test::ExactPlant plant(plant_with(ratio), true);
  plant.q = elbow_low();
  plant.qd = Eigen::VectorXd::Zero(7);
  const Eigen::Matrix4d H0 = tip_pose(m, plant.q);
  c.reset(plant.q);
  Outcome r;
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(7);
  const int steps = static_cast<int>(duration / kDt);
  for (int k = 0; k < steps; ++k) {
    Eigen::Matrix4d H = H0;
    H(1, 3) += 0.1 * std::sin(2.0 * M_PI * k * kDt / 4.0);
    if (latch_at >= 0.0 && k >= static_cast<int>(latch_at / kDt)) H(0, 3) = std::numeric_limits<double>::quiet_NaN();
    c.set_reference(H);
    const double T = plant.kinetic_energy();
    const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
    const seaic::Telemetry& t = c.telemetry();
    r.max_kinetic = std::max(r.max_kinetic, T);
    if (std::isfinite(t.unforeseen_work)) r.max_unforeseen = std::max(r.max_unforeseen, t.unforeseen_work);
    if (t.status.inertia_fallback && r.fallback_step < 0) {
      r.fallback_step = k;
      r.mismatch_joint = t.inertia_mismatch_joint;
    }
    if (t.status.fault && r.fault_step < 0) {
      r.fault_step = k;
      r.fault = t.status.fault_code;
      r.kinetic_at_fault = T;
    }
    if (r.fault_step >= 0) {
      r.max_after_fault = std::max(r.max_after_fault, T);
      if (k == r.fault_step + 2000) r.kinetic_2s_after_fault = T;
    }
    EXPECT_TRUE(plant.advance(tau, kDt, 4, none)) << "step " << k;
  }
  return r;
}

}  // namespace

TEST(PlantMismatch, TheStopRemovesEnergyFromAPlantWithoutItsDrives) {
  // The regression: the model's drives, a plant without them (PyBullet's, or a URDF without <dynamics>).
  // The stop's damping, bounded on the links alone, must never pump: after the fault the plant's energy only falls.
  for (double certainty : {1.0, 0.0}) {
    ControllerParams p = ControllerParams::paper(7);
    p.armature_certainty = certainty;
    p.inertia_mismatch_tolerance = 1e300;  // no fallback: the stop alone
    const Outcome r = track(0.0, p, 3.5, 0.5);
    // c = 1: the held damping pumps and the tanks are overdrawn within milliseconds (with the arm holding
    // hundreds of kJ); c = 0: nothing goes wrong until the NaN reference at 0.5 s.
    ASSERT_EQ(r.fault, certainty == 1.0 ? seaic::Fault::energy_overdraft : seaic::Fault::nonfinite_reference);
    EXPECT_LE(r.max_after_fault, r.kinetic_at_fault + 0.05) << "certainty " << certainty;
    EXPECT_LT(r.kinetic_2s_after_fault, 1e-3) << "certainty " << certainty;
    std::cout << "[plant mismatch/stop] certainty " << certainty << ": kinetic energy " << r.kinetic_at_fault
              << " J at the fault, at most " << r.max_after_fault << " J after it, " << r.kinetic_2s_after_fault
              << " J 2 s later\n";
  }
}

TEST(PlantMismatch, ALighterPlantThanDeclaredIsCaughtInItsFirstPeriodsAndTheLinksTakeOver) {
  ControllerParams p = ControllerParams::paper(7);  // armature_certainty 1: the model is trusted
  const Outcome r = track(0.0, p, 3.0);
  ASSERT_GE(r.fallback_step, 0);
  EXPECT_LE(r.fallback_step, 10);
  EXPECT_GE(r.mismatch_joint, 4);  // a wrist joint: the links move ~1e-3 of what the drives add there
  EXPECT_LT(r.mismatch_joint, 7);
  EXPECT_EQ(r.fault_step, -1);
  EXPECT_LE(r.max_kinetic, 1.02 * p.E_max);
  // Without the fallback, the held damping pumps until the tanks are overdrawn: the check that cannot pass blind.
  p.inertia_mismatch_tolerance = 1e300;
  const Outcome blind = track(0.0, p, 0.2);
  EXPECT_EQ(blind.fault, seaic::Fault::energy_overdraft);
  EXPECT_GT(blind.kinetic_at_fault, 10.0);
  EXPECT_LE(blind.max_after_fault, blind.kinetic_at_fault + 0.05);  // and the stop does not pump on
  std::cout << "[plant mismatch/fallback] caught at step " << r.fallback_step << " (joint " << r.mismatch_joint + 1
            << "), max kinetic energy " << r.max_kinetic << " J; blind: energy_overdraft at step " << blind.fault_step
            << " with " << blind.kinetic_at_fault << " J in the arm\n";
}

TEST(PlantMismatch, APlantWithinTheDeclaredRangeNeverExceedsTheForesight) {
  // c at or below the plant's share of the drives: no fallback, no fault, E_max held on the plant's own energy,
  // and every period's work within the foresight on M_lo (the bound the detection relies on).
  for (const auto& [ratio, certainty] :
       std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.1, 0.1}, {0.5, 0.5}, {0.5, 0.1}, {1.0, 1.0}, {2.0, 1.0}}) {
    ControllerParams p = ControllerParams::paper(7);
    p.armature_certainty = certainty;
    const Outcome r = track(ratio, p, 3.0);
    EXPECT_EQ(r.fault_step, -1) << "ratio " << ratio << ", certainty " << certainty;
    EXPECT_EQ(r.fallback_step, -1) << "ratio " << ratio << ", certainty " << certainty;
    EXPECT_LE(r.max_unforeseen, p.inertia_mismatch_tolerance) << "ratio " << ratio << ", certainty " << certainty;
    EXPECT_LE(r.max_kinetic, 1.02 * p.E_max) << "ratio " << ratio << ", certainty " << certainty;
  }
}

TEST(PlantMismatch, TheDampingBoundHoldsOnTheDeclaredPlant) {
  // B_a from the damping torque of unit velocities (β = 1): Δt·eig(M_lo⁻¹ B_a) ≤ damping_bound on M_lo =
  // links + c·drives, and (so that the check can fail) above it on the links when c = 1.
  const RobotModel m = modelled();
  const Eigen::VectorXd q = elbow_low(), A = seaic_test::lwr4_drive_inertia();
  RobotData d(m);
  ASSERT_TRUE(d.compute_all(q));
  for (double certainty : {0.0, 0.3, 1.0}) {
    ControllerParams p = ControllerParams::paper(7);
    p.armature_certainty = certainty;
    p.power_limit = p.energy_limit = false;
    Controller c(m, p);
    c.set_reference(tip_pose(m, q));
    Eigen::MatrixXd Ba(7, 7);
    for (int j = 0; j < 7; ++j) {
      c.reset(q);
      c.step(q, Eigen::VectorXd::Unit(7, j));
      Ba.col(j) = -c.telemetry().damping_torque;
    }
    Eigen::MatrixXd M_lo = d.mass_matrix;
    M_lo.diagonal() -= (1.0 - certainty) * A;
    Eigen::MatrixXd M_links = d.mass_matrix;
    M_links.diagonal() -= A;
    const double on_declared =
        kDt * Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Ba + Ba.transpose()), M_lo)
                  .eigenvalues()
                  .maxCoeff();
    const double on_links =
        kDt * Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Ba + Ba.transpose()), M_links)
                  .eigenvalues()
                  .maxCoeff();
    EXPECT_LE(on_declared, p.damping_bound * (1.0 + 1e-9)) << "certainty " << certainty;
    if (certainty == 1.0) EXPECT_GT(on_links, 2.0);  // the model's bound would pump on the bare links
    if (certainty == 0.0) EXPECT_LE(on_links, p.damping_bound * (1.0 + 1e-9));
  }
}

TEST(PlantMismatch, AnOverdraftNamesItsJoint) {
  const RobotModel m = modelled();
  ControllerParams p = ControllerParams::paper(7);
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, 0.6);
  p.tank_epsilon = 0.5;
  p.energy_limit = p.power_limit = false;
  Controller c(m, p);
  const Eigen::VectorXd q = elbow_low(), zero = Eigen::VectorXd::Zero(7);
  Eigen::Matrix4d H = tip_pose(m, q);
  H(1, 3) += 0.2;
  c.set_reference(H);
  c.reset(q);
  const Eigen::VectorXd tau0 = c.step(q, zero) - c.telemetry().gravity_torque;
  EXPECT_EQ(c.telemetry().overdraft_joint, -1);
  Eigen::VectorXd jump = Eigen::VectorXd::Zero(7);
  Eigen::Index strongest = 0;
  tau0.cwiseAbs().maxCoeff(&strongest);
  jump(strongest) = 0.5 * (tau0(strongest) > 0 ? 1.0 : -1.0);  // only this joint moves along its torque
  c.step(q + jump, zero);
  ASSERT_EQ(c.telemetry().status.fault_code, seaic::Fault::energy_overdraft);
  EXPECT_EQ(c.telemetry().overdraft_joint, strongest);
  // A jump in q with the velocity still zero is a host's glitch, not a pumping mode (no joint came out faster):
  // the overdraft stop answers it, the inertia check does not take the plant for lighter.
  EXPECT_FALSE(c.telemetry().status.inertia_fallback);
  EXPECT_EQ(c.telemetry().inertia_mismatch_joint, -1);
  c.reset(q);
  c.step(q, zero);
  EXPECT_EQ(c.telemetry().overdraft_joint, -1);
  EXPECT_FALSE(c.telemetry().status.inertia_fallback);
}

TEST(PlantMismatch, BadCertaintyAndToleranceAreRefusedByName) {
  ControllerParams p = ControllerParams::paper(7);
  for (double bad : {-0.1, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    p.armature_certainty = bad;
    try {
      p.validate(7);
      ADD_FAILURE() << "armature_certainty " << bad << " accepted";
    } catch (const seaic::InvalidParameter& e) {
      EXPECT_NE(std::string(e.what()).find("armature_certainty"), std::string::npos) << e.what();
    }
  }
  p.armature_certainty = 0.5;
  p.inertia_mismatch_tolerance = -1.0;
  EXPECT_THROW(p.validate(7), seaic::InvalidParameter);
}

namespace {
struct PayloadOutcome {
  double first_report = -1.0;  // s
  double error_at_end = 0.0;   // payload_error_N
  bool reported_when_matched = false;
};

// The modelled LWR at rest at the elbow-low pose; the plant carries `carried`, the controller is told `told`.
PayloadOutcome hold_with_payload(double carried, double told) {
  const RobotModel m = modelled();
  ControllerParams p = ControllerParams::paper(7);
  p.contact.observer_gain = 50.0;
  p.contact.payload_threshold = 5.0;
  p.payload.mass = told;
  p.payload.com = Eigen::Vector3d(0.0, 0.0, 0.05);
  Controller c(m, p);
  seaic_test::ExactPlant plant(m, true);
  seaic::Payload load;
  load.mass = carried;
  load.com = Eigen::Vector3d(0.0, 0.0, 0.05);
  plant.set_payload(load);
  plant.q = elbow_low();
  plant.qd = Eigen::VectorXd::Zero(7);
  c.set_reference(tip_pose(m, plant.q));
  c.reset(plant.q);
  PayloadOutcome out;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
    const seaic::Telemetry& t = c.telemetry();
    if (t.status.payload_mismatch && out.first_report < 0.0) out.first_report = k * kDt;
    out.error_at_end = t.payload_error_N;
    EXPECT_TRUE(plant.advance(tau, kDt, 4, Eigen::VectorXd::Zero(7)));
  }
  return out;
}
}  // namespace

TEST(PlantMismatch, APayloadToldButNotCarriedOrCarriedButNotToldIsReportedWithinASecondAtRest) {
  const double weight = 2.0 * 9.81;
  const PayloadOutcome missing = hold_with_payload(0.0, 2.0), unknown = hold_with_payload(2.0, 0.0),
                       matched = hold_with_payload(2.0, 2.0);
  EXPECT_GE(missing.first_report, 0.0);
  EXPECT_LE(missing.first_report, 1.0);
  EXPECT_NEAR(missing.error_at_end, -weight, 0.05 * weight);  // lighter than declared
  EXPECT_GE(unknown.first_report, 0.0);
  EXPECT_LE(unknown.first_report, 1.0);
  EXPECT_NEAR(unknown.error_at_end, weight, 0.05 * weight);  // heavier than declared
  EXPECT_LT(matched.first_report, 0.0);
  EXPECT_NEAR(matched.error_at_end, 0.0, 0.05 * weight);
  std::cout << "[plant mismatch/payload] 2 kg told, none carried: reported after " << missing.first_report
            << " s, error " << missing.error_at_end << " N; carried, not told: " << unknown.first_report << " s, "
            << unknown.error_at_end << " N; matched: " << matched.error_at_end << " N\n";
}
