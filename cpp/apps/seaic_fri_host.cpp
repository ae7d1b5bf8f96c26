// seaic-fri-host: the seaic controller on a KUKA LWR 4+ through FRI 1.0 (KRC 2), or on a KRC emulator
// (seaic fri-emulator).
//
//   seaic-fri-host --port PORT [--robot lwr4] [--urdf FILE] [--params FILE.json] [--print-params]
//                  [--duration S] [--reference hold|paper] [--e-max J] [--p-max W] [--log FILE.csv]
//                  [--krc HOST:PORT] [--velocity-filter S] [--hold-periods N] [--start-timeout S]
//                  [--link-timeout S] [--load K] [--no-rt]
//
// The controller's parameters: the paper's (ControllerParams::paper) with gravity compensation off (the KRC's),
// position_noise 1e-6 rad and velocity_noise 0.05 rad/s (below), then the fields FILE.json names (params_json.hpp;
// seaic.hardware.write_host_params writes one from Python), then --e-max and --p-max if given. --print-params
// prints the result as JSON and exits (--port is then not needed). --load K starts K busy threads at normal
// priority for the run (seaic::hw::CpuLoad), to measure the latency tails under load; never on a robot's real run.
//
// It binds PORT, answers each measurement datagram to the address it came from, and runs the controller, the
// independent monitor and the watchdog in one loop (seaic::hw::ControlLoop) in joint impedance mode with zero
// stiffness and damping and the torque in addJntTrq (the KRC compensates gravity: the controller's own is off).
// Without --reference paper it holds the tip pose of the first measurement it may command. It ends after
// --duration s of the robot's clock, or when no measurement came for --link-timeout s; then it prints the counters,
// the monitor's report and the latency percentiles. Exit status: 0 clean, 1 a fault or a monitor violation,
// 2 bad arguments, 3 no commandable measurement within --start-timeout.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "params_json.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/control/monitor_config.hpp"
#include "seaic/control/telemetry.hpp"
#include "seaic/errors.hpp"
#include "seaic/hw/control_loop.hpp"
#include "seaic/hw/fri_robot.hpp"
#include "seaic/hw/realtime.hpp"
#include "seaic/model/lwr4.hpp"
#include "seaic/safety/energy_monitor.hpp"

#include <unistd.h>

#ifndef SEAIC_SOURCE_URDF_DIR
#define SEAIC_SOURCE_URDF_DIR "urdf"
#endif

