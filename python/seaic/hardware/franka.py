"""seaic on a Franka arm (Panda, FR3) through ``pylibfranka``, libfranka's own Python bindings (PyPI).

The loop (``run_franka``), once per state the robot sends (1 kHz):

1. ``state, period = control.readOnce()`` (``Robot.start_torque_control()``'s active control): q, q̇ and the time
   since the last state on the robot's clock. A period longer than 1 ms means states were missed (this process was
   late); they are counted, and a gap of ``hold_periods`` or more starts a protective stop. libfranka itself stops
   the robot after 20 (``communication_constraints_violation``).
2. ``control_command_success_rate`` below ``min_success_rate`` starts a protective stop too.
3. ``Controller.step(q, q̇)``, with gravity compensation off (the robot adds its own: Franka's FCI documentation,
   "the robot compensates gravity and friction internally") and the maker's torque-rate limit,
   ``torque_rate_limit`` = 1000 N·m/s per joint (libfranka's rate_limiting.h, ``kMaxTorqueRate``), in the step
   itself: the tanks bill the torque that is sent, and the robot never sees a discontinuity it would stop for
   (``controller_torque_discontinuity``).
4. The independent ``EnergyMonitor`` on the same sample and torque.
5. ``control.writeOnce(Torques(τ))``.

At the end (``duration`` on the robot's clock) the loop starts a protective stop, steps until the arm is at rest
(``settle_time`` at most), and sends the last command with ``motion_finished``. A libfranka exception (a reflex, a
lost connection) ends the loop: the robot has stopped itself; the report says which and ``run_franka`` does not
recover (``Robot.automatic_error_recovery()`` is the operator's decision). See docs/hardware.md for the bring-up.

Not tried on a Franka: no robot here. The loop runs in the tests against ``seaic.hardware.franka_standin``, a
simulated Panda with pylibfranka's interface, and passes pylibfranka's own ``Torques`` to it when installed.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np

from .. import _core
from ..invariants import rate_limit_had_priority

#: N·m/s per joint: libfranka's rate_limiting.h ``kMaxTorqueRate``.
MAX_TORQUE_RATE = 1000.0
#: s: libfranka's control period (kDeltaT).
PERIOD = 1e-3
#: The states libfranka lets pass without a command before it stops the robot (communication_constraints_violation).
LIBFRANKA_LOST_LIMIT = 20


@dataclass
class FrankaConfig:
    """What run_franka does besides the controller's own parameters."""

    duration: float = 10.0  #: s on the robot's clock, then a protective stop and the end
    #: periods in one gap (missed states) that start a protective stop; below libfranka's own 20
    hold_periods: int = 10
    #: the robot's control_command_success_rate (over its last 100 commands) below which a protective stop starts
    min_success_rate: float = 0.9
    stop_category: int = 1  #: of every stop the loop starts (1: brake, then gravity compensation only)
    settle_time: float = 2.0  #: s the end's stop may take to bring the arm to rest before the motion is finished
    record: bool = False  #: keep every step's time, q, q̇, torque, energy and power in the report

    def validate(self) -> None:
        """@throws ValueError naming the field."""
        if not self.duration > 0.0:
            raise ValueError(f"duration: must be > 0 s, got {self.duration}")
        if not 1 <= self.hold_periods < LIBFRANKA_LOST_LIMIT:
            raise ValueError(f"hold_periods: must be in [1, {LIBFRANKA_LOST_LIMIT}), got {self.hold_periods}")
        if not 0.0 <= self.min_success_rate <= 1.0:
            raise ValueError(f"min_success_rate: must be in [0, 1], got {self.min_success_rate}")
        if self.stop_category not in (1, 2):
            raise ValueError(f"stop_category: must be 1 or 2, got {self.stop_category}")
        if not self.settle_time >= 0.0:
            raise ValueError(f"settle_time: must be >= 0 s, got {self.settle_time}")


