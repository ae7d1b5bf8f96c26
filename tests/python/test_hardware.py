"""seaic on a robot's link, without a robot: KUKA FRI 1.0 between the C++ host (seaic-fri-host, its own codec) and
the KRC emulator (seaic.hardware, a codec written apart with ``struct``) on loopback. The datagrams against the
published layout; the paper's task through the link with the monitor clean; lost and delayed measurements counted
and held; junk datagrams counted and ignored; the host's safe stop when the KRC goes silent."""

from __future__ import annotations

import importlib.util
import os
import re
import socket
import struct
import subprocess

import numpy as np
import pytest

from seaic.__main__ import fri_host_executable
from seaic.hardware import EmulatorConfig, fri, run_emulator

HOST = fri_host_executable()
needs_mujoco = pytest.mark.skipif(
    importlib.util.find_spec("mujoco") is None, reason="the emulator's simulator (mujoco) is missing"
)


def test_the_emulators_datagrams_are_the_published_layout():
    """Sizes and offsets from the fact sheet (../shared/design/fri.md), read back with plain struct calls."""
    m = fri.Measurement(send_sequence=0x1234, timestamp=2.5, state=fri.STATE_COMMAND, quality=fri.QUALITY_OK)
    m.data["measured_joint_position"][:] = np.arange(7) * 0.125
    m.data["gravity"][6] = -3.5
    b = fri.encode_measurement(m)
    assert len(b) == 916
    assert struct.unpack_from("<4H", b, 0) == (0x1234, 0, 916, 0x2006)
    assert struct.unpack_from("<f2H", b, 140) == (2.5, 2, 2)  # timestamp, state, quality
    assert struct.unpack_from("<2H", b, 180)[1] == 3  # joint impedance
    assert struct.unpack_from("<7f", b, 216) == tuple(np.arange(7) * 0.125)  # msrJntPos
    assert struct.unpack_from("<f", b, 912) == (-3.5,)  # the last gravity entry ends the datagram
    c = bytearray(376)
    struct.pack_into("<4H", c, 0, 9, 0x1234, 376, 0x1005)
    struct.pack_into("<I", c, 140, 0x35)
    struct.pack_into("<7f", c, 220, *[1.5] * 7)  # addJntTrq
    cmd = fri.decode_command(bytes(c))
    assert cmd is not None and cmd.reflected_sequence == 0x1234 and cmd.flags == 0x35
    assert np.all(cmd.data["added_joint_torque"] == 1.5) and np.all(cmd.data["joint_stiffness"] == 0.0)
    bad = bytearray(c)
    struct.pack_into("<H", bad, 6, 0x2006)
    assert fri.decode_command(bytes(bad)) is None and fri.decode_command(bytes(c[:375])) is None


class _Host:
    """seaic-fri-host on an ephemeral port; waits for its "listening" line (an event, not a fixed time)."""

    def __init__(self, *args: str):
        self.proc = subprocess.Popen(
            [HOST, "--port", "0", "--no-rt", *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        found = re.search(r"listening on UDP port (\d+)", line)
        assert found, line
        self.port = int(found.group(1))

    def finish(self, timeout: float = 120.0) -> tuple[int, str]:
        out, _ = self.proc.communicate(timeout=timeout)
        return self.proc.returncode, out


def _count(out: str, what: str) -> int:
    found = re.search(r"(\d+) " + what, out)
    assert found, f"{what!r} not in:\n{out}"
    return int(found.group(1))


@needs_mujoco
@pytest.mark.skipif(not os.path.exists(HOST), reason="the package was built without seaic-fri-host")
def test_the_papers_task_through_fri_keeps_the_limits_with_the_monitor_clean():
    # lockstep: the emulator may take longer than a period on a busy machine; the watchdog is not under test here
    host = _Host("--duration", "4", "--reference", "paper", "--hold-periods", "100000")
    r = run_emulator(EmulatorConfig(to=("127.0.0.1", host.port), duration=4.5, lockstep=True))
    status, out = host.finish()
    assert status == 0, out
    assert "no violation" in out and _count(out, "fault steps") == 0 and _count(out, "monitor violations") == 0
    assert r.dropped == r.late == r.foreign == r.refused == 0
    assert r.command_periods > 3900 and _count(out, "stepped") >= 3900
    energy = float(re.search(r"max E_tot ([0-9.]+) J", out).group(1))
    power = float(re.search(r"max delivered power ([0-9.]+) W", out).group(1))
    assert energy <= 1.0 * (1 + 1e-6) and power <= 2.0 * (1 + 1e-6)  # E_max = 1 J, P_max = 2 W (the paper's)
    assert energy > 0.9 and power > 1.5  # the limits were reached: the task asks for more
    assert r.max_speed < 1.0


@needs_mujoco
@pytest.mark.skipif(not os.path.exists(HOST), reason="the package was built without seaic-fri-host")
def test_lost_and_delayed_measurements_are_counted_held_and_the_silent_krc_stopped_safely():
    host = _Host("--duration", "30", "--link-timeout", "3")
    stray = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

    def stray_measurement(k: int) -> None:  # another sender's, before the KRC's first and in the middle of the run
        if k in (0, 2000):
            stray.sendto(fri.encode_measurement(fri.Measurement(send_sequence=9)), ("127.0.0.1", host.port))

    cfg = EmulatorConfig(
        to=("127.0.0.1", host.port),
        duration=3.0,
        lockstep=True,
        loss=0.05,
        delay=0.002,
        delay_share=0.02,
        junk_at=1500,
        seed=3,
    )
    try:
        r = run_emulator(cfg, on_period=stray_measurement)
    finally:
        stray.close()
    status, out = host.finish()  # the KRC went silent after 3 s: the host stops and ends on its own
    assert status == 0, out
    assert _count(out, "lost") == r.dropped > 100  # every lost measurement counted (5 % of 3000)
    assert r.delayed > 20 and r.junk == 3
    # the KRC's own junk: a short datagram, a foreign id, a replay; the stray sender's: before the KRC commanded it
    # was followed until the KRC's first came (a new sequence), once the KRC commanded it is dropped unread
    assert _count(out, "malformed") == 1 and _count(out, "foreign") == 1 and _count(out, "out of order") == 1
    assert _count(out, "from foreign senders") == 1
    assert _count(out, "watchdog stops") == 1  # the silence: a protective stop after 20 periods
    assert "the link is gone" in out
    assert _count(out, "monitor violations") == 0 and _count(out, "fault steps") == 0
