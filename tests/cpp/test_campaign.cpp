// The closed-loop episode runner (seaic::run_episode): a clean episode keeps every invariant with exact books; a
// broken drive is found; a bad spec is refused by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <utility>

#include "alloc_counter.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/model/algorithms.hpp"
#include "seaic/model/kdl_dynamics.hpp"
#include "seaic/sim/campaign.hpp"
#include "seaic/sim/exact_plant.hpp"
#include "test_util.hpp"

namespace {
seaic::EpisodeSpec paper_episode(const seaic::RobotModel& m) {
  seaic::EpisodeSpec s;
  s.params = seaic::ControllerParams::paper(7);
  s.q0 = seaic_test::elbow_low();
  s.duration = 4.0;
  s.sway_amplitude = Eigen::Vector3d(0, 0.3, 0);
  s.pushes.push_back({1.0, 1.5, Eigen::Vector3d(0, 0, -20.0)});
  seaic::RobotData d(m);
  Eigen::Matrix4d H = seaic::forward_kinematics(m, d, s.q0);
  H(2, 3) += 0.1;
  s.reference_times.push_back(2.0);
  s.reference_poses.push_back(H);
  return s;
}
}  // namespace

TEST(Campaign, CleanEpisodeKeepsEveryInvariant) {
  const seaic::RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  seaic::EpisodeSpec s = paper_episode(m);
  s.noise_q = 1e-4;
  s.drop_probability = 0.01;
  s.jitter = 0.1;
  const seaic::EpisodeResult r = seaic::run_episode(m, s);
  EXPECT_FALSE(r.violated) << r.what;
  EXPECT_EQ(r.steps, 4000);
  EXPECT_LE(r.energy_over, 1e-9);
  EXPECT_LE(r.power_over, 1e-9);
  EXPECT_LE(r.balance_error, 1e-9);
  EXPECT_EQ(r.monitor_violations, 0);
  std::cout << "[campaign] paper episode with noise, drops, jitter, a push and a step: max (E-E_max)/E_max "
            << r.energy_over << ", balance " << r.balance_error << " J, deficit " << r.deficit << " J\n";
}

TEST(Campaign, TheTraceIsTheEpisodeStepByStep) {
  // The traced run gives the same result as the untraced one, and its rows are the episode's: the reference step
  // at 2 s, the push from 1 to 1.5 s, E_tot within E_max, the books' totals on the last row.
  const seaic::RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  seaic::EpisodeSpec s = paper_episode(m);
  s.drop_probability = 0.01;
  const seaic::EpisodeResult plain = seaic::run_episode(m, s, m);
  seaic::EpisodeTrace trace;
  const seaic::EpisodeResult traced = seaic::run_episode(m, s, m, trace);
  EXPECT_EQ(traced.steps, plain.steps);
  EXPECT_EQ(traced.energy_over, plain.energy_over);
  EXPECT_EQ(traced.balance_error, plain.balance_error);
  const std::size_t n = trace.time.size();
  ASSERT_EQ(n, 4000u);
  EXPECT_EQ(trace.dof, 7);
  EXPECT_EQ(trace.q.size(), 7 * n);
  EXPECT_EQ(trace.reference.size(), 16 * n);
  EXPECT_EQ(trace.tip_force.size(), 3 * n);
  EXPECT_EQ(trace.tank_energy.size(), 7 * n);
  EXPECT_DOUBLE_EQ(trace.time[1000], 1.0);
  EXPECT_EQ(trace.tip_force[3 * 1200 + 2], -20.0);  // the push at 1.2 s
  EXPECT_EQ(trace.tip_force[3 * 1600 + 2], 0.0);
  EXPECT_EQ(trace.reference[16 * 2100 + 14], s.reference_poses[0](2, 3));  // column-major: (2, 3) is entry 14
  EXPECT_NE(trace.reference[16 * 1900 + 14], s.reference_poses[0](2, 3));
  const std::size_t drops = static_cast<std::size_t>(std::count(trace.dropped.begin(), trace.dropped.end(), 1));
  EXPECT_GT(drops, 10u);
  EXPECT_LT(drops, 80u);
  for (std::size_t k = 0; k < n; ++k)
    if (trace.tip_force[3 * k + 2] == 0.0 && trace.time[k] < 1.0)
      EXPECT_LE(trace.total_energy[k], s.params.E_max * (1 + 1e-9)) << k;
  trace.time.clear();
  seaic::run_episode(m, s, m, trace);  // cleared, not appended to
  EXPECT_EQ(trace.time.size(), n);
}

