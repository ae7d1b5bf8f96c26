// The safety functions beyond energy and power (issue 26): joint-range and zone barriers (closed forms and finite
// differences of their potentials; never outward; part of E_max; acting with empty tanks), the TCP speed limit, the
// protective stop (at rest within the bounds it reported, dissipative, holding; category 1 sends Ĝ only), on the
// modelled LWR 4+ with its drives (ExactPlant), and the step with every function on allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "plant.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/control/safety_functions.hpp"
#include "seaic/errors.hpp"
#include "seaic/model/algorithms.hpp"
#include "test_util.hpp"

using seaic::Controller;
using seaic::ControllerParams;
using seaic::RobotModel;
using seaic::Zone;
using seaic_test::elbow_low;

namespace {

constexpr double kDt = 1e-3;
constexpr double kInf = std::numeric_limits<double>::infinity();

RobotModel modelled() {
  return seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
}

Eigen::Matrix4d tip_pose(const RobotModel& m, const Eigen::VectorXd& q) {
  seaic::RobotData d(m);
  return seaic::forward_kinematics(m, d, q);
}

ControllerParams lwr_params() {
  ControllerParams p = ControllerParams::paper(7);
  p.torque_limit = (Eigen::VectorXd(7) << 176, 176, 100, 100, 100, 38, 38).finished();  // the LWR 4+'s
  return p;
}

// 2 × the kinetic energy of the model at q with joint j moving at `speed` (0 when not `thrown`).
double plant_start_energy(const RobotModel& m, const Eigen::VectorXd& q, double speed, Eigen::Index j, bool thrown) {
  if (!thrown) return 0.0;
  seaic::RobotData d(m);
  d.compute_all(q);
  return d.mass_matrix(j, j) * speed * speed;
}

}  // namespace

TEST(SafetyFunctions, ADepletedTankDoesNotFadeTheBarrierButItsGuardKeepsTheTankWhole) {
  seaic::EnergyTanks tanks(2);
  tanks.reset(Eigen::Vector2d(0.0, 0.0), seaic::TankPolicy::per_joint);
  const Eigen::Vector2d barrier(-30.0, 0.0), spring(-5.0, 4.0), toward(2.0, 1.0), away(-2.0, 1.0);
  const Eigen::Vector2d inertia(1.0, 1.0);
  const Eigen::VectorXd unfaded = barrier;
  Eigen::VectorXd out(2);
  seaic::VectorXb depleted(2);
  for (auto policy : {seaic::TankPolicy::per_joint, seaic::TankPolicy::shared}) {
    tanks.reset(Eigen::Vector2d(0.0, 0.0), policy);
    // Absorbing (joint 0 moving into the barrier): the barrier passes whole, the spring is faded to nothing.
    tanks.gate(barrier + spring, toward, inertia, 0.5, kDt, seaic::DepletedLaw::fade, out, depleted, 0.0, &unfaded);
    EXPECT_EQ(out(0), barrier(0));
    EXPECT_EQ(out(1), 0.0);
    // Without the exemption the law fades it too.
    tanks.gate(barrier + spring, toward, inertia, 0.5, kDt, seaic::DepletedLaw::fade, out, depleted);
    EXPECT_EQ(out(0), 0.0);
    // Delivering (joint 0 moving out): the guard lets an empty tank pay nothing.
    tanks.gate(barrier + spring, away, inertia, 0.5, kDt, seaic::DepletedLaw::fade, out, depleted, 0.0, &unfaded);
    EXPECT_LE(out(0) * away(0) + out(1) * away(1), 0.0);
  }
}