namespace {

struct Options {
  int port = -1;
  std::string robot = "lwr4";
  std::string urdf;  // empty: default_urdf()
  double duration = 60.0;
  std::string reference = "hold";
  std::string log;
  std::string krc;               // HOST:PORT, or empty: the first sender that may be commanded
  double velocity_filter = 0.0;  // the raw difference quotient (FriRemoteConfig::velocity_time_constant)
  std::string params;            // FILE.json, or empty
  bool print_params = false;
  std::optional<double> E_max, P_max;  // the paper's unless given
  int hold_periods = 20;
  double start_timeout = 30.0;
  double link_timeout = 1.0;
  int load = 0;  // busy threads (--load)
  bool realtime = true;
};

// The LWR 4+'s URDF next to this executable: installed by CMake (PREFIX/bin → PREFIX/share/seaic/urdf), in the
// Python package (seaic/bin → seaic/urdf), or the source tree's when run from a build directory.
std::string default_urdf() {
  std::vector<char> exe(4096, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", exe.data(), exe.size() - 1);
  std::vector<std::string> candidates;
  if (n > 0) {
    std::string dir(exe.data(), static_cast<std::size_t>(n));
    dir = dir.substr(0, dir.rfind('/'));
    candidates = {dir + "/../share/seaic/urdf", dir + "/../urdf"};
  }
  candidates.emplace_back(SEAIC_SOURCE_URDF_DIR);
  for (const std::string& c : candidates) {
    std::string path = c + "/kuka_lwr4plus.urdf";
    if (std::ifstream(path).good()) return path;
  }
  return candidates.back() + "/kuka_lwr4plus.urdf";
}

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(
      stderr,
      "seaic-fri-host: %s\nusage: seaic-fri-host --port PORT [--robot lwr4] [--urdf FILE] [--params FILE.json] "
      "[--print-params] [--duration S] "
      "[--reference hold|paper] [--e-max J] [--p-max W] [--log FILE.csv] [--krc HOST:PORT] [--velocity-filter S] "
      "[--hold-periods N] "
      "[--start-timeout S] [--link-timeout S] [--load K] [--no-rt]\n",
      why.c_str());
  std::exit(2);
}

double number(const std::string& flag, const char* text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= lo && v <= hi))
    usage(flag + " " + text + ": expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-rt" || a == "--print-params") {
      (a == "--no-rt" ? o.realtime : o.print_params) = a == "--print-params";
      continue;
    }
    if (i + 1 >= argc) usage(a == "--help" || a == "-h" ? "help" : a + " needs a value");
    const char* v = argv[++i];
    if (a == "--port")
      o.port = static_cast<int>(number(a, v, 0, 65535));
    else if (a == "--robot")
      o.robot = v;
    else if (a == "--urdf")
      o.urdf = v;
    else if (a == "--params")
      o.params = v;
    else if (a == "--duration")
      o.duration = number(a, v, 0.0, 1e7);
    else if (a == "--reference")
      o.reference = v;
    else if (a == "--log")
      o.log = v;
    else if (a == "--krc")
      o.krc = v;
    else if (a == "--e-max")
      o.E_max = number(a, v, 1e-6, 1e6);
    else if (a == "--p-max")
      o.P_max = number(a, v, 1e-6, 1e6);
    else if (a == "--velocity-filter")
      o.velocity_filter = number(a, v, 0.0, 0.999);
    else if (a == "--hold-periods")
      o.hold_periods = static_cast<int>(number(a, v, 1, 100000));
    else if (a == "--start-timeout")
      o.start_timeout = number(a, v, 0.0, 1e6);
    else if (a == "--load")
      o.load = static_cast<int>(number(a, v, 0, 256));
    else if (a == "--link-timeout")
      o.link_timeout = number(a, v, 0.001, 1e6);
    else
      usage("unknown option " + a);
  }
  if (o.port < 0 && !o.print_params) usage("--port is required");
  if (o.urdf.empty()) o.urdf = default_urdf();
  if (o.robot != "lwr4") usage("--robot " + o.robot + ": FRI 1.0 drives the LWR 4+ only (lwr4)");
  if (o.reference != "hold" && o.reference != "paper") usage("--reference " + o.reference + ": hold or paper");
  return o;
}

void go_realtime(bool wanted) {
  if (wanted)
    std::printf("%s\n", seaic::hw::enter_realtime(80).describe(80).c_str());
  else
    std::printf("--no-rt: normal scheduling, memory not locked\n");
}

// The log: the time, every scalar telemetry field (for_each_telemetry_field's doubles, in its order), the
// status's fault and protective_stop, q, q̇ and the torque; one row a step, kept in memory during the run (the loop
// writes no file; rows beyond the reserved hour are not kept) and written at the end.
class Log {
 public:
  explicit Log(std::size_t rows) {
    names_.emplace_back("time");
    seaic::for_each_telemetry_field([this](const char* name, auto member, const char*) {
      if constexpr (is_scalar<decltype(member)>) names_.emplace_back(name);
    });
    for (const char* flag : {"fault", "protective_stop"}) names_.emplace_back(flag);
    for (const char* name : {"q", "qd", "torque"})
      for (int i = 0; i < 7; ++i) names_.push_back(std::string(name) + "_" + std::to_string(i));
    data_.reserve(rows * names_.size());
  }

  /// One row; allocation-free (nothing once the reserved rows are full).
  void add(double t, const seaic::hw::RobotState& state, const seaic::Telemetry& tel) noexcept {
    if (data_.size() + names_.size() > data_.capacity()) return;
    data_.push_back(t);
    seaic::for_each_telemetry_field([&](const char*, auto member, const char*) {
      if constexpr (is_scalar<decltype(member)>) data_.push_back(tel.*member);
    });
    data_.push_back(tel.status.fault ? 1.0 : 0.0);
    data_.push_back(tel.status.protective_stop ? 1.0 : 0.0);
    for (const Eigen::VectorXd* v : {&state.q, &state.qd, &tel.torque})
      for (int i = 0; i < 7; ++i) data_.push_back((*v)(i));
  }

