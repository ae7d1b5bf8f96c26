// Safety on any arm (issue 9): the energy overdraft fault and its safe stop, the rate limit on the controller's
// torque only (never on gravity compensation, and across resets and non-latched faults), light links, the
// independent monitor, and mutants that the invariant checker must catch.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "alloc_counter.hpp"
#include "invariant_checker.hpp"
#include "plant.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/control/monitor_config.hpp"
#include "seaic/control/spatial_spring.hpp"
#include "seaic/model/algorithms.hpp"
#include "seaic/model/kdl_dynamics.hpp"
#include "seaic/safety/energy_monitor.hpp"
#include "test_util.hpp"

using seaic::Controller;
using seaic::ControllerParams;
using seaic::RobotData;
using seaic::RobotModel;
using seaic_test::elbow_low;

namespace {

Eigen::Matrix4d moved(const RobotModel& m, const Eigen::VectorXd& q, const Eigen::Vector3d& dp) {
  RobotData d(m);
  Eigen::Matrix4d H = seaic::forward_kinematics(m, d, q);
  H.topRightCorner<3, 1>() += dp;
  return H;
}

}  // namespace

TEST(Safety, OverdraftLatchesAFaultWhoseOutputIsGravityCompensationAndDissipativeDamping) {
  const RobotModel m = seaic_test::lwr4();
  ControllerParams p = ControllerParams::paper(7);
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, 0.6);
  p.tank_epsilon = 0.5;
  p.energy_limit = p.power_limit = false;
  Controller c(m, p);
  const Eigen::VectorXd q = elbow_low(), zero = Eigen::VectorXd::Zero(7);
  c.set_reference(moved(m, q, {0.0, 0.2, 0.0}));
  c.reset(q);
  const Eigen::VectorXd tau0 = c.step(q, zero) - c.telemetry().gravity_torque;  // the spring pulls
  ASSERT_FALSE(c.telemetry().status.fault);
  // The host's next sample comes with the arm moved far along that torque (a stalled loop, a jump in q):
  // the tanks pay τ_o·Δq > what they hold. Beyond overdraft_tolerance that is a latched fault.
  const Eigen::VectorXd q1 = q + 0.5 * tau0.normalized();
  Eigen::VectorXd qd = 0.3 * tau0.normalized();
  const Eigen::VectorXd tau = c.step(q1, qd);
  const seaic::Telemetry& t = c.telemetry();
  EXPECT_TRUE(t.status.fault);
  EXPECT_EQ(t.status.fault_code, seaic::Fault::energy_overdraft);
  EXPECT_GT(t.total_tank_deficit, 1e-3);
  EXPECT_NEAR(t.tank_deficit.sum(), t.total_tank_deficit, 1e-15);
  EXPECT_EQ(t.tank_energy.minCoeff(), 0.0);
  // Safe stop: Ĝ(q) plus damping that removes energy (and is paid by no tank).
  RobotData d(m);
  EXPECT_LT((tau - seaic::gravity_torques(m, d, q1) - t.damping_torque).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(t.damping_torque.dot(qd), 0.0);
  EXPECT_NEAR(t.delivered_power, t.damping_torque.dot(qd), 1e-12);
  EXPECT_EQ(t.potential_energy, 0.0);
  EXPECT_TRUE(std::isfinite(t.position_error) && std::isfinite(t.kinetic_energy));  // no stale telemetry
  // Latched: good input does not clear it; reset does.
  c.step(q1, zero);
  EXPECT_EQ(c.telemetry().status.fault_code, seaic::Fault::energy_overdraft);
  c.reset(q1);
  c.step(q1, zero);
  EXPECT_FALSE(c.telemetry().status.fault);
  EXPECT_EQ(c.telemetry().total_tank_deficit, 0.0);
}