TEST(SafetyFunctions, ZonesRefuseWhatIsNotARegion) {
  EXPECT_THROW(Zone::half_space(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), seaic::InvalidParameter);
  EXPECT_THROW(Zone::half_space(Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), 0.0), seaic::InvalidParameter);
  EXPECT_THROW(Zone::half_space(Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Constant(NAN)), seaic::InvalidParameter);
  EXPECT_THROW(Zone::box(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, 0.09), 0.05), seaic::InvalidParameter);
  try {
    Zone::box(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, 0.09), 0.05);
  } catch (const seaic::InvalidParameter& e) {
    EXPECT_EQ(e.parameter(), "zone.box");
  }
  ControllerParams p = ControllerParams::paper(7);
  Zone bad = Zone::half_space(Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero());
  bad.margin = -1.0;
  p.zones = {Zone::half_space(Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()), bad};
  try {
    p.validate(7);
    ADD_FAILURE() << "a negative margin passed";
  } catch (const seaic::InvalidParameter& e) {
    EXPECT_EQ(e.parameter(), "zones[1].margin");
  }
  p.zones.clear();
  p.tcp_speed_limit = 0.0;
  EXPECT_THROW(p.validate(7), seaic::InvalidParameter);
  p.tcp_speed_limit.reset();
  p.joint_limit_margin = -0.1;
  EXPECT_THROW(p.validate(7), seaic::InvalidParameter);
}

TEST(SafetyFunctions, AJointMarginTooNarrowForTheTorqueLimitsIsRefusedNamingTheJoint) {
  const RobotModel m = modelled();
  ControllerParams p = lwr_params();
  p.joint_limit_margin = 0.05;  // 2√2·1 J/0.05 = 57 N·m > 38 N·m on joints 5 and 6
  try {
    Controller c(m, p);
    ADD_FAILURE() << "accepted";
  } catch (const seaic::InvalidParameter& e) {
    EXPECT_EQ(e.parameter(), "joint_limit_margin");
    EXPECT_NE(std::string(e.what()).find("joint 5"), std::string::npos) << e.what();
  }
  p.joint_limit_margin = 0.1;  // 28 N·m
  EXPECT_NO_THROW(Controller(m, p));
  p.joint_limit_margin = 2.1;  // wider than half of joint 1's range (±2.09 rad)
  EXPECT_THROW(Controller(m, p), seaic::InvalidParameter);
}

TEST(SafetyFunctions, TheJointBarrierIsTheGradientOfItsPotentialAndNeverPushesOutward) {
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(2, -1.0), upper = Eigen::VectorXd::Constant(2, 1.0);
  const double d = 0.2, E = 1.0, k = seaic::barrier_stiffness(E, d);
  EXPECT_NEAR(0.5 * k * d * d, seaic::barrier_capacity * E, 1e-12);
  Eigen::VectorXd K(2);
  seaic::joint_barrier_stiffness(E, d, Eigen::VectorXd(), K);  // no torque limits: the energy's stiffness
  EXPECT_EQ(K(0), k);
  seaic::joint_barrier_stiffness(E, d, Eigen::Vector2d(200.0, 10.0), K);  // half the torque at the inner edge
  EXPECT_EQ(K(0), 0.5 * 200.0 / d);
  EXPECT_EQ(K(1), k);  // 10 N·m: less than the energy's
  K.setConstant(k);
  Eigen::VectorXd tau(2), still = Eigen::VectorXd::Zero(2);
  bool active = false;
  // Inside the free range: nothing.
  EXPECT_EQ(seaic::joint_limit_barrier(Eigen::Vector2d(0.5, -0.7), still, lower, upper, d, K, kDt, tau, active), 0.0);
  EXPECT_FALSE(active);
  EXPECT_EQ(tau.norm(), 0.0);
  // In the margins and beyond the limit: τ = −dV/dq (central differences), pointing into the range.
  for (double x : {0.85, 0.95, 1.05}) {
    const Eigen::Vector2d q(x, -x);
    const double V = seaic::joint_limit_barrier(q, still, lower, upper, d, K, kDt, tau, active);
    EXPECT_TRUE(active);
    const double p = x - (1.0 - d);
    EXPECT_NEAR(V, 2 * 0.5 * k * p * p, 1e-9 * V);
    Eigen::VectorXd scratch(2);
    for (int n = 0; n < 2; ++n) {
      Eigen::Vector2d a = q, b = q;
      a(n) += 1e-6;
      b(n) -= 1e-6;
      const double Va = seaic::joint_limit_barrier(a, still, lower, upper, d, K, kDt, scratch, active);
      const double Vb = seaic::joint_limit_barrier(b, still, lower, upper, d, K, kDt, scratch, active);
      EXPECT_NEAR(tau(n), -(Va - Vb) / 2e-6, 1e-5 * std::abs(tau(n)));
    }
    EXPECT_LT(tau(0), 0.0);
    EXPECT_GT(tau(1), 0.0);
    // Moving toward the limit it is damped harder; moving back into the range it is never reversed by damping.
    Eigen::VectorXd out(2), back(2);
    seaic::joint_limit_barrier(q, Eigen::Vector2d(3.0, -3.0), lower, upper, d, K, kDt, out, active);
    EXPECT_NEAR(out(0), tau(0) - 2 * k * kDt * 3.0, 1e-9 * k);
    seaic::joint_limit_barrier(q, Eigen::Vector2d(-300.0, 300.0), lower, upper, d, K, kDt, back, active);
    EXPECT_EQ(back(0), tau(0));
    EXPECT_EQ(back(1), tau(1));
  }
}

