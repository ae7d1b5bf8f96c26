// seaic::hw::ControlLoop over an in-process robot (the LWR 4+'s exact plant, gravity compensated by the "robot",
// as the KRC does) and over FriRobot on loopback against a KRC played by a thread of this test: the nominal loop,
// the watchdog, a degraded link, the checks at construction, no allocation in cycle(), the latency histogram.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "alloc_counter.hpp"
#include "seaic/control/monitor_config.hpp"
#include "seaic/errors.hpp"
#include "seaic/hw/control_loop.hpp"
#include "seaic/hw/fri_robot.hpp"
#include "seaic/model/algorithms.hpp"
#include "seaic/model/lwr4.hpp"
#include "seaic/model/robot_data.hpp"
#include "seaic/sim/exact_plant.hpp"
#include "test_util.hpp"

using seaic::hw::Commanding;
using seaic::hw::CycleStatus;
using seaic::hw::WaitStatus;

namespace {

constexpr double kPeriod = 0.001;

seaic::ControllerParams host_params() {
  seaic::ControllerParams p = seaic::ControllerParams::paper(7);
  p.gravity_compensation = false;  // the robot compensates gravity
  return p;
}

// A robot whose link is a script: the plant (no gravity: the robot compensates it) advances one period per
// wait_for_state; a period listed in `drop` gives no state (the torque is held), `commanding` says what the
// robot takes.
class PlantRobot final : public seaic::hw::RobotInterface {
 public:
  explicit PlantRobot(const seaic::RobotModel& model) : plant_(model, false), held_(Eigen::VectorXd::Zero(7)) {
    plant_.q = seaic::lwr4::elbow_low();
    plant_.qd.setZero();
  }
  int dof() const noexcept override { return 7; }
  bool compensates_gravity() const noexcept override { return true; }
  seaic::hw::WaitStatus wait_for_state(double, seaic::hw::RobotState& s) noexcept override {
    plant_.advance(held_, kPeriod, 2, none_);
    ++period_;
    if (period_ >= drop_from && period_ < drop_to) return WaitStatus::timeout;
    s.time = period_ * kPeriod;
    s.q = plant_.q;
    s.qd = plant_.qd;
    s.commanding = period_ >= degrade_from ? Commanding::degraded : Commanding::ready;
    return WaitStatus::state;
  }
  bool send_torque(const Eigen::Ref<const Eigen::VectorXd>& torque) noexcept override {
    held_ = torque;
    return true;
  }
  double period() const noexcept override { return kPeriod; }
  double communication_quality() const noexcept override { return 1.0; }
  void stop() noexcept override {}

  seaic::ExactPlant plant_;
  Eigen::VectorXd held_, none_ = Eigen::VectorXd::Zero(7);
  long period_ = 0;
  long drop_from = -1, drop_to = -1, degrade_from = 1L << 40;
};

struct Rig {
  seaic::RobotModel model = seaic_test::lwr4();
  PlantRobot robot{model};
  seaic::Controller controller{model, host_params()};
  seaic::EnergyMonitor monitor{model, seaic::monitor_config(host_params())};
  std::unique_ptr<seaic::hw::ControlLoop> loop;
  Rig() {
    loop = std::make_unique<seaic::hw::ControlLoop>(robot, controller, &monitor);
    seaic::RobotData data(model);
    Eigen::Matrix4d H = seaic::forward_kinematics(model, data, robot.plant_.q);
    H(1, 3) += 0.05;  // 5 cm away: the spring works, the limits act
    controller.set_reference(H);
  }
};

}  // namespace

TEST(ControlLoop, StepsEveryStateWithTheMonitorClean) {
  Rig r;
  ASSERT_TRUE(r.loop->start(1.0, false));
  for (int k = 0; k < 2000; ++k) ASSERT_EQ(r.loop->cycle(), CycleStatus::stepped);
  const seaic::hw::LoopCounters& c = r.loop->counters();
  EXPECT_EQ(c.stepped, 2001u);  // start() answers the first state
  EXPECT_EQ(c.missed + c.fault_steps + c.monitor_violations + c.watchdog_stops, 0u);
  EXPECT_EQ(r.monitor.report().steps, 2001);
  EXPECT_LT(r.controller.telemetry().position_error, 0.01);  // pulled to the reference
  EXPECT_EQ(r.loop->step_time().count(), 2001u);
}