TEST(Safety, TorqueRateLimitNeverStarvesGravityCompensation) {
  // 10 N·m/s while holding a pose with gravity: the controller's part is rate-limited, Ĝ(q) is not.
  const RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  ControllerParams p = ControllerParams::paper(7);
  p.torque_rate_limit = 10.0;
  Controller c(m, p);
  seaic_test::ExactPlant plant(m, true);
  plant.q = elbow_low();
  plant.qd = Eigen::VectorXd::Zero(7);
  const Eigen::Matrix4d H0 = moved(m, plant.q, Eigen::Vector3d::Zero());
  c.set_reference(H0);
  c.reset(plant.q);
  seaic_test::InvariantChecker checker(std::make_shared<const RobotModel>(m), p, plant.q);
  double drift = 0;
  Eigen::VectorXd previous = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::VectorXd q = plant.q, qd = plant.qd;
    const Eigen::VectorXd tau = c.step(q, qd);
    const seaic::Telemetry& t = c.telemetry();
    ASSERT_EQ(checker.check(c, k * 1e-3, q, qd, tau, t), "") << "step " << k;
    const Eigen::VectorXd tau_o = tau - t.gravity_torque;
    EXPECT_LE((tau_o - previous).cwiseAbs().maxCoeff(), 10.0 * 1e-3 * (1 + 1e-12)) << "step " << k;
    previous = tau_o;
    drift = std::max(drift, (t.tip_pose.topRightCorner<3, 1>() - H0.topRightCorner<3, 1>()).norm());
    plant.advance(tau, 1e-3, 2, Eigen::VectorXd::Zero(7));
  }
  EXPECT_LT(drift, 0.01);
}

TEST(Safety, TorqueRateLimitHoldsAfterResetAndAcrossNonLatchedFaults) {
  const RobotModel m = seaic_test::lwr4();
  ControllerParams p = ControllerParams::paper(7);
  p.torque_rate_limit = 1000.0;  // 1 N·m per 1 ms step
  p.energy_limit = p.power_limit = false;
  p.gravity_compensation = false;
  Controller c(m, p);
  const Eigen::VectorXd q = elbow_low(), zero = Eigen::VectorXd::Zero(7);
  c.reset(q);
  c.step(q, zero);  // no reference yet: a non-latched fault
  ASSERT_EQ(c.telemetry().status.fault_code, seaic::Fault::no_reference);
  c.set_reference(moved(m, q, {0.0, 0.3, 0.0}));  // about 120 N·m wanted at once
  Eigen::VectorXd previous = c.telemetry().torque;
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd tau = c.step(q, zero);
    EXPECT_LE((tau - previous).cwiseAbs().maxCoeff(), 1.0 + 1e-12) << "step " << k;
    EXPECT_TRUE(c.telemetry().status.torque_rate_limit_active);
    previous = tau;
  }
  // A reset keeps the last torque sent: the next step ramps from it, not from zero or at a jump.
  c.reset(q);
  c.set_reference(moved(m, q, {0.0, -0.3, 0.0}));
  const Eigen::VectorXd tau = c.step(q, zero);
  EXPECT_LE((tau - previous).cwiseAbs().maxCoeff(), 1.0 + 1e-12);
  EXPECT_GT(previous.cwiseAbs().maxCoeff(), 4.0);
}

TEST(Safety, TorqueLimitBelowGravityRaisesAFlag) {
  const RobotModel m = seaic_test::lwr4();
  ControllerParams p = ControllerParams::paper(7);
  RobotData d(m);
  const Eigen::VectorXd q = elbow_low();
  const Eigen::VectorXd G = seaic::gravity_torques(m, d, q);
  p.torque_limit = (G.cwiseAbs() * 0.5).cwiseMax(1.0);
  Controller c(m, p);
  c.set_reference(moved(m, q, Eigen::Vector3d::Zero()));
  c.reset(q);
  const Eigen::VectorXd tau = c.step(q, Eigen::VectorXd::Zero(7));
  const seaic::Telemetry& t = c.telemetry();
  EXPECT_TRUE(t.status.gravity_limited);
  // The gravity compensation sent is Ĝ within ±torque_limit; at rest on the reference the controller's part is 0,
  // inside its box: nothing of it was clipped.
  EXPECT_FALSE(t.status.torque_limit_active);
  for (int i = 0; i < 7; ++i) {
    EXPECT_DOUBLE_EQ(t.gravity_torque(i), std::clamp(G(i), -p.torque_limit(i), p.torque_limit(i))) << i;
    EXPECT_NEAR(tau(i), t.gravity_torque(i), 1e-9) << i;
  }
  EXPECT_LE((tau.cwiseAbs() - p.torque_limit).maxCoeff(), 1e-12);
}

