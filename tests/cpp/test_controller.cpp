// The multi-DOF controller on the LWR 4+: the torque is the spring's energy gradient, λ and β follow
// (19) and (22), the tanks balance exactly and never go below zero, the step allocates nothing.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "alloc_counter.hpp"
#include "plant.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/control/monitor_config.hpp"
#include "seaic/errors.hpp"
#include "seaic/model/algorithms.hpp"
#include "seaic/safety/energy_monitor.hpp"
#include "test_util.hpp"

using seaic::Controller;
using seaic::ControllerParams;
using seaic::RobotData;
using seaic::RobotModel;
using seaic::SpatialSpring;
using seaic_test::lwr4;
using seaic_test::random_q;

namespace {

using seaic_test::elbow_low;

Eigen::Matrix4d pose_of(const RobotModel& m, const Eigen::VectorXd& q) {
  RobotData d(m);
  return seaic::forward_kinematics(m, d, q);
}

Eigen::Matrix4d offset(const Eigen::Matrix4d& H, const Eigen::Vector3d& dp, const Eigen::Vector3d& rot) {
  Eigen::Matrix4d out = H;
  out.topRightCorner<3, 1>() += dp;
  if (rot.norm() > 0)
    out.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(rot.norm(), rot.normalized()).toRotationMatrix() * H.topLeftCorner<3, 3>();
  return out;
}

ControllerParams spring_only() {
  ControllerParams p = ControllerParams::paper(7);
  p.energy_limit = p.power_limit = p.tanks = p.gravity_compensation = false;
  return p;
}

// V(q): the spring energy of the tip against the reference, from the model's pose.
double spring_energy(const RobotModel& m, RobotData& d, const SpatialSpring& s, const Eigen::Matrix4d& H_v0,
                     const Eigen::VectorXd& q) {
  return s.energy(H_v0.inverse() * seaic::forward_kinematics(m, d, q));
}

// ∂V/∂q by central differences (h = 1e-6 rad).
Eigen::VectorXd spring_energy_gradient(const RobotModel& m, RobotData& d, const SpatialSpring& s,
                                       const Eigen::Matrix4d& H_v0, const Eigen::VectorXd& q) {
  Eigen::VectorXd grad(q.size());
  const double h = 1e-6;
  for (int j = 0; j < q.size(); ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp(j) += h;
    qm(j) -= h;
    grad(j) = (spring_energy(m, d, s, H_v0, qp) - spring_energy(m, d, s, H_v0, qm)) / (2 * h);
  }
  return grad;
}

}  // namespace

TEST(Controller, TorqueIsMinusTheGradientOfTheSpringEnergy) {
  // Damping off (q̇ = 0), gravity, limits and tanks off: τ = −∂V(q)/∂q through the whole arm.
  const RobotModel m = lwr4();
  RobotData d(m);
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 30; ++trial) {
    ControllerParams p = spring_only();
    p.K_t = Eigen::Vector3d(800, 1200, 1000).asDiagonal();
    p.K_o = Eigen::Vector3d(90, 110, 100).asDiagonal();
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) p.K_c(i, j) = p.K_c(j, i) = 10.0 * n(rng);
    Controller c(m, p);
    const Eigen::VectorXd q = random_q(m, rng);
    const Eigen::Matrix4d H_v0 = offset(pose_of(m, q), 0.1 * Eigen::Vector3d(n(rng), n(rng), n(rng)),
                                        0.4 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    ASSERT_TRUE(c.set_reference(H_v0));
    c.reset(q);
    const Eigen::VectorXd tau = c.step(q, Eigen::VectorXd::Zero(7));
    ASSERT_FALSE(c.telemetry().status.fault);
    const SpatialSpring s(p.K_o, p.K_t, p.K_c);
    const Eigen::VectorXd grad = spring_energy_gradient(m, d, s, H_v0, q);
    EXPECT_LT((tau + grad).norm(), 1e-6 * std::max(1.0, grad.norm())) << "trial " << trial;
    EXPECT_NEAR(c.telemetry().initial_potential_energy, spring_energy(m, d, s, H_v0, q), 1e-12);
  }
}