@dataclass
class FrankaReport:
    """What the loop counted. Times in s."""

    steps: int = 0
    missed: int = 0  #: states missed (periods beyond 1 ms between two states)
    longest_gap: int = 0  #: the most periods between two states
    gap_stops: int = 0  #: protective stops for a gap of hold_periods or more
    success_rate_stops: int = 0  #: protective stops for a low control_command_success_rate
    fault_steps: int = 0  #: steps in the controller's fault state
    monitor_violations: int = 0
    #: of monitor_violations, those on steps where the torque-rate limit held the torque: the limit has priority
    #: over P_max (docs/controller.md, step 8), since the robot stops a motion whose torque jumps
    rate_held_violations: int = 0
    rate_limited_steps: int = 0  #: steps whose torque the torque-rate limit held back
    at_rest: bool = False  #: the end's stop brought the arm to rest within settle_time
    error: str = ""  #: the libfranka exception that ended the loop, or ""
    min_success_rate: float = 1.0
    max_total_energy: float = 0.0
    max_delivered_power: float = 0.0
    #: the loop's own timing, s: ``step`` (Controller.step), ``work`` (readOnce's return to writeOnce's), each with
    #: p50, p99, p99.9 and max
    timing: dict = dataclasses.field(default_factory=dict)
    log: dict = dataclasses.field(default_factory=dict)  #: record: per-step arrays

    @property
    def ok(self) -> bool:
        """No fault step, no monitor violation, no libfranka error, and the arm at rest at the end."""
        return self.fault_steps == 0 and self.monitor_violations == 0 and not self.error and self.at_rest


def franka_params(params: _core.ControllerParams) -> _core.ControllerParams:
    """A copy of ``params`` for libfranka's torque control: gravity compensation off (the robot adds it), the
    maker's torque-rate limit (unless a lower one is set), the period 1 ms."""
    p = params.copy()
    p.gravity_compensation = False
    p.torque_rate_limit = min(MAX_TORQUE_RATE, p.torque_rate_limit or MAX_TORQUE_RATE)
    p.period = PERIOD
    return p


def _check(controller: _core.Controller, config: FrankaConfig) -> None:
    config.validate()
    params = controller.params
    if controller.dof != 7:
        raise ValueError(f"dof: a Franka arm has 7 joints, the controller {controller.dof}")
    if params.gravity_compensation:
        raise ValueError("gravity_compensation: the robot adds gravity itself; use franka_params(params)")
    if params.torque_rate_limit is None or params.torque_rate_limit > MAX_TORQUE_RATE:
        raise ValueError(
            f"torque_rate_limit: must be set and <= {MAX_TORQUE_RATE} N m/s (libfranka's), "
            f"got {params.torque_rate_limit}"
        )


def _torques_type() -> Callable[[list], Any]:
    """pylibfranka's Torques when it is installed (a stand-in takes it too), else the stand-in's own."""
    try:
        from pylibfranka import Torques

        return Torques
    except ImportError:
        from .franka_standin import Torques as StandInTorques

        return StandInTorques


class _Timing:
    def __init__(self) -> None:
        self.step: list[float] = []
        self.work: list[float] = []

    def summary(self) -> dict:
        out = {}
        for name, values in (("step", self.step), ("work", self.work)):
            if values:
                v = np.asarray(values)
                out[name] = {p: float(np.percentile(v, q)) for p, q in (("p50", 50), ("p99", 99), ("p99.9", 99.9))}
                out[name]["max"] = float(v.max())
        return out