TEST(Safety, GravityCutByATorqueLimitIsNotPowerTheControllerDelivers) {
  // A2 and A4 limited to half of what holds them: the arm falls. The part of Ĝ a limit cuts is gravity the arm is
  // left to (the plant's potential energy), not energy the controller delivers: its own part τ − gravity_torque
  // keeps every invariant (no power while T ≥ E_max, P ≤ P_max, the tanks' balance, no deficit), by its numbers and
  // by the monitor's (which subtracts its own Ĝ within the same limits). Before, τ_o was forced to lim − Ĝ on the
  // cut joints: power into a falling arm, billed to the tanks until the overdraft stop.
  const RobotModel m = seaic_test::lwr4();
  ControllerParams p = ControllerParams::paper(7);
  p.E_max = 0.5;
  RobotData d(m);
  const Eigen::VectorXd q0 = elbow_low();
  const Eigen::VectorXd G = seaic::gravity_torques(m, d, q0);
  p.torque_limit = Eigen::VectorXd::Constant(7, 200.0);
  p.torque_limit(1) = 0.5 * std::abs(G(1));
  p.torque_limit(3) = 0.5 * std::abs(G(3));
  Controller c(m, p);
  seaic_test::ExactPlant plant(m, true);
  plant.q = q0;
  plant.qd = Eigen::VectorXd::Zero(7);
  c.set_reference(moved(m, q0, Eigen::Vector3d::Zero()));
  c.reset(plant.q);
  seaic_test::InvariantChecker checker(std::make_shared<const RobotModel>(m), p, plant.q);
  int cut = 0;
  double max_T = 0;
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 1500; ++k) {
    const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
    const seaic::Telemetry& t = c.telemetry();
    cut += t.status.gravity_limited;
    max_T = std::max(max_T, t.kinetic_energy);
    const std::string broke = checker.check(c, k * p.period, plant.q, plant.qd, tau, t);
    ASSERT_EQ(broke, "") << "step " << k;
    ASSERT_TRUE(plant.advance(tau, p.period, 1, none));
  }
  EXPECT_GT(cut, 100);              // the limits did cut gravity compensation
  EXPECT_GT(max_T, 2.0 * p.E_max);  // and the arm fell: its energy is gravity's
  // Then a latched fault (a non-finite sample) while it still falls: the stop, clipped within the limits with gravity
  // cut, delivers no power by the controller's measure on any step, and neither path allocates.
  c.step(Eigen::VectorXd::Constant(7, std::nan("")), plant.qd);
  ASSERT_TRUE(c.telemetry().status.fault);
  seaic::Telemetry out(7);
  std::size_t allocations = 0;
  int clipped = 0, cut_after = 0;
  for (int k = 0; k < 500; ++k) {
    {
      seaic_test::AllocationCounter counter;
      c.step(plant.q, plant.qd, out);
      allocations += counter.count_this_thread();
    }
    ASSERT_TRUE(out.status.fault) << k;
    cut_after += out.status.gravity_limited;
    clipped += out.status.torque_limit_active;
    const double power = (out.torque - out.gravity_torque).dot(plant.qd);
    ASSERT_LE(power, 1e-12 * (1.0 + out.torque.norm() * plant.qd.norm())) << "step " << k;
    ASSERT_TRUE(plant.advance(out.torque, p.period, 1, none));
  }
  EXPECT_GT(cut_after, 100);
  EXPECT_GT(clipped, 100);
  if (seaic_test::allocation_counting_available()) EXPECT_EQ(allocations, 0u);
  std::cout << "[safety/gravity cut] " << cut << " steps cut, T_k up to " << max_T << " J; after the fault " << clipped
            << " of 500 steps clipped the stop\n";
}