TEST(Controller, EnergyScaleFollowsEquation19) {
  const RobotModel m = lwr4();
  RobotData d(m);
  ControllerParams p = ControllerParams::paper(7);
  p.power_limit = false;
  p.tanks = false;
  Controller c(m, p);
  const Eigen::VectorXd q = elbow_low();
  const Eigen::Matrix4d H = pose_of(m, q);
  const SpatialSpring s(p.K_o, p.K_t, p.K_c);
  const Eigen::MatrixXd M = seaic::mass_matrix(m, d, q);
  enum Branch { one, partial, zero };
  struct Case {
    Eigen::Vector3d dp, rot;
    double speed;
    Branch branch;
  };
  const Case cases[] = {
      {{0.02, 0, 0}, {0, 0, 0}, 0.0, one},           // V_pi = 0.2 J < E_max: λ = 1
      {{0.05, 0, 0}, {0, 0, 0}, 0.0, partial},       // V_pi = 1.25 J: λ = E_max / V_pi
      {{0, 0.03, 0.01}, {0.2, 0, 0}, 0.3, partial},  // both kinetic and spring energy
      {{0.05, 0, 0}, {0, 0, 0}, 3.0, zero},          // kinetic energy alone above E_max: λ = 0
  };
  for (const Case& k : cases) {
    const Eigen::Matrix4d H_v0 = offset(H, k.dp, k.rot);
    ASSERT_TRUE(c.set_reference(H_v0));
    c.reset(q);
    const Eigen::VectorXd qd = Eigen::VectorXd::Constant(7, k.speed);
    c.step(q, qd);
    const auto& t = c.telemetry();
    const double T_k = 0.5 * qd.dot(M * qd);
    const double V_pi = s.energy(H_v0.inverse() * H);
    const double lambda = T_k + V_pi <= p.E_max ? 1.0 : std::clamp((p.E_max - T_k) / V_pi, 0.0, 1.0);
    EXPECT_NEAR(t.kinetic_energy, T_k, 1e-12);
    EXPECT_NEAR(t.initial_potential_energy, V_pi, 1e-12);
    EXPECT_NEAR(t.energy_scale, lambda, 1e-12);
    // Each constructed state lands in the branch it was built for.
    if (k.branch == one) EXPECT_EQ(t.energy_scale, 1.0);
    if (k.branch == partial) EXPECT_TRUE(t.energy_scale > 0.0 && t.energy_scale < 1.0) << t.energy_scale;
    if (k.branch == zero) EXPECT_GT(T_k, p.E_max);
    EXPECT_EQ(t.status.energy_limit_active, lambda < 1.0);
    if (lambda < 1.0 && T_k < p.E_max) EXPECT_NEAR(t.total_energy, p.E_max, 1e-12);
    if (T_k > p.E_max) {
      EXPECT_EQ(t.energy_scale, 0.0);
      EXPECT_EQ(t.spring_wrench.norm(), 0.0);
    }
    EXPECT_NEAR(t.potential_energy, lambda * V_pi, 1e-12);
  }
  // With the limit switched off between steps, λ = 1 whatever the energy.
  c.set_energy_limit(false);
  c.step(q, Eigen::VectorXd::Constant(7, 3.0));
  EXPECT_EQ(c.telemetry().energy_scale, 1.0);
  EXPECT_FALSE(c.telemetry().status.energy_limit_active);
}

TEST(Controller, DampingScaleFollowsEquation22) {
  // With the drives' armature in the model the sampled-data bound does not act at 1 kHz: β is eq. (22).
  const RobotModel m = lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  RobotData d(m);
  ControllerParams p = ControllerParams::paper(7);
  p.energy_limit = false;
  p.tanks = false;
  p.gravity_compensation = false;
  Controller c(m, p);
  const Eigen::VectorXd q = elbow_low();
  const Eigen::Matrix4d H_v0 = offset(pose_of(m, q), {0.0, 0.05, 0.0}, {0, 0, 0});
  ASSERT_TRUE(c.set_reference(H_v0));
  // The spring torque (independently: −∂V/∂q by finite differences), and a velocity along it.
  const SpatialSpring s(p.K_o, p.K_t, p.K_c);
  const Eigen::VectorXd tau_s = -spring_energy_gradient(m, d, s, H_v0, q);
  for (double speed : {0.001, 0.01, 0.05, 0.2}) {
    const Eigen::VectorXd qd = speed * tau_s.normalized();
    c.reset(q);
    c.step(q, qd);
    const auto& t = c.telemetry();
    const double P_s = tau_s.dot(qd), D = qd.dot(p.B * qd);
    const double beta = P_s - D <= p.P_max ? 1.0 : (P_s - p.P_max) / D;
    EXPECT_NEAR(t.damping_scale, beta, 1e-6 * beta) << speed;
    EXPECT_EQ(t.status.power_limit_active, beta > 1.0);
    EXPECT_FALSE(t.status.damping_capped);
    EXPECT_EQ(t.damping_cap_ratio, 1.0);
    EXPECT_GE(t.damping_scale, 1.0);
    if (beta > 1.0) {
      // P_c = P_max exactly, from the torque actually computed.
      EXPECT_NEAR(t.torque_before_tanks.dot(qd), p.P_max, 1e-12 * std::max(1.0, P_s));
      EXPECT_NEAR(t.controller_power, p.P_max, 1e-12 * std::max(1.0, P_s));
    } else {
      EXPECT_LE(t.controller_power, p.P_max);
    }
  }
}