TEST(Campaign, ABrokenDriveIsFound) {
  const seaic::RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  seaic::EpisodeSpec s = paper_episode(m);
  s.fault_power = 3.0 * s.params.P_max;
  const seaic::EpisodeResult r = seaic::run_episode(m, s);
  EXPECT_TRUE(r.violated);
  EXPECT_GT(r.power_over, 1.0);
  EXPECT_FALSE(r.what.empty());
}

TEST(Campaign, BadSpecsAreRefusedByName) {
  const seaic::RobotModel m = seaic_test::lwr4();
  auto refused = [&m](void (*spoil)(seaic::EpisodeSpec&), const std::string& field) {
    seaic::EpisodeSpec s = paper_episode(m);
    spoil(s);
    try {
      seaic::run_episode(m, s);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const seaic::InvalidParameter& e) {
      EXPECT_EQ(e.parameter(), field) << e.what();
    }
  };
  refused([](seaic::EpisodeSpec& s) { s.q0.resize(6); }, "q0");
  refused([](seaic::EpisodeSpec& s) { s.duration = 0; }, "duration");
  refused([](seaic::EpisodeSpec& s) { s.duration = 1e300; }, "duration");  // would never end
  refused([](seaic::EpisodeSpec& s) { s.substeps = 0; }, "substeps");
  refused([](seaic::EpisodeSpec& s) { s.reference_times.push_back(1.0); }, "reference_times");
  refused([](seaic::EpisodeSpec& s) { s.drop_probability = 1.0; }, "drop_probability");
  refused([](seaic::EpisodeSpec& s) { s.pushes[0].end = 0.5; }, "pushes");
  refused([](seaic::EpisodeSpec& s) { s.params.E_max = -1; }, "E_max");
}

// The plant's tip force: on one substep it is exactly τ_ext = J_vᵀ f with KDL's Jacobian at q; held over 0.3 s on a
// free arm (no gravity, no friction, from rest) its work f·Δp (constant force: path independent, Δp from KDL's
// forward kinematics) becomes the kinetic energy (KDL's, link by link) within the integrator's error; no allocation.
TEST(ExactPlant, TipForceIsJacobianTransposeAndDoesItsWork) {
  const seaic::RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  seaic::KdlDynamics kdl(m);
  const Eigen::Vector3d f(4.0, -6.0, 10.0);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);

  seaic::ExactPlant a(m, false), b(m, false);
  a.q = b.q = seaic_test::elbow_low();
  a.qd = b.qd = Eigen::VectorXd::LinSpaced(7, -0.3, 0.4);
  ASSERT_TRUE(kdl.compute_jacobian(a.q));
  const Eigen::VectorXd tau_ext = kdl.jacobian.topRows<3>().transpose() * f;
  ASSERT_TRUE(a.advance(zero, 1e-3, 1, zero, f));
  ASSERT_TRUE(b.advance(zero, 1e-3, 1, tau_ext));
  EXPECT_LT((a.q - b.q).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((a.qd - b.qd).cwiseAbs().maxCoeff(), 1e-12);

  seaic::ExactPlant plant(m, false);
  plant.q = seaic_test::elbow_low();
  ASSERT_TRUE(kdl.compute_jacobian(plant.q));
  const Eigen::Vector3d p0 = kdl.tip_pose.topRightCorner<3, 1>();
  std::size_t allocations = 0;
  for (int k = 0; k < 300; ++k) {
    const seaic_test::AllocationCounter counter;
    ASSERT_TRUE(plant.advance(zero, 1e-3, 10, zero, f));
    allocations += counter.count_this_thread();
  }
  EXPECT_EQ(allocations, 0u);
  ASSERT_TRUE(kdl.compute_jacobian(plant.q));
  const double work = f.dot(kdl.tip_pose.topRightCorner<3, 1>() - p0);
  ASSERT_TRUE(kdl.compute_energy_terms(plant.q, plant.qd));
  EXPECT_GT(work, 0.1);
  EXPECT_NEAR(kdl.kinetic_energy, work, 1e-3 * work);
  std::cout << "[plant] tip force work " << work << " J, kinetic energy " << kdl.kinetic_energy << " J (rel "
            << std::abs(kdl.kinetic_energy - work) / work << ")\n";
  const Eigen::Vector3d nan(std::nan(""), 0.0, 0.0);
  const Eigen::VectorXd q_before = plant.q;
  EXPECT_FALSE(plant.advance(zero, 1e-3, 1, zero, nan));  // refused, the state left as it was
  EXPECT_EQ(plant.q, q_before);
  // q and qd are public: a wrong size after a direct assignment is refused, not read past.
  plant.qd = Eigen::VectorXd::Zero(9);
  EXPECT_FALSE(plant.advance(zero, 1e-3, 1, zero, f));
  EXPECT_TRUE(std::isnan(plant.kinetic_energy()));
  plant.qd = Eigen::VectorXd::Zero(7);
  plant.q = Eigen::VectorXd::Zero(5);
  EXPECT_FALSE(plant.advance(Eigen::VectorXd::Zero(5), 1e-3, 1, Eigen::VectorXd::Zero(5), f));
  EXPECT_TRUE(std::isnan(plant.kinetic_energy()));
}

