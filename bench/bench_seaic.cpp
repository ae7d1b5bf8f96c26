// Google Benchmark: each model call, the one-pass dynamics, the spatial spring, the full controller
// step (limits and tanks on and off), the 1-DOF step and the closed-loop runner, on the LWR 4+.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "bench_common.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/control/one_dof_controller.hpp"
#include "seaic/sim/campaign.hpp"

namespace {

using seaic_bench::Fixture;

void BM_KdlPose(benchmark::State& s) {
  Fixture f;
  for (auto _ : s) benchmark::DoNotOptimize(f.kdl.compute_forward_kinematics(f.next_q()));
}
void BM_KdlJacobian(benchmark::State& s) {  // includes its own forward kinematics
  Fixture f;
  for (auto _ : s) benchmark::DoNotOptimize(f.kdl.compute_jacobian(f.next_q()));
}
void BM_KdlMassMatrix(benchmark::State& s) {
  Fixture f;
  for (auto _ : s) benchmark::DoNotOptimize(f.kdl.compute_mass_matrix(f.next_q()));
}
void BM_KdlGravity(benchmark::State& s) {
  Fixture f;
  for (auto _ : s) benchmark::DoNotOptimize(f.kdl.compute_gravity_torques(f.next_q()));
}
void BM_KdlCoriolis(benchmark::State& s) {
  Fixture f;
  for (auto _ : s) benchmark::DoNotOptimize(f.kdl.compute_coriolis_torques(f.next_q(), f.qd));
}
// The EnergyMonitor's terms: ½ q̇ᵀMq̇ link by link and G from the segments' weights, with KDL's types.
void BM_KdlEnergyTerms(benchmark::State& s) {
  Fixture f;
  for (auto _ : s) benchmark::DoNotOptimize(f.kdl.compute_energy_terms(f.next_q(), f.qd));
}
// Pose, Jacobian, M and G with KDL's separate solvers (each redoes the forward kinematics).
void BM_KdlSeparateAll(benchmark::State& s) {
  Fixture f;
  for (auto _ : s) {
    const Eigen::VectorXd& q = f.next_q();
    benchmark::DoNotOptimize(f.kdl.compute_jacobian(q) && f.kdl.compute_mass_matrix(q) &&
                             f.kdl.compute_gravity_torques(q));
  }
}
// The same four results in seaic's one pass.
void BM_OnePass(benchmark::State& s) {
  Fixture f;
  for (auto _ : s) benchmark::DoNotOptimize(f.data.compute_all(f.next_q()));
}
// C(q, q̇)q̇ by seaic's recursive Newton-Euler.
void BM_Coriolis(benchmark::State& s) {
  Fixture f;
  for (auto _ : s) benchmark::DoNotOptimize(f.data.compute_coriolis_torques(f.next_q(), f.qd));
}
void BM_SpatialSpring(benchmark::State& s) {
  Fixture f;
  const seaic::SpatialSpring spring(100 * Eigen::Matrix3d::Identity(), 1000 * Eigen::Matrix3d::Identity(),
                                    Eigen::Matrix3d::Zero());
  seaic::Vector6d W;
  double V;
  for (auto _ : s) {
    spring.evaluate(f.relative_pose, W, V);
    benchmark::DoNotOptimize(W);
    benchmark::DoNotOptimize(V);
  }
}
// The step on the paper's LWR 4+ model: the drives' rotor inertia as armature (the sampled-data damping bound
// then does not act), or the bare links (it acts on every step: the eigen-decomposition of L⁻¹B̄L⁻ᵀ runs).
// `certainty` < 1: the model with its drives, its damping bound counting on that share of them (armature_certainty):
// at 0 the bound acts on every step, as on the bare links.
void controller_step(benchmark::State& s, bool limits, bool tanks, bool bare_links = false, double certainty = 1.0) {
  Fixture f;
  seaic::ControllerParams p = seaic::ControllerParams::paper(7);
  p.energy_limit = p.power_limit = limits;
  p.tanks = tanks;
  // The ring of configurations jumps between steps, and the tanks are billed for each jump: with the paper's
  // 12 J they would be overdrawn within a few hundred steps (the step then measures its fault path).
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, 1e9);
  p.armature_certainty = certainty;
  seaic::Controller c(bare_links ? f.model : f.model.with_armature(seaic::lwr4::drive_inertia()), p);
  c.set_reference(f.reference);
  c.reset(f.q0);
  for (auto _ : s) benchmark::DoNotOptimize(c.step(f.next_q(), f.qd).data());
  s.counters["fault"] = c.telemetry().status.fault;
}
void BM_ControllerStep(benchmark::State& s) {
  controller_step(s, true, true);
}
void BM_ControllerStepLimitsOff(benchmark::State& s) {
  controller_step(s, false, true);
}
void BM_ControllerStepTanksOff(benchmark::State& s) {
  controller_step(s, true, false);
}
void BM_ControllerStepPlain(benchmark::State& s) {
  controller_step(s, false, false);
}
void BM_ControllerStepBareLinks(benchmark::State& s) {
  controller_step(s, true, true, true);
}
void BM_ControllerStepCertaintyZero(benchmark::State& s) {
  controller_step(s, true, true, false, 0.0);
}
void BM_ControllerStepCertaintyHalf(benchmark::State& s) {
  controller_step(s, true, true, false, 0.5);
}