class _Loop:
    """One run's state: what the steps share."""

    def __init__(self, controller, monitor, config: FrankaConfig, report: FrankaReport):
        self.controller, self.monitor, self.config, self.report = controller, monitor, config, report
        self.t = 0.0
        self.stopped = False
        self.timing = _Timing()
        self.log: dict[str, list] = {k: [] for k in ("time", "q", "qd", "torque", "total_energy", "delivered_power")}

    def stop(self, counter: str) -> None:
        if not self.stopped:
            self.controller.protective_stop(self.config.stop_category)
            self.stopped = True
            setattr(self.report, counter, getattr(self.report, counter) + 1)

    def end_stop(self) -> None:
        """The end of the run: a protective stop that is not a fault (not counted)."""
        if not self.stopped:
            self.controller.protective_stop(self.config.stop_category)
            self.stopped = True

    def observe(self, state: Any, period: float) -> None:
        """Stages 1 and 2: the gap since the last state and the robot's success rate."""
        self.t += period
        gap = int(round(period / PERIOD))
        if gap > 1:
            self.report.missed += gap - 1
        self.report.longest_gap = max(self.report.longest_gap, gap)
        if gap >= self.config.hold_periods:
            self.stop("gap_stops")
        rate = float(state.control_command_success_rate)
        self.report.min_success_rate = min(self.report.min_success_rate, rate)
        if rate < self.config.min_success_rate:
            self.stop("success_rate_stops")

    def step(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Stages 3 and 4: the controller and the monitor on the same sample and torque."""
        began = time.perf_counter()
        tau = self.controller.step(q, qd)
        self.timing.step.append(time.perf_counter() - began)
        tel = self.controller.telemetry
        r = self.report
        r.steps += 1
        r.fault_steps += bool(tel.status.fault)
        r.rate_limited_steps += bool(tel.status.torque_rate_limit_active)
        r.max_total_energy = max(r.max_total_energy, float(tel.total_energy))
        r.max_delivered_power = max(r.max_delivered_power, float(tel.delivered_power))
        if self.monitor is not None and not self.monitor.update(self.t, q, qd, tau, tel.potential_energy):
            r.monitor_violations += 1
            r.rate_held_violations += rate_limit_had_priority(self.controller.params, tel.status)
        if self.config.record:
            for key, value in (("time", self.t), ("q", q), ("qd", qd), ("torque", tau.copy())):
                self.log[key].append(value)
            self.log["total_energy"].append(float(tel.total_energy))
            self.log["delivered_power"].append(float(tel.delivered_power))
        return tau


def run_franka(
    robot: Any,
    model: _core.RobotModel,
    controller: _core.Controller,
    monitor: Optional[_core.EnergyMonitor] = None,
    config: Optional[FrankaConfig] = None,
    reference: Optional[Callable[[float], np.ndarray]] = None,
) -> FrankaReport:
    """Torque control of a Franka arm (``pylibfranka.Robot`` or a stand-in with its interface) by ``controller``
    (built on ``model``) for ``config.duration`` s (see the module's comment for the loop). ``reference(t)``: the
    tip's reference pose (4×4) at t s after the start, or None to hold the tip pose of the first state. The
    controller and the monitor are reset at the first state's q.

    @throws ValueError naming what does not fit libfranka (dof, gravity_compensation, torque_rate_limit) or a bad
    config field, before the robot moves. A libfranka exception during the run is caught and in ``error``."""
    cfg = dataclasses.replace(config) if config is not None else FrankaConfig()
    _check(controller, cfg)
    torques = _torques_type()
    report = FrankaReport()
    loop = _Loop(controller, monitor, cfg, report)
    control = robot.start_torque_control()
    try:
        _run(control, model, loop, torques, reference)
    except Exception as e:  # noqa: BLE001 - a libfranka exception: the robot has stopped itself
        if type(e).__name__ not in ("ControlException", "NetworkException", "CommandException", "RealtimeException"):
            raise
        report.error = f"{type(e).__name__}: {e}"
    report.timing = loop.timing.summary()
    if cfg.record:
        report.log = {k: np.asarray(v) for k, v in loop.log.items()}
    return report


def _run(control: Any, model: _core.RobotModel, loop: _Loop, torques: Callable[[list], Any], reference) -> None:
    """The first state (reset, reference), the task, then the end's stop and the last command."""
    state, _ = control.readOnce()
    q = np.asarray(state.q, dtype=float)
    ctrl = loop.controller
    ctrl.set_reference(reference(0.0) if reference is not None else model.forward_kinematics(q))
    ctrl.reset(q)
    if loop.monitor is not None:
        loop.monitor.reset(q)
    cfg = loop.config
    end = cfg.duration + cfg.settle_time
    period = 0.0
    while True:
        began = time.perf_counter()
        loop.observe(state, period)
        if loop.t >= cfg.duration:
            loop.end_stop()
        if reference is not None and not loop.stopped:
            ctrl.set_reference(reference(loop.t + PERIOD))
        tau = loop.step(np.asarray(state.q, dtype=float), np.asarray(state.dq, dtype=float))
        command = torques(tau.tolist())
        tel = ctrl.telemetry
        done = loop.t >= cfg.duration and (not tel.status.stopping or loop.t >= end)
        if done:
            loop.report.at_rest = not tel.status.stopping
            command.motion_finished = True
        control.writeOnce(command)
        loop.timing.work.append(time.perf_counter() - began)
        if done:
            return
        state, duration = control.readOnce()
        period = duration.to_sec()


def panda_setup(
    E_max: Optional[float] = None,
    P_max: Optional[float] = None,  # noqa: N803 - the paper's names
) -> tuple[_core.RobotModel, _core.ControllerParams, _core.Controller, _core.EnergyMonitor]:
    """seaic's ``panda`` preset (the Franka Hand's fingers locked; Gaz et al. 2019's identified inertials) for
    libfranka: ``(model, params, controller, monitor)`` with franka_params applied and E_max, P_max (J, W) when
    given. @throws InvalidParameter naming a bad E_max or P_max."""
    from .. import robots

    preset = robots.get("panda")
    params = franka_params(preset.params)
    if E_max is not None:
        params.E_max = E_max
    if P_max is not None:
        params.P_max = P_max
    controller = _core.Controller(preset.model, params)
    monitor = _core.EnergyMonitor(preset.model, _core.MonitorConfig.from_params(params))
    return preset.model, params, controller, monitor


def connect(ip: str, ignore_realtime: bool = False) -> Any:
    """A ``pylibfranka.Robot`` at ``ip`` (``ignore_realtime``: RealtimeConfig.kIgnore, for a kernel without
    PREEMPT_RT; the loop's timing then shows what it costs). @throws ImportError if pylibfranka is missing."""
    import pylibfranka

    config = pylibfranka.RealtimeConfig.kIgnore if ignore_realtime else pylibfranka.RealtimeConfig.kEnforce
    return pylibfranka.Robot(ip, config)


def describe(report: FrankaReport) -> str:
    """The report in a few lines, as ``seaic franka`` prints it."""
    r = report
    lines = [
        f"franka: {r.steps} steps, {r.missed} states missed (longest gap {r.longest_gap} periods), "
        f"{r.gap_stops} gap stops, {r.success_rate_stops} success-rate stops (lowest rate {r.min_success_rate:.3f}), "
        f"{r.fault_steps} fault steps, {r.monitor_violations} monitor violations ({r.rate_held_violations} while the "
        f"rate limit held the torque), {r.rate_limited_steps} rate-limited steps",
        f"energy: max E_tot {r.max_total_energy:.6f} J, max delivered power {r.max_delivered_power:.6f} W; "
        + ("at rest at the end" if r.at_rest else "NOT at rest at the end"),
    ]
    for name, t in r.timing.items():
        lines.append(
            f"  {name:5s} p50 {1e6 * t['p50']:8.1f}  p99 {1e6 * t['p99']:8.1f}  p99.9 {1e6 * t['p99.9']:8.1f}  "
            f"max {1e6 * t['max']:8.1f} us"
        )
    if r.error:
        lines.append(f"ended by the robot: {r.error}")
    return "\n".join(lines)
