// The latency tails of seaic::hw::ControlLoop over FRI 1.0 on loopback (issue 29, item 5):
//
//   seaic_bench_fri_loop [--cycles N=1000000] [--load K=cores] [--no-rt]
//
// A KRC thread (SCHED_FIFO 79 where permitted) wakes at absolute 1 ms times (clock_nanosleep, CLOCK_MONOTONIC),
// advances the LWR 4+'s exact plant (its drives as armature, gravity compensated as the KRC does) by the last
// answer's addJntTrq, sends the measurement over UDP and takes the answer when it comes within the period. The host
// thread (SCHED_FIFO 80) runs FriRobot + ControlLoop (the controller, the monitor, the watchdog) on the paper's
// reference. K load threads (normal priority) keep every core busy with floating-point work for the whole run.
// Printed: p50/p99/p99.9/max of the controller's step, of the loop's own work (state in → torque out), of the KRC's
// wake-up lateness and of the round trip (measurement sent → answer received), and the loop's counters.
#include <time.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "seaic/control/controller.hpp"
#include "seaic/control/monitor_config.hpp"
#include "seaic/hw/control_loop.hpp"
#include "seaic/hw/fri_robot.hpp"
#include "seaic/hw/realtime.hpp"
#include "seaic/model/lwr4.hpp"
#include "seaic/sim/exact_plant.hpp"

namespace {

namespace fri = seaic::hw::fri;
constexpr long kPeriodNs = 1000000;

long long now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void print(const char* name, const seaic::hw::LatencyHistogram& h) {
  std::printf("  %-22s p50 %8.2f  p99 %8.2f  p99.9 %8.2f  max %9.2f us  (%llu)\n", name, 1e6 * h.percentile(50),
              1e6 * h.percentile(99), 1e6 * h.percentile(99.9), 1e6 * h.max(),
              static_cast<unsigned long long>(h.count()));
}

struct Krc {
  seaic::hw::LatencyHistogram wake, round_trip;
  std::uint64_t unanswered = 0;
};

// Longer than 60 lines: the KRC's period (sleep, advance, send, wait for the answer) as one sequence.
// NOLINTNEXTLINE(readability-function-size)
void play_krc(const seaic::RobotModel& model, std::uint16_t host_port, long cycles, bool rt, Krc& out,
              std::atomic<bool>& quit, std::atomic<bool>& done) {
  if (rt) seaic::hw::enter_realtime(79);
  seaic::ExactPlant plant(model, false);  // the KRC compensates gravity: the plant has none
  plant.q = seaic::lwr4::elbow_low();
  plant.qd.setZero();
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(7);
  seaic::hw::UdpSocket socket(0, 0x7F000001);
  fri::Measurement m = fri::new_measurement();
  m.interface.state = fri::InterfaceState::command;
  m.interface.quality = fri::Quality::perfect;
  m.interface.measurement_period = 1e-3f;
  std::array<std::uint8_t, fri::measurement_size> bytes{};
  std::array<std::uint8_t, 1024> in{};
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (long k = 0; k < cycles && !quit; ++k) {
    next.tv_nsec += kPeriodNs;
    while (next.tv_nsec >= 1000000000L) next.tv_nsec -= 1000000000L, ++next.tv_sec;
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
    const long long woke = now_ns();
    const long long target = static_cast<long long>(next.tv_sec) * 1000000000LL + next.tv_nsec;
    out.wake.add(1e-9 * static_cast<double>(woke - target));
    plant.advance(tau, 1e-3, 2, none);
    m.header.send_sequence = static_cast<std::uint16_t>(k);
    m.interface.timestamp = static_cast<float>(1e-3 * static_cast<double>(k));
    for (int i = 0; i < 7; ++i)
      m.data.measured_joint_position[static_cast<std::size_t>(i)] = static_cast<float>(plant.q(i));
    fri::encode(m, bytes);
    const long long sent = now_ns();
    socket.send(bytes.data(), bytes.size(), {0x7F000001, host_port});
    bool answered = false;
    for (;;) {  // the answer must come before the next period
      const double left = 1e-9 * static_cast<double>(target + kPeriodNs - now_ns());
      const seaic::hw::Received r = socket.receive(in.data(), in.size(), left > 0 ? left : 0.0);
      if (r.status != seaic::hw::ReceiveStatus::datagram) break;
      fri::Command c;
      if (fri::decode(in.data(), r.size, c) == fri::DecodeStatus::ok &&
          c.header.reflected_sequence == m.header.send_sequence) {
        out.round_trip.add(1e-9 * static_cast<double>(now_ns() - sent));
        for (int i = 0; i < 7; ++i) tau(i) = c.command.added_joint_torque[static_cast<std::size_t>(i)];
        answered = true;
        break;
      }
    }
    if (!answered) ++out.unanswered;  // the last torque is held
  }
  done = true;
}

}  // namespace