TEST(SafetyFunctions, TheZoneBarrierIsTheGradientOfItsPotentialOnTheTipAndItsPoints) {
  const double E = 1.0;
  const Zone floor =
      Zone::half_space(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(0, 0, 0.3), 0.05, {Eigen::Vector3d(0.02, -0.03, 0.1)});
  const Zone box = Zone::box(Eigen::Vector3d(-0.5, -0.5, 0.0), Eigen::Vector3d(0.5, 0.5, 1.0), 0.1);
  const std::vector<Zone> zones{floor, box};
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  H.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  H.topRightCorner<3, 1>() = Eigen::Vector3d(0.45, -0.1, 0.29);  // in the floor's margin and the box's x margin
  seaic::Vector6d W, scratch;
  bool active = false;
  const double V = seaic::zone_barrier(zones, H, seaic::Vector6d::Zero(), E, kDt, W, active);
  ASSERT_TRUE(active);
  ASSERT_GT(V, 0.0);
  auto energy = [&](const Eigen::Matrix4d& pose) {
    bool a = false;
    return seaic::zone_barrier(zones, pose, seaic::Vector6d::Zero(), E, kDt, scratch, a);
  };
  const double h = 1e-7;
  for (int i = 0; i < 3; ++i) {  // force = −∂V/∂x_tip, moment = −∂V/∂θ (a small rotation of the tip about base axis i)
    Eigen::Matrix4d a = H, b = H;
    a(i, 3) += h;
    b(i, 3) -= h;
    EXPECT_NEAR(W(i), -(energy(a) - energy(b)) / (2 * h), 1e-5 * W.head<3>().norm() + 1e-9);
    Eigen::Matrix4d ra = H, rb = H;
    ra.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(h, Eigen::Vector3d::Unit(i)).toRotationMatrix() * H.topLeftCorner<3, 3>();
    rb.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(-h, Eigen::Vector3d::Unit(i)).toRotationMatrix() * H.topLeftCorner<3, 3>();
    EXPECT_NEAR(W(3 + i), -(energy(ra) - energy(rb)) / (2 * h), 1e-5 * W.norm() + 1e-9);
  }
  // Far inside both: nothing.
  H.topRightCorner<3, 1>() = Eigen::Vector3d(0.0, 0.0, 0.6);
  EXPECT_EQ(seaic::zone_barrier(zones, H, seaic::Vector6d::Zero(), E, kDt, W, active), 0.0);
  EXPECT_FALSE(active);
}