// The tank guard's noise margin (ControllerParams::position_noise) on the plant: encoder noise of amplitude δ,
// alternating in sign from period to period (the worst case: every measured Δq off by 2δ), bills a tank that has
// next to nothing above ε. With position_noise = δ no tank is ever overdrawn; without it (the paper's guard) the
// first noisy period already overdraws and latches energy_overdraft, so this test fails on a guard that ignores
// the margin.
TEST(ExactPlant, ThePositionNoiseMarginKeepsANoisyEmptyTankWhole) {
  auto model =
      std::make_shared<const seaic::RobotModel>(seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia()));
  const double delta = 1e-3;  // rad
  auto run = [&](double margin) {
    seaic::ControllerParams p = seaic::ControllerParams::paper(7);
    p.tank_epsilon = 1e-6;
    p.tank_initial_energy = Eigen::VectorXd::Constant(1, 0.01);
    p.position_noise = margin;
    seaic::Controller ctrl(model, p);
    seaic::ExactPlant plant(*model);
    plant.q = seaic_test::elbow_low();
    plant.qd.setZero();
    seaic::RobotData data(*model);
    Eigen::Matrix4d H = seaic::forward_kinematics(*model, data, plant.q);
    H(1, 3) += 0.2;
    ctrl.set_reference(H);
    ctrl.reset(plant.q);
    Eigen::VectorXd q_meas(7), tau_ext = Eigen::VectorXd::Zero(7);
    double worst = 0.0;
    for (int k = 0; k < 3000; ++k) {
      for (int i = 0; i < 7; ++i) q_meas(i) = plant.q(i) + delta * ((k + i) % 2 == 0 ? 1.0 : -1.0);
      const Eigen::VectorXd& tau = ctrl.step(q_meas, plant.qd);
      worst = std::max(worst, ctrl.telemetry().total_tank_deficit);
      if (ctrl.telemetry().status.fault) return std::make_pair(worst, ctrl.telemetry().status.fault_code);
      EXPECT_TRUE(plant.advance(tau, 1e-3, 1, tau_ext));
    }
    return std::make_pair(worst, seaic::Fault::none);
  };
  const auto with_margin = run(delta);
  EXPECT_EQ(with_margin.first, 0.0);
  EXPECT_EQ(with_margin.second, seaic::Fault::none);
  const auto without = run(0.0);
  EXPECT_GT(without.first, 1e-4);  // J: the noise's bill, which the margin keeps out of an emptied tank
  EXPECT_EQ(without.second, seaic::Fault::energy_overdraft);
}