  void write(const std::string& path) const {
    std::ofstream f(path);
    if (!f) throw std::runtime_error("--log " + path + ": cannot be written");
    for (std::size_t c = 0; c < names_.size(); ++c) f << (c ? "," : "") << names_[c];
    f << '\n';
    f.precision(17);
    for (std::size_t k = 0; k < data_.size(); k += names_.size()) {
      for (std::size_t c = 0; c < names_.size(); ++c) f << (c ? "," : "") << data_[k + c];
      f << '\n';
    }
  }

 private:
  template <typename Member>
  struct Field;
  template <typename T>
  struct Field<T seaic::Telemetry::*> {
    static constexpr bool scalar = std::is_same_v<T, double>;
  };
  template <typename Member>
  static constexpr bool is_scalar = Field<Member>::scalar;
  std::vector<std::string> names_;
  std::vector<double> data_;
};

void print_latency(const char* name, const seaic::hw::LatencyHistogram& h) {
  std::printf("  %-16s p50 %8.1f  p99 %8.1f  p99.9 %8.1f  max %8.1f us  (%llu)\n", name, 1e6 * h.percentile(50),
              1e6 * h.percentile(99), 1e6 * h.percentile(99.9), 1e6 * h.max(),
              static_cast<unsigned long long>(h.count()));
}

int report(const seaic::hw::ControlLoop& loop, const seaic::hw::FriRobot& robot, const seaic::EnergyMonitor& monitor) {
  const seaic::hw::LoopCounters& c = loop.counters();
  const seaic::hw::FriCounters& n = robot.remote().counters();
  std::printf(
      "loop: %llu stepped, %llu idle, %llu missed (longest run %llu), %llu watchdog stops, %llu degraded "
      "stops, %llu fault steps, %llu monitor violations\n",
      (unsigned long long)c.stepped, (unsigned long long)c.idle, (unsigned long long)c.missed,
      (unsigned long long)c.longest_miss_run, (unsigned long long)c.watchdog_stops,
      (unsigned long long)c.degraded_stops, (unsigned long long)c.fault_steps,
      (unsigned long long)c.monitor_violations);
  std::printf(
      "fri: %llu received, %llu accepted, %llu lost, %llu out of order, %llu malformed, %llu foreign, "
      "%llu answered (%llu with torque), %llu from foreign senders\n",
      (unsigned long long)n.received, (unsigned long long)n.accepted, (unsigned long long)n.lost,
      (unsigned long long)n.out_of_order, (unsigned long long)n.malformed, (unsigned long long)n.foreign,
      (unsigned long long)n.answered, (unsigned long long)n.commanded, (unsigned long long)robot.foreign_senders());
  const seaic::MonitorReport& m = monitor.report();
  std::printf("monitor: %lld samples, max E_tot %.6f J, max delivered power %.6f W, %s\n", (long long)m.steps,
              m.max_total_energy, m.max_delivered_power, m.ok() ? "no violation" : "VIOLATION");
  std::printf("latency:\n");
  print_latency("step", loop.step_time());
  print_latency("loop work", loop.work_time());
  print_latency("arrival jitter", loop.arrival_jitter());
  return c.fault_steps == 0 && c.monitor_violations == 0 && m.ok() ? 0 : 1;
}

