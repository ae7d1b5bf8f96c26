"""A KRC 2 with FRI 1.0 for tests and for users without a robot: the LWR 4+ simulated (MuJoCo: the drives as
armature, exact; or PyBullet), one measurement datagram per period to a remote, the remote's answer applied.

What it plays (from ../shared/design/fri.md and how FRI users run torque control):
- joint impedance mode with the KRC's gravity compensation: the arm gets G(q) (the KRC's model: seaic's LWR 4+) plus
  the last answer's ``addJntTrq`` (its stiffness and damping must be 0: anything else is refused as a protocol
  error and counted); an answer that does not arrive by the next period leaves the last torque held;
- monitor mode first (the arm held by the KRC's own position control), then command mode once the quality is ok
  for ``monitor_time``; back to monitor mode if it falls below bad, as the KRC drops out of command mode;
- the quality from the answer rate over the last 100 measurements: ≥ 0.98 perfect, ≥ 0.85 ok, ≥ 0.6 bad, else
  unacceptable (the thresholds are this emulator's choice, so that 5 % random loss stays ok: KUKA does not publish
  the KRC's);
- packet loss (a measurement not sent, with probability ``loss``) and delay spikes (``delay`` s before a
  measurement is sent, with probability ``delay_share``), drawn from ``seed``.

``lockstep``: wait for each answer (up to ``answer_timeout`` s) instead of the wall clock's next period, so that a
test on a busy machine is deterministic; off, it keeps 1 kHz by the wall clock (a late answer counts as missed).
"""

from __future__ import annotations

import dataclasses
import socket
import time
from collections import deque
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .._core import RobotModel
from .._lwr4 import LWR4_TIP, LWR4_URDF
from ..robots import ELBOW_LOW
from ..sim import Simulation, SimulationConfig
from . import fri


@dataclass
class EmulatorConfig:
    to: tuple[str, int] = ("127.0.0.1", 49938)  #: the remote (host) address
    port: int = 0  #: this KRC's own UDP port (0: one the system picks)
    sim: str = "mujoco"  #: "mujoco" or "pybullet"
    duration: float = 10.0  #: s of simulated time
    period: float = 1e-3  #: s
    q0: Optional[np.ndarray] = None  #: the start, rad (None: the paper's elbow-low posture)
    loss: float = 0.0  #: probability that a measurement is not sent
    delay: float = 0.0  #: s, the length of a delay spike
    delay_share: float = 0.0  #: probability that a measurement is delayed by ``delay``
    monitor_time: float = 0.1  #: s in monitor mode with a good answer rate before command mode
    lockstep: bool = False
    answer_timeout: float = 2.0  #: s, lockstep's wait for each answer
    #: s without any answer after which the emulator ends (the host is gone); None: run the whole duration
    quit_after_silence: Optional[float] = 1.0
    #: at this period, also send from the KRC's own socket a short datagram, one with a foreign id and the previous
    #: measurement again (a remote must count and ignore each); None: never
    junk_at: Optional[int] = None
    seed: int = 0

    def validate(self) -> None:
        if self.sim not in ("mujoco", "pybullet"):
            raise ValueError(f"sim: {self.sim!r} is not 'mujoco' or 'pybullet'")
        for name in ("loss", "delay_share"):
            if not 0.0 <= getattr(self, name) < 1.0:
                raise ValueError(f"{name}: must be in [0, 1), got {getattr(self, name)}")
        for name in ("duration", "period", "answer_timeout"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)}")
        if not 0.0 <= self.delay < 1.0:
            raise ValueError(f"delay: must be in [0, 1) s, got {self.delay}")