TEST(Safety, BareLinksOfTheLwrWithThePapersGainsStayBoundedWithoutDeficit) {
  // The LWR 4+'s links without drives (A6 moves 7e-5 kg·m²) and B = 50 I: b Δt / M ≈ 700 on the last joint.
  for (bool limits : {true, false}) {
    const RobotModel m = seaic_test::lwr4();
    ControllerParams p = ControllerParams::paper(7);
    p.energy_limit = p.power_limit = limits;
    Controller c(m, p);
    seaic_test::ExactPlant plant(m, true);
    plant.q = elbow_low();
    plant.qd = Eigen::VectorXd::Zero(7);
    const Eigen::Matrix4d H = moved(m, plant.q, {0.0, 0.1, 0.0});
    c.set_reference(H);
    c.reset(plant.q);
    seaic_test::InvariantChecker checker(std::make_shared<const RobotModel>(m), p, plant.q);
    double max_T = 0;
    for (int k = 0; k < 8000; ++k) {
      const Eigen::VectorXd q = plant.q, qd = plant.qd;
      const Eigen::VectorXd tau = c.step(q, qd);
      ASSERT_EQ(checker.check(c, k * 1e-3, q, qd, tau, c.telemetry()), "") << "limits " << limits << ", step " << k;
      max_T = std::max(max_T, plant.kinetic_energy());
      plant.advance(tau, 1e-3, 4, Eigen::VectorXd::Zero(7));
    }
    EXPECT_LT(c.telemetry().position_error, 0.005) << "limits " << limits;
    if (limits) EXPECT_LE(max_T, 1.02 * p.E_max);
    EXPECT_GT(checker.capped, 1000);  // the bound acted
    std::cout << "[safety/bare LWR links] limits " << (limits ? "on" : "off") << ": max kinetic energy " << max_T
              << " J, final error " << c.telemetry().position_error << " m, steps with the damping bound acting "
              << checker.capped << "\n";
  }
}

TEST(Monitor, FlagsAPlantedViolationAtTheRightStep) {
  // The arm moves towards a reference 30 cm away; a test double sends 100 N·m more than the controller on joint
  // 1, in the direction of its motion, from step 300 on: the monitor's power check fires at that very sample,
  // its tank ledger when the extra work has used up the tank's initial energy.
  const RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  ControllerParams p = ControllerParams::paper(7);
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, 1.0);
  Controller c(m, p);
  seaic::EnergyMonitor monitor(m, seaic::monitor_config(p));
  seaic_test::ExactPlant plant(m, true);
  plant.q = elbow_low();
  plant.qd = Eigen::VectorXd::Zero(7);
  c.set_reference(moved(m, plant.q, {0.0, 0.3, 0.0}));
  c.reset(plant.q);
  monitor.reset(plant.q);
  const int planted = 300;
  // The test's own ledger per joint: the initial energy less Σ (τ sent − Ĝ)(k−1)·Δq.
  Eigen::VectorXd ledger = Eigen::VectorXd::Constant(7, 1.0), held = Eigen::VectorXd::Zero(7), q_previous = plant.q;
  long tank_step = -1;
  for (int k = 0; k < 3000; ++k) {
    ledger -= held.cwiseProduct(plant.q - q_previous);
    if (tank_step < 0 && ledger.minCoeff() < -1e-9) tank_step = k;
    Eigen::VectorXd tau = c.step(plant.q, plant.qd);
    if (k == planted) ASSERT_GT(std::abs(plant.qd(0)), 0.03);  // 100 N·m then delivers more than 3 W
    if (k >= planted) tau(0) += 100.0 * (plant.qd(0) >= 0 ? 1.0 : -1.0);
    const bool clean = monitor.update(k * 1e-3, plant.q, plant.qd, tau, c.telemetry().potential_energy);
    if (k < planted) ASSERT_TRUE(clean) << "step " << k;
    held = tau - c.telemetry().gravity_torque;
    q_previous = plant.q;
    plant.advance(tau, 1e-3, 2, Eigen::VectorXd::Zero(7));
  }
  const seaic::MonitorReport& r = monitor.report();
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.power.first_step, planted);
  EXPECT_NEAR(r.power.first_time, planted * 1e-3, 1e-12);
  EXPECT_GT(r.tank.count, 0);
  EXPECT_GT(tank_step, planted);
  EXPECT_EQ(r.tank.first_step, tank_step);
  if (r.energy.count > 0) EXPECT_GT(r.energy.first_step, planted);  // the extra torque then speeds the arm up
}

