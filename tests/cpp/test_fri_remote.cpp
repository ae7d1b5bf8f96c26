// The remote's half of an FRI 1.0 session (seaic::hw::FriRemote) on synthetic measurements, and the UDP socket on
// loopback: what is accepted, what is refused and counted, the velocity estimate against closed forms, the answer's
// fields, and no allocation in receive() or answer().
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "alloc_counter.hpp"
#include "seaic/errors.hpp"
#include "seaic/hw/fri_remote.hpp"
#include "seaic/hw/udp.hpp"

namespace fri = seaic::hw::fri;
using seaic::hw::FriRemote;
using seaic::hw::FriRemoteConfig;

namespace {

constexpr double kStep = 1.0 / 1024.0;  // a position step every float and double hold exactly

struct Krc {  // the KRC's side, enough to drive a remote
  fri::Measurement m = fri::new_measurement();
  std::array<std::uint8_t, fri::measurement_size> bytes{};
  Krc() {
    m.interface.state = fri::InterfaceState::command;
    m.interface.quality = fri::Quality::perfect;
    m.interface.measurement_period = 0.001f;
  }
  // The measurement with sequence `seq` at time `t` with every joint at `q`.
  const std::array<std::uint8_t, fri::measurement_size>& at(std::uint16_t seq, double t, double q) {
    m.header.send_sequence = seq;
    m.interface.timestamp = static_cast<float>(t);
    for (float& v : m.data.measured_joint_position) v = static_cast<float>(q);
    fri::encode(m, bytes);
    return bytes;
  }
};

fri::Command decoded(const std::array<std::uint8_t, fri::command_size>& b) {
  fri::Command c;
  EXPECT_EQ(fri::decode(b.data(), b.size(), c), fri::DecodeStatus::ok);
  return c;
}

}  // namespace

TEST(FriRemote, AnswersEachMeasurementInJointImpedanceWithTheTorqueAdded) {
  Krc krc;
  FriRemote remote;
  const auto& b = krc.at(41, 0.5, 0.25);
  ASSERT_TRUE(remote.receive(b.data(), b.size()));
  EXPECT_EQ(remote.q(), Eigen::VectorXd::Constant(7, 0.25));
  EXPECT_EQ(remote.qd(), Eigen::VectorXd::Zero(7));  // the first measurement has no velocity
  EXPECT_DOUBLE_EQ(remote.time(), 0.5);
  EXPECT_NEAR(remote.period(), 0.001, 1e-9);
  EXPECT_TRUE(remote.commandable());
  Eigen::VectorXd tau(7);
  tau << 1, -2, 3, -4, 5, -6, 7;
  const fri::Command c = decoded(remote.answer(tau));
  EXPECT_EQ(c.header.reflected_sequence, 41);
  EXPECT_EQ(c.command.flags, 0x0035u);  // joint position, torque, stiffness and damping
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(c.command.added_joint_torque[i], static_cast<float>(tau(static_cast<Eigen::Index>(i))));
    EXPECT_EQ(c.command.joint_stiffness[i], 0.0f);
    EXPECT_EQ(c.command.joint_damping[i], 0.0f);
    EXPECT_EQ(c.command.joint_position[i], 0.25f);  // echoes msrJntPos
  }
  EXPECT_EQ(remote.counters().answered, 1u);
  EXPECT_EQ(remote.counters().commanded, 1u);
}

TEST(FriRemote, SendsTorqueOnlyWhereTheKrcAppliesItAndRunsTheTaskOnlyAtTheQualitySet) {
  Krc krc;
  FriRemote remote;  // minimum_quality ok
  Eigen::VectorXd tau = Eigen::VectorXd::Constant(7, 2.0);
  std::uint16_t seq = 0;
  struct Case {
    fri::InterfaceState state;
    fri::Quality quality;
    bool applies, commandable;
  };
  const Case cases[] = {
      {fri::InterfaceState::monitor, fri::Quality::perfect, false, false},
      {fri::InterfaceState::command, fri::Quality::unacceptable, false, false},
      {fri::InterfaceState::command, fri::Quality::bad, true, false},  // applied: a host brakes, not floats
      {fri::InterfaceState::command, fri::Quality::invalid, false, false},
      {fri::InterfaceState::invalid, fri::Quality::perfect, false, false},
      {fri::InterfaceState::command, fri::Quality::ok, true, true},
  };
  for (const Case& c : cases) {
    krc.m.interface.state = c.state;
    krc.m.interface.quality = c.quality;
    ++seq;
    const auto& b = krc.at(seq, seq * 0.001, 0.0);
    ASSERT_TRUE(remote.receive(b.data(), b.size()));
    EXPECT_EQ(remote.applies_torque(), c.applies) << seq;
    EXPECT_EQ(remote.commandable(), c.commandable) << seq;
    const fri::Command command = decoded(remote.answer(tau));
    for (float v : command.command.added_joint_torque) EXPECT_EQ(v, c.applies ? 2.0f : 0.0f) << seq;
  }
  tau(3) = std::numeric_limits<double>::quiet_NaN();  // not sent
  EXPECT_EQ(decoded(remote.answer(tau)).command.added_joint_torque[0], 0.0f);
  tau(3) = 1e300;  // beyond a float
  EXPECT_EQ(decoded(remote.answer(tau)).command.added_joint_torque[0], 0.0f);
  EXPECT_EQ(remote.counters().answered, 8u);
  EXPECT_EQ(remote.counters().commanded, 2u);
}

