// rt_host: the seaic controller in a 1 kHz real-time loop against an exact-model plant.
//
//   rt_host [seconds=5] [--no-rt] [urdf]
//
// The loop wakes at absolute times (clock_nanosleep, CLOCK_MONOTONIC, TIMER_ABSTIME), reads the plant's
// state, runs Controller::step (noexcept, allocation-free, lock-free), feeds the independent EnergyMonitor
// (likewise) and applies the torque to the plant, which is the arm's own rigid-body model with the drives'
// rotor inertia as armature, integrated with two sub-steps.
// It asks for SCHED_FIFO and mlockall and says so when it is not permitted (it then runs as a normal
// process). A second thread changes the controller's limits every 0.5 s through publish_params(), as an
// operator's UI would. At the end it prints the step time and wake-up jitter percentiles (jitter: how late
// each wake-up came after its target; after a missed deadline the schedule is resynchronised).
#include <time.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <seaic/control/controller.hpp>
#include <seaic/control/monitor_config.hpp>
#include <seaic/hw/realtime.hpp>
#include <seaic/model/lwr4.hpp>
#include <seaic/safety/energy_monitor.hpp>
#include <seaic/sim/exact_plant.hpp>

namespace {

constexpr long kPeriodNs = 1000000;  // 1 kHz

long long now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void add_ns(timespec& t, long ns) {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1000000000L) {
    t.tv_nsec -= 1000000000L;
    ++t.tv_sec;
  }
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p / 100.0 * (v.size() - 1) + 0.5));
  return v[i];
}

struct Options {
  double seconds = 5.0;
  bool realtime = true;
  std::string urdf = std::string(SEAIC_URDF_DIR) + "/kuka_lwr4plus.urdf";
};

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-rt")
      o.realtime = false;
    else if (i == 1 && std::atof(argv[i]) > 0)
      o.seconds = std::atof(argv[i]);
    else if (a.size() > 5 && a.substr(a.size() - 5) == ".urdf")
      o.urdf = a;
    else
      return false;
  }
  return true;
}

// Everything that allocates or may throw happens here, before the loop.
struct Setup {
  std::shared_ptr<const seaic::RobotModel> model;
  seaic::ControllerParams params;
  std::unique_ptr<seaic::Controller> ctrl;
  std::unique_ptr<seaic::EnergyMonitor> monitor;
  std::unique_ptr<seaic::ExactPlant> plant;
};

Setup setup(const Options& o) {
  Setup s;
  s.model = std::make_shared<const seaic::RobotModel>(
      seaic::RobotModel::from_urdf_file(o.urdf, seaic::lwr4::base_link, seaic::lwr4::tip_link)
          .with_armature(seaic::lwr4::drive_inertia()));
  s.params = seaic::ControllerParams::paper(s.model->dof());
  s.params.kinetic_energy_includes_armature = false;  // the paper's link-only energy
  s.ctrl = std::make_unique<seaic::Controller>(s.model, s.params);
  seaic::MonitorConfig envelope = seaic::monitor_config(s.params);
  envelope.P_max = 4.0;  // the monitor holds the envelope: the operator thread switches P_max between 2 and 4 W
  s.monitor = std::make_unique<seaic::EnergyMonitor>(s.model, envelope);
  s.plant = std::make_unique<seaic::ExactPlant>(*s.model, true);
  s.plant->q = seaic::lwr4::elbow_low();
  s.ctrl->set_reference(seaic::lwr4::paper_reference(0.0));
  s.ctrl->reset(s.plant->q);
  s.monitor->reset(s.plant->q);
  return s;
}

void go_realtime(bool realtime) {
  if (realtime)
    std::printf("%s\n", seaic::hw::enter_realtime(80).describe(80).c_str());
  else
    std::printf("--no-rt: normal scheduling, memory not locked\n");
}

struct LoopRecord {
  std::vector<double> step_us, jitter_us, plant_us;
  long faults = 0, misses = 0;
  long long skipped = 0;
};

