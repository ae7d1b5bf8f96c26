// Google Benchmark: each model call, the one-pass dynamics, the spatial spring, the full controller
// step (limits and tanks on and off) and the 1-DOF step, on the LWR 4+.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "bench_common.hpp"
#include "seaic/controller.hpp"
#include "seaic/one_dof_controller.hpp"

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
void controller_step(benchmark::State& s, bool limits, bool tanks, bool bare_links = false) {
  Fixture f;
  seaic::ControllerParams p = seaic::ControllerParams::paper(7);
  p.energy_limit = p.power_limit = limits;
  p.tanks = tanks;
  // The ring of configurations jumps between steps, and the tanks are billed for each jump: with the paper's
  // 12 J they would be overdrawn within a few hundred steps (the step then measures its fault path).
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, 1e9);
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
BENCHMARK(BM_KdlSeparateAll);
BENCHMARK(BM_OnePass);
BENCHMARK(BM_Coriolis);
BENCHMARK(BM_SpatialSpring);
BENCHMARK(BM_ControllerStep);
BENCHMARK(BM_ControllerStepLimitsOff);
BENCHMARK(BM_ControllerStepTanksOff);
BENCHMARK(BM_ControllerStepPlain);
BENCHMARK(BM_ControllerStepBareLinks);
BENCHMARK(BM_OneDofStep);
