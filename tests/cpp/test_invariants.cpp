// Randomized invariant suite on the exact-model plant: the LWR 4+ with its drives, the LWR 4+'s bare links
// (a last link of 7e-5 kg·m²), and random chains with light distal links; random SPD damping up to 100 I,
// gains, limits, tanks, reference steps, pushes, a simulated hand and period jitter. Every step is checked
// from the plant's state (InvariantChecker). Seeded and replayable:
//   SEAIC_EPISODES=N  number of episodes (default 600, seeds 1..N: seeds 155 and 579 are the first to catch two
//                     mutants of the tank policies, so a smaller N misses them)
//   SEAIC_SEED=S      run the one episode with seed S (the replay command printed on failure)
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>
#include <sstream>

#include "invariant_checker.hpp"
#include "plant.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/model/algorithms.hpp"
#include "test_util.hpp"

using seaic::Controller;
using seaic::ControllerParams;
using seaic::RobotData;
using seaic::RobotModel;
using seaic::TankPolicy;

namespace {

struct EpisodeResult {
  std::string robot;
  std::string failure;  // the first failing step, "" if none
  std::unique_ptr<seaic_test::InvariantChecker> checker;
  int steps = 0;
  bool posture = false;
  TankPolicy policy = TankPolicy::per_joint;
  bool sensing = false;  // contact awareness on
};

std::string replay(unsigned seed) {
  std::ostringstream os;
  os << "seed " << seed << "; replay: SEAIC_SEED=" << seed << " build/cpp/seaic_tests --gtest_filter='Invariants.*'";
  return os.str();
}

Eigen::Matrix3d random_rotation(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, max_angle);
  Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  return Eigen::AngleAxisd(u(rng), axis.normalized()).toRotationMatrix();
}

// The robot of an episode: 40 % the LWR 4+ with 0.5-1.5x its drives, 20 % its bare links, 40 % a random chain.
std::shared_ptr<const RobotModel> episode_robot(std::mt19937& rng, std::string& name, Eigen::VectorXd& q0) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double pick = u(rng);
  if (pick < 0.6) {
    const double scale = pick < 0.4 ? 0.5 + u(rng) : 0.0;
    name = scale > 0 ? "LWR 4+ with drives x" + std::to_string(scale) : "LWR 4+ bare links";
    q0 = seaic_test::elbow_low();
    for (int i = 0; i < 7; ++i) q0(i) += 0.6 * (u(rng) - 0.5);
    return std::make_shared<const RobotModel>(
        seaic_test::lwr4().with_armature(scale * seaic_test::lwr4_drive_inertia()));
  }
  const int n = 3 + static_cast<int>(u(rng) * 5);
  name = "random " + std::to_string(n) + "-joint chain";
  q0 = Eigen::VectorXd::NullaryExpr(n, [&](Eigen::Index) { return 2.0 * (u(rng) - 0.5); });
  return std::make_shared<const RobotModel>(
      RobotModel::from_urdf_string(seaic_test::random_chain_urdf(rng, n), "base", "l" + std::to_string(n)));
}