namespace {
// A closed-loop run on the exact-model plant (with drive inertia) that makes the tanks work: the
// reference jumps, the limits are switched on and off, and a random external torque pushes the arm.
// Checks at every step that each tank equals its independent energy balance and is never below zero.
struct RunResult {
  double worst_balance = 0, lowest_tank = 1e9, deficit = 0;
  int depleted_steps = 0;
};
RunResult closed_loop_run(unsigned seed, int steps, double jitter) {
  const RobotModel m = lwr4();
  ControllerParams p = ControllerParams::paper(7);
  p.gravity_compensation = false;
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, 0.8);
  p.tank_epsilon = 0.5;
  Controller c(m, p);
  seaic_test::ExactPlant plant(m.with_armature(seaic_test::lwr4_drive_inertia()), false);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(1.0 - jitter, 1.0 + jitter);
  plant.q = elbow_low();
  plant.qd = Eigen::VectorXd::Zero(7);
  const Eigen::Matrix4d H0 = pose_of(m, plant.q);
  c.set_reference(H0);
  c.reset(plant.q);
  const Eigen::VectorXd H_initial = c.tanks().energy();
  Eigen::VectorXd paid = Eigen::VectorXd::Zero(7), held = Eigen::VectorXd::Zero(7), q_prev = plant.q;
  Eigen::VectorXd tau_ext = Eigen::VectorXd::Zero(7);
  RunResult r;
  for (int k = 0; k < steps; ++k) {
    if (k % 400 == 0) {
      c.set_reference(
          offset(H0, 0.1 * Eigen::Vector3d(n(rng), n(rng), n(rng)), 0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng))));
      c.set_energy_limit(k % 1200 != 0);
      c.set_power_limit(k % 800 != 0);
      for (int i = 0; i < 7; ++i) tau_ext(i) = 5.0 * n(rng);
    }
    const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
    const auto& t = c.telemetry();
    EXPECT_FALSE(t.status.fault);
    paid += held.cwiseProduct(plant.q - q_prev);  // independent sum of torque × joint increment
    const Eigen::VectorXd expected = H_initial - paid - c.tanks().discarded() + c.tanks().deficit();
    r.worst_balance = std::max(r.worst_balance, (t.tank_energy - expected).cwiseAbs().maxCoeff());
    r.lowest_tank = std::min(r.lowest_tank, t.tank_energy.minCoeff());
    r.depleted_steps += t.status.tank_depleted.any();
    held = tau;  // gravity compensation is off: all of the torque came from the tanks
    q_prev = plant.q;
    plant.advance(tau, 1e-3 * u(rng), 2, tau_ext);
  }
  r.deficit = c.tanks().deficit().sum();
  return r;
}
}  // namespace

TEST(Controller, TanksBalanceExactlyAndNeverGoBelowZero) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const RunResult r = closed_loop_run(seed, 20000, 0.0);
    EXPECT_LT(r.worst_balance, 1e-12) << "seed " << seed;
    EXPECT_GE(r.lowest_tank, 0.0) << "seed " << seed;
    EXPECT_EQ(r.deficit, 0.0) << "seed " << seed;
    EXPECT_GT(r.depleted_steps, 0) << "seed " << seed << ": the run must exercise depleted tanks";
  }
}