TEST(SafetyFunctions, SpeedScaleIsTheLargestShareWithinTheLimit) {
  const Eigen::Vector3d c(0.1, 0, 0), d(0.3, 0, 0);
  EXPECT_NEAR(seaic::speed_scale(c, d, 0.25), 0.5, 1e-15);                           // 0.1 + 0.5·0.3 = 0.25
  EXPECT_EQ(seaic::speed_scale(c, -d, 0.25), 1.0);                                   // braking: all of it
  EXPECT_EQ(seaic::speed_scale(Eigen::Vector3d(0.3, 0, 0), -d, 0.25), 0.0);          // already beyond: none
  EXPECT_NEAR(seaic::speed_scale(Eigen::Vector3d(0, 0.2, 0), d, 0.25), 0.5, 1e-15);  // √(0.2² + 0.15²) = 0.25
}

TEST(SafetyFunctions, TheStopBoundIsTheClosedFormOfItsLaw) {
  // No torque limit, no ramp: T falls at 2rρ/Δt from T0 to the rest energy v²/(2Φ), one period late.
  const double T0 = 0.5, Phi = 3.0, rho = 0.5, r = 1.0, v = 1e-3;
  const seaic::StopBound b = seaic::stop_bound(T0, Phi, rho, kInf, kInf, r, kDt, v, 0, 2);
  const double rest = v * v / (2 * Phi);
  EXPECT_NEAR(b.rest_energy, rest, 1e-18);
  EXPECT_NEAR(b.time, kDt + kDt / (2 * r * rho) * std::log(T0 / rest), 1e-12);
  EXPECT_NEAR(b.distance,
              std::sqrt(2 * Phi * T0) * kDt + std::sqrt(2 * Phi) * (std::sqrt(T0) - std::sqrt(rest)) * kDt / (r * rho),
              1e-12);
  // A torque limit: √T falls linearly at a√(ρ/2) first; slower, so later and farther.
  const seaic::StopBound limited = seaic::stop_bound(T0, Phi, rho, 5.0, kInf, r, kDt, v, 0, 2);
  EXPECT_GT(limited.time, b.time);
  EXPECT_GT(limited.distance, b.distance);
  const double u_star = 5.0 * kDt / (r * std::sqrt(2 * rho));
  EXPECT_NEAR(limited.time,
              kDt + (std::sqrt(T0) - u_star) / (5.0 * std::sqrt(0.5 * rho)) +
                  kDt / (2 * r * rho) * std::log(u_star * u_star / rest),
              1e-12);
  EXPECT_TRUE(std::isinf(seaic::stop_bound(T0, Phi, rho, 0.0, kInf, r, kDt, v, 0, 2).time));  // no torque to brake
  // A rate limit alone: T^¼ falls linearly at c3/4 until the deadbeat rate is the slower (c1 T = c3 T^¾).
  const double b3 = 100.0, c1 = 2 * r * rho / kDt, c3 = b3 * std::pow(2 * rho, 0.75), cross = std::pow(c3 / c1, 4.0);
  const seaic::StopBound rated = seaic::stop_bound(T0, Phi, rho, kInf, b3, r, kDt, v, 0, 2);
  EXPECT_NEAR(rated.time, kDt + 4 * (std::pow(T0, 0.25) - std::pow(cross, 0.25)) / c3 + std::log(cross / rest) / c1,
              1e-12);
}