TEST(Monitor, AgreesWithACleanRunAndCountsBadInput) {
  const RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  const ControllerParams p = ControllerParams::paper(7);
  Controller c(m, p);
  seaic::EnergyMonitor monitor(m, seaic::monitor_config(p));
  seaic_test::ExactPlant plant(m, true);
  plant.q = elbow_low();
  plant.qd = Eigen::VectorXd::Zero(7);
  c.set_reference(moved(m, plant.q, {0.1, 0.1, -0.1}));
  c.reset(plant.q);
  monitor.reset(plant.q);
  double worst_T = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
    ASSERT_TRUE(monitor.update(k * 1e-3, plant.q, plant.qd, tau, c.telemetry().potential_energy)) << k;
    worst_T = std::max(worst_T, std::abs(monitor.kinetic_energy() - c.telemetry().kinetic_energy));
    EXPECT_LT((monitor.tank_ledger() - c.telemetry().tank_energy).cwiseAbs().maxCoeff(), 1e-9);
    plant.advance(tau, 1e-3, 2, Eigen::VectorXd::Zero(7));
  }
  EXPECT_LT(worst_T, 1e-12);
  EXPECT_TRUE(monitor.report().ok());
  EXPECT_NEAR(monitor.report().delivered_energy, c.telemetry().delivered_energy, 1e-9);
  Eigen::VectorXd bad = plant.q;
  bad(3) = NAN;
  EXPECT_FALSE(monitor.update(3.0, bad, plant.qd, Eigen::VectorXd::Zero(7), 0.0));
  EXPECT_EQ(monitor.report().energy.count, 1);
  EXPECT_FALSE(monitor.update(3.001, plant.q.head(6), plant.qd, Eigen::VectorXd::Zero(7), 0.0));
  seaic::MonitorConfig bad_config = seaic::monitor_config(p);
  bad_config.P_max = -1;
  EXPECT_THROW(seaic::EnergyMonitor(m, bad_config), seaic::InvalidParameter);
}

// The checker must fail on the defects it exists to catch: streams from a real run with one defect planted.
TEST(InvariantChecker, CatchesMutants) {
  const auto m = std::make_shared<const RobotModel>(seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia()));
  const ControllerParams p = ControllerParams::paper(7);
  enum Mutant { none, kinetic_identity, kinetic_no_half, hidden_deficit, extra_torque, negative_tank, energy_above };
  for (Mutant mutant :
       {none, kinetic_identity, kinetic_no_half, hidden_deficit, extra_torque, negative_tank, energy_above}) {
    Controller c(m, p);
    seaic_test::ExactPlant plant(*m, true);
    plant.q = elbow_low();
    plant.qd = Eigen::VectorXd::Constant(7, 0.2);
    c.set_reference(moved(*m, plant.q, {0.0, 0.15, 0.0}));
    c.reset(plant.q);
    seaic_test::InvariantChecker checker(m, p, plant.q);
    std::string first;
    for (int k = 0; k < 1500 && first.empty(); ++k) {
      const Eigen::VectorXd q = plant.q, qd = plant.qd;
      Eigen::VectorXd tau = c.step(q, qd);
      seaic::Telemetry t = c.telemetry();
      const bool now = k >= 500;
      if (now && mutant == kinetic_identity) t.kinetic_energy = 0.5 * qd.squaredNorm();
      if (now && mutant == kinetic_no_half) t.kinetic_energy *= 2.0;
      if (now && mutant == hidden_deficit) t.tank_energy(2) += 1e-3;  // a tank reporting more than it holds
      if (now && mutant == extra_torque) tau(1) += 2.0;
      if (now && mutant == negative_tank) t.tank_energy(0) = -1e-6;
      if (now && mutant == energy_above) t.potential_energy = p.E_max;  // energy over the limit while T_k > 0
      first = checker.check(c, k * 1e-3, q, qd, tau, t);
      plant.advance(tau, 1e-3, 2, Eigen::VectorXd::Zero(7));
    }
    if (mutant == none)
      EXPECT_EQ(first, "");
    else
      EXPECT_NE(first, "") << "mutant " << mutant << " was not caught";
  }
}