TEST(Controller, TanksStayNonNegativeWhenPeriodsVary) {
  // Joint increments up to ±50 % off the forecast: the guard's margin still keeps every tank ≥ 0.
  const RunResult r = closed_loop_run(7, 20000, 0.5);
  EXPECT_LT(r.worst_balance, 1e-12);
  EXPECT_GE(r.lowest_tank, 0.0);
  EXPECT_EQ(r.deficit, 0.0);
}

TEST(Controller, FaultOnNonFiniteInputIsLatchedUntilReset) {
  const RobotModel m = lwr4();
  RobotData d(m);
  Controller c(m, ControllerParams::paper(7));
  const Eigen::VectorXd q = elbow_low();
  c.set_reference(offset(pose_of(m, q), {0.05, 0, 0}, {0, 0, 0}));
  c.reset(q);
  c.step(q, Eigen::VectorXd::Zero(7));
  EXPECT_FALSE(c.telemetry().status.fault);
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(7);
  bad(3) = NAN;
  const Eigen::VectorXd tau = c.step(q, bad);
  EXPECT_TRUE(c.telemetry().status.fault);
  EXPECT_EQ(c.telemetry().status.fault_code, seaic::Fault::nonfinite_state);
  EXPECT_LT((tau - seaic::gravity_torques(m, d, q)).norm(), 1e-12);  // gravity compensation only
  c.step(q, Eigen::VectorXd::Zero(7));                               // good input again: still latched
  EXPECT_TRUE(c.telemetry().status.fault);
  Eigen::VectorXd nan_q = q;
  nan_q(0) = INFINITY;
  EXPECT_TRUE(c.step(nan_q, Eigen::VectorXd::Zero(7)).isZero());  // G(q) not finite: zero torque
  c.reset(q);
  c.step(q, Eigen::VectorXd::Zero(7));
  EXPECT_FALSE(c.telemetry().status.fault);
  Eigen::Matrix4d H = pose_of(m, q);
  H(0, 0) = NAN;
  EXPECT_FALSE(c.set_reference(H));
  c.step(q, Eigen::VectorXd::Zero(7));
  EXPECT_EQ(c.telemetry().status.fault_code, seaic::Fault::nonfinite_reference);
  H = pose_of(m, q);
  H.topLeftCorner<3, 3>() *= 1.1;
  EXPECT_FALSE(c.set_reference(H));
  c.reset(q);
  c.step(q, Eigen::VectorXd::Zero(7));
  EXPECT_EQ(c.telemetry().status.fault_code, seaic::Fault::invalid_reference);
  c.step(q.head(6), Eigen::VectorXd::Zero(7));
  EXPECT_TRUE(c.telemetry().torque.allFinite());
}

TEST(Controller, StepBeforeAnyReferenceFaultsWithoutLatching) {
  const RobotModel m = lwr4();
  Controller c(m, ControllerParams::paper(7));
  const Eigen::VectorXd q = elbow_low();
  c.reset(q);
  c.step(q, Eigen::VectorXd::Zero(7));
  EXPECT_EQ(c.telemetry().status.fault_code, seaic::Fault::no_reference);
  c.set_reference(pose_of(m, q));
  c.step(q, Eigen::VectorXd::Zero(7));
  EXPECT_FALSE(c.telemetry().status.fault);
}