ControllerParams episode_params(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * u01(rng); };
  ControllerParams p = ControllerParams::paper(n);
  p.K_t = (uniform(200, 2000) * Eigen::Vector3d(uniform(0.8, 1.2), uniform(0.8, 1.2), uniform(0.8, 1.2))).asDiagonal();
  p.K_o = (uniform(20, 200) * Eigen::Vector3d(uniform(0.8, 1.2), uniform(0.8, 1.2), uniform(0.8, 1.2))).asDiagonal();
  const double kc = 0.1 * std::sqrt(p.K_t(0, 0) * p.K_o(0, 0)) * u01(rng);
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) p.K_c(i, j) = p.K_c(j, i) = kc * uniform(-1, 1) / 3.0;
  // B: SPD with eigenvalues 10-100 N·m·s/rad, diagonal in half of the episodes, rotated in the others.
  const Eigen::VectorXd d = Eigen::VectorXd::NullaryExpr(n, [&](Eigen::Index) { return uniform(10, 100); });
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
  if (u01(rng) < 0.5) Q = Eigen::MatrixXd::Random(n, n).householderQr().householderQ();
  p.B = Q * d.asDiagonal() * Q.transpose();
  p.B = 0.5 * (p.B + p.B.transpose());
  p.E_max = uniform(0.25, 2.5);
  p.P_max = uniform(2.0, 80.0);
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, uniform(0.5, 12.0));
  p.tank_epsilon = uniform(0.05, 0.4);
  if (u01(rng) < 0.3) p.tank_max_energy = p.tank_initial_energy(0) + uniform(0.0, 5.0);
  p.gravity_compensation = u01(rng) < 0.7;
  if (u01(rng) < 0.5)
    p.K_q = Eigen::VectorXd::NullaryExpr(n, [&](Eigen::Index) { return uniform(0, 20); }).asDiagonal();
  if (u01(rng) < 0.3) {  // a payload: up to 2 kg, a few cm off the tip
    p.payload.mass = uniform(0, 2);
    p.payload.com = Eigen::Vector3d(uniform(-0.05, 0.05), uniform(-0.05, 0.05), uniform(0, 0.1));
    p.payload.inertia =
        (p.payload.mass * 1e-3 * Eigen::Vector3d(uniform(1, 2), uniform(1, 2), uniform(1, 2))).asDiagonal();
  }
  // The tank policy: 40 % per joint (the paper), 30 % one shared reservoir, 30 % budgeted (a budget of 0-10 J
  // refilled at 5-100 % of P_max).
  const double policy = u01(rng);
  if (policy >= 0.4) p.tank_policy = policy < 0.7 ? TankPolicy::shared : TankPolicy::budgeted;
  if (p.tank_policy == TankPolicy::budgeted) {
    p.tank_budget = uniform(0.0, 10.0);
    p.tank_refill_power = uniform(0.05, 1.0) * p.P_max;
  }
  // Contact awareness in half of the episodes: the observer, a force threshold and one of the reactions (the
  // episodes' pushes and reference steps trigger it); a wrench feedforward in a fifth.
  if (u01(rng) < 0.5) {
    p.contact.observer_gain = uniform(20.0, 200.0);
    p.contact.force_threshold = uniform(3.0, 20.0);
    p.contact.reaction = static_cast<seaic::ContactReaction>(static_cast<int>(uniform(0.0, 3.999)));
    p.contact.contact_E_max = uniform(0.2, 1.0) * p.E_max;
    p.contact.contact_P_max = uniform(0.2, 1.0) * p.P_max;
    p.contact.retract_distance = uniform(0.01, 0.1);
  }
  if (u01(rng) < 0.2)
    p.wrench_feedforward << uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-10, 10), uniform(-10, 10),
        uniform(-10, 10);
  return p;
}

// One episode; every invariant is checked at every step (the first failure names the seed and the step).
EpisodeResult run_episode(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * u01(rng); };
  std::normal_distribution<double> n01(0, 1);
  EpisodeResult r;
  Eigen::VectorXd q0;
  const auto model = episode_robot(rng, r.robot, q0);
  const int n = model->dof();
  const ControllerParams p = episode_params(rng, n);
  Controller c(model, p);
  r.posture = p.K_q.size() != 0;
  r.policy = p.tank_policy;
  r.sensing = p.contact.detects();
  seaic_test::ExactPlant plant(*model, p.gravity_compensation);
  plant.set_payload(p.payload);  // the plant carries what the controller is told it carries
  plant.q = q0;
  plant.qd = Eigen::VectorXd::NullaryExpr(n, [&](Eigen::Index) { return 0.2 * n01(rng); });
  RobotData d(*model);
  const Eigen::Matrix4d H0 = seaic::forward_kinematics(*model, d, q0);
  auto random_reference = [&]() {
    Eigen::Matrix4d H = H0;
    Eigen::Vector3d dir(n01(rng), n01(rng), n01(rng));
    H.topRightCorner<3, 1>() += uniform(0.0, 0.5) * dir.normalized();                     // steps up to 0.5 m ...
    H.topLeftCorner<3, 3>() = random_rotation(rng, M_PI / 2) * H0.topLeftCorner<3, 3>();  // ... and 90°
    return H;
  };
  c.set_reference(random_reference());
  c.reset(plant.q);
  r.checker = std::make_unique<seaic_test::InvariantChecker>(model, p, plant.q);
  seaic_test::InvariantChecker& checker = *r.checker;

  const int steps = 2000;
  const double dt = 1e-3, jitter = u01(rng) < 0.3 ? 0.5 : 0.0;  // plant periods 0.5-1.5 ms in 30 % of episodes
  const int pulse_start = static_cast<int>(uniform(0, steps)), pulse_len = static_cast<int>(uniform(200, 500));
  const Eigen::Vector3d pulse = uniform(0, 40) * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
  const bool hand = u01(rng) < 0.5;
  const Eigen::Vector3d grasp_offset(uniform(-0.1, 0.1), uniform(-0.1, 0.1), uniform(-0.1, 0.1));
  const int reference_change = static_cast<int>(uniform(0, steps));
  const int switch_step = static_cast<int>(uniform(0, steps));
  const bool switch_energy = u01(rng) < 0.5, switch_power = u01(rng) < 0.5;
  double time = 0.0;
  for (int k = 0; k < steps; ++k) {
    if (k == reference_change) c.set_reference(random_reference());
    if (k == switch_step) {
      if (switch_energy) c.set_energy_limit(!c.params().energy_limit);
      if (switch_power) c.set_power_limit(!c.params().power_limit);
    }
    const Eigen::VectorXd q = plant.q, qd = plant.qd;
    const Eigen::VectorXd tau = c.step(q, qd);
    const std::string failure = checker.check(c, time, q, qd, tau, c.telemetry());
    if (!failure.empty() && r.failure.empty()) {
      std::ostringstream os;
      os << replay(seed) << " (" << r.robot << "), step " << k << ": " << failure << "tanks "
         << c.tanks().energy().transpose() << ", deficit " << c.tanks().deficit().transpose();
      r.failure = os.str();
    }

    // External force: a pulse and, in half of the episodes, a hand (spring-damper to a moving grasp point).
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    if (k >= pulse_start && k < pulse_start + pulse_len) f += pulse;
    const seaic::Matrix6Xd& J = seaic::jacobian(*model, d, q);
    const Eigen::Vector3d p_tip = d.tip_pose.topRightCorner<3, 1>();
    if (hand && k > steps / 2) {
      const Eigen::Vector3d v_tip = J.topRows<3>() * qd;
      const Eigen::Vector3d grasp = H0.topRightCorner<3, 1>() + grasp_offset * std::sin(2 * M_PI * k * dt);
      Eigen::Vector3d fh = 300.0 * (grasp - p_tip) - 20.0 * v_tip;
      if (fh.norm() > 40.0) fh *= 40.0 / fh.norm();
      f += fh;
    }
    const Eigen::VectorXd tau_ext = J.topRows<3>().transpose() * f;
    const double period = dt * (1.0 + jitter * (2 * u01(rng) - 1));
    plant.advance(tau, period, 2, tau_ext);
    time += period;
    ++r.steps;
  }
  return r;
}

}  // namespace

