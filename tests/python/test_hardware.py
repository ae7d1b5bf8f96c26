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

from seaic.hardware import EmulatorConfig, fri, run_emulator
from seaic.hardware.host import fri_host_executable, read_host_params, write_host_params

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


@pytest.mark.skipif(not os.path.exists(HOST), reason="the package was built without seaic-fri-host")
def test_the_hosts_params_file_carries_every_field_it_reads(tmp_path):
    """Python writes --params FILE.json (json), the host reads it (nlohmann/json, through the C++ field list) and
    prints what it will run with: every field comes back as written, and the host's list is Python's fields less
    the four it does not read. A key it does not know, a wrong size and a field it cannot take are refused."""
    import seaic
    from seaic.hardware.host import NOT_READ, host_params_dict

    p = seaic.ControllerParams.paper(7)
    p.gravity_compensation = False
    p.E_max, p.P_max = 0.7, 1.3
    p.K_t = np.diag([800.0, 900.0, 1000.0])
    p.K_c = 0.5 * (np.ones((3, 3)) - np.eye(3))
    rng = np.random.default_rng(1)
    a = rng.normal(size=(7, 7))
    p.B = a @ a.T + 10.0 * np.eye(7)
    p.tank_initial_energy = np.arange(7) + 10.0
    p.tank_max_energy = 30.0
    p.tank_policy = seaic.TankPolicy.shared
    p.torque_limit = np.full(7, 80.0)
    p.torque_rate_limit = 500.0
    p.K_q, p.q_rest = 2.0 * np.eye(7), np.linspace(-0.5, 0.5, 7)
    p.kinetic_energy_includes_armature = False
    p.wrench_feedforward = np.array([0.0, 0.0, 0.1, 1.0, 0.0, -2.0])
    p.tcp_speed_limit = 0.25
    p.velocity_noise = 0.01
    path = tmp_path / "params.json"
    write_host_params(p, path)
    got, expected = read_host_params(path, HOST), host_params_dict(p)
    assert set(got) == set(expected)  # the C++ list is Python's fields less NOT_READ
    assert set(seaic.ControllerParams.paper(7).as_dict()) - set(got) == set(NOT_READ)
    for key, value in expected.items():
        if isinstance(value, (list, float)) and key != "tank_policy":
            assert np.array_equal(np.atleast_1d(np.asarray(got[key], dtype=float)), np.atleast_1d(value)), key
        else:
            assert got[key] == value, key
    assert read_host_params(None, HOST)["E_max"] == 1.0  # without a file: the paper's
    path.write_text('{"E_max": 0.5, "bogus": 1}')
    with pytest.raises(RuntimeError, match="bogus: not a field"):
        read_host_params(path, HOST)
    path.write_text('{"K_t": [[1, 0, 0], [0, 1, 0]]}')
    with pytest.raises(RuntimeError, match="K_t: expected 3x3"):
        read_host_params(path, HOST)
    path.write_text('{"E_max": -1}')
    with pytest.raises(RuntimeError, match="E_max"):
        read_host_params(path, HOST)
    with_payload = p.copy()
    with_payload.payload = seaic.Payload(mass=1.0)
    with pytest.raises(ValueError, match="payload"):
        write_host_params(with_payload, path)


def _fri_run(params, duration: float, tmp_path) -> dict[str, np.ndarray]:
    """The paper's task through seaic-fri-host (--params) and the emulator (MuJoCo, lockstep): the host's log."""
    path, log = tmp_path / "params.json", tmp_path / "log.csv"
    write_host_params(params, path)
    host = _Host(
        "--duration", str(duration), "--reference", "paper", "--hold-periods", "100000",
        "--params", str(path), "--log", str(log),
    )  # fmt: skip
    run_emulator(EmulatorConfig(to=("127.0.0.1", host.port), duration=duration + 0.5, lockstep=True))
    status, out = host.finish()
    assert status == 0, out
    data = np.genfromtxt(log, delimiter=",", names=True)
    return {name: data[name] for name in data.dtype.names}


@needs_mujoco
@pytest.mark.skipif(not os.path.exists(HOST), reason="the package was built without seaic-fri-host")
@pytest.mark.parametrize("limits", ["off", "on"])
def test_fig7_through_fri_matches_the_same_run_in_process(limits, tmp_path):
    """One Fig. 7 part (20 s, as in the default 60 s run) on MuJoCo two ways: in-process (seaic's closed loop, q and
    q̇ exact, the controller adds gravity) and through FRI (the KRC's gravity compensation, float32 positions, q̇
    from their difference quotient). The same parameters, from one ControllerParams. Fig. 7's numbers (mean and SD
    of ‖e_t‖ and ‖e_o‖, max E_tot and P_c) agree within 2 %."""
    from seaic.experiments.common import RunConfig, lwr4_paper_setup, run_arm

    duration = 20.0
    _, params, _ = lwr4_paper_setup()
    params.position_noise, params.velocity_noise = 1e-6, 0.05  # the host's defaults, in both
    on = limits == "on"
    result = run_arm(
        "in-process",
        RunConfig(duration=duration, backend="mujoco", params=params.copy()),
        lambda t: {"part": 0, "energy_limit": on, "power_limit": on},
        [("part", 0.0, duration)],
        None,
    )
    inprocess = result.summary["parts"]["part"]
    fri_params = params.copy()
    fri_params.gravity_compensation = False  # the KRC's
    fri_params.energy_limit = fri_params.power_limit = on
    log = _fri_run(fri_params, duration, tmp_path)
    assert len(log["time"]) == int(duration * 1000) and np.all(log["fault"] == 0)
    through_fri = {
        "position_error_mean_m": np.mean(log["position_error"]),
        "position_error_sd_m": np.std(log["position_error"]),
        "orientation_error_mean_rad": np.mean(log["orientation_error"]),
        "orientation_error_sd_rad": np.std(log["orientation_error"]),
        "max_total_energy_J": np.max(log["total_energy"]),
        "max_controller_power_W": np.max(log["controller_power"]),
    }
    for key, value in through_fri.items():
        assert value == pytest.approx(inprocess[key], rel=0.005), (key, value, inprocess[key])  # 2 % asked; 1e-4 seen
    if on:
        assert through_fri["max_total_energy_J"] <= 1.0 + 1e-9 and through_fri["max_controller_power_W"] <= 2.0 + 1e-9
    else:
        assert through_fri["max_total_energy_J"] > 3.0  # the limits off: the task's own energy, well above E_max
    print(
        f"[fri/fig7] limits {limits}: " + ", ".join(f"{k} {v:.5g} / {inprocess[k]:.5g}" for k, v in through_fri.items())
    )