// The 1 kHz loop: wake, step the controller, feed the monitor, advance the plant; resynchronise after a miss.
LoopRecord run_loop(Setup& s, long cycles) {
  LoopRecord r;
  r.step_us.reserve(cycles);
  r.jitter_us.reserve(cycles);
  r.plant_us.reserve(cycles);
  const Eigen::VectorXd zero_torque = Eigen::VectorXd::Zero(s.model->dof());
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  add_ns(next, kPeriodNs);
  for (long k = 0; k < cycles; ++k) {
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
    const long long woke = now_ns();
    const long long target = static_cast<long long>(next.tv_sec) * 1000000000LL + next.tv_nsec;
    const double t = k * 1e-3;
    s.ctrl->set_reference(seaic::lwr4::paper_reference(t));
    const Eigen::VectorXd& tau = s.ctrl->step(s.plant->q, s.plant->qd);
    const long long done = now_ns();
    s.monitor->update(t, s.plant->q, s.plant->qd, tau, s.ctrl->telemetry().potential_energy);
    r.faults += s.ctrl->telemetry().status.fault;
    r.step_us.push_back((done - woke) * 1e-3);
    r.jitter_us.push_back((woke - target) * 1e-3);
    s.plant->advance(tau, 1e-3, 2, zero_torque);
    const long long plant_done = now_ns();
    r.plant_us.push_back((plant_done - done) * 1e-3);
    if (plant_done - target > kPeriodNs) ++r.misses;
    add_ns(next, kPeriodNs);
    const long long next_ns = static_cast<long long>(next.tv_sec) * 1000000000LL + next.tv_nsec;
    if (plant_done > next_ns) {  // a whole period behind: resynchronise rather than run late cycles back to back
      const long long behind = (plant_done - next_ns) / kPeriodNs + 1;
      r.skipped += behind;
      for (long long b = 0; b < behind; ++b) add_ns(next, kPeriodNs);
    }
  }
  return r;
}

int report(const Setup& s, const LoopRecord& r, long cycles) {
  const auto& tel = s.ctrl->telemetry();
  std::printf("cycles %ld, faults %ld, deadline misses %ld, periods skipped after a miss %lld\n", cycles, r.faults,
              r.misses, r.skipped);
  std::printf("step time   (us): p50 %.2f  p99 %.2f  p99.9 %.2f  max %.2f\n", percentile(r.step_us, 50),
              percentile(r.step_us, 99), percentile(r.step_us, 99.9), percentile(r.step_us, 100));
  std::printf("wake jitter (us): p50 %.2f  p99 %.2f  p99.9 %.2f  max %.2f\n", percentile(r.jitter_us, 50),
              percentile(r.jitter_us, 99), percentile(r.jitter_us, 99.9), percentile(r.jitter_us, 100));
  std::printf("plant       (us): p50 %.2f  p99 %.2f  max %.2f (simulation, not part of the controller)\n",
              percentile(r.plant_us, 50), percentile(r.plant_us, 99), percentile(r.plant_us, 100));
  std::printf("final: total energy %.4f J (E_max %.1f), position error %.4f m, tank energy min %.3f J\n",
              tel.total_energy, s.params.E_max, tel.position_error, tel.tank_energy.minCoeff());
  const seaic::MonitorReport& m = s.monitor->report();
  std::printf("monitor: %lld samples, violations energy %lld, power %lld, tank %lld\n", static_cast<long long>(m.steps),
              static_cast<long long>(m.energy.count), static_cast<long long>(m.power.count),
              static_cast<long long>(m.tank.count));
  return r.faults == 0 && m.ok() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    std::fprintf(stderr, "usage: rt_host [seconds > 0] [--no-rt] [file.urdf]\n");
    return 2;
  }
  Setup s;
  try {
    s = setup(o);
  } catch (const seaic::Error& e) {
    std::fprintf(stderr, "setup failed: %s\n", e.what());
    return 1;
  }
  const long cycles = static_cast<long>(o.seconds * 1000.0);
  go_realtime(o.realtime);
  // An operator thread changes the limits now and then; the loop never waits for it. It works on its own copy of
  // the parameters (Controller::params() belongs to the stepping thread).
  std::atomic<bool> stop{false};
  std::thread operator_thread([ctrl = s.ctrl.get(), &stop, p = s.params]() mutable {
    for (int i = 0; !stop.load(); ++i) {
      p.P_max = (i % 2) ? 2.0 : 4.0;
      ctrl->publish_params(p);
      for (int k = 0; k < 50 && !stop.load(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  const LoopRecord r = run_loop(s, cycles);
  stop = true;
  operator_thread.join();
  return report(s, r, cycles);
}