TEST(FriRemote, CountsAndIgnoresShortForeignMisSizedLateAndDuplicateDatagrams) {
  Krc krc;
  FriRemote remote;
  auto good = krc.at(65534, 0.0, kStep);
  ASSERT_TRUE(remote.receive(good.data(), good.size()));
  const std::uint8_t junk[3] = {1, 2, 3};
  EXPECT_FALSE(remote.receive(junk, sizeof junk));
  EXPECT_FALSE(remote.receive(good.data(), 900));
  auto foreign = good;
  foreign[6] = 0x05, foreign[7] = 0x10;
  EXPECT_FALSE(remote.receive(foreign.data(), foreign.size()));
  EXPECT_FALSE(remote.receive(good.data(), good.size()));  // the same sequence count again
  auto late = krc.at(65533, 0.5, 9.0);
  EXPECT_FALSE(remote.receive(late.data(), late.size()));
  EXPECT_EQ(remote.q(), Eigen::VectorXd::Constant(7, kStep));  // nothing refused reached the state
  // Across the wrap: 65534 → 2 skips 65535, 0 and 1.
  auto next = krc.at(2, 0.004, 2 * kStep);
  ASSERT_TRUE(remote.receive(next.data(), next.size()));
  const seaic::hw::FriCounters& n = remote.counters();
  EXPECT_EQ(n.received, 7u);
  EXPECT_EQ(n.accepted, 2u);
  EXPECT_EQ(n.malformed, 2u);
  EXPECT_EQ(n.foreign, 1u);
  EXPECT_EQ(n.out_of_order, 2u);
  EXPECT_EQ(n.lost, 3u);
  // The velocity across the gap spans the 4 periods the sequence counts say: one step in 4 ms.
  EXPECT_NEAR(remote.qd()(0), kStep / 0.004, 1e-6);  // the raw quotient (the default, no filter)
}

TEST(FriRemote, TheVelocityEstimateIsTheFilteredDifferenceQuotient) {
  // A ramp of one exact step per millisecond: v = kStep / 1 ms. With τ = 0 the estimate is v from the second
  // measurement on; with τ it is v (1 − a^k), a = τ/(τ + Δt), after k differences (the closed form of the filter).
  const double dt = 1.0 / 1024.0, v = kStep / dt;  // both exact in float
  for (const double tau : {0.0, 0.002}) {
    FriRemoteConfig config;
    config.velocity_time_constant = tau;
    FriRemote remote(config);
    Krc krc;
    krc.m.interface.measurement_period = static_cast<float>(dt);
    const double a = tau / (tau + dt);
    for (int k = 0; k <= 40; ++k) {
      const auto& b = krc.at(static_cast<std::uint16_t>(k), k * dt, k * kStep);
      ASSERT_TRUE(remote.receive(b.data(), b.size()));
      const double expected = k == 0 ? 0.0 : v * (1.0 - std::pow(a, k));
      ASSERT_NEAR(remote.qd()(6), expected, 1e-9 * v) << "tau " << tau << " k " << k;
    }
  }
}

TEST(FriRemote, TheVelocityHoldsOnAKrcClockOfHours) {
  // 20 000 s into the KRC's clock a float32 timestamp has a step of 2/1024 s: consecutive measurements 1/1024 s
  // apart carry equal or doubled stamps. The estimate takes the time from the sequence counts and the period.
  const double dt = 1.0 / 1024.0, v = kStep / dt;
  FriRemoteConfig config;
  config.velocity_time_constant = 0.0;
  FriRemote remote(config);
  Krc krc;
  krc.m.interface.measurement_period = static_cast<float>(dt);
  for (int k = 0; k <= 20; ++k) {
    const auto& b = krc.at(static_cast<std::uint16_t>(k), 20000.0 + k * dt, k * kStep);
    ASSERT_TRUE(remote.receive(b.data(), b.size()));
    if (k > 0) ASSERT_NEAR(remote.qd()(0), v, 1e-9 * v) << k;
  }
  EXPECT_NEAR(remote.time(), 20000.0 + 20 * dt, 1e-9);  // advanced in double, not read from the float stamps
}