TEST(ControlLoop, TheWatchdogStopsAfterHoldPeriodsWithoutAState) {
  for (const long gap : {19L, 20L}) {
    Rig r;
    r.robot.drop_from = 300, r.robot.drop_to = 300 + gap;
    ASSERT_TRUE(r.loop->start(1.0, false));
    int missed = 0;
    for (int k = 0; k < 1500; ++k) missed += r.loop->cycle() == CycleStatus::missed;
    const seaic::hw::LoopCounters& c = r.loop->counters();
    EXPECT_EQ(missed, gap);
    EXPECT_EQ(c.longest_miss_run, static_cast<std::uint64_t>(gap));
    EXPECT_EQ(c.watchdog_stops, gap >= 20 ? 1u : 0u) << gap;
    EXPECT_EQ(r.controller.telemetry().status.protective_stop, gap >= 20) << gap;
    EXPECT_EQ(c.monitor_violations, 0u);  // the held torque is billed over the gap by both
  }
}

TEST(ControlLoop, ADegradedLinkBrakesAndHolds) {
  Rig r;
  r.robot.degrade_from = 200;
  ASSERT_TRUE(r.loop->start(1.0, false));
  for (int k = 0; k < 1200; ++k) r.loop->cycle();
  EXPECT_EQ(r.loop->counters().degraded_stops, 1u);
  EXPECT_TRUE(r.controller.telemetry().status.protective_stop);
  EXPECT_LT(r.robot.plant_.qd.norm(), 1e-3);  // braked to rest and held
  EXPECT_EQ(r.loop->counters().monitor_violations, 0u);
}

TEST(ControlLoop, RefusesGravityAddedTwiceAndAWrongSizeByName) {
  const seaic::RobotModel model = seaic_test::lwr4();
  PlantRobot robot(model);
  seaic::Controller with_gravity(model, seaic::ControllerParams::paper(7));
  try {
    seaic::hw::ControlLoop loop(robot, with_gravity, nullptr);
    FAIL() << "accepted gravity compensation twice";
  } catch (const seaic::InvalidParameter& e) {
    EXPECT_EQ(e.parameter(), "gravity_compensation");
  }
  seaic::hw::LoopConfig config;
  config.hold_periods = 0;
  seaic::Controller c(model, host_params());
  EXPECT_THROW(seaic::hw::ControlLoop(robot, c, nullptr, config), seaic::InvalidParameter);
}

TEST(ControlLoop, ACycleAllocatesNothing) {
  if (!seaic_test::allocation_counting_available()) GTEST_SKIP() << "allocation counting unavailable";
  Rig r;
  r.robot.drop_from = 100, r.robot.drop_to = 130;  // the watchdog's stop included
  ASSERT_TRUE(r.loop->start(1.0, false));
  seaic_test::AllocationCounter counter;
  for (int k = 0; k < 500; ++k) r.loop->cycle();
  EXPECT_EQ(counter.count_this_thread(), 0u);
  EXPECT_EQ(r.loop->counters().watchdog_stops, 1u);
}

TEST(LatencyHistogram, PercentilesOfAKnownSample) {
  seaic::hw::LatencyHistogram h;
  EXPECT_EQ(h.percentile(50), 0.0);
  for (int i = 1; i <= 1000; ++i) h.add(i * 1e-6 - 0.5e-7);  // 1..1000 µs, each inside its bin
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_NEAR(h.percentile(50), 500e-6, 1e-9);
  EXPECT_NEAR(h.percentile(99), 990e-6, 1e-9);
  EXPECT_NEAR(h.percentile(99.9), 999e-6, 1e-9);
  EXPECT_NEAR(h.max(), 1000e-6 - 0.5e-7, 1e-15);
  h.add(0.5);  // beyond the bins: the maximum, exactly
  EXPECT_DOUBLE_EQ(h.percentile(100), 0.5);
  EXPECT_DOUBLE_EQ(h.max(), 0.5);
}

// ---------------------------------------------------------------- FRI on loopback
namespace {

namespace fri = seaic::hw::fri;

// The KRC's side in a thread: a measurement every period from the plant (gravity compensated: the plant has
// none), the answer's addJntTrq applied for the next period. Sequence counts listed in `skip` are not sent (lost
// packets); after `count` measurements it stops.
void play_krc(std::uint16_t host_port, int count, const std::vector<int>& skip, std::atomic<int>& answered,
              const std::atomic<bool>& quit, double drive_scale) {
  // The KRC's arm: the LWR with drive_scale times the drives' inertia the controller's model declares.
  const seaic::RobotModel model = seaic_test::lwr4().with_armature(drive_scale * seaic_test::lwr4_drive_inertia());
  seaic::ExactPlant plant(model, false);
  plant.q = seaic::lwr4::elbow_low();
  plant.qd.setZero();
  seaic::hw::UdpSocket socket(0, 0x7F000001);
  fri::Measurement m = fri::new_measurement();
  m.interface.state = fri::InterfaceState::command;
  m.interface.quality = fri::Quality::perfect;
  m.interface.measurement_period = static_cast<float>(kPeriod);
  m.robot.control = fri::ControlMode::joint_impedance;
  std::array<std::uint8_t, fri::measurement_size> out{};
  std::array<std::uint8_t, 1024> in{};
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < count && !quit; ++k) {
    plant.advance(tau, kPeriod, 2, Eigen::VectorXd::Zero(7));
    if (std::find(skip.begin(), skip.end(), k) != skip.end()) continue;
    m.header.send_sequence = static_cast<std::uint16_t>(k);
    m.interface.timestamp = static_cast<float>(k * kPeriod);
    for (int i = 0; i < 7; ++i) m.data.measured_joint_position[i] = static_cast<float>(plant.q(i));
    fri::encode(m, out);
    socket.send(out.data(), out.size(), {0x7F000001, host_port});
    const seaic::hw::Received r = socket.receive(in.data(), in.size(), 2.0);  // the answer, as soon as it comes
    fri::Command c;
    if (r.status == seaic::hw::ReceiveStatus::datagram && fri::decode(in.data(), r.size, c) == fri::DecodeStatus::ok &&
        c.header.reflected_sequence == m.header.send_sequence) {
      for (int i = 0; i < 7; ++i) tau(i) = c.command.added_joint_torque[i];
      ++answered;
    }
  }
}

}  // namespace

