// The same controller step with Pinocchio's algorithms for the kinematics and dynamics (the spring,
// the safety layer and the tanks are seaic's own classes, so only the dynamics differ), side by side
// with seaic's step. Before timing, the two steps' torques must agree to 1e-9 over a run.
#include <benchmark/benchmark.h>
#include <algorithm>
#include <chrono>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <kdl/chain.hpp>
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <vector>

#include "bench_common.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/model/lwr4.hpp"

namespace {

Eigen::Vector3d to_eigen(const KDL::Vector& v) {
  return {v.x(), v.y(), v.z()};
}

// A Pinocchio model of seaic's chain: each movable segment is a joint placed at the segment's pose at
// q = 0, turning about its axis (which, for URDF chains, passes through that pose's origin).
pinocchio::Model pinocchio_model(const seaic::RobotModel& m) {
  pinocchio::Model model;
  model.gravity.linear(m.gravity());
  pinocchio::JointIndex parent = 0;
  for (const KDL::Segment& seg : m.chain().segments) {
    const KDL::Joint& j = seg.getJoint();
    if (j.getType() != KDL::Joint::RotAxis && j.getType() != KDL::Joint::TransAxis) {
      std::fprintf(stderr, "bench_pinocchio: fixed segments are not supported by this baseline\n");
      std::exit(1);
    }
    const KDL::Frame F0 = seg.pose(0.0);
    Eigen::Matrix3d R0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R0(r, c) = F0.M(r, c);
    const pinocchio::SE3 placement(R0, to_eigen(F0.p));
    const Eigen::Vector3d axis = R0.transpose() * to_eigen(j.JointAxis()).normalized();
    if (j.getType() == KDL::Joint::RotAxis)
      parent = model.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(axis), placement, j.getName());
    else
      parent = model.addJoint(parent, pinocchio::JointModelPrismaticUnaligned(axis), placement, j.getName());
    const KDL::RigidBodyInertia& I = seg.getInertia();
    const Eigen::Vector3d c = to_eigen(I.getCOG());
    Eigen::Matrix3d Io;
    for (int k = 0; k < 3; ++k) {
      KDL::Vector e = KDL::Vector::Zero();
      e(k) = 1.0;
      Io.col(k) = to_eigen(I.getRotationalInertia() * e);
    }
    const Eigen::Matrix3d Ic = Io - I.getMass() * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    model.appendBodyToJoint(parent, pinocchio::Inertia(I.getMass(), c, Ic), pinocchio::SE3::Identity());
  }
  model.armature = m.armature();  // Pinocchio's crba adds it to M's diagonal, as seaic's one pass does
  return model;
}

// H_t^0 (data.oMi of the last joint), J (rows [v; ω], base frame, tip origin), M (symmetric) and G from
// Pinocchio. `fast`: crba with the WORLD convention, which fills oMi and every joint's Jacobian on its way, the
// tip's Jacobian read from that, and the gravity pass (two passes over the chain). Otherwise the usage of the
// first baseline: computeJointJacobians + crba + computeGeneralizedGravity (three passes).
void pinocchio_dynamics(const pinocchio::Model& model, pinocchio::Data& data, const Eigen::VectorXd& q, bool fast,
                        Eigen::Matrix<double, 6, Eigen::Dynamic>& J) {
  const pinocchio::JointIndex tip = model.njoints - 1;
  if (!fast) pinocchio::computeJointJacobians(model, data, q);
  pinocchio::crba(model, data, q, pinocchio::Convention::WORLD);
  pinocchio::getJointJacobian(model, data, tip, pinocchio::LOCAL_WORLD_ALIGNED, J);
  data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
  pinocchio::computeGeneralizedGravity(model, data, q);
}

