"""KUKA FRI 1.0's datagrams (LWR 4+, KRC 2) with Python's ``struct``: written apart from the C++ codec
(seaic::hw::fri), so that a host and this emulator talking to each other cross-check both.

Layout from ../shared/design/fri.md (the facts of KUKA's ``friComm.h``): little endian, 4-byte floats, a measurement
(datagram id 0x2006) of 916 bytes and a command (0x1005) of 376 bytes; field names here are seaic's.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

import numpy as np

MEASUREMENT_ID = 0x2006
COMMAND_ID = 0x1005
JOINTS = 7

# Header: sendSeqCount, reflSeqCount, packetSize, datagramId. KRL: realData[16], intData[16], boolData, fill.
_HEADER = "4H"
_KRL = "16f16iHH"
# Interface state: timestamp, state, quality, desiredMsrSampleTime, desiredCmdSampleTime, safetyLimits,
# answerRate, latency, jitter, missRate, missCounter. Robot state: power, control, error, warning, temperature[7].
_INTERFACE = "f2H3f4fI"
_ROBOT = "4H7f"
#: The robot data's arrays in order, with their lengths (msrJntPos .. gravity).
ROBOT_DATA = (
    ("measured_joint_position", 7),
    ("measured_cartesian_pose", 12),
    ("commanded_joint_position", 7),
    ("commanded_joint_position_offset", 7),
    ("commanded_cartesian_pose", 12),
    ("commanded_cartesian_pose_offset", 12),
    ("measured_joint_torque", 7),
    ("estimated_external_joint_torque", 7),
    ("estimated_external_tcp_wrench", 6),
    ("jacobian", 42),
    ("mass_matrix", 49),
    ("gravity", 7),
)
#: The command's arrays after cmdFlags, in order (jntPos .. cartDamping).
COMMAND_DATA = (
    ("joint_position", 7),
    ("cartesian_pose", 12),
    ("added_joint_torque", 7),
    ("added_tcp_wrench", 6),
    ("joint_stiffness", 7),
    ("joint_damping", 7),
    ("cartesian_stiffness", 6),
    ("cartesian_damping", 6),
)
MEASUREMENT = struct.Struct("<" + _HEADER + _KRL + _INTERFACE + _ROBOT + f"{sum(n for _, n in ROBOT_DATA)}f")
COMMAND = struct.Struct("<" + _HEADER + _KRL + "I" + f"{sum(n for _, n in COMMAND_DATA)}f")
assert MEASUREMENT.size == 916 and COMMAND.size == 376

STATE_OFF, STATE_MONITOR, STATE_COMMAND = 0, 1, 2
QUALITY_UNACCEPTABLE, QUALITY_BAD, QUALITY_OK, QUALITY_PERFECT = 0, 1, 2, 3
CONTROL_JOINT_IMPEDANCE = 3
FLAG_JOINT_POSITION, FLAG_JOINT_TORQUE, FLAG_JOINT_STIFFNESS, FLAG_JOINT_DAMPING = 0x0001, 0x0004, 0x0010, 0x0020


@dataclass
class Measurement:
    """What the KRC sends once per period. Arrays as numpy float arrays of the lengths in ``ROBOT_DATA``."""

    send_sequence: int = 0
    reflected_sequence: int = 0
    timestamp: float = 0.0  #: s
    state: int = STATE_MONITOR
    quality: int = QUALITY_PERFECT
    measurement_period: float = 1e-3  #: s
    command_period: float = 1e-3  #: s
    answer_rate: float = 1.0
    latency: float = 0.0
    jitter: float = 0.0
    miss_rate: float = 0.0
    miss_counter: int = 0
    control: int = CONTROL_JOINT_IMPEDANCE
    power: int = 0x7F
    data: dict[str, np.ndarray] = field(default_factory=lambda: {k: np.zeros(n) for k, n in ROBOT_DATA})


@dataclass
class Command:
    """What the remote answers."""

    send_sequence: int
    reflected_sequence: int
    flags: int
    data: dict[str, np.ndarray]


def encode_measurement(m: Measurement) -> bytes:
    """The measurement's 916 bytes."""
    arrays = np.concatenate([np.asarray(m.data[k], dtype=float).reshape(n) for k, n in ROBOT_DATA])
    return MEASUREMENT.pack(
        m.send_sequence & 0xFFFF,
        m.reflected_sequence & 0xFFFF,
        MEASUREMENT.size,
        MEASUREMENT_ID,
        *([0.0] * 16),
        *([0] * 16),
        0,
        0,
        m.timestamp,
        m.state & 0xFFFF,
        m.quality & 0xFFFF,
        m.measurement_period,
        m.command_period,
        0.0,
        m.answer_rate,
        m.latency,
        m.jitter,
        m.miss_rate,
        m.miss_counter,
        m.power,
        m.control,
        0,
        0,
        *([0.0] * 7),
        *arrays.tolist(),
    )


def decode_command(data: bytes) -> Command | None:
    """A command from its bytes, or None if they are not one (size, id or packetSize wrong)."""
    if len(data) != COMMAND.size:
        return None
    v = COMMAND.unpack(data)
    if v[3] != COMMAND_ID or v[2] != COMMAND.size:
        return None
    flags = v[4 + 34]
    arrays, at = {}, 4 + 34 + 1
    for name, n in COMMAND_DATA:
        arrays[name] = np.asarray(v[at : at + n], dtype=float)
        at += n
    return Command(send_sequence=v[0], reflected_sequence=v[1], flags=flags, data=arrays)