TEST(SafetyFunctions, JointBarrierKeepsEveryJointInItsRangeWithEmptyTanksWithinEmax) {
  // A posture rest and a reference 0.2 rad past the limit of the joint nearest one, pulling with the tanks nearly
  // empty: the barrier (not faded by them) holds the joint inside, and the barrier's energy stays within E_max.
  const RobotModel m = modelled();
  for (double tank : {12.0, 0.6}) {
    ControllerParams p = lwr_params();
    p.joint_limit_margin = 0.15;
    p.tank_initial_energy = Eigen::VectorXd::Constant(1, tank);
    Eigen::VectorXd target = elbow_low();
    Eigen::Index j = 0;
    (m.upper_limits() - target).cwiseMin(target - m.lower_limits()).minCoeff(&j);
    const bool up = m.upper_limits()(j) - target(j) < target(j) - m.lower_limits()(j);
    target(j) = up ? m.upper_limits()(j) + 0.2 : m.lower_limits()(j) - 0.2;
    p.K_q = 20.0 * Eigen::MatrixXd::Identity(7, 7);
    p.q_rest = target;
    Controller c(m, p);
    seaic::ExactPlant plant(m, true);
    plant.q = elbow_low();
    plant.qd.setZero();
    if (tank < 1.0) plant.qd(j) = up ? 0.8 : -0.8;  // and thrown toward the limit
    c.set_reference(tip_pose(m, target));
    c.reset(plant.q);
    double worst = -1e9, max_barrier = 0, max_total = 0;
    int active = 0;
    for (int k = 0; k < 6000; ++k) {
      const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
      const seaic::Telemetry& t = c.telemetry();
      ASSERT_FALSE(t.status.fault) << "step " << k;
      worst = std::max(worst, ((plant.q - m.upper_limits()).cwiseMax(m.lower_limits() - plant.q)).maxCoeff());
      max_barrier = std::max(max_barrier, t.barrier_energy);
      max_total = std::max(max_total, t.total_energy);
      active += t.status.joint_limit_active;
      ASSERT_TRUE(plant.advance(tau, kDt, 4, Eigen::VectorXd::Zero(7)));
    }
    EXPECT_GT(active, 100) << "the barrier never acted (tanks " << tank << " J)";
    EXPECT_LT(worst, 0.0) << "a joint went past its limit (tanks " << tank << " J)";
    const double T0 = 0.5 * plant_start_energy(m, elbow_low(), up ? 0.8 : -0.8, j, tank < 1.0);
    EXPECT_LE(max_barrier, std::max(p.E_max, T0) * (1 + 1e-9));
    EXPECT_EQ(c.tanks().total_deficit(), 0.0);
    std::cout << "[safety functions/joint] tanks " << tank << " J: closest " << -worst
              << " rad inside a limit, barrier " << max_barrier << " J at most, " << active << " steps active\n";
  }
}

TEST(SafetyFunctions, TheTcpSpeedStaysWithinItsLimitWithoutLessDamping) {
  const RobotModel m = modelled();
  ControllerParams p = lwr_params();
  p.E_max = 10.0;
  p.P_max = 100.0;
  p.tcp_speed_limit = 0.25;
  Controller c(m, p);
  seaic::ExactPlant plant(m, true);
  plant.q = elbow_low();
  plant.qd.setZero();
  const Eigen::Matrix4d H0 = tip_pose(m, plant.q);
  c.reset(plant.q);
  double top = 0.0;
  int limited = 0;
  for (int k = 0; k < 4000; ++k) {
    Eigen::Matrix4d H = H0;
    H(1, 3) += 0.3 * std::sin(k * kDt / 0.3);  // up to 1 m/s
    c.set_reference(H);
    const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
    const seaic::Telemetry& t = c.telemetry();
    ASSERT_FALSE(t.status.fault);
    top = std::max(top, t.tip_speed);
    limited += t.status.speed_limit_active;
    EXPECT_GE(t.damping_scale, 1.0);
    ASSERT_TRUE(plant.advance(tau, kDt, 4, Eigen::VectorXd::Zero(7)));
  }
  EXPECT_GT(limited, 100);
  EXPECT_LE(top, 0.25 + 0.005);
  std::cout << "[safety functions/speed] top TCP speed " << top << " m/s with a 0.25 m/s limit (" << limited
            << " steps limited)\n";
}