TEST(Robustness, AWrongSizeRecordIsRefusedWithoutLatching) {
  const RobotModel m = seaic_test::lwr4();
  Controller c(m, ControllerParams::paper(7));
  const Eigen::VectorXd q = elbow_low(), zero = Eigen::VectorXd::Zero(7);
  c.set_reference(moved(m, q, Eigen::Vector3d::Zero()));
  c.reset(q);
  seaic::Telemetry wrong(6), right(7);
  EXPECT_FALSE(c.step(q, zero, wrong));
  EXPECT_TRUE(wrong.status.fault);
  EXPECT_EQ(wrong.status.fault_code, seaic::Fault::wrong_size);
  EXPECT_TRUE(c.step(q, zero, right));  // not latched
  EXPECT_FALSE(right.status.fault);
}

TEST(Robustness, SwitchingTheTanksOffStillBillsThePeriodTheyPaidFor) {
  const RobotModel m = seaic_test::lwr4();
  ControllerParams p = ControllerParams::paper(7);
  p.energy_limit = p.power_limit = false;
  Controller c(m, p);
  const Eigen::VectorXd q = elbow_low(), zero = Eigen::VectorXd::Zero(7);
  c.set_reference(moved(m, q, {0.0, 0.1, 0.0}));
  c.reset(q);
  const Eigen::VectorXd tau_o = c.step(q, zero) - c.telemetry().gravity_torque;  // sent through the tanks
  const Eigen::VectorXd before = c.tanks().energy();
  ControllerParams off = p;
  off.tanks = false;
  c.set_params(off);
  const Eigen::VectorXd q1 = q + 1e-3 * tau_o.normalized();
  c.step(q1, zero);
  EXPECT_LT((c.tanks().energy() - (before - tau_o.cwiseProduct(q1 - q))).cwiseAbs().maxCoeff(), 1e-15);
  const Eigen::VectorXd after = c.tanks().energy();
  c.step(q1 + (q1 - q), zero);  // the torque of the last step was not paid by the tanks: frozen now
  EXPECT_EQ(c.tanks().energy(), after);
}