TEST(Controller, StepAllocatesNothingOnAnyPath) {
  if (!seaic_test::allocation_counting_available()) GTEST_SKIP() << "malloc interposition unavailable";
  const RobotModel m = lwr4();
  ControllerParams p = ControllerParams::paper(7);
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, 0.6);
  p.tank_epsilon = 0.5;
  p.body_region = seaic::iso15066::region("chest");  // the collision estimate (stage 9) runs on every path
  Controller c(m, p);
  Controller no_ref(m, p);
  seaic::Telemetry external(7), wrong(6);
  const Eigen::VectorXd q = elbow_low(), q6 = q.head(6);
  const Eigen::Matrix4d H = pose_of(m, q);
  const Eigen::Matrix4d far = offset(H, {0.2, 0.1, 0}, {0.5, 0, 0});
  Eigen::Matrix4d nan_ref = H;
  nan_ref(1, 3) = NAN;
  Eigen::VectorXd qd(7), nan_qd = Eigen::VectorXd::Zero(7), zero = Eigen::VectorXd::Zero(7);
  qd << 0.3, -0.2, 0.4, 0.1, -0.5, 0.2, 0.3;
  nan_qd(2) = NAN;
  const Eigen::VectorXd slow = 0.01 * qd, fast = 3.0 * qd, q1 = q + 1e-4 * qd, q2 = q + 2e-4 * qd;
  // A velocity along the spring torque towards `far`: the spring delivers power, the power limit acts.
  Controller drain(m, p);
  drain.set_reference(far);
  drain.reset(q);
  drain.set_energy_limit(false);
  drain.step(q, zero);
  const Eigen::VectorXd along = 0.05 * drain.telemetry().torque_before_tanks.normalized();
  Eigen::VectorXd q_drain = q;
  // The same drain on a shared reservoir and on budgeted tanks (their refill runs).
  ControllerParams p_shared = p, p_budget = p;
  p_shared.tank_policy = seaic::TankPolicy::shared;
  p_shared.tank_initial_energy = Eigen::VectorXd::Constant(1, 0.03);  // a reservoir of 0.21 J, ε = 0.1 J
  p_shared.tank_epsilon = 0.1;
  p_budget.tank_policy = seaic::TankPolicy::budgeted;
  p_budget.tank_budget = 1e3;
  p_budget.tank_refill_power = 0.01;
  Controller pooled(m, p_shared), budget(m, p_budget);
  for (Controller* k : {&pooled, &budget}) {
    k->set_reference(far);
    k->set_energy_limit(false);
  }
  bool seen_refill = false, seen_pooled_depleted = false;
  // The contact stages: the observer, the TCP wrench, detection and a latched reaction, and the feedforward.
  ControllerParams p_contact = p;
  p_contact.contact.observer_gain = 100.0;
  p_contact.contact.force_threshold = 1.0;
  p_contact.contact.torque_threshold = Eigen::VectorXd::Constant(7, 2.0);
  p_contact.contact.reaction = seaic::ContactReaction::retract;
  p_contact.wrench_feedforward(5) = 2.0;
  Controller sensing(m, p_contact);
  sensing.set_reference(far);
  bool seen_contact = false, seen_reaction = false;
  bool seen_energy = false, seen_power = false, seen_depleted = false, seen_fault = false, seen_guard = false;
  bool seen_capped = false, seen_overdraft = false, seen_collision = false;
  // An overdraft: the tanks billed for a jump in q along the torque they passed.
  Controller overdrawn(m, p);
  overdrawn.set_reference(far);
  overdrawn.set_energy_limit(false);
  overdrawn.set_power_limit(false);
  overdrawn.reset(q);
  const Eigen::VectorXd jumped =
      q + 0.5 * (overdrawn.step(q, zero) - overdrawn.telemetry().gravity_torque).normalized();
  seaic::EnergyMonitor monitor(m, seaic::monitor_config(p));
  // Model error: a model with drives whose damping bound counts on 30 % of them (M_lo formed every step).
  ControllerParams p_uncertain = ControllerParams::paper(7);
  p_uncertain.armature_certainty = 0.3;
  p_uncertain.K_q = 10.0 * Eigen::MatrixXd::Identity(7, 7);  // and a posture spring (rest: where reset puts it)
  Controller uncertain(m.with_armature(seaic_test::lwr4_drive_inertia()), p_uncertain);
  uncertain.set_reference(far);
  bool seen_fallback = false, seen_posture = false;
  seaic_test::AllocationCounter counter;
  for (int i = 0; i < 100000; ++i) {
    switch (i % 10) {
      case 0:
        c.reset(q);
        c.set_reference(H);
        c.step(q, zero);
        break;  // at rest
      case 1:
        c.set_reference(far);
        c.step(q, slow);
        break;                                    // energy limit
      case 2: c.step(q1, qd); break;              // tanks draw
      case 3: c.step(q2, fast, external); break;  // caller-owned record
      case 4:
        c.set_energy_limit(i % 20 == 4);
        c.set_power_limit(i % 20 != 4);
        c.step(q, qd);
        break;
      case 5: c.step(q, nan_qd); break;  // fault
      case 6: c.step(q, qd); break;      // latched
      case 7:
        c.reset(q);
        c.set_reference(nan_ref);
        c.step(q, qd);
        break;  // reference fault
      case 8:
        c.reset(q);
        c.set_reference(H);
        c.step(q6, qd);
        c.step(q, qd, wrong);
        break;  // wrong sizes
      case 9:   // no reference; power limit, depletion
        no_ref.step(q, qd);
        if (i % 20000 == 9) {
          drain.reset(q);
          q_drain = q;
        }
        drain.step(q_drain, along);
        if (i % 20000 == 9) pooled.reset(q), budget.reset(q);
        pooled.step(q_drain, along);
        budget.step(q_drain, along);
        seen_refill |= budget.telemetry().refill_power > 0.0;
        if (i % 20000 == 9) sensing.reset(q);
        if (i % 4000 == 9) sensing.release_contact();
        sensing.step(q_drain, along);
        seen_contact |= sensing.telemetry().status.contact;
        seen_reaction |= sensing.telemetry().status.contact_reaction_active;
        seen_pooled_depleted |= pooled.telemetry().status.tank_depleted.all();
        q_drain += 1e-3 * along;
        break;
    }
    if (i % 1000 == 0) {  // the overdraft fault and its safe stop, and the monitor
      overdrawn.reset(q);
      overdrawn.step(q, zero);
      overdrawn.step(jumped, qd);
      seen_overdraft |= overdrawn.telemetry().status.fault_code == seaic::Fault::energy_overdraft;
      seen_fallback |= overdrawn.telemetry().status.inertia_fallback;
      uncertain.reset(q);
      uncertain.step(q, qd);
      uncertain.step(q1, qd);
      seen_posture |= uncertain.telemetry().posture_energy > 0.0;
      uncertain.step(q, nan_qd);  // its stop
      monitor.reset(q);
      monitor.update(0.0, q1, qd, overdrawn.telemetry().torque, 0.5);
    }
    const auto& s = (i % 10 == 3) ? external.status : (i % 10 == 9) ? drain.telemetry().status : c.telemetry().status;
    seen_capped |= s.damping_capped;
    seen_energy |= s.energy_limit_active;
    seen_power |= s.power_limit_active;
    seen_depleted |= s.tank_depleted.any();
    seen_fault |= s.fault;
    seen_guard |= s.tank_guard_active;
    seen_collision |= c.telemetry().collision_force > 0.0 && c.telemetry().reflected_mass > 0.0;
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(seen_collision);
  EXPECT_TRUE(seen_energy);
  EXPECT_TRUE(seen_power);
  EXPECT_TRUE(seen_depleted);
  EXPECT_TRUE(seen_fault);
  EXPECT_TRUE(seen_guard);
  EXPECT_TRUE(seen_capped);
  EXPECT_TRUE(seen_overdraft);
  EXPECT_TRUE(seen_fallback);
  EXPECT_TRUE(seen_posture);
  EXPECT_TRUE(seen_refill);
  EXPECT_TRUE(seen_contact);
  EXPECT_TRUE(seen_reaction);
  EXPECT_TRUE(seen_pooled_depleted);
}