int main(int argc, char** argv) {
  long cycles = 1000000;
  int load_threads = static_cast<int>(std::thread::hardware_concurrency());
  bool rt = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-rt")
      rt = false;
    else if (a == "--cycles" && i + 1 < argc)
      cycles = std::atol(argv[++i]);
    else if (a == "--load" && i + 1 < argc)
      load_threads = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: seaic_bench_fri_loop [--cycles N] [--load K] [--no-rt]\n");
      return 2;
    }
  }
  std::printf("%ld cycles at 1 kHz, %d load threads, %s\n", cycles, load_threads,
              rt ? seaic::hw::enter_realtime(80).describe(80).c_str() : "--no-rt");
  const seaic::RobotModel model = seaic::RobotModel::from_urdf_file(SEAIC_LWR4_URDF, "lwr_base_link", "lwr_7_link")
                                      .with_armature(seaic::lwr4::drive_inertia());
  seaic::ControllerParams params = seaic::ControllerParams::paper(7);
  params.gravity_compensation = false;
  params.position_noise = 1e-6;
  params.velocity_noise = 0.05;
  seaic::Controller controller(model, params);
  seaic::EnergyMonitor monitor(model, seaic::monitor_config(params));
  seaic::hw::FriRobot robot(0, 0x7F000001);
  auto loop = std::make_unique<seaic::hw::ControlLoop>(robot, controller, &monitor);
  controller.set_reference(seaic::lwr4::paper_reference(0.0));
  std::atomic<bool> quit{false};
  auto cpu_load = std::make_unique<seaic::hw::CpuLoad>(load_threads);
  auto krc_result = std::make_unique<Krc>();
  std::atomic<bool> krc_done{false};
  std::thread krc(play_krc, std::cref(model), robot.port(), cycles, rt, std::ref(*krc_result), std::ref(quit),
                  std::ref(krc_done));
  if (!loop->start(10.0, false)) {
    std::printf("no measurement within 10 s\n");
    quit = true;
  }
  while (!quit && static_cast<long>(robot.remote().counters().accepted) < cycles) {
    controller.set_reference(seaic::lwr4::paper_reference(loop->state().time + 1e-3));
    const seaic::hw::CycleStatus s = loop->cycle();
    if (s == seaic::hw::CycleStatus::link_error || (s == seaic::hw::CycleStatus::missed && krc_done)) break;
  }
  quit = true;
  krc.join();
  cpu_load.reset();
  const seaic::hw::LoopCounters& c = loop->counters();
  std::printf(
      "loop: %llu stepped, %llu missed (longest run %llu), %llu watchdog stops, %llu degraded stops, %llu "
      "fault steps, %llu monitor violations; KRC: %llu periods unanswered\n",
      (unsigned long long)c.stepped, (unsigned long long)c.missed, (unsigned long long)c.longest_miss_run,
      (unsigned long long)c.watchdog_stops, (unsigned long long)c.degraded_stops, (unsigned long long)c.fault_steps,
      (unsigned long long)c.monitor_violations, (unsigned long long)krc_result->unanswered);
  print("controller step", loop->step_time());
  print("loop work", loop->work_time());
  print("KRC wake-up lateness", krc_result->wake);
  print("round trip", krc_result->round_trip);
  return c.monitor_violations == 0 && c.fault_steps == 0 ? 0 : 1;
}