@dataclass
class EmulatorReport:
    """What the emulator saw. Counts are of measurements (periods)."""

    periods: int = 0
    sent: int = 0
    dropped: int = 0  #: measurements not sent (loss)
    delayed: int = 0
    answered: int = 0  #: answers to the measurement of their period
    late: int = 0  #: answers that came after their period (ignored)
    foreign: int = 0  #: datagrams that were not a command
    refused: int = 0  #: commands with stiffness or damping not 0 (a remote not in torque control)
    command_periods: int = 0  #: periods in command mode
    dropped_to_monitor: int = 0  #: times command mode was left for a low quality
    ended_by_silence: bool = False
    junk: int = 0  #: junk datagrams sent (junk_at)
    overruns: int = 0  #: times this emulator fell more than a period behind its 1 kHz schedule and restarted it
    final_q: list[float] = dataclasses.field(default_factory=list)
    max_speed: float = 0.0  #: rad/s, the largest joint speed seen
    time: list[float] = dataclasses.field(default_factory=list)
    q: list[list[float]] = dataclasses.field(default_factory=list)


def _quality(rate: float) -> int:
    if rate >= 0.98:
        return fri.QUALITY_PERFECT
    if rate >= 0.85:
        return fri.QUALITY_OK
    if rate >= 0.6:
        return fri.QUALITY_BAD
    return fri.QUALITY_UNACCEPTABLE


def lwr4() -> RobotModel:
    """The LWR 4+'s links (no drives: the KRC's gravity compensation needs only the links)."""
    return RobotModel.from_urdf_file(LWR4_URDF, "lwr_base_link", LWR4_TIP)


class _Krc:
    """The KRC's state between periods."""

    def __init__(self, cfg: EmulatorConfig):
        self.cfg = cfg
        self.model = lwr4()  # the KRC's own model, for its gravity compensation
        q0 = np.asarray(cfg.q0 if cfg.q0 is not None else ELBOW_LOW, dtype=float)
        self.sim = Simulation(SimulationConfig(backend=cfg.sim, time_step=cfg.period))
        self.sim.reset(q0)
        self.hold = q0.copy()  # the KRC's position control target in monitor mode
        self.torque = np.zeros(fri.JOINTS)
        self.answers: deque[bool] = deque(maxlen=100)
        self.state = fri.STATE_MONITOR
        self.good_since: Optional[float] = None
        self.rng = np.random.default_rng(cfg.seed)
        self.last_sent: Optional[bytes] = None

    def rate(self) -> float:
        return sum(self.answers) / len(self.answers) if self.answers else 0.0

    def advance(self) -> None:
        q, qd = self.sim.joint_state()
        gravity = np.asarray(self.model.gravity_torques(q))
        if self.state == fri.STATE_COMMAND:
            tau = gravity + self.torque
        else:  # the KRC's own position control holds the arm
            tau = gravity + 800.0 * (self.hold - q) - 40.0 * qd
        self.sim.step(tau)

    def switch_mode(self, t: float, report: EmulatorReport) -> None:
        rate = self.rate()
        if self.state == fri.STATE_MONITOR:
            if len(self.answers) >= 20 and _quality(rate) >= fri.QUALITY_OK:
                self.good_since = t if self.good_since is None else self.good_since
                if t - self.good_since >= self.cfg.monitor_time:
                    self.state = fri.STATE_COMMAND
                    self.torque[:] = 0.0
            else:
                self.good_since = None
        elif _quality(rate) < fri.QUALITY_BAD:
            self.state = fri.STATE_MONITOR
            self.hold, _ = self.sim.joint_state()
            self.good_since = None
            report.dropped_to_monitor += 1


def _measurement(krc: _Krc, k: int, t: float) -> bytes:
    q, _ = krc.sim.joint_state()
    m = fri.Measurement(send_sequence=k, timestamp=t, state=krc.state, quality=_quality(krc.rate()))
    m.measurement_period = m.command_period = krc.cfg.period
    m.answer_rate = krc.rate()
    m.data["measured_joint_position"] = q
    m.data["gravity"] = np.asarray(krc.model.gravity_torques(q))
    return fri.encode_measurement(m)