// The controller's parameters (the file comment says in which order they are set). @throws std::invalid_argument
// naming a bad --params file or key, InvalidParameter naming a bad value.
seaic::ControllerParams host_params(const Options& o) {
  seaic::ControllerParams params = seaic::ControllerParams::paper(7);
  params.gravity_compensation = false;  // the KRC compensates gravity
  params.position_noise = 1e-6;         // msrJntPos is float32: ≈ 2.4e-7 rad of rounding at |q| ≤ π
  params.velocity_noise = 0.05;         // the velocity estimate's noise and lag on the task's accelerations
  if (!o.params.empty()) {
    std::ifstream f(o.params);
    if (!f) throw std::invalid_argument("--params " + o.params + ": cannot be read");
    std::stringstream text;
    text << f.rdbuf();
    seaic::apps::read_params_json(text.str(), params);
  }
  if (o.E_max) params.E_max = *o.E_max;
  if (o.P_max) params.P_max = *o.P_max;
  params.validate(7);
  return params;
}

// Longer than 60 lines: the host's one sequence (set up, start, the loop with its reference and log, the end),
// read top to bottom.
// NOLINTNEXTLINE(readability-function-size)
int run(const Options& o) {
  seaic::RobotModel model = seaic::RobotModel::from_urdf_file(o.urdf, "lwr_base_link", "lwr_7_link")
                                .with_armature(seaic::lwr4::drive_inertia());
  const seaic::ControllerParams params = host_params(o);
  seaic::Controller controller(model, params);
  seaic::EnergyMonitor monitor(model, seaic::monitor_config(params));
  seaic::hw::FriRemoteConfig link;
  link.velocity_time_constant = o.velocity_filter;
  const seaic::hw::Endpoint krc = o.krc.empty() ? seaic::hw::Endpoint{} : seaic::hw::parse_endpoint(o.krc);
  seaic::hw::FriRobot robot(static_cast<std::uint16_t>(o.port), 0, link, krc);
  seaic::hw::LoopConfig config;
  config.hold_periods = o.hold_periods;
  auto loop = std::make_unique<seaic::hw::ControlLoop>(robot, controller, &monitor, config);
  Log log(o.log.empty() ? 0 : static_cast<std::size_t>(std::min(o.duration, 3600.0) * 1000.0) + 16);
  std::printf("seaic-fri-host: listening on UDP port %u\n", robot.port());
  std::fflush(stdout);
  go_realtime(o.realtime);
  std::unique_ptr<seaic::hw::CpuLoad> cpu_load;
  if (o.load > 0) {
    cpu_load = std::make_unique<seaic::hw::CpuLoad>(o.load);
    std::printf("--load: %d busy threads at normal priority\n", o.load);
  }
  if (o.reference == "paper") controller.set_reference(seaic::lwr4::paper_reference(0.0));
  if (!loop->start(o.start_timeout, o.reference == "hold")) {
    std::printf("no measurement the KRC lets us command within %.1f s\n", o.start_timeout);
    return 3;
  }
  const double t0 = loop->state().time;
  std::printf("commanding from %s (t = %.3f s)\n", robot.krc().to_string().c_str(), t0);
  std::fflush(stdout);
  auto last_state = std::chrono::steady_clock::now();
  for (;;) {
    const double t = loop->state().time - t0;
    if (t >= o.duration) break;
    if (o.reference == "paper") controller.set_reference(seaic::lwr4::paper_reference(t + 0.001));
    const seaic::hw::CycleStatus s = loop->cycle();
    const auto now = std::chrono::steady_clock::now();
    if (s == seaic::hw::CycleStatus::link_error) break;
    if (s != seaic::hw::CycleStatus::missed) {
      last_state = now;
    } else if (std::chrono::duration<double>(now - last_state).count() > o.link_timeout) {
      std::printf("no measurement for %.3f s: the link is gone\n", o.link_timeout);
      break;
    }
    if (s == seaic::hw::CycleStatus::stepped) log.add(loop->state().time - t0, loop->state(), controller.telemetry());
  }
  robot.stop();
  cpu_load.reset();
  const int status = report(*loop, robot, monitor);
  if (!o.log.empty()) log.write(o.log);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    if (o.print_params) {
      std::printf("%s\n", seaic::apps::write_params_json(host_params(o)).c_str());
      return 0;
    }
    return run(o);
  } catch (const seaic::InvalidParameter& e) {
    std::fprintf(stderr, "seaic-fri-host: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "seaic-fri-host: %s\n", e.what());
  }
  return 2;
}
