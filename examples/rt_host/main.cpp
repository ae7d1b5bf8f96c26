// rt_host: the seaic controller in a 1 kHz real-time loop against an exact-model plant.
//
//   rt_host [seconds=5] [--no-rt] [urdf]
//
// The loop is seaic::hw::ControlLoop, the one a robot's host runs (seaic-fri-host on FRI): the controller, the
// independent EnergyMonitor on the same sample and torque, and the watchdog. The robot is PlantRobot below, a
// seaic::hw::RobotInterface over the arm's own rigid-body model with the drives' rotor inertia as armature
// (ExactPlant, two sub-steps a period): each wait for a state sleeps to the next 1 ms tick (clock_nanosleep,
// CLOCK_MONOTONIC, TIMER_ABSTIME), advances the plant one period with the torque last sent and returns its state.
// It asks for SCHED_FIFO and mlockall and says so when it is not permitted (it then runs as a normal
// process). A second thread changes the controller's limits every 0.5 s through publish_params(), as an
// operator's UI would. At the end it prints the loop's counters and the percentiles of the step time, the loop's
// work, the wake-up jitter (how late each wake-up came after its tick; after a missed tick the schedule is
// resynchronised) and the plant's time.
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
#include <seaic/hw/control_loop.hpp>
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

// The exact plant as a robot (the controller adds gravity: compensates_gravity() is false). Allocation-free after
// the first state.
class PlantRobot final : public seaic::hw::RobotInterface {
 public:
  PlantRobot(seaic::ExactPlant& plant, int dof)
      : plant_(plant), torque_(Eigen::VectorXd::Zero(dof)), zero_(Eigen::VectorXd::Zero(dof)) {
    clock_gettime(CLOCK_MONOTONIC, &next_);
  }
  int dof() const noexcept override { return static_cast<int>(torque_.size()); }
  bool compensates_gravity() const noexcept override { return false; }
  double period() const noexcept override { return kPeriodNs * 1e-9; }
  double communication_quality() const noexcept override { return 1.0; }
  void stop() noexcept override {}
  bool send_torque(const Eigen::Ref<const Eigen::VectorXd>& torque) noexcept override {
    torque_ = torque;
    return true;
  }

  // Sleeps to the next tick, advances the plant a period with the last torque (not on the first state), returns q,
  // q̇. The timeout is not needed: the plant's state comes on every tick.
  seaic::hw::WaitStatus wait_for_state(double /*timeout*/, seaic::hw::RobotState& state) noexcept override {
    add_ns(next_, kPeriodNs);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_, nullptr) == EINTR) {
    }
    const long long target = static_cast<long long>(next_.tv_sec) * 1000000000LL + next_.tv_nsec;
    const long long woke = now_ns();
    wake_jitter_.add((woke - target) * 1e-9);
    if (ticks_ > 0) plant_.advance(torque_, kPeriodNs * 1e-9, 2, zero_);
    const long long advanced = now_ns();
    plant_time_.add((advanced - woke) * 1e-9);
    if (advanced - target > kPeriodNs) {  // a whole period behind: resynchronise rather than run late ticks
      const long long behind = (advanced - target) / kPeriodNs;
      skipped_ += behind;
      for (long long b = 0; b < behind; ++b) add_ns(next_, kPeriodNs);
    }
    state.time = static_cast<double>(ticks_++) * kPeriodNs * 1e-9;
    state.q = plant_.q;
    state.qd = plant_.qd;
    state.commanding = seaic::hw::Commanding::ready;
    return seaic::hw::WaitStatus::state;
  }

  const seaic::hw::LatencyHistogram& wake_jitter() const noexcept { return wake_jitter_; }
  const seaic::hw::LatencyHistogram& plant_time() const noexcept { return plant_time_; }
  long long skipped() const noexcept { return skipped_; }

 private:
  seaic::ExactPlant& plant_;
  Eigen::VectorXd torque_, zero_;
  timespec next_{};
  long long ticks_ = 0, skipped_ = 0;
  seaic::hw::LatencyHistogram wake_jitter_, plant_time_;
};

void print(const char* name, const seaic::hw::LatencyHistogram& h) {
  std::printf("%-12s(us): p50 %.2f  p99 %.2f  p99.9 %.2f  max %.2f\n", name, 1e6 * h.percentile(50),
              1e6 * h.percentile(99), 1e6 * h.percentile(99.9), 1e6 * h.max());
}

int report(const Setup& s, const seaic::hw::ControlLoop& loop, const PlantRobot& robot) {
  const auto& tel = s.ctrl->telemetry();
  const seaic::hw::LoopCounters& c = loop.counters();
  std::printf("cycles %llu, stepped %llu, fault steps %llu, missed %llu, ticks skipped after a late one %lld\n",
              static_cast<unsigned long long>(c.cycles), static_cast<unsigned long long>(c.stepped),
              static_cast<unsigned long long>(c.fault_steps), static_cast<unsigned long long>(c.missed),
              robot.skipped());
  print("step time", loop.step_time());
  print("loop work", loop.work_time());
  print("wake jitter", robot.wake_jitter());
  print("plant", robot.plant_time());
  std::printf("final: total energy %.4f J (E_max %.1f), position error %.4f m, tank energy min %.3f J\n",
              tel.total_energy, s.params.E_max, tel.position_error, tel.tank_energy.minCoeff());
  const seaic::MonitorReport& m = s.monitor->report();
  std::printf("monitor: %lld samples, violations energy %lld, power %lld, tank %lld\n", static_cast<long long>(m.steps),
              static_cast<long long>(m.energy.count), static_cast<long long>(m.power.count),
              static_cast<long long>(m.tank.count));
  return c.fault_steps == 0 && c.monitor_violations == 0 && m.ok() ? 0 : 1;
}

// The 1 kHz loop: ControlLoop over the plant, the paper's reference set before each cycle.
int run(Setup& s, long cycles) {
  PlantRobot robot(*s.plant, s.model->dof());
  seaic::hw::ControlLoop loop(robot, *s.ctrl, s.monitor.get());
  if (!loop.start(1.0, false)) return 1;
  for (long k = 1; k < cycles; ++k) {
    s.ctrl->set_reference(seaic::lwr4::paper_reference(static_cast<double>(k) * kPeriodNs * 1e-9));
    if (loop.cycle() == seaic::hw::CycleStatus::link_error) break;
  }
  return report(s, loop, robot);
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
  const int status = run(s, cycles);
  stop = true;
  operator_thread.join();
  return status;
}