TEST(Controller, ParametersChangeBetweenStepsAndBadOnesAreRefused) {
  const RobotModel m = lwr4();
  Controller c(m, ControllerParams::paper(7));
  ControllerParams p = c.params();
  p.K_t *= 0.5;
  c.set_params(p);
  EXPECT_EQ(c.params().K_t(0, 0), 500.0);
  ControllerParams bad = p;
  bad.E_max = -1;
  EXPECT_THROW(c.set_params(bad), seaic::InvalidParameter);
  EXPECT_EQ(c.params().E_max, 1.0);  // the old values are kept
  EXPECT_EQ(c.params().K_t(0, 0), 500.0);
}

TEST(Controller, TorqueAndTorqueRateLimits) {
  const RobotModel m = lwr4();
  ControllerParams p = ControllerParams::paper(7);
  p.torque_limit = Eigen::VectorXd::Constant(7, 20.0);
  p.torque_rate_limit = 1000.0;  // N·m/s: at most 1 N·m per 1 ms step
  p.energy_limit = false;
  Controller c(m, p);
  const Eigen::VectorXd q = elbow_low(), zero = Eigen::VectorXd::Zero(7);
  const Eigen::Matrix4d H = pose_of(m, q);
  c.set_reference(H);
  c.reset(q);
  const Eigen::VectorXd first = c.step(q, zero);  // first step after reset: not rate-limited
  EXPECT_FALSE(c.telemetry().status.torque_rate_limit_active);
  c.set_reference(offset(H, {0.0, 0.2, 0.0}, {0, 0, 0}));  // 40 N·m-class torques wanted at once
  Eigen::VectorXd previous = first;
  bool rate_seen = false, limit_seen = false;
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd tau = c.step(q, zero);
    const auto& s = c.telemetry().status;
    EXPECT_LE((tau - previous).cwiseAbs().maxCoeff(), 1.0 + 1e-12);
    EXPECT_LE(tau.cwiseAbs().maxCoeff(), 20.0);
    rate_seen |= s.torque_rate_limit_active;
    limit_seen |= s.torque_limit_active;
    previous = tau;
  }
  EXPECT_TRUE(rate_seen);
  EXPECT_TRUE(limit_seen);
  // The tanks pay for what was sent (the clamped torque less gravity compensation), not for τ_c.
  const Eigen::VectorXd H_before = c.telemetry().tank_energy,
                        sent = c.telemetry().torque - c.telemetry().gravity_torque;
  ASSERT_TRUE(c.telemetry().status.torque_limit_active);
  Eigen::VectorXd dq(7);
  dq << 1e-3, -2e-3, 1e-3, 2e-3, -1e-3, 1e-3, -1e-3;
  c.step(q + dq, zero);
  EXPECT_LT((c.telemetry().tank_energy - (H_before - sent.cwiseProduct(dq))).cwiseAbs().maxCoeff(), 1e-14);
  ControllerParams bad = p;
  bad.torque_limit = Eigen::VectorXd::Constant(6, 1.0);
  EXPECT_THROW(c.set_params(bad), seaic::InvalidParameter);
  bad.torque_limit = Eigen::VectorXd::Constant(7, -1.0);
  EXPECT_THROW(c.set_params(bad), seaic::InvalidParameter);
  bad = p;
  bad.torque_rate_limit = 0.0;
  EXPECT_THROW(c.set_params(bad), seaic::InvalidParameter);
}