// seaic's control law (docs/controller.md) with Pinocchio supplying H_t^0, J, M and G. It leaves out what seaic's
// step adds when it does not act on these inputs (the sampled-data damping bound's eigen-decomposition, the
// delivered-power guard, the contact stage, the collision estimate and the telemetry record): it does less work
// than the step it is timed against, and agrees with its torque to 1e-9 (checked before timing).
struct PinocchioStep {
  PinocchioStep(const seaic::RobotModel& m, const seaic::ControllerParams& p, bool fast_dynamics)
      : fast(fast_dynamics),
        model(pinocchio_model(m)),
        data(model),
        params(p),
        spring(p.K_o, p.K_t, p.K_c),
        tanks(m.dof()),
        J(6, m.dof()),
        n(m.dof()) {
    J.setZero();
    tau.setZero(n);
    tau_c.setZero(n);
    tau_o.setZero(n);
    damping.setZero(n);
    momentum.setZero(n);
    inertia.setZero(n);
    q_prev.setZero(n);
    held.setZero(n);
    dq.setZero(n);
    depleted.setConstant(n, false);
  }
  void reset(const Eigen::VectorXd& q, const Eigen::Matrix4d& reference) {
    reference_inverse = reference.inverse();
    Eigen::VectorXd h(n);
    params.initial_tank_energies(h);
    tanks.reset(h);
    q_prev = q;
    held.setZero();
    first = true;
  }
  const Eigen::VectorXd& step(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    if (!first) {
      dq = q - q_prev;
      tanks.absorb(held, dq, INFINITY);
    }
    first = false;
    const pinocchio::JointIndex tip = model.njoints - 1;
    pinocchio_dynamics(model, data, q, fast, J);
    Eigen::Matrix4d H = data.oMi[tip].toHomogeneousMatrix();
    const Eigen::Matrix4d H_tv = reference_inverse * H;
    seaic::Vector6d W;
    double V;
    spring.evaluate(H_tv, W, V);
    momentum.noalias() = data.M * qd;
    const double T = 0.5 * qd.dot(momentum);
    double lambda = 1.0;
    if (T + V > params.E_max) lambda = V > 0 ? std::clamp((params.E_max - T) / V, 0.0, 1.0) : 0.0;
    const Eigen::Matrix3d R = H.topLeftCorner<3, 3>();
    seaic::Vector6d Wb;
    Wb.head<3>() = lambda * (R * W.tail<3>());
    Wb.tail<3>() = lambda * (R * W.head<3>());
    tau_c.noalias() = J.transpose() * Wb;
    damping.noalias() = params.B * qd;
    const double Ps = tau_c.dot(qd), D = qd.dot(damping);
    const double beta = (Ps - D > params.P_max && D > 0) ? (Ps - params.P_max) / D : 1.0;
    tau_c.noalias() -= beta * damping;
    // The tank guard's effective inertia per joint, 1/(M⁻¹)_nn (seaic's step takes it from its Cholesky factor),
    // from Pinocchio's own sparse Cholesky of M and M⁻¹ (into data.Minv: no allocation; it was a temporary LLT and
    // an identity solve, which allocated and ran Eigen's blocked paths).
    pinocchio::cholesky::decompose(model, data);
    pinocchio::cholesky::computeMinv(model, data);
    inertia = data.Minv.diagonal().cwiseInverse();
    tanks.gate(tau_c, qd, inertia, params.tank_epsilon, params.period, seaic::DepletedLaw::fade, tau_o, depleted);
    tau = tau_o + data.g;
    held = tau_o;
    q_prev = q;
    return tau;
  }
  bool fast;
  pinocchio::Model model;
  pinocchio::Data data;
  seaic::ControllerParams params;
  seaic::SpatialSpring spring;
  seaic::EnergyTanks tanks;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  int n;
  Eigen::Matrix4d reference_inverse;
  Eigen::VectorXd tau, tau_c, tau_o, damping, momentum, q_prev, held, dq, inertia;
  Eigen::Array<bool, Eigen::Dynamic, 1> depleted;
  bool first = true;
};

// The paper's parameters with tanks too large to be overdrawn by the ring's jumps between configurations (each
// jump is billed to the tanks: 12 J would be gone within a few hundred steps, and seaic's step would then time
// its fault path), as in seaic_bench's BM_ControllerStep.
seaic::ControllerParams bench_params() {
  seaic::ControllerParams p = seaic::ControllerParams::paper(7);
  p.tank_initial_energy = Eigen::VectorXd::Constant(1, 1e9);
  return p;
}

// The check that must pass before anything is timed.
double check_agreement() {
  static double checked = -1;  // Google Benchmark calls a benchmark function several times
  if (checked >= 0) return checked;
  seaic_bench::Fixture f;
  const seaic::ControllerParams p = bench_params();
  const seaic::RobotModel driven = f.model.with_armature(seaic::lwr4::drive_inertia());
  double worst = 0;
  for (bool fast : {false, true}) {
    seaic::Controller c(driven, p);
    PinocchioStep pin(driven, p, fast);
    c.set_reference(f.reference);
    c.reset(f.q0);
    pin.reset(f.q0, f.reference);
    for (int k = 0; k < 2000; ++k) {
      const Eigen::VectorXd& q = f.next_q();
      const Eigen::VectorXd a = c.step(q, f.qd);
      const Eigen::VectorXd& b = pin.step(q, f.qd);
      worst = std::max(worst, (a - b).cwiseAbs().maxCoeff() / std::max(1.0, a.cwiseAbs().maxCoeff()));
    }
    if (c.telemetry().status.fault) worst = INFINITY;
  }
  if (!(worst < 1e-9)) {
    std::fprintf(stderr, "bench_pinocchio: disagreement %.3g above 1e-9: not timing\n", worst);
    std::exit(1);
  }
  checked = worst;
  return worst;
}

