"""A stand-in for a Franka Panda behind ``pylibfranka``: the classes and methods ``seaic.hardware.franka`` uses, with
pylibfranka's names (a test holds them to the installed pylibfranka's), on a simulated Panda (seaic's ``panda``
preset, MuJoCo or PyBullet). No robot here: it plays what Franka documents, not what a Panda measures.

What it plays, per 1 ms period (libfranka's facts: its documentation and rate_limiting.h):
- the robot's own gravity compensation (from the preset's model) plus the last command's ``tau_J``;
- ``readOnce()`` returns the state and the time since the last one (``Duration``); the first returns 0;
- a command whose torque changes faster than 1000 N·m/s on a joint (``kMaxTorqueRate``, with 1 % slack) ends the
  motion with ``ControlException`` (``controller_torque_discontinuity``), as the robot's does;
- ``gaps``: at the periods listed, the host "misses" that many states (the robot holds the last torque meanwhile and
  the next ``readOnce`` reports the longer time); 20 or more and the robot stops (``ControlException``,
  ``communication_constraints_violation``), as libfranka does;
- ``success_rate``: what ``control_command_success_rate`` reports, a function of the time (default 1).
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from typing import Callable, Optional

import numpy as np

from .. import robots
from ..sim import Simulation

MAX_TORQUE_RATE = 1000.0  #: N·m/s (libfranka's kMaxTorqueRate)
PERIOD = 1e-3
LOST_LIMIT = 20


class ControlException(RuntimeError):
    """pylibfranka.ControlException: the motion ended with the robot's reflex or a broken rule."""


class NetworkException(RuntimeError):
    """pylibfranka.NetworkException."""


class RobotMode(enum.IntEnum):
    """pylibfranka.RobotMode's members."""

    Other = 0
    Idle = 1
    Move = 2
    Guiding = 3
    Reflex = 4
    UserStopped = 5
    AutomaticErrorRecovery = 6


class Duration:
    """pylibfranka.Duration."""

    def __init__(self, seconds: float):
        self._seconds = float(seconds)

    def to_sec(self) -> float:
        return self._seconds


class Torques:
    """pylibfranka.Torques: ``tau_J`` (7 values, N·m) and ``motion_finished``."""

    def __init__(self, tau_J: Sequence[float]):  # noqa: N803 - pylibfranka's name
        if len(tau_J) != 7:
            raise TypeError(f"tau_J: 7 values expected, got {len(tau_J)}")
        self.tau_J = [float(v) for v in tau_J]
        self.motion_finished = False


class RobotState:
    """The pylibfranka.RobotState fields this stand-in fills: q, dq, tau_J (the commanded torque plus gravity, as
    the joint torque sensors would see it at rest), O_T_EE (column-major, like libfranka's), time,
    control_command_success_rate, robot_mode."""

    def __init__(self) -> None:
        self.q: list[float] = [0.0] * 7
        self.dq: list[float] = [0.0] * 7
        self.tau_J: list[float] = [0.0] * 7
        self.O_T_EE: list[float] = [0.0] * 16
        self.time = Duration(0.0)
        self.control_command_success_rate = 1.0
        self.robot_mode = RobotMode.Idle


class ActiveControlBase:
    """pylibfranka.ActiveControlBase for torque control: readOnce, writeOnce."""

    def __init__(self, robot: Robot):
        self._robot = robot

    def readOnce(self) -> tuple[RobotState, Duration]:  # noqa: N802 - pylibfranka's name
        return self._robot._read()

    def writeOnce(self, command) -> None:  # noqa: N802
        self._robot._write(command)


class Robot:
    """pylibfranka.Robot(robot_ip_address, realtime_config) on a simulated Panda. The keywords after them are the
    stand-in's: ``backend`` ("mujoco" or "pybullet"), ``q0`` (rad; the preset's by default), ``gaps`` ({period:
    states missed}) and ``success_rate`` (t → [0, 1])."""

    def __init__(
        self,
        robot_ip_address: str = "stand-in",
        realtime_config: object = None,
        *,
        backend: str = "mujoco",
        q0: Optional[Sequence[float]] = None,
        gaps: Optional[dict[int, int]] = None,
        success_rate: Optional[Callable[[float], float]] = None,
    ):
        self.robot_ip_address = robot_ip_address
        preset = robots.get("panda")
        self.model = preset.model  # the robot's own model: its gravity compensation
        self.sim = Simulation(preset.simulation_config(backend=backend, time_step=PERIOD))
        self.q0 = np.asarray(preset.q0 if q0 is None else q0, dtype=float)
        self.sim.reset(self.q0)
        self.gaps = dict(gaps or {})
        self.success_rate = success_rate or (lambda t: 1.0)
        self.period_index = 0  # periods since start_torque_control
        self.torque = np.zeros(7)  # the last command's tau_J
        self.active = False
        self.finished = False
        self.commands = 0
        self.max_torque_rate = 0.0  # N·m/s, the largest rate commanded
        self._pending = False  # a state was read and awaits its command

    # pylibfranka's Robot methods
    def start_torque_control(self) -> ActiveControlBase:
        if self.active:
            raise ControlException("a motion is already running")
        self.active, self.finished = True, False
        self.period_index = 0
        return ActiveControlBase(self)

    def read_once(self) -> RobotState:
        return self._state()

    def stop(self) -> None:
        self.active = False

    def close(self) -> None:
        """The stand-in's own: closes the simulator."""
        self.sim.close()

    # the simulated robot
    def _state(self) -> RobotState:
        s = RobotState()
        q, qd = self.sim.joint_state()
        s.q, s.dq = q.tolist(), qd.tolist()
        s.tau_J = (self.torque + np.asarray(self.model.gravity_torques(q))).tolist()
        s.O_T_EE = np.asarray(self.model.forward_kinematics(q)).flatten(order="F").tolist()
        t = self.period_index * PERIOD
        s.time = Duration(t)
        s.control_command_success_rate = float(self.success_rate(t))
        s.robot_mode = RobotMode.Move if self.active else RobotMode.Idle
        return s

    def _advance(self) -> None:
        q, _ = self.sim.joint_state()
        self.sim.step(np.asarray(self.model.gravity_torques(q)) + self.torque)
        self.period_index += 1

    def _read(self) -> tuple[RobotState, Duration]:
        if not self.active or self.finished:
            raise ControlException("no motion is running")
        if not self._pending and self.commands == 0 and self.period_index == 0:
            self._pending = True
            return self._state(), Duration(0.0)
        periods = 1 + self.gaps.get(self.period_index, 0)
        if periods - 1 >= LOST_LIMIT:
            self.active = False
            raise ControlException("communication_constraints_violation: the robot missed too many commands")
        for _ in range(periods):
            self._advance()
        self._pending = True
        return self._state(), Duration(periods * PERIOD)

    def _write(self, command) -> None:
        if not self._pending:
            raise ControlException("writeOnce without a readOnce before it")
        tau = np.asarray(command.tau_J, dtype=float)
        if tau.shape != (7,) or not np.all(np.isfinite(tau)):
            self.active = False
            raise ControlException("tau_J: 7 finite values expected")
        rate = float(np.max(np.abs(tau - self.torque))) / PERIOD
        self.max_torque_rate = max(self.max_torque_rate, rate)
        if rate > MAX_TORQUE_RATE * 1.01:
            self.active = False
            raise ControlException(f"controller_torque_discontinuity: {rate:.0f} N m/s > {MAX_TORQUE_RATE:.0f}")
        self.torque = tau
        self.commands += 1
        self._pending = False
        if command.motion_finished:
            self.finished = True
            self.active = False