TEST(Controller, ParametersPublishedFromAnotherThreadApplyWholeWithoutAllocatingInTheStep) {
  const RobotModel m = lwr4();
  ControllerParams a = ControllerParams::paper(7), b = ControllerParams::paper(7);
  b.K_t *= 0.5;
  b.E_max = 2.0;
  b.B *= 2.0;
  b.power_limit = false;
  b.tank_initial_energy = Eigen::VectorXd::Constant(7, 10.0);
  Controller c(m, a);
  const Eigen::VectorXd q = elbow_low(), qd = Eigen::VectorXd::Constant(7, 0.1);
  const Eigen::Matrix4d H = pose_of(m, q), H2 = offset(H, {0.01, 0, 0}, {0, 0, 0});
  c.set_reference(H);
  c.reset(q);
  std::atomic<bool> stop{false};
  std::atomic<int> rejected{0}, published{0};
  std::thread writer([&] {
    ControllerParams bad = a;
    bad.P_max = -1;
    for (int i = 0; !stop.load(); ++i) {
      c.publish_params(i % 2 ? a : b);
      c.publish_reference(i % 2 ? H : H2);
      ++published;
      try {
        c.publish_params(bad);
      } catch (const seaic::InvalidParameter&) {
        ++rejected;
      }
    }
  });
  while (published.load() < 2) std::this_thread::yield();
  int seen_a = 0, seen_b = 0;
  std::size_t step_allocations = 0;
  std::string torn;  // a failure inside the loop ends it and is reported after the writer has been joined
  // At least 20 000 steps, and on until both parameter sets have been seen (a slow or busy machine).
  for (int k = 0; torn.empty() && (k < 20000 || ((seen_a == 0 || seen_b == 0) && k < 2000000)); ++k) {
    seaic_test::AllocationCounter counter;
    c.step(q, qd);
    step_allocations += counter.count_this_thread();
    const ControllerParams& p = c.params();
    const bool is_a = p.K_t(0, 0) == 1000.0 && p.E_max == 1.0 && p.B(0, 0) == 50.0 && p.power_limit &&
                      p.tank_initial_energy.size() == 1;
    const bool is_b = p.K_t(0, 0) == 500.0 && p.E_max == 2.0 && p.B(0, 0) == 100.0 && !p.power_limit &&
                      p.tank_initial_energy.size() == 7;
    if (!(is_a || is_b)) torn = "a torn parameter set at step " + std::to_string(k);
    if (!(p.P_max > 0.0)) torn = "a rejected change applied at step " + std::to_string(k);
    const Eigen::Matrix4d& r = c.reference();
    if (!(r == H || r == H2)) torn = "a torn reference at step " + std::to_string(k);
    seen_a += is_a;
    seen_b += is_b;
  }
  stop = true;
  writer.join();
  EXPECT_EQ(torn, "");
  EXPECT_GT(seen_a, 0);
  EXPECT_GT(seen_b, 0);
  EXPECT_GT(rejected.load(), 0);
  if (seaic_test::allocation_counting_available()) EXPECT_EQ(step_allocations, 0u);
}