void pinocchio_dynamics_bench(benchmark::State& s, bool fast) {  // H_t^0, J, M, G: the work of seaic's one pass
  seaic_bench::Fixture f;
  const pinocchio::Model model = pinocchio_model(f.model.with_armature(seaic::lwr4::drive_inertia()));
  pinocchio::Data data(model);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 7);
  J.setZero();
  for (auto _ : s) {
    pinocchio_dynamics(model, data, f.next_q(), fast, J);
    benchmark::DoNotOptimize(data.g.data());
    benchmark::DoNotOptimize(J.data());
  }
}
void BM_PinocchioDynamics(benchmark::State& s) {
  pinocchio_dynamics_bench(s, false);
}
void BM_PinocchioDynamicsFast(benchmark::State& s) {
  pinocchio_dynamics_bench(s, true);
}

void pinocchio_step_bench(benchmark::State& s, bool fast) {
  s.counters["agreement"] = check_agreement();
  seaic_bench::Fixture f;
  PinocchioStep pin(f.model.with_armature(seaic::lwr4::drive_inertia()), bench_params(), fast);
  pin.reset(f.q0, f.reference);
  for (auto _ : s) benchmark::DoNotOptimize(pin.step(f.next_q(), f.qd).data());
}
void BM_PinocchioStep(benchmark::State& s) {
  pinocchio_step_bench(s, false);
}
void BM_PinocchioStepFast(benchmark::State& s) {
  pinocchio_step_bench(s, true);
}

void BM_SeaicStep(benchmark::State& s) {  // the same, in the same binary and run
  seaic_bench::Fixture f;
  seaic::Controller c(f.model.with_armature(seaic::lwr4::drive_inertia()), bench_params());
  c.set_reference(f.reference);
  c.reset(f.q0);
  for (auto _ : s) benchmark::DoNotOptimize(c.step(f.next_q(), f.qd).data());
  s.counters["fault"] = c.telemetry().status.fault;
}

// The ratio paired at a fine grain: each iteration times 256 of seaic's steps and 256 of Pinocchio's faster
// steps back to back (in alternating order), so that this VM's slow and fast spells, which last from a fraction
// of a second to minutes, fall on both alike; "ratio" is the median over the iterations of seaic / Pinocchio.
void BM_PairedStepRatio(benchmark::State& s) {
  s.counters["agreement"] = check_agreement();
  seaic_bench::Fixture fs, fp;
  const seaic::RobotModel driven = fs.model.with_armature(seaic::lwr4::drive_inertia());
  seaic::Controller c(driven, bench_params());
  c.set_reference(fs.reference);
  c.reset(fs.q0);
  PinocchioStep pin(driven, bench_params(), true);
  pin.reset(fp.q0, fp.reference);
  constexpr int kSteps = 256;
  std::vector<double> ratios;
  ratios.reserve(1 << 16);
  using Clock = std::chrono::steady_clock;
  auto time_seaic = [&] {
    const auto t0 = Clock::now();
    for (int k = 0; k < kSteps; ++k) benchmark::DoNotOptimize(c.step(fs.next_q(), fs.qd).data());
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  auto time_pinocchio = [&] {
    const auto t0 = Clock::now();
    for (int k = 0; k < kSteps; ++k) benchmark::DoNotOptimize(pin.step(fp.next_q(), fp.qd).data());
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  for (auto _ : s) {
    double a = 0.0, b = 0.0;
    if (ratios.size() % 2 == 0) {
      a = time_seaic();
      b = time_pinocchio();
    } else {
      b = time_pinocchio();
      a = time_seaic();
    }
    if (ratios.size() < ratios.capacity()) ratios.push_back(a / b);
  }
  std::sort(ratios.begin(), ratios.end());
  s.counters["ratio"] = ratios.empty() ? NAN : ratios[ratios.size() / 2];
  s.counters["fault"] = c.telemetry().status.fault;
}

void BM_SeaicOnePass(benchmark::State& s) {
  seaic_bench::Fixture f;
  seaic::RobotData data(f.model.with_armature(seaic::lwr4::drive_inertia()));
  for (auto _ : s) benchmark::DoNotOptimize(data.compute_all(f.next_q()));
}

}  // namespace

BENCHMARK(BM_PinocchioDynamics);
BENCHMARK(BM_PinocchioDynamicsFast);
BENCHMARK(BM_SeaicOnePass);
BENCHMARK(BM_PinocchioStep);
BENCHMARK(BM_PinocchioStepFast);
BENCHMARK(BM_SeaicStep);
BENCHMARK(BM_PairedStepRatio);