TEST(SafetyFunctions, AProtectiveStopBringsTheArmToRestWithinItsBoundsThenHoldsOrSendsGravityAndDamping) {
  const RobotModel m = modelled();
  for (auto category : {Controller::StopCategory::category_2, Controller::StopCategory::category_1}) {
    ControllerParams p = lwr_params();
    p.energy_limit = p.power_limit = false;  // the paper's fastest part
    Controller c(m, p);
    seaic::ExactPlant plant(m, true);
    plant.q = elbow_low();
    plant.qd.setZero();
    const Eigen::Matrix4d H0 = tip_pose(m, plant.q);
    c.reset(plant.q);
    double time_bound = 0, distance_bound = 0, T_at_stop = 0;
    int stop_step = -1, rest_step = -1;
    Eigen::Vector3d x0 = Eigen::Vector3d::Zero();
    double farthest = 0.0, max_T_after = 0.0, speed_at_stop = 0.0;
    for (int k = 0; k < 3500; ++k) {
      Eigen::Matrix4d H = H0;
      H(1, 3) += 0.3 * std::sin(2 * M_PI * k * kDt / 4.0);
      c.set_reference(H);
      if (k == 2000) {  // the reference's fastest point
        c.protective_stop(category);
        stop_step = k;
        time_bound = c.telemetry().stop_time_bound;
        distance_bound = c.telemetry().stop_distance_bound;
        x0 = c.telemetry().tip_pose.topRightCorner<3, 1>();
        T_at_stop = plant.kinetic_energy();
        speed_at_stop = c.telemetry().tip_speed;
      }
      const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
      const seaic::Telemetry& t = c.telemetry();
      ASSERT_FALSE(t.status.fault);
      if (stop_step >= 0) {
        EXPECT_TRUE(t.status.protective_stop);
        EXPECT_EQ(t.energy_scale, t.status.stopping ? 0.0 : t.energy_scale);
        max_T_after = std::max(max_T_after, plant.kinetic_energy());
        if (t.status.stopping) EXPECT_LE(t.delivered_power, 1e-12) << "braking delivered power at step " << k;
        if (rest_step < 0) farthest = std::max(farthest, (t.tip_pose.topRightCorner<3, 1>() - x0).norm());
        if (rest_step < 0 && t.tip_speed < 1e-3) rest_step = k;
        if (category == Controller::StopCategory::category_1 && !t.status.stopping) {  // Ĝ − B_a(1) q̇ (no barrier)
          EXPECT_LT((tau - t.gravity_torque - t.damping_torque).cwiseAbs().maxCoeff(), 1e-12)
              << "category 1 at rest sends Ĝ and the damping only";
          EXPECT_LE(t.damping_torque.dot(plant.qd), 0.0);
        }
      }
      ASSERT_TRUE(plant.advance(tau, kDt, 4, Eigen::VectorXd::Zero(7)));
    }
    ASSERT_GT(rest_step, 0);
    const double rest_time = (rest_step - stop_step) * kDt;
    EXPECT_GT(speed_at_stop, 0.2);
    EXPECT_LE(rest_time, time_bound);
    EXPECT_LE(farthest, distance_bound);
    EXPECT_LE(rest_time, 0.05);
    EXPECT_LE(farthest, 0.02);
    EXPECT_LE(max_T_after, T_at_stop * (1 + 1e-9));
    EXPECT_LT(plant.qd.norm(), 1e-3) << "the hold drifts";
    EXPECT_FALSE(c.telemetry().status.stopping);
    // resume(): the spring pulls to the reference again.
    c.resume();
    c.step(plant.q, plant.qd);
    EXPECT_FALSE(c.telemetry().status.protective_stop);
    EXPECT_GT(c.telemetry().energy_scale, 0.0);
    std::cout << "[safety functions/stop] category " << static_cast<int>(category) << ": from " << speed_at_stop
              << " m/s at rest after " << rest_time << " s and " << farthest << " m (bounds " << time_bound << " s, "
              << distance_bound << " m)\n";
  }
}

