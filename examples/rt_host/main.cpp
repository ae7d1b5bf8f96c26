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
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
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

#include <seaic/controller.hpp>
#include <seaic/energy_monitor.hpp>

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

// The plant: M(q) q̈ + C(q, q̇) q̇ + G(q) = τ, M including the model's armature (the drives). Allocation-free.
class Plant {
 public:
  explicit Plant(const seaic::RobotModel& model)
      : data_(model), llt_(model.dof()), M_(model.dof(), model.dof()), rhs_(model.dof()), qdd_(model.dof()) {}
  void advance(const Eigen::VectorXd& tau, double dt) {
    for (int s = 0; s < 2; ++s) {
      data_.compute_all(q);
      data_.compute_coriolis_torques(q, qd);
      M_ = data_.mass_matrix;
      rhs_ = tau - data_.coriolis_torques - data_.gravity_torques;
      llt_.compute(M_);
      qdd_ = llt_.solve(rhs_);
      qd += 0.5 * dt * qdd_;
      q += 0.5 * dt * qd;
    }
  }
  Eigen::VectorXd q, qd;

 private:
  seaic::RobotData data_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd M_;
  Eigen::VectorXd rhs_, qdd_;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p / 100.0 * (v.size() - 1) + 0.5));
  return v[i];
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 5.0;
  bool realtime = true;
  std::string urdf = std::string(SEAIC_URDF_DIR) + "/kuka_lwr4plus.urdf";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-rt")
      realtime = false;
    else if (i == 1 && std::atof(argv[i]) > 0)
      seconds = std::atof(argv[i]);
    else if (a.size() > 5 && a.substr(a.size() - 5) == ".urdf")
      urdf = a;
    else {
      std::fprintf(stderr, "usage: rt_host [seconds > 0] [--no-rt] [file.urdf]\n");
      return 2;
    }
  }

  // ---- setup: everything that allocates or may throw happens here
  std::shared_ptr<const seaic::RobotModel> model;
  std::unique_ptr<seaic::Controller> ctrl;
  std::unique_ptr<seaic::EnergyMonitor> monitor;
  seaic::ControllerParams params;
  try {
    Eigen::VectorXd drives(7);
    drives << 2.0, 2.0, 2.01, 1.92, 0.776, 0.391, 0.399;  // reflected rotor inertia, kg m² (parameters.md, S4)
    model = std::make_shared<const seaic::RobotModel>(
        seaic::RobotModel::from_urdf_file(urdf, "lwr_base_link", "lwr_7_link").with_armature(drives));
    params = seaic::ControllerParams::paper(model->dof());
    params.kinetic_energy_includes_armature = false;  // the paper's link-only energy
    ctrl = std::make_unique<seaic::Controller>(model, params);
    seaic::MonitorConfig envelope = seaic::MonitorConfig::from(params);
    envelope.P_max = 4.0;  // the monitor holds the envelope: the operator thread switches P_max between 2 and 4 W
    monitor = std::make_unique<seaic::EnergyMonitor>(model, envelope);
  } catch (const seaic::Error& e) {
    std::fprintf(stderr, "setup failed: %s\n", e.what());
    return 1;
  }
  Plant plant(*model);
  plant.q.resize(7);
  plant.q << 0, 101.29, 0, 81.86, 0, 70.57, 0;
  plant.q *= M_PI / 180.0;
  plant.qd = Eigen::VectorXd::Zero(7);
  Eigen::Matrix4d reference = Eigen::Matrix4d::Identity();
  reference.topLeftCorner<3, 3>() << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  reference.topRightCorner<3, 1>() << -0.6, 0.0, 0.6;
  ctrl->set_reference(reference);
  ctrl->reset(plant.q);
  monitor->reset(plant.q);

  const long cycles = static_cast<long>(seconds * 1000.0);
  std::vector<double> step_us, jitter_us, plant_us;
  step_us.reserve(cycles);
  jitter_us.reserve(cycles);
  plant_us.reserve(cycles);

  if (!realtime) {
    std::printf("--no-rt: normal scheduling, memory not locked\n");
  } else if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    std::printf("note: mlockall not permitted (%s): memory may be paged; run as root or grant CAP_IPC_LOCK\n",
                std::strerror(errno));
  sched_param sp{};
  sp.sched_priority = 80;
  const int sched_err = realtime ? pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) : -1;
  if (sched_err > 0)
    std::printf("note: SCHED_FIFO not permitted (%s): running with normal scheduling; timings are not real-time\n",
                std::strerror(sched_err));
  else if (sched_err == 0)
    std::printf("running with SCHED_FIFO priority 80\n");

  // An operator thread changes the limits now and then; the loop never waits for it. It works on its own copy of
  // the parameters (Controller::params() belongs to the stepping thread).
  std::atomic<bool> stop{false};
  std::thread operator_thread([&ctrl, &stop, p = params]() mutable {
    for (int i = 0; !stop.load(); ++i) {
      p.P_max = (i % 2) ? 2.0 : 4.0;
      ctrl->publish_params(p);
      for (int k = 0; k < 50 && !stop.load(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });

  // ---- the 1 kHz loop
  long faults = 0, misses = 0;
  long long skipped = 0;
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  add_ns(next, kPeriodNs);
  for (long k = 0; k < cycles; ++k) {
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
    const long long woke = now_ns();
    const long long target = static_cast<long long>(next.tv_sec) * 1000000000LL + next.tv_nsec;
    const double t = k * 1e-3;
    reference(1, 3) = 0.3 * std::sin(2 * M_PI * t / 4.0);  // the paper's reference (30)
    ctrl->set_reference(reference);
    const Eigen::VectorXd& tau = ctrl->step(plant.q, plant.qd);
    const long long done = now_ns();
    monitor->update(t, plant.q, plant.qd, tau, ctrl->telemetry().potential_energy);
    faults += ctrl->telemetry().status.fault;
    step_us.push_back((done - woke) * 1e-3);
    jitter_us.push_back((woke - target) * 1e-3);
    plant.advance(tau, 1e-3);
    const long long plant_done = now_ns();
    plant_us.push_back((plant_done - done) * 1e-3);
    if (plant_done - target > kPeriodNs) ++misses;
    add_ns(next, kPeriodNs);
    // Fallen a whole period behind (the process was not scheduled): resynchronise rather than run late
    // cycles back to back, and count the cycles lost.
    const long long next_ns = static_cast<long long>(next.tv_sec) * 1000000000LL + next.tv_nsec;
    if (plant_done > next_ns) {
      const long long behind = (plant_done - next_ns) / kPeriodNs + 1;
      skipped += behind;
      for (long long b = 0; b < behind; ++b) add_ns(next, kPeriodNs);
    }
  }
  stop = true;
  operator_thread.join();

  const auto& tel = ctrl->telemetry();
  std::printf("cycles %ld, faults %ld, deadline misses %ld, periods skipped after a miss %lld\n", cycles, faults,
              misses, skipped);
  std::printf("step time   (us): p50 %.2f  p99 %.2f  p99.9 %.2f  max %.2f\n", percentile(step_us, 50),
              percentile(step_us, 99), percentile(step_us, 99.9), percentile(step_us, 100));
  std::printf("wake jitter (us): p50 %.2f  p99 %.2f  p99.9 %.2f  max %.2f\n", percentile(jitter_us, 50),
              percentile(jitter_us, 99), percentile(jitter_us, 99.9), percentile(jitter_us, 100));
  std::printf("plant       (us): p50 %.2f  p99 %.2f  max %.2f (simulation, not part of the controller)\n",
              percentile(plant_us, 50), percentile(plant_us, 99), percentile(plant_us, 100));
  std::printf("final: total energy %.4f J (E_max %.1f), position error %.4f m, tank energy min %.3f J\n",
              tel.total_energy, ctrl->params().E_max, tel.position_error, tel.tank_energy.minCoeff());
  const seaic::MonitorReport& r = monitor->report();
  std::printf("monitor: %lld samples, violations energy %lld, power %lld, tank %lld\n", static_cast<long long>(r.steps),
              static_cast<long long>(r.energy.count), static_cast<long long>(r.power.count),
              static_cast<long long>(r.tank.count));
  return faults == 0 && r.ok() ? 0 : 1;
}