TEST(FriRemote, ANonFinitePositionGivesNoVelocityAndIsCounted) {
  Krc krc;
  FriRemote remote;
  auto b = krc.at(1, 0.001, 0.0);
  ASSERT_TRUE(remote.receive(b.data(), b.size()));
  krc.m.data.measured_joint_position[2] = std::numeric_limits<float>::quiet_NaN();
  krc.m.header.send_sequence = 2;
  fri::encode(krc.m, b);
  ASSERT_TRUE(remote.receive(b.data(), b.size()));
  EXPECT_TRUE(std::isnan(remote.qd()(0)));  // the controller's step faults (nonfinite_state) on it
  EXPECT_EQ(remote.counters().not_finite, 1u);
  const auto& c = krc.at(3, 0.003, 0.0);
  ASSERT_TRUE(remote.receive(c.data(), c.size()));
  EXPECT_EQ(remote.qd(), Eigen::VectorXd::Zero(7));  // a fresh start after it
}

TEST(FriRemote, RefusesBadSettingsByName) {
  FriRemoteConfig c;
  c.velocity_time_constant = -1.0;
  EXPECT_THROW(
      try { FriRemote r(c); } catch (const seaic::InvalidParameter& e) {
        EXPECT_EQ(e.parameter(), "velocity_time_constant");
        throw;
      },
      seaic::InvalidParameter);
  c = {};
  c.minimum_quality = fri::Quality::invalid;
  EXPECT_THROW(FriRemote r(c), seaic::InvalidParameter);
}

TEST(FriRemote, ReceiveAndAnswerAllocateNothing) {
  if (!seaic_test::allocation_counting_available()) GTEST_SKIP() << "allocation counting unavailable";
  Krc krc;
  FriRemote remote;
  Eigen::VectorXd tau = Eigen::VectorXd::Constant(7, 0.5);
  std::array<std::array<std::uint8_t, fri::measurement_size>, 50> frames{};
  for (std::size_t k = 0; k < frames.size(); ++k)
    frames[k] = krc.at(static_cast<std::uint16_t>(k), k * 0.001, k * kStep);
  seaic_test::AllocationCounter counter;
  for (const auto& f : frames) {
    remote.receive(f.data(), f.size());
    remote.answer(tau);
  }
  EXPECT_EQ(counter.count_this_thread(), 0u);
  EXPECT_EQ(remote.counters().commanded, frames.size());
}

TEST(UdpSocket, ALoopbackRoundTripAnswersTheSender) {
  seaic::hw::UdpSocket krc(0, 0x7F000001), host(0, 0x7F000001);
  ASSERT_NE(krc.port(), 0);
  ASSERT_NE(host.port(), krc.port());
  std::array<std::uint8_t, 2048> buffer{};
  // Nothing queued: a zero timeout returns at once.
  EXPECT_EQ(host.receive(buffer.data(), buffer.size(), 0.0).status, seaic::hw::ReceiveStatus::timeout);
  Krc frame;
  const auto& m = frame.at(7, 0.007, 0.5);
  ASSERT_TRUE(krc.send(m.data(), m.size(), {0x7F000001, host.port()}));
  const seaic::hw::Received r = host.receive(buffer.data(), buffer.size(), 10.0);  // returns when it arrives
  ASSERT_EQ(r.status, seaic::hw::ReceiveStatus::datagram);
  EXPECT_EQ(r.size, fri::measurement_size);
  EXPECT_EQ(r.from, (seaic::hw::Endpoint{0x7F000001, krc.port()}));
  FriRemote remote;
  ASSERT_TRUE(remote.receive(buffer.data(), r.size));
  const auto& answer = remote.answer(Eigen::VectorXd::Zero(7));
  ASSERT_TRUE(host.send(answer.data(), answer.size(), r.from));
  std::array<std::uint8_t, 100> small{};  // a datagram larger than the buffer: its full size is reported
  const seaic::hw::Received back = krc.receive(small.data(), small.size(), 10.0);
  ASSERT_EQ(back.status, seaic::hw::ReceiveStatus::datagram);
  EXPECT_EQ(back.size, fri::command_size);
}

TEST(UdpSocket, EndpointsParseAndRefuseByText) {
  EXPECT_EQ(seaic::hw::parse_endpoint("127.0.0.1:49938"), (seaic::hw::Endpoint{0x7F000001, 49938}));
  EXPECT_EQ(seaic::hw::parse_endpoint("localhost:5"), (seaic::hw::Endpoint{0x7F000001, 5}));
  EXPECT_EQ((seaic::hw::Endpoint{0xC0A80001, 80}).to_string(), "192.168.0.1:80");
  for (const char* bad :
       {"127.0.0.1", ":80", "127.0.0.1:", "host:80", "127.0.0.1:0", "127.0.0.1:70000", "127.0.0.1:8x"}) {
    EXPECT_THROW(seaic::hw::parse_endpoint(bad), std::invalid_argument) << bad;
  }
  seaic::hw::UdpSocket taken(0, 0x7F000001);
  EXPECT_THROW(seaic::hw::UdpSocket again(taken.port(), 0x7F000001), std::system_error);
}
