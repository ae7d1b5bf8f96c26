// seaic: KUKA FRI 1.0's datagrams (LWR 4+ on a KRC 2) as plain structs, and their wire format.
//
// Source of the layout: KUKA's friComm.h (FRI 1.0, datagram ids 0x2006 and 0x1005), as summarised in
// ../shared/design/fri.md; the code here is written from those facts. The names follow seaic's style; each
// field's comment gives friComm.h's name. Wire format: little endian, floats IEEE 754 single precision, every
// field at a 4-byte or 2-byte offset with no padding (the structs are packed on 4-byte boundaries and every
// record's size is a multiple of 4).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace seaic::hw::fri {

inline constexpr std::uint16_t measurement_id = 0x2006;  ///< KRC → remote (datagramId)
inline constexpr std::uint16_t command_id = 0x1005;      ///< remote → KRC (datagramId)
inline constexpr std::size_t measurement_size = 916;     ///< bytes: header 8 + KRL 132 + 40 + 36 + robot data 700
inline constexpr std::size_t command_size = 376;         ///< bytes: header 8 + KRL 132 + command 236
inline constexpr std::size_t header_size = 8;
inline constexpr std::uint16_t default_port = 49938;  ///< the remote's default UDP port
inline constexpr int joints = 7;

/// The interface's state (friComm.h FRI_STATE; −1 on the wire is 0xFFFF).
enum class InterfaceState : std::uint16_t { invalid = 0xFFFF, off = 0, monitor = 1, command = 2 };
/// The link's quality (FRI_QUALITY): commanding needs at least `bad`; KUKA's examples wait for `perfect`.
enum class Quality : std::uint16_t { invalid = 0xFFFF, unacceptable = 0, bad = 1, ok = 2, perfect = 3 };
/// The KRC's control strategy (FRI_CTRL).
enum class ControlMode : std::uint16_t { other = 0, position = 1, cartesian_impedance = 2, joint_impedance = 3 };

/// Command::flags bits (FRI_CMD_*): which command fields the KRC reads.
namespace command_flags {
inline constexpr std::uint32_t joint_position = 0x0001;
inline constexpr std::uint32_t joint_torque = 0x0004;  ///< addJntTrq
inline constexpr std::uint32_t joint_stiffness = 0x0010;
inline constexpr std::uint32_t joint_damping = 0x0020;
inline constexpr std::uint32_t cartesian_position = 0x0100;
inline constexpr std::uint32_t tcp_force_torque = 0x0400;
inline constexpr std::uint32_t cartesian_stiffness = 0x1000;
inline constexpr std::uint32_t cartesian_damping = 0x2000;
}  // namespace command_flags

/// Both directions' first 8 bytes (FRI_HEADER). Sequence counters are 16-bit and wrap.
struct Header {
  std::uint16_t send_sequence = 0;       ///< sendSeqCount
  std::uint16_t reflected_sequence = 0;  ///< reflSeqCount: the remote mirrors the last measurement's send_sequence
  std::uint16_t packet_size = 0;         ///< packetSize, bytes
  std::uint16_t datagram_id = 0;         ///< datagramId
};

/// The KRL exchange, both directions (FRI_KRL): 132 bytes.
struct KrlData {
  std::array<float, 16> real{};            ///< realData ($FRI_TO_REA / $FRI_FRM_REA)
  std::array<std::int32_t, 16> integer{};  ///< intData
  std::uint16_t flags = 0;                 ///< boolData (one bit each)
  std::uint16_t fill = 0;                  ///< fill (padding to 4 bytes)
};

/// The link's statistics over the last 100 packets (FRI_INTF_STATISTICS).
struct LinkStatistics {
  float answer_rate = 0;           ///< answerRate, share of packets answered (0..1)
  float latency = 0;               ///< latency, s
  float jitter = 0;                ///< jitter, s
  float miss_rate = 0;             ///< missRate (0..1)
  std::uint32_t miss_counter = 0;  ///< missCounter: packets missed in total
};

/// The interface's state record (FRI_INTF_STATE): 40 bytes.
struct InterfaceRecord {
  float timestamp = 0;                         ///< s
  InterfaceState state = InterfaceState::off;  ///< state
  Quality quality = Quality::unacceptable;     ///< quality
  float measurement_period = 0;                ///< desiredMsrSampleTime, s
  float command_period = 0;                    ///< desiredCmdSampleTime, s
  float safety_limits = 0;                     ///< safetyLimits
  LinkStatistics statistics;                   ///< stat
};

/// The robot's state record (FRI_ROBOT_STATE): 36 bytes.
struct RobotRecord {
  std::uint16_t power = 0;  ///< power: one bit per drive that is on
  ControlMode control = ControlMode::other;
  std::uint16_t error = 0;
  std::uint16_t warning = 0;
  std::array<float, joints> temperature{};  ///< °C
};