TEST(SafetyFunctions, TheStepWithEveryFunctionOnAllocatesNothing) {
  if (!seaic_test::allocation_counting_available()) GTEST_SKIP() << "malloc interposition unavailable";
  const RobotModel m = modelled();
  ControllerParams p = lwr_params();
  p.joint_limit_margin = 0.15;
  p.tcp_speed_limit = 0.1;
  p.torque_rate_limit = 1000.0;
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, 0.6);  // the tanks run down: the unfaded path
  const Eigen::Matrix4d H0 = tip_pose(m, elbow_low());
  p.zones = {Zone::half_space(Eigen::Vector3d::UnitZ(), H0.block<3, 1>(0, 3) - Eigen::Vector3d(0, 0, 0.02), 0.05,
                              {Eigen::Vector3d(0, 0, 0.05)}),
             Zone::box(Eigen::Vector3d::Constant(-2), Eigen::Vector3d::Constant(2), 0.1)};
  Controller c(m, p);
  seaic::ExactPlant plant(m, true);
  plant.q = elbow_low();
  plant.qd.setZero();
  Eigen::VectorXd target = elbow_low();
  target(3) = m.upper_limits()(3) + 0.2;
  c.set_reference(tip_pose(m, target));
  c.reset(plant.q);
  seaic::Telemetry out(7);
  std::size_t allocations = 0;
  bool zone = false, joint = false, speed = false, stopping = false;
  for (int k = 0; k < 3000; ++k) {
    if (k == 2000) c.protective_stop(Controller::StopCategory::category_2);
    if (k == 2600) c.resume();
    {
      seaic_test::AllocationCounter counter;
      c.step(plant.q, plant.qd, out);
      allocations += counter.count_this_thread();
    }
    zone |= out.status.zone_active;
    joint |= out.status.joint_limit_active;
    speed |= out.status.speed_limit_active;
    stopping |= out.status.stopping;
    ASSERT_TRUE(plant.advance(out.torque, kDt, 2, Eigen::VectorXd::Zero(7)));
  }
  EXPECT_TRUE(zone && speed && stopping) << zone << speed << stopping;
  EXPECT_EQ(allocations, 0u);
  (void)joint;
}

TEST(SafetyFunctions, AZoneOnALinkFrameIsTheGradientOfItsPotentialThroughThatPointsJacobian) {
  // The step's barrier on a link frame, taken apart: its potential V(q) from the frame's position alone, and the
  // torque J_pᵀ f that the step adds, against −∂V/∂q by finite differences (at rest: no damping term). The step's
  // own barrier_energy is the same V.
  const RobotModel m = modelled();
  seaic::RobotData d(m);
  const seaic::LinkFrame elbow = m.link_frame("lwr_4_link");
  const Eigen::VectorXd q = elbow_low();
  auto position = [&](const Eigen::VectorXd& at) {
    Eigen::Matrix4d H;
    d.compute_forward_kinematics(at);
    d.frame_pose(elbow.segment, elbow.in_segment, H);
    return Eigen::Vector3d(H.topRightCorner<3, 1>());
  };
  const Eigen::Vector3d x0 = position(q);
  const Zone wall =
      Zone::half_space(Eigen::Vector3d(-1, 0, 1), x0 + Eigen::Vector3d(0.02, 0, -0.01), 0.05, {}, {"lwr_4_link"});
  const double E = 1.0;
  auto energy = [&](const Eigen::VectorXd& at, Eigen::Vector3d* force) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero(), mo = Eigen::Vector3d::Zero();
    bool active = false;
    const double V = seaic::zone_point_barrier(wall, position(at), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), E,
                                               kDt, f, mo, active);
    if (force) *force = f;
    return V;
  };
  Eigen::Vector3d f;
  const double V = energy(q, &f);
  ASSERT_GT(V, 0.0) << "the elbow is inside the wall's margin";
  seaic::Matrix3Xd Jp(3, 7);
  position(q);
  ASSERT_TRUE(d.point_jacobian(elbow.segment, x0, Jp));
  const Eigen::VectorXd torque = Jp.transpose() * f;
  for (int j = 0; j < 7; ++j) {
    Eigen::VectorXd a = q, b = q;
    a(j) += 1e-7;
    b(j) -= 1e-7;
    EXPECT_NEAR(torque(j), -(energy(a, nullptr) - energy(b, nullptr)) / 2e-7, 1e-5 * torque.norm() + 1e-9)
        << "joint " << j;
  }
  // The controller at rest there, with nothing else in force: its barrier energy is V and its torque less
  // gravity is the barrier's (the reference at the TCP, no posture spring, B acts on q̇ = 0 only).
  ControllerParams p = lwr_params();  // the spring at rest at its reference: no wrench, no posture spring
  p.zones = {wall};
  Controller c(m, p);
  c.set_reference(tip_pose(m, q));
  c.reset(q);
  c.step(q, Eigen::VectorXd::Zero(7));
  const seaic::Telemetry& t = c.telemetry();
  EXPECT_TRUE(t.status.zone_active);
  EXPECT_NEAR(t.barrier_energy, V, 1e-12 * V);
  EXPECT_LT((t.torque - t.gravity_torque - torque).cwiseAbs().maxCoeff(), 1e-9 * torque.norm());
}