// The closed-loop runner (seaic.campaign): 2 s episodes on the LWR 4+ with its drives, the paper's limits and
// tanks, the independent monitor, a sway of the reference and a 15 N push; `contact` adds the momentum observer
// with a reaction. steps/s is the rate of control periods (controller + monitor + plant + checks).
void runner_episode(benchmark::State& s, bool contact, bool monitor) {
  Fixture f;
  const seaic::RobotModel model = f.model.with_armature(seaic::lwr4::drive_inertia());
  seaic::EpisodeSpec spec;
  spec.params = seaic::ControllerParams::paper(7);
  if (contact) {
    spec.params.contact.observer_gain = 50.0;
    spec.params.contact.force_threshold = 8.0;
    spec.params.contact.reaction = seaic::ContactReaction::lower_limits;
  }
  spec.monitor = monitor;
  spec.q0 = f.q0;
  spec.duration = 2.0;
  spec.substeps = 1;
  spec.sway_amplitude = Eigen::Vector3d(0.0, 0.1, 0.05);
  spec.sway_period = 2.0;
  spec.pushes.push_back({0.8, 1.2, Eigen::Vector3d(0.0, 15.0, 0.0)});
  std::int64_t steps = 0;
  for (auto _ : s) {
    const seaic::EpisodeResult r = seaic::run_episode(model, spec);
    steps += r.steps;
    if (r.violated) s.SkipWithError(r.what.c_str());
  }
  s.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
void BM_RunnerEpisode(benchmark::State& s) {
  runner_episode(s, false, true);
}
void BM_RunnerEpisodeContact(benchmark::State& s) {
  runner_episode(s, true, true);
}
void BM_RunnerEpisodeNoMonitor(benchmark::State& s) {
  runner_episode(s, false, false);
}

void BM_OneDofStep(benchmark::State& s) {
  seaic::OneDofController c{seaic::OneDofParams{}};
  c.set_reference(0.2);
  c.reset(0.0);
  double x = 0, v = 0.1;
  for (auto _ : s) {
    benchmark::DoNotOptimize(c.step(x, v));
    x += 1e-4;
    if (x > 0.3) x = 0;
  }
}

}  // namespace

BENCHMARK(BM_KdlPose);
BENCHMARK(BM_KdlJacobian);
BENCHMARK(BM_KdlMassMatrix);
BENCHMARK(BM_KdlGravity);
BENCHMARK(BM_KdlCoriolis);
BENCHMARK(BM_KdlEnergyTerms);
BENCHMARK(BM_KdlSeparateAll);
BENCHMARK(BM_OnePass);
BENCHMARK(BM_Coriolis);
BENCHMARK(BM_SpatialSpring);
BENCHMARK(BM_ControllerStep);
BENCHMARK(BM_ControllerStepLimitsOff);
BENCHMARK(BM_ControllerStepTanksOff);
BENCHMARK(BM_ControllerStepPlain);
BENCHMARK(BM_ControllerStepBareLinks);
BENCHMARK(BM_ControllerStepCertaintyZero);
BENCHMARK(BM_ControllerStepCertaintyHalf);
BENCHMARK(BM_OneDofStep);
BENCHMARK(BM_RunnerEpisode)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RunnerEpisodeContact)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RunnerEpisodeNoMonitor)->Unit(benchmark::kMillisecond);