/// The robot's data (FRI_ROBOT_DATA): 700 bytes, in this order.
struct RobotData {
  std::array<float, joints> measured_joint_position{};          ///< msrJntPos, rad
  std::array<float, 12> measured_cartesian_pose{};              ///< msrCartPos: 3×4 frame, row major, m
  std::array<float, joints> commanded_joint_position{};         ///< cmdJntPos, rad
  std::array<float, joints> commanded_joint_position_offset{};  ///< cmdJntPosFriOffset, rad
  std::array<float, 12> commanded_cartesian_pose{};             ///< cmdCartPos
  std::array<float, 12> commanded_cartesian_pose_offset{};      ///< cmdCartPosFriOffset
  std::array<float, joints> measured_joint_torque{};            ///< msrJntTrq, N·m
  std::array<float, joints> estimated_external_joint_torque{};  ///< estExtJntTrq, N·m
  std::array<float, 6> estimated_external_tcp_wrench{};         ///< estExtTcpFT: Fx, Fy, Fz, Tz, Ty, Tx
  std::array<float, 6 * joints> jacobian{};                     ///< jacobian: 6×7 row major, rows X Y Z RZ RY RX
  std::array<float, joints * joints> mass_matrix{};             ///< massMatrix: 7×7
  std::array<float, joints> gravity{};                          ///< gravity: the KRC's gravity torques, N·m
};

/// KRC → remote, once per period (FRI_MSR_DATA, datagram id 0x2006).
struct Measurement {
  Header header;
  KrlData krl;
  InterfaceRecord interface;
  RobotRecord robot;
  RobotData data;
};

/// The command record (FRI_ROBOT_COMMAND): 236 bytes.
struct CommandData {
  std::uint32_t flags = 0;                         ///< cmdFlags (command_flags)
  std::array<float, joints> joint_position{};      ///< jntPos, rad
  std::array<float, 12> cartesian_pose{};          ///< cartPos
  std::array<float, joints> added_joint_torque{};  ///< addJntTrq, N·m, added to the KRC's own control
  std::array<float, 6> added_tcp_wrench{};         ///< addTcpFT
  std::array<float, joints> joint_stiffness{};     ///< jntStiffness, N·m/rad
  std::array<float, joints> joint_damping{};       ///< jntDamping, normalized
  std::array<float, 6> cartesian_stiffness{};      ///< cartStiffness
  std::array<float, 6> cartesian_damping{};        ///< cartDamping
};

/// Remote → KRC, one answer per measurement (FRI_CMD_DATA, datagram id 0x1005).
struct Command {
  Header header;
  KrlData krl;
  CommandData command;
};

/// Why a datagram was not decoded.
enum class DecodeStatus : std::uint8_t {
  ok = 0,
  too_short,   ///< fewer bytes than a header
  foreign,     ///< another datagram id
  wrong_size,  ///< the id is right, but the byte count or the header's packet_size is not the datagram's size
};
const char* to_string(DecodeStatus status) noexcept;

/// Writes `m` as its 916 bytes (header.packet_size and datagram_id as `m` has them). noexcept, no allocation.
void encode(const Measurement& m, std::array<std::uint8_t, measurement_size>& bytes) noexcept;
/// Writes `c` as its 376 bytes. noexcept, no allocation.
void encode(const Command& c, std::array<std::uint8_t, command_size>& bytes) noexcept;
/// Reads a measurement from `size` bytes; `out` is written only on DecodeStatus::ok. noexcept, no allocation.
DecodeStatus decode(const std::uint8_t* bytes, std::size_t size, Measurement& out) noexcept;
/// Reads a command from `size` bytes; `out` is written only on DecodeStatus::ok. noexcept, no allocation.
DecodeStatus decode(const std::uint8_t* bytes, std::size_t size, Command& out) noexcept;

/// A measurement with its header's id and size set (the KRC side of a test or an emulator fills the rest).
Measurement new_measurement() noexcept;
/// A command with its header's id and size set.
Command new_command() noexcept;

/// `a` is after `b` in 16-bit wrapping order (0 follows 65535): the signed difference a − b is in [1, 32767].
inline bool sequence_after(std::uint16_t a, std::uint16_t b) noexcept {
  const auto d = static_cast<std::uint16_t>(a - b);
  return d != 0 && d < 0x8000;
}
/// How many counts `a` is after `b` (wrapping), 0 if it is not after.
inline int sequence_gap(std::uint16_t a, std::uint16_t b) noexcept {
  return sequence_after(a, b) ? static_cast<int>(static_cast<std::uint16_t>(a - b)) : 0;
}

}  // namespace seaic::hw::fri