TEST(SafetyFunctions, AZoneOnTheElbowKeepsItAboveATableThePostureDrivesItThrough) {
  // The LWR's elbow (lwr_4_link) driven 8 cm through a table plane by the posture and the reference (the TCP stays
  // 17 cm above it): with the zone listing the elbow, the elbow stays above the plane, the barrier's energy within
  // E_max, no allocation in any step; with the zone on the TCP alone, the elbow goes through (the check can fail).
  const RobotModel m = modelled();
  seaic::RobotData d(m);
  const seaic::LinkFrame elbow = m.link_frame("lwr_4_link");
  auto elbow_z = [&](const Eigen::VectorXd& q) {
    Eigen::Matrix4d H;
    d.compute_forward_kinematics(q);
    d.frame_pose(elbow.segment, elbow.in_segment, H);
    return H(2, 3);
  };
  Eigen::VectorXd target = elbow_low();
  target(1) += 0.4;
  const double table = elbow_z(elbow_low()) - 0.06;
  ASSERT_LT(elbow_z(target), table - 0.07);
  ASSERT_GT(tip_pose(m, target)(2, 3), table + 0.1);
  for (bool listed : {true, false}) {
    ControllerParams p = lwr_params();
    p.K_q = 20.0 * Eigen::MatrixXd::Identity(7, 7);
    p.q_rest = target;
    p.zones = {Zone::half_space(Eigen::Vector3d::UnitZ(), Eigen::Vector3d(0, 0, table), 0.05, {},
                                listed ? std::vector<std::string>{"lwr_4_link"} : std::vector<std::string>{})};
    Controller c(m, p);
    seaic::ExactPlant plant(m, true);
    plant.q = elbow_low();
    plant.qd.setZero();
    c.set_reference(tip_pose(m, target));
    c.reset(plant.q);
    seaic::Telemetry out(7);
    double lowest = 1e9, max_total = 0;
    std::size_t allocations = 0;
    int active = 0;
    for (int k = 0; k < 5000; ++k) {
      {
        seaic_test::AllocationCounter counter;
        c.step(plant.q, plant.qd, out);
        allocations += counter.count_this_thread();
      }
      ASSERT_FALSE(out.status.fault) << "step " << k;
      lowest = std::min(lowest, elbow_z(plant.q) - table);
      max_total = std::max(max_total, out.total_energy);
      active += out.status.zone_active;
      ASSERT_TRUE(plant.advance(out.torque, kDt, 4, Eigen::VectorXd::Zero(7)));
    }
    if (listed) {
      EXPECT_GT(active, 1000);
      EXPECT_GT(lowest, 0.0) << "the elbow went through the table";
      EXPECT_LE(max_total, p.E_max * (1 + 1e-9));
      EXPECT_EQ(c.tanks().total_deficit(), 0.0);
      std::cout << "[safety functions/zone on a link] the elbow came within " << 1e3 * lowest << " mm of the table, "
                << active << " steps active, E_tot <= " << max_total << " J\n";
    } else {
      EXPECT_EQ(active, 0);
      EXPECT_LT(lowest, -0.05) << "without the elbow listed, the posture takes it through";
    }
    if (seaic_test::allocation_counting_available()) EXPECT_EQ(allocations, 0u) << "listed: " << listed;
  }
}