TEST(Payload, RunTimePayloadEqualsAPayloadLinkAndKdl) {
  seaic::Payload pl;
  pl.mass = 1.3;
  pl.com = Eigen::Vector3d(0.02, -0.01, 0.08);
  pl.inertia = Eigen::Vector3d(0.004, 0.005, 0.003).asDiagonal();
  seaic::LoadOptions o;
  o.payload = pl;
  const RobotModel bare = seaic_test::lwr4(),
                   loaded = RobotModel::from_urdf_file(SEAIC_LWR4_URDF, "lwr_base_link", "lwr_7_link", o);
  RobotData run(bare), at_load(loaded);
  seaic::KdlDynamics kdl(bare);
  run.set_payload(pl);
  kdl.set_payload(pl);
  std::mt19937 rng(3);
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = seaic_test::random_q(bare, rng);
    run.compute_all(q);
    at_load.compute_all(q);
    ASSERT_TRUE(kdl.compute_mass_matrix(q) && kdl.compute_gravity_torques(q));
    EXPECT_LT((run.mass_matrix - at_load.mass_matrix).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((run.gravity_torques - at_load.gravity_torques).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((kdl.mass_matrix - at_load.mass_matrix).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((kdl.gravity_torques - at_load.gravity_torques).cwiseAbs().maxCoeff(), 1e-12);
  }
  run.set_payload(seaic::Payload());  // removed again
  RobotData plain(bare);
  plain.compute_all(elbow_low());
  run.compute_all(elbow_low());
  EXPECT_LT((run.mass_matrix - plain.mass_matrix).cwiseAbs().maxCoeff(), 1e-15);
  seaic::Payload bad = pl;
  bad.inertia(0, 0) = 0.1;  // breaks the triangle inequality
  EXPECT_THROW(bad.validate(), seaic::InvalidParameter);
}

TEST(Posture, TheTorqueIsMinusTheGradientAndTheEnergyIsInsideTheBudget) {
  const RobotModel m = seaic_test::lwr4();
  ControllerParams p = ControllerParams::paper(7);
  p.K_q = Eigen::VectorXd::LinSpaced(7, 5.0, 40.0).asDiagonal();
  p.q_rest = elbow_low();
  p.tanks = p.gravity_compensation = p.power_limit = false;
  p.energy_limit = false;
  Controller c(m, p);
  const Eigen::Matrix4d H = moved(m, elbow_low(), Eigen::Vector3d::Zero());
  c.set_reference(H);
  Eigen::VectorXd q = elbow_low();
  q(2) += 0.2;  // the elbow turned: the tip moves too, but the posture spring adds its own torque
  c.reset(q);
  const Eigen::VectorXd tau = c.step(q, Eigen::VectorXd::Zero(7));
  // −∂(V_spring + V_q)/∂q by central differences.
  const seaic::SpatialSpring spring(p.K_o, p.K_t, p.K_c);
  RobotData d(m);
  auto V = [&](const Eigen::VectorXd& x) {
    const Eigen::VectorXd e = x - p.q_rest;
    return spring.energy(H.inverse() * seaic::forward_kinematics(m, d, x)) + 0.5 * e.dot(p.K_q * e);
  };
  Eigen::VectorXd grad(7);
  for (int j = 0; j < 7; ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp(j) += 1e-6;
    qm(j) -= 1e-6;
    grad(j) = (V(qp) - V(qm)) / 2e-6;
  }
  EXPECT_LT((tau + grad).norm(), 1e-6 * grad.norm());
  EXPECT_NEAR(c.telemetry().posture_energy, 0.5 * 0.2 * 0.2 * p.K_q(2, 2), 1e-12);
  // With the energy limit on, the posture spring is scaled with the spatial one: E_tot = E_max exactly.
  p.energy_limit = true;
  p.E_max = 0.3;
  c.set_params(p);
  c.step(q, Eigen::VectorXd::Zero(7));
  EXPECT_NEAR(c.telemetry().total_energy, 0.3, 1e-12);
  EXPECT_LT(c.telemetry().energy_scale, 1.0);
}

// A dropped cycle: the drive holds the command it was sent (gravity compensation at the q it was computed for).
// mark_held() makes the monitor bill that command's τ_o = τ − Ĝ(q_sent) over the held period, not τ − Ĝ(q_now).
TEST(Monitor, BillsAHeldCommandWithTheTauItWasSentWith) {
  const RobotModel m = seaic_test::lwr4();
  seaic::MonitorConfig cfg;
  cfg.tank_initial_energy = Eigen::VectorXd::Constant(1, 5.0);
  seaic::KdlDynamics kdl(m);
  const Eigen::VectorXd q0 = elbow_low(), qd = Eigen::VectorXd::Constant(7, 0.1);
  const Eigen::VectorXd q1 = q0 + 0.01 * qd, q2 = q1 + 0.01 * qd;
  ASSERT_TRUE(kdl.compute_gravity_torques(q0));
  const Eigen::VectorXd tau_o = Eigen::VectorXd::LinSpaced(7, -2.0, 3.0), tau = tau_o + kdl.gravity_torques;
  for (bool held : {true, false}) {
    seaic::EnergyMonitor monitor(m, cfg);
    monitor.reset(q0);
    monitor.update(0.0, q0, qd, tau, 0.0);
    if (held) monitor.mark_held();
    monitor.update(0.01, q1, qd, tau, 0.0);  // the same torque: the command held (or sent again at q1)
    monitor.update(0.02, q2, qd, tau, 0.0);
    ASSERT_TRUE(kdl.compute_gravity_torques(q1));
    const Eigen::VectorXd second = held ? tau_o : (tau - kdl.gravity_torques).eval();
    const Eigen::VectorXd expected =
        Eigen::VectorXd::Constant(7, 5.0) - tau_o.cwiseProduct(q1 - q0) - second.cwiseProduct(q2 - q1);
    EXPECT_LT((monitor.tank_ledger() - expected).cwiseAbs().maxCoeff(), 1e-12) << "held " << held;
  }
}

TEST(Safety, AProtectiveStopBrakesTheJointsThatHaveRoomWhenGravityIsCutOnAnother) {
  // A2 limited to half of what holds it (gravity cut there: the arm sags about it) and the wrist thrown at 2 rad/s;
  // a protective stop at once. A2 has no room for a brake that pushes it the way gravity needs, and a single κ sized
  // on it would be 0 for every joint: the wrist would never be braked. Left out of κ (clipped, power capped at 0),
  // the brake stops the wrist within 0.1 s and never delivers power, by the controller's measure and the monitor's
  // (whose energy check the throw itself breaks: the wrist starts above E_max).
  const RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  ControllerParams p = ControllerParams::paper(7);
  RobotData d(m);
  const Eigen::VectorXd q0 = elbow_low();
  const Eigen::VectorXd G = seaic::gravity_torques(m, d, q0);
  p.torque_limit = (Eigen::VectorXd(7) << 176, 176, 100, 100, 100, 38, 38).finished();
  p.torque_limit(1) = 0.5 * std::abs(G(1));
  Controller c(m, p);
  seaic_test::ExactPlant plant(m, true);
  plant.q = q0;
  plant.qd = Eigen::VectorXd::Zero(7);
  plant.qd(4) = 2.0;
  plant.qd(5) = -2.0;
  c.set_reference(moved(m, q0, Eigen::Vector3d::Zero()));
  c.reset(plant.q);
  c.protective_stop(Controller::StopCategory::category_2);
  seaic::EnergyMonitor monitor(m, seaic::monitor_config(p));
  monitor.reset(plant.q);
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(7);
  int cut = 0;
  double wrist = 0.0;
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
    const seaic::Telemetry& t = c.telemetry();
    ASSERT_TRUE(t.status.stopping) << "step " << k;
    cut += t.status.gravity_limited;
    const double power = (tau - t.gravity_torque).dot(plant.qd);
    ASSERT_LE(power, 1e-9) << "step " << k;
    monitor.update(k * p.period, plant.q, plant.qd, tau, t.potential_energy);
    ASSERT_TRUE(plant.advance(tau, p.period, 4, none));
    wrist = std::max(std::abs(plant.qd(4)), std::abs(plant.qd(5)));
  }
  EXPECT_EQ(cut, 100);
  EXPECT_LT(wrist, 0.05) << "the wrist was not braked";
  EXPECT_EQ(monitor.report().power.count + monitor.report().tank.count, 0)
      << monitor.report().power.count << " " << monitor.report().tank.count << " " << monitor.report().energy.count;
  EXPECT_LE(monitor.report().max_delivered_power, 1e-9) << "the monitor saw the stop deliver power";
  std::cout << "[safety/stop with gravity cut] the wrist at " << wrist << " rad/s after 0.1 s\n";
}
