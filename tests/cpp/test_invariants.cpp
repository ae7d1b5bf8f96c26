// Randomized invariant suite on the exact-model plant (the project's own model, drive inertia added,
// integrated with sub-steps). Seeded and replayable:
//   SEAIC_EPISODES=N  number of episodes (default 150; seeds 1..N)
//   SEAIC_SEED=S      run the one episode with seed S (the replay command printed on failure)
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>
#include <sstream>

#include "plant.hpp"
#include "seaic/controller.hpp"
#include "test_util.hpp"

using seaic::Controller;
using seaic::ControllerParams;
using seaic::RobotData;
using seaic::RobotModel;

namespace {

struct EpisodeMaxima {
  double energy_over = -INFINITY;  // max (E_tot − E_max)/E_max where the bound applies
  double power_over = -INFINITY;   // max (P_c − P_max)/P_max with the power limit on
  double injected_above = -INFINITY;  // max P_c while E_tot > E_max (should be ≤ 0)
  double lowest_tank = INFINITY;
  double balance_error = 0;
  double deficit = 0;
  int steps = 0, energy_active = 0, power_active = 0, depleted = 0;
};

std::string replay(unsigned seed) {
  std::ostringstream os;
  os << "seed " << seed << "; replay: SEAIC_SEED=" << seed
     << " build/cpp/seaic_tests --gtest_filter='Invariants.*'";
  return os.str();
}

Eigen::Matrix3d random_rotation(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, max_angle);
  Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  return Eigen::AngleAxisd(u(rng), axis.normalized()).toRotationMatrix();
}

// One episode; every invariant is checked at every step (failures name the seed and the step).
EpisodeMaxima run_episode(const RobotModel& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * u01(rng); };
  std::normal_distribution<double> n(0, 1);

  ControllerParams p = ControllerParams::paper(7);
  p.K_t = (uniform(200, 2000) * Eigen::Vector3d(uniform(0.8, 1.2), uniform(0.8, 1.2), uniform(0.8, 1.2))).asDiagonal();
  p.K_o = (uniform(20, 200) * Eigen::Vector3d(uniform(0.8, 1.2), uniform(0.8, 1.2), uniform(0.8, 1.2))).asDiagonal();
  const double kc = 0.1 * std::sqrt(p.K_t(0, 0) * p.K_o(0, 0)) * u01(rng);
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) p.K_c(i, j) = p.K_c(j, i) = kc * uniform(-1, 1) / 3.0;
  p.B = Eigen::VectorXd::NullaryExpr(7, [&](Eigen::Index) { return uniform(10, 80); }).asDiagonal();
  p.E_max = uniform(0.25, 2.5);
  p.P_max = uniform(2.0, 80.0);
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, uniform(0.5, 12.0));
  p.tank_epsilon = uniform(0.05, 0.4);
  if (u01(rng) < 0.3) p.tank_max_energy = p.tank_initial_energy(0) + uniform(0.0, 5.0);
  p.gravity_compensation = u01(rng) < 0.7;
  Controller c(m, p);

  Eigen::VectorXd drives = seaic_test::lwr4_drive_inertia() * uniform(0.5, 1.5);
  seaic_test::ExactPlant plant(m, drives, p.gravity_compensation);
  Eigen::VectorXd q0(7);
  q0 << 0, 101.29, 0, 81.86, 0, 70.57, 0;
  q0 *= M_PI / 180.0;
  for (int i = 0; i < 7; ++i) q0(i) += uniform(-0.3, 0.3);
  plant.q = q0;
  plant.qd = Eigen::VectorXd::NullaryExpr(7, [&](Eigen::Index) { return 0.2 * n(rng); });
  RobotData d(m);
  const Eigen::Matrix4d H0 = m.forward_kinematics(d, q0);
  auto random_reference = [&]() {
    Eigen::Matrix4d H = H0;
    Eigen::Vector3d dir(n(rng), n(rng), n(rng));
    H.topRightCorner<3, 1>() += uniform(0.0, 0.5) * dir.normalized();  // steps up to 0.5 m ...
    H.topLeftCorner<3, 3>() = random_rotation(rng, M_PI / 2) * H0.topLeftCorner<3, 3>();  // ... and 90°
    return H;
  };
  c.set_reference(random_reference());
  c.reset(plant.q);

  const int steps = 2000;
  const double dt = 1e-3;
  const int pulse_start = static_cast<int>(uniform(0, steps)), pulse_len = static_cast<int>(uniform(200, 500));
  const Eigen::Vector3d pulse = uniform(0, 40) * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  const bool hand = u01(rng) < 0.5;
  const Eigen::Vector3d grasp_offset(uniform(-0.1, 0.1), uniform(-0.1, 0.1), uniform(-0.1, 0.1));
  const int reference_change = static_cast<int>(uniform(0, steps));
  const int switch_step = static_cast<int>(uniform(0, steps));
  const bool switch_energy = u01(rng) < 0.5, switch_power = u01(rng) < 0.5;

  EpisodeMaxima r;
  const Eigen::VectorXd H_initial = c.tanks().energy();
  Eigen::VectorXd paid = Eigen::VectorXd::Zero(7), held = Eigen::VectorXd::Zero(7), q_prev = plant.q;
  for (int k = 0; k < steps; ++k) {
    if (k == reference_change) c.set_reference(random_reference());
    if (k == switch_step) {
      if (switch_energy) c.set_energy_limit(!c.params().energy_limit);
      if (switch_power) c.set_power_limit(!c.params().power_limit);
    }
    const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
    const seaic::Telemetry& t = c.telemetry();
    const ControllerParams& cp = c.params();
    const std::string where = replay(seed) + ", step " + std::to_string(k);
    EXPECT_FALSE(t.status.fault) << where;
    EXPECT_TRUE(tau.allFinite()) << where;
    EXPECT_GE(t.energy_scale, 0.0) << where;
    EXPECT_LE(t.energy_scale, 1.0) << where;
    EXPECT_GE(t.damping_scale, 1.0) << where;
    EXPECT_TRUE(std::isfinite(t.damping_scale)) << where;
    if (cp.power_limit) {
      EXPECT_LE(t.controller_power, cp.P_max * (1 + 1e-9)) << where;
      r.power_over = std::max(r.power_over, (t.controller_power - cp.P_max) / cp.P_max);
    }
    if (cp.energy_limit) {
      if (t.kinetic_energy < cp.E_max) {
        EXPECT_LE(t.total_energy, cp.E_max * (1 + 1e-9)) << where;
        r.energy_over = std::max(r.energy_over, (t.total_energy - cp.E_max) / cp.E_max);
      }
      if (t.total_energy > cp.E_max * (1 + 1e-9)) {
        EXPECT_LE(t.controller_power, 1e-9) << where << ": power injected while E_tot > E_max";
        r.injected_above = std::max(r.injected_above, t.controller_power);
      }
    }
    // Tanks: never below zero and equal to their exact balance (independent sum of τ_o·Δq).
    paid += held.cwiseProduct(plant.q - q_prev);
    const Eigen::VectorXd expected = H_initial - paid - c.tanks().discarded() + c.tanks().deficit();
    const double err = (t.tank_energy - expected).cwiseAbs().maxCoeff();
    EXPECT_LT(err, 1e-9) << where;
    EXPECT_GE(t.tank_energy.minCoeff(), 0.0) << where;
    r.balance_error = std::max(r.balance_error, err);
    r.lowest_tank = std::min(r.lowest_tank, t.tank_energy.minCoeff());
    r.energy_active += t.status.energy_limit_active;
    r.power_active += t.status.power_limit_active;
    r.depleted += t.status.tank_depleted.any();
    held = tau - t.gravity_torque;
    q_prev = plant.q;

    // External force: a pulse and, in half of the episodes, a hand (spring-damper to a moving grasp point).
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    if (k >= pulse_start && k < pulse_start + pulse_len) f += pulse;
    m.jacobian(d, plant.q);
    const Eigen::Vector3d p_tip = d.tip_pose.topRightCorner<3, 1>();
    if (hand && k > steps / 2) {
      const Eigen::Vector3d v_tip = d.jacobian.topRows<3>() * plant.qd;
      const Eigen::Vector3d grasp = H0.topRightCorner<3, 1>() + grasp_offset * std::sin(2 * M_PI * k * dt);
      Eigen::Vector3d fh = 300.0 * (grasp - p_tip) - 20.0 * v_tip;
      if (fh.norm() > 40.0) fh *= 40.0 / fh.norm();
      f += fh;
    }
    const Eigen::VectorXd tau_ext = d.jacobian.topRows<3>().transpose() * f;
    plant.advance(tau, dt, 2, tau_ext);
    ++r.steps;
  }
  r.deficit = c.tanks().deficit().sum();
  return r;
}

}  // namespace