// The controller's model declares the LWR's drives; the KRC's arm has none, half or twice of them. Without drives
// the plant is lighter than declared: the inertia fallback must find it, and nothing may break. (With a 0.5 ms
// velocity filter instead of the raw difference quotient, the drive-less plant went unstable: 95 J.)
class FriRobotOnAPlant : public ::testing::TestWithParam<double> {};

TEST_P(FriRobotOnAPlant, ClosesTheLoopOnLoopbackAndCountsLostMeasurements) {
  const seaic::RobotModel model = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  seaic::hw::FriRobot robot(0, 0x7F000001);
  seaic::Controller controller(model, host_params());
  seaic::EnergyMonitor monitor(model, seaic::monitor_config(host_params()));
  seaic::hw::LoopConfig config;
  config.wait_margin = 1000.0;  // the KRC thread shares the machine: wait for it (up to 1 s), not for its clock
  auto loop = std::make_unique<seaic::hw::ControlLoop>(robot, controller, &monitor, config);
  seaic::RobotData data(model);
  Eigen::Matrix4d H = seaic::forward_kinematics(model, data, seaic::lwr4::elbow_low());
  H(1, 3) += 0.05;
  controller.set_reference(H);
  std::atomic<int> answered{0};
  std::atomic<bool> quit{false};
  const std::vector<int> skip = {300, 301, 302, 700};
  std::thread krc(play_krc, robot.port(), 1500, std::cref(skip), std::ref(answered), std::cref(quit), GetParam());
  ASSERT_TRUE(loop->start(10.0, false));
  while (robot.remote().counters().accepted < 1500 - skip.size()) {
    if (loop->cycle() == CycleStatus::link_error) break;
    if (controller.telemetry().status.fault) {
      ADD_FAILURE() << "fault " << seaic::to_string(controller.telemetry().status.fault_code) << " at "
                    << loop->state().time << " qd " << loop->state().qd.transpose();
      break;
    }
  }
  quit = true;
  krc.join();
  EXPECT_EQ(answered.load(), static_cast<int>(1500 - skip.size()));
  const seaic::hw::FriCounters& n = robot.remote().counters();
  EXPECT_EQ(n.lost, 4u);
  EXPECT_EQ(n.malformed + n.foreign + n.out_of_order, 0u);
  EXPECT_EQ(loop->counters().monitor_violations, 0u);
  EXPECT_EQ(loop->counters().fault_steps, 0u);
  EXPECT_LT(controller.telemetry().position_error, 0.01);
  EXPECT_GT(robot.communication_quality(), 0.9);
  EXPECT_EQ(controller.telemetry().status.inertia_fallback, GetParam() == 0.0);
  EXPECT_LE(monitor.report().max_total_energy, 1.0 * (1 + 1e-9));
}

INSTANTIATE_TEST_SUITE_P(DriveInertia, FriRobotOnAPlant, ::testing::Values(1.0, 0.0, 0.5, 2.0));

TEST(ControlLoop, WithoutAReferenceItHoldsTheFirstPose) {
  const seaic::RobotModel model = seaic_test::lwr4();
  PlantRobot robot(model);
  seaic::Controller controller(model, host_params());  // no reference set
  seaic::hw::ControlLoop loop(robot, controller, nullptr);
  ASSERT_TRUE(loop.start(1.0));
  seaic::RobotData data(model);
  EXPECT_TRUE(controller.reference().isApprox(seaic::forward_kinematics(model, data, loop.state().q), 1e-12));
  for (int k = 0; k < 500; ++k) loop.cycle();
  EXPECT_EQ(loop.counters().fault_steps, 0u);  // the first step had its reference
  EXPECT_LT(controller.telemetry().position_error, 1e-6);
}
