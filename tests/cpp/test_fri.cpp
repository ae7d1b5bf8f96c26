// FRI 1.0's datagrams against the published layout (../shared/design/fri.md, from KUKA's friComm.h): the sizes,
// every record's byte offset (the offsets below are the running sums of the fact sheet's field sizes, written
// out by hand), little-endian bytes, round trips and the refusals.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <random>

#include "seaic/hw/fri.hpp"

namespace fri = seaic::hw::fri;

namespace {

std::uint16_t u16_at(const std::uint8_t* b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}
std::uint32_t u32_at(const std::uint8_t* b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
float f32_at(const std::uint8_t* b, std::size_t at) {
  const std::uint32_t bits = u32_at(b, at);
  float v = 0;
  std::memcpy(&v, &bits, 4);
  return v;
}

}  // namespace

TEST(Fri, TheMeasurementIsItsPublishedLayoutByteForByte) {
  fri::Measurement m = fri::new_measurement();
  m.header.send_sequence = 0x1234;
  m.header.reflected_sequence = 0xBEEF;
  m.krl.real[0] = 1.5f;
  m.krl.integer[0] = -2;
  m.krl.flags = 0x00A5;
  m.interface.timestamp = 12.25f;
  m.interface.state = fri::InterfaceState::command;
  m.interface.quality = fri::Quality::perfect;
  m.interface.measurement_period = 0.001f;
  m.interface.command_period = 0.002f;
  m.interface.safety_limits = 3.0f;
  m.interface.statistics = {0.99f, 0.0004f, 0.00002f, 0.01f, 77u};
  m.robot = {0x7F, fri::ControlMode::joint_impedance, 5, 6, {}};
  m.robot.temperature[6] = 41.0f;
  auto& d = m.data;
  d.measured_joint_position[0] = 0.1f, d.measured_cartesian_pose[0] = 0.2f, d.commanded_joint_position[0] = 0.3f;
  d.commanded_joint_position_offset[0] = 0.4f, d.commanded_cartesian_pose[0] = 0.5f;
  d.commanded_cartesian_pose_offset[0] = 0.6f, d.measured_joint_torque[0] = 0.7f;
  d.estimated_external_joint_torque[0] = 0.8f, d.estimated_external_tcp_wrench[0] = 0.9f, d.jacobian[0] = 1.1f;
  d.mass_matrix[0] = 1.2f, d.gravity[0] = 1.3f, d.gravity[6] = -1.4f;
  std::array<std::uint8_t, fri::measurement_size> b{};
  fri::encode(m, b);
  const std::uint8_t* p = b.data();
  static_assert(fri::measurement_size == 916);
  // header 0..8
  EXPECT_EQ(p[0], 0x34);  // little endian
  EXPECT_EQ(p[1], 0x12);
  EXPECT_EQ(u16_at(p, 2), 0xBEEF);
  EXPECT_EQ(u16_at(p, 4), 916);
  EXPECT_EQ(u16_at(p, 6), 0x2006);
  // KRL 8..140: realData[16] at 8, intData[16] at 72, boolData at 136, fill at 138
  EXPECT_EQ(u32_at(p, 8), 0x3FC00000u);  // 1.5f
  EXPECT_EQ(u32_at(p, 72), 0xFFFFFFFEu);
  EXPECT_EQ(u16_at(p, 136), 0x00A5);
  EXPECT_EQ(u16_at(p, 138), 0);
  // interface state 140..180
  EXPECT_EQ(f32_at(p, 140), 12.25f);
  EXPECT_EQ(u16_at(p, 144), 2);
  EXPECT_EQ(u16_at(p, 146), 3);
  EXPECT_EQ(f32_at(p, 148), 0.001f);
  EXPECT_EQ(f32_at(p, 152), 0.002f);
  EXPECT_EQ(f32_at(p, 156), 3.0f);
  EXPECT_EQ(f32_at(p, 160), 0.99f);
  EXPECT_EQ(f32_at(p, 164), 0.0004f);
  EXPECT_EQ(f32_at(p, 168), 0.00002f);
  EXPECT_EQ(f32_at(p, 172), 0.01f);
  EXPECT_EQ(u32_at(p, 176), 77u);
  // robot state 180..216
  EXPECT_EQ(u16_at(p, 180), 0x7F);
  EXPECT_EQ(u16_at(p, 182), 3);
  EXPECT_EQ(u16_at(p, 184), 5);
  EXPECT_EQ(u16_at(p, 186), 6);
  EXPECT_EQ(f32_at(p, 188 + 6 * 4), 41.0f);
  // robot data 216..916
  EXPECT_EQ(f32_at(p, 216), 0.1f);   // msrJntPos[7]
  EXPECT_EQ(f32_at(p, 244), 0.2f);   // msrCartPos[12]
  EXPECT_EQ(f32_at(p, 292), 0.3f);   // cmdJntPos[7]
  EXPECT_EQ(f32_at(p, 320), 0.4f);   // cmdJntPosFriOffset[7]
  EXPECT_EQ(f32_at(p, 348), 0.5f);   // cmdCartPos[12]
  EXPECT_EQ(f32_at(p, 396), 0.6f);   // cmdCartPosFriOffset[12]
  EXPECT_EQ(f32_at(p, 444), 0.7f);   // msrJntTrq[7]
  EXPECT_EQ(f32_at(p, 472), 0.8f);   // estExtJntTrq[7]
  EXPECT_EQ(f32_at(p, 500), 0.9f);   // estExtTcpFT[6]
  EXPECT_EQ(f32_at(p, 524), 1.1f);   // jacobian[42]
  EXPECT_EQ(f32_at(p, 692), 1.2f);   // massMatrix[49]
  EXPECT_EQ(f32_at(p, 888), 1.3f);   // gravity[7]
  EXPECT_EQ(f32_at(p, 912), -1.4f);  // its last entry ends the datagram
}

TEST(Fri, TheCommandIsItsPublishedLayoutByteForByte) {
  fri::Command c = fri::new_command();
  c.header.reflected_sequence = 0xFFFF;
  c.command.flags = fri::command_flags::joint_position | fri::command_flags::joint_torque |
                    fri::command_flags::joint_stiffness | fri::command_flags::joint_damping;
  auto& d = c.command;
  d.joint_position[0] = 0.1f, d.cartesian_pose[0] = 0.2f, d.added_joint_torque[0] = 0.3f;
  d.added_joint_torque[6] = -7.0f, d.added_tcp_wrench[0] = 0.4f, d.joint_stiffness[0] = 0.5f;
  d.joint_damping[0] = 0.6f, d.cartesian_stiffness[0] = 0.7f, d.cartesian_damping[0] = 0.8f;
  d.cartesian_damping[5] = 0.9f;
  std::array<std::uint8_t, fri::command_size> b{};
  fri::encode(c, b);
  const std::uint8_t* p = b.data();
  static_assert(fri::command_size == 376);
  EXPECT_EQ(u16_at(p, 2), 0xFFFF);
  EXPECT_EQ(u16_at(p, 4), 376);
  EXPECT_EQ(u16_at(p, 6), 0x1005);
  EXPECT_EQ(u32_at(p, 140), 0x0035u);  // cmdFlags
  EXPECT_EQ(f32_at(p, 144), 0.1f);     // jntPos[7]
  EXPECT_EQ(f32_at(p, 172), 0.2f);     // cartPos[12]
  EXPECT_EQ(f32_at(p, 220), 0.3f);     // addJntTrq[7]
  EXPECT_EQ(f32_at(p, 244), -7.0f);
  EXPECT_EQ(f32_at(p, 248), 0.4f);  // addTcpFT[6]
  EXPECT_EQ(f32_at(p, 272), 0.5f);  // jntStiffness[7]
  EXPECT_EQ(f32_at(p, 300), 0.6f);  // jntDamping[7]
  EXPECT_EQ(f32_at(p, 328), 0.7f);  // cartStiffness[6]
  EXPECT_EQ(f32_at(p, 352), 0.8f);  // cartDamping[6]
  EXPECT_EQ(f32_at(p, 372), 0.9f);  // its last entry ends the datagram
}

TEST(Fri, EveryByteRoundTrips) {
  std::mt19937 rng(7);
  std::array<std::uint8_t, fri::measurement_size> b{};
  for (std::uint8_t& x : b) x = static_cast<std::uint8_t>(rng());
  b[4] = 916 & 0xFF, b[5] = 916 >> 8, b[6] = 0x06, b[7] = 0x20;
  fri::Measurement m;
  ASSERT_EQ(fri::decode(b.data(), b.size(), m), fri::DecodeStatus::ok);
  std::array<std::uint8_t, fri::measurement_size> again{};
  fri::encode(m, again);
  EXPECT_EQ(again, b);  // every field read is written back at the same place (a NaN's bits too)

  std::array<std::uint8_t, fri::command_size> cb{};
  for (std::uint8_t& x : cb) x = static_cast<std::uint8_t>(rng());
  cb[4] = 376 & 0xFF, cb[5] = 376 >> 8, cb[6] = 0x05, cb[7] = 0x10;
  fri::Command c;
  ASSERT_EQ(fri::decode(cb.data(), cb.size(), c), fri::DecodeStatus::ok);
  std::array<std::uint8_t, fri::command_size> cagain{};
  fri::encode(c, cagain);
  EXPECT_EQ(cagain, cb);
}

TEST(Fri, ShortForeignAndMisSizedDatagramsAreRefusedAndLeaveTheRecord) {
  fri::Measurement m = fri::new_measurement();
  m.data.measured_joint_position[3] = 0.5f;
  std::array<std::uint8_t, fri::measurement_size> b{};
  fri::encode(m, b);
  fri::Measurement out;
  out.data.gravity[0] = 9.0f;
  EXPECT_EQ(fri::decode(b.data(), 7, out), fri::DecodeStatus::too_short);
  EXPECT_EQ(fri::decode(nullptr, 916, out), fri::DecodeStatus::too_short);
  EXPECT_EQ(fri::decode(b.data(), 915, out), fri::DecodeStatus::wrong_size);
  std::array<std::uint8_t, fri::measurement_size + 4> longer{};
  std::memcpy(longer.data(), b.data(), b.size());
  EXPECT_EQ(fri::decode(longer.data(), longer.size(), out), fri::DecodeStatus::wrong_size);
  auto bad_size = b;
  bad_size[4] = 0;  // packetSize says 768
  EXPECT_EQ(fri::decode(bad_size.data(), bad_size.size(), out), fri::DecodeStatus::wrong_size);
  auto foreign = b;
  foreign[6] = 0x05, foreign[7] = 0x10;  // a command where a measurement belongs
  EXPECT_EQ(fri::decode(foreign.data(), foreign.size(), out), fri::DecodeStatus::foreign);
  fri::Command c;
  EXPECT_EQ(fri::decode(b.data(), b.size(), c), fri::DecodeStatus::foreign);
  EXPECT_EQ(out.data.gravity[0], 9.0f);  // untouched by every refusal
  ASSERT_EQ(fri::decode(b.data(), b.size(), out), fri::DecodeStatus::ok);
  EXPECT_EQ(out.data.measured_joint_position[3], 0.5f);
  EXPECT_STREQ(fri::to_string(fri::DecodeStatus::foreign), "foreign");
}

TEST(Fri, SequenceCountersWrap) {
  EXPECT_TRUE(fri::sequence_after(0, 65535));
  EXPECT_EQ(fri::sequence_gap(2, 65534), 4);
  EXPECT_FALSE(fri::sequence_after(5, 5));  // a duplicate
  EXPECT_FALSE(fri::sequence_after(4, 5));  // late
  EXPECT_EQ(fri::sequence_gap(4, 5), 0);
  EXPECT_TRUE(fri::sequence_after(5 + 32767, 5));
  EXPECT_FALSE(fri::sequence_after(static_cast<std::uint16_t>(5 + 32768), 5));
}