TEST(Controller, ConcurrentWritersOfParametersAndReferencesNeverTearAndNeverBlockTheStep) {
  const RobotModel m = lwr4();
  ControllerParams a = ControllerParams::paper(7), b = ControllerParams::paper(7);
  b.K_t *= 0.5;
  b.E_max = 2.0;
  Controller c(m, a);
  const Eigen::VectorXd q = elbow_low(), qd = Eigen::VectorXd::Constant(7, 0.05);
  const Eigen::Matrix4d H = pose_of(m, q), H2 = offset(H, {0.01, 0, 0}, {0, 0, 0});
  c.set_reference(H);
  c.reset(q);
  std::atomic<bool> stop{false};
  std::atomic<long> params_published{0}, references_published{0};
  std::thread params_writer([&] {
    for (int i = 0; !stop.load(); ++i, ++params_published) c.publish_params(i % 2 ? a : b);
  });
  std::thread reference_writer([&] {
    for (int i = 0; !stop.load(); ++i, ++references_published) c.publish_reference(i % 2 ? H : H2);
  });
  std::string torn;
  for (int k = 0; k < 20000 && torn.empty(); ++k) {
    c.step(q, qd);
    const ControllerParams& p = c.params();
    if (!((p.K_t(0, 0) == 1000.0 && p.E_max == 1.0) || (p.K_t(0, 0) == 500.0 && p.E_max == 2.0)))
      torn = "a torn parameter set at step " + std::to_string(k);
    if (!(c.reference() == H || c.reference() == H2)) torn = "a torn reference at step " + std::to_string(k);
    if (c.telemetry().status.fault) torn = "a fault at step " + std::to_string(k);
  }
  stop = true;
  params_writer.join();
  reference_writer.join();
  EXPECT_EQ(torn, "");
  EXPECT_GT(params_published.load(), 0);
  EXPECT_GT(references_published.load(), 0);
}

// Stage 9 reuses the damping stage's factor of M: its reflected mass is the one computed from scratch
// (seaic::reflected_mass, a fresh LLT) along the tip's velocity, with and without the drives' armature counted.
TEST(Controller, CollisionEstimateUsesTheReflectedMassAlongTheTipVelocity) {
  const RobotModel m = lwr4().with_armature(Eigen::VectorXd::Constant(7, 0.5));
  RobotData d(m);
  std::mt19937 rng(12);
  for (bool armature : {true, false}) {
    ControllerParams p = ControllerParams::paper(7);
    p.kinetic_energy_includes_armature = armature;
    Controller c(m, p);
    const Eigen::VectorXd q = random_q(m, rng);
    const Eigen::VectorXd qd = Eigen::VectorXd::LinSpaced(7, -0.3, 0.4);
    c.set_reference(seaic::forward_kinematics(m, d, q));
    c.reset(q);
    c.step(q, qd);
    ASSERT_FALSE(c.telemetry().status.fault);
    ASSERT_TRUE(d.compute_all(q));
    const Eigen::Vector3d v = d.jacobian.topRows<3>() * qd;
    const RobotModel energy_model = armature ? m : lwr4();
    RobotData e(energy_model);
    const double expected = seaic::reflected_mass(energy_model, e, q, v);
    EXPECT_NEAR(c.telemetry().reflected_mass, expected, 1e-12 * expected) << "armature counted: " << armature;
  }
}