TEST(Invariants, RandomEpisodesOnTheExactModelPlant) {
  const RobotModel m = seaic_test::lwr4();
  unsigned first = 1, last = 150;
  if (const char* e = std::getenv("SEAIC_EPISODES")) last = static_cast<unsigned>(std::atoi(e));
  if (const char* s = std::getenv("SEAIC_SEED")) first = last = static_cast<unsigned>(std::atoi(s));
  EpisodeMaxima all;
  unsigned worst_energy_seed = 0, worst_power_seed = 0, lowest_tank_seed = 0;
  long energy_active = 0, power_active = 0, depleted = 0, steps = 0;
  double deficit = 0;
  for (unsigned seed = first; seed <= last; ++seed) {
    const EpisodeMaxima r = run_episode(m, seed);
    if (r.energy_over > all.energy_over) all.energy_over = r.energy_over, worst_energy_seed = seed;
    if (r.power_over > all.power_over) all.power_over = r.power_over, worst_power_seed = seed;
    if (r.lowest_tank < all.lowest_tank) all.lowest_tank = r.lowest_tank, lowest_tank_seed = seed;
    all.injected_above = std::max(all.injected_above, r.injected_above);
    all.balance_error = std::max(all.balance_error, r.balance_error);
    energy_active += r.energy_active;
    power_active += r.power_active;
    depleted += r.depleted;
    steps += r.steps;
    deficit += r.deficit;
    if (HasFailure()) {
      std::cout << "first failing episode: " << replay(seed) << "\n";
      break;
    }
  }
  std::cout << "[invariants/exact-plant] episodes " << (last - first + 1) << " (seeds " << first << ".." << last
            << "), " << steps << " steps: max (E_tot-E_max)/E_max = " << all.energy_over << " (seed "
            << worst_energy_seed << "), max (P_c-P_max)/P_max = " << all.power_over << " (seed " << worst_power_seed
            << "), max P_c while E_tot > E_max = " << all.injected_above << " W, lowest tank = " << all.lowest_tank
            << " J (seed " << lowest_tank_seed << "), max tank balance error = " << all.balance_error
            << " J, total tank deficit = " << deficit << " J; steps with the energy limit acting " << energy_active
            << ", power limit " << power_active << ", a tank depleted " << depleted << "\n";
  RecordProperty("episodes", static_cast<int>(last - first + 1));
  // The suite must exercise what it checks.
  if (last - first > 20) {
    EXPECT_GT(energy_active, 0);
    EXPECT_GT(power_active, 0);
    EXPECT_GT(depleted, 0);
  }
}