def _take_answer(krc: _Krc, data: bytes, expected: int, report: EmulatorReport) -> bool:
    """Applies an answer to measurement ``expected``; True if it was that answer."""
    c = fri.decode_command(data)
    if c is None:
        report.foreign += 1
        return False
    if c.reflected_sequence != expected & 0xFFFF:
        report.late += 1
        return False
    if np.any(c.data["joint_stiffness"] != 0.0) or np.any(c.data["joint_damping"] != 0.0):
        report.refused += 1
        return True  # answered, but not in torque control: its torque is not applied
    if c.flags & fri.FLAG_JOINT_TORQUE:
        krc.torque = c.data["added_joint_torque"].copy()
    return True


def _exchange(sock: socket.socket, krc: _Krc, k: int, t: float, start: float, report: EmulatorReport) -> bool:
    """Period k's measurement out (or lost, or late by a delay spike) and its answer in. True if answered."""
    cfg = krc.cfg
    if krc.rng.random() < cfg.loss:
        report.dropped += 1
        return False
    if cfg.delay > 0.0 and krc.rng.random() < cfg.delay_share:
        report.delayed += 1
        time.sleep(cfg.delay)
    measurement = _measurement(krc, k, t)
    if cfg.junk_at == k and krc.last_sent is not None:
        for junk in (b"\x06\x20\x01", bytes(fri.COMMAND.size), krc.last_sent):
            sock.sendto(junk, cfg.to)
        report.junk = 3
    sock.sendto(measurement, cfg.to)
    krc.last_sent = measurement
    report.sent += 1
    sent = time.monotonic()
    # The answer is due by the next period; an emulator that sent late itself still gives it most of a period.
    deadline = sent + cfg.answer_timeout if cfg.lockstep else max(start + (k + 1) * cfg.period, sent + 0.9 * cfg.period)
    while True:
        left = deadline - time.monotonic()
        if left <= 0.0:
            return False
        sock.settimeout(left)
        try:
            data, _ = sock.recvfrom(2048)
        except socket.timeout:
            return False
        if _take_answer(krc, data, k, report):
            return True


def run_emulator(
    config: Optional[EmulatorConfig] = None,
    on_ready: Optional[Callable[[int], None]] = None,
    record: bool = False,
    on_period: Optional[Callable[[int], None]] = None,
) -> EmulatorReport:
    """Plays the KRC for ``config.duration`` s; ``on_ready(port)`` is called once the socket is bound, ``on_period(k)``
    before period k's measurement is sent. ``record``: keep the time and q of every period in the report."""
    cfg = dataclasses.replace(config) if config is not None else EmulatorConfig()
    cfg.validate()
    krc = _Krc(cfg)
    report = EmulatorReport()
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind(("0.0.0.0", cfg.port))
        if on_ready is not None:
            on_ready(sock.getsockname()[1])
        last_answer = start = time.monotonic()
        for k in range(int(round(cfg.duration / cfg.period))):
            t = k * cfg.period
            krc.advance()
            krc.switch_mode(t, report)
            report.periods += 1
            report.command_periods += krc.state == fri.STATE_COMMAND
            q, qd = krc.sim.joint_state()
            report.max_speed = max(report.max_speed, float(np.max(np.abs(qd))))
            if record:
                report.time.append(t)
                report.q.append(q.tolist())
            if on_period is not None:
                on_period(k)
            answered = _exchange(sock, krc, k, t, start, report)
            if not cfg.lockstep:  # the next period starts on the clock, however early the answer came
                behind = time.monotonic() - (start + (k + 1) * cfg.period)
                if behind > cfg.period:  # this process fell behind its own schedule: start it again from now
                    start += behind
                    report.overruns += 1
                time.sleep(max(0.0, start + (k + 1) * cfg.period - time.monotonic()))
            krc.answers.append(answered)
            if answered:
                report.answered += 1
                last_answer = time.monotonic()
            elif cfg.quit_after_silence is not None and time.monotonic() - last_answer > cfg.quit_after_silence:
                report.ended_by_silence = True
                break
        report.final_q = krc.sim.joint_state()[0].tolist()
    finally:
        sock.close()
        krc.sim.close()
    return report