TEST(Invariants, RandomEpisodesOnTheExactModelPlant) {
  unsigned first = 1, last = 600;
  if (const char* e = std::getenv("SEAIC_EPISODES")) last = static_cast<unsigned>(std::atoi(e));
  if (const char* s = std::getenv("SEAIC_SEED")) first = last = static_cast<unsigned>(std::atoi(s));
  double energy_over = -INFINITY, power_over = -INFINITY, injected_above = -INFINITY, lowest_tank = INFINITY;
  double balance_error = 0;
  unsigned worst_energy_seed = 0, worst_power_seed = 0, lowest_tank_seed = 0;
  long energy_active = 0, power_active = 0, capped = 0, depleted = 0, steps = 0, light = 0, posture = 0;
  long shared = 0, budgeted = 0, refilled = 0, sensing = 0, contacts = 0;
  for (unsigned seed = first; seed <= last; ++seed) {
    const EpisodeResult r = run_episode(seed);
    const seaic_test::InvariantChecker* checker = r.checker.get();
    EXPECT_EQ(r.failure, "");
    if (checker->energy_over > energy_over) energy_over = checker->energy_over, worst_energy_seed = seed;
    if (checker->power_over > power_over) power_over = checker->power_over, worst_power_seed = seed;
    if (checker->lowest_tank < lowest_tank) lowest_tank = checker->lowest_tank, lowest_tank_seed = seed;
    injected_above = std::max(injected_above, checker->injected_above);
    balance_error = std::max(balance_error, checker->balance_error);
    energy_active += checker->energy_active;
    power_active += checker->power_active;
    capped += checker->capped;
    depleted += checker->depleted;
    steps += r.steps;
    light += r.robot.find("drives") == std::string::npos;
    posture += r.posture;
    shared += r.policy == TankPolicy::shared;
    budgeted += r.policy == TankPolicy::budgeted;
    refilled += checker->refill_seen > 0.0;
    sensing += r.sensing;
    contacts += checker->contacts;
    if (HasFailure()) break;
  }
  std::cout << "[invariants/exact-plant] episodes " << (last - first + 1) << " (seeds " << first << ".." << last << ", "
            << light << " on bare links or random light chains, " << posture << " with posture stiffness, " << shared
            << " with a shared tank, " << budgeted << " budgeted, " << refilled << " of them refilled, " << sensing
            << " with contact detection, " << contacts << " steps in contact), " << steps
            << " steps: max (E_tot-E_max)/E_max = " << energy_over << " (seed " << worst_energy_seed
            << "), max (P-P_max)/P_max = " << power_over << " (seed " << worst_power_seed
            << "), max delivered power while T_k >= E_max = " << injected_above << " W, lowest tank = " << lowest_tank
            << " J (seed " << lowest_tank_seed << "), max tank balance error = " << balance_error
            << " J, tank deficit 0 J; steps with the energy limit acting " << energy_active << ", power limit "
            << power_active << ", damping bound " << capped << ", a tank depleted " << depleted << "\n";
  // The suite must exercise what it checks.
  if (last - first > 20) {
    EXPECT_GT(energy_active, 0);
    EXPECT_GT(power_active, 0);
    EXPECT_GT(capped, 0);
    EXPECT_GT(depleted, 0);
    EXPECT_GT(shared, 0);
    EXPECT_GT(refilled, 0);
    EXPECT_GT(contacts, 0);
  }
}
