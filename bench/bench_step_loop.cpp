// A benchmark-only Python module (not part of seaic): the C++ step of BM_ControllerStep, run n times from one
// Python call and timed inside C++, so that bench_python.py can alternate it with the same step called through
// the bindings in rounds of a few milliseconds and take the bindings' overhead as the median of the paired
// differences (this VM's slow spells last seconds: timed minutes apart, the two are not comparable).
#include <pybind11/pybind11.h>

#include <chrono>
#include <memory>

#include "bench_common.hpp"
#include "seaic/control/controller.hpp"

namespace {

struct StepLoop {
  seaic_bench::Fixture fixture;
  std::unique_ptr<seaic::Controller> controller;
  StepLoop() {
    seaic::ControllerParams p = seaic::ControllerParams::paper(7);
    p.tank_initial_energy = Eigen::VectorXd::Constant(1, 1e9);  // as BM_ControllerStep: the ring's jumps are billed
    controller = std::make_unique<seaic::Controller>(fixture.model.with_armature(seaic::lwr4::drive_inertia()), p);
    controller->set_reference(fixture.reference);
    controller->reset(fixture.q0);
  }
};

/// Runs BM_ControllerStep's step n times; returns the mean time of one step, µs.
/// @throws std::runtime_error if a step faulted (the figure would be the fault path's).
double step_loop_us(long n) {
  static StepLoop loop;  // built on first use, with the GIL held
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < n; ++k) sink += loop.controller->step(loop.fixture.next_q(), loop.fixture.qd)(0);
  const auto t1 = std::chrono::steady_clock::now();
  if (loop.controller->telemetry().status.fault || !(sink == sink)) throw std::runtime_error("the step faulted");
  return std::chrono::duration<double, std::micro>(t1 - t0).count() / static_cast<double>(n);
}

}  // namespace

PYBIND11_MODULE(seaic_step_loop, m) {
  m.doc() = "Benchmark-only: BM_ControllerStep's C++ step timed in C++ (bench/bench_python.py)";
  m.def("step_loop_us", &step_loop_us, pybind11::arg("n"));
}
