"""``seaic/Reach-v0``: a Gymnasium environment in which an agent commands the reference pose of a seaic-controlled
arm on MuJoCo, and seaic enforces every limit whatever the agent does.

- **Action** (``Box(-1, 1)``, 3 values, or 4 with ``stiffness_action``): the reference position, ``start + a ·
  workspace`` per axis (m, base frame; the start's orientation is held); with ``stiffness_action`` the fourth value
  sets the translational stiffness to ``K_t · (0.625 + 0.375 a)`` (a quarter to all of the preset's). The
  reference is what the controller pulls toward: the energy and power limits, the tanks and the monitor are the
  robot's own (its preset's ``E_max``, ``P_max``).
- **Observation** (``Box``, float64): q and q̇ (n each), the TCP position (3), the goal (3), the reference position
  (3), and E_tot/E_max, P_c/P_max, λ, β (4).
- **Reward**: −‖TCP − goal‖ (m), each step.
- **Termination**: the TCP within ``goal_tolerance`` of the goal, or a controller fault. **Truncation**: after
  ``max_episode_steps`` steps (the registration's 200).
- **Info**: ``total_energy``, ``controller_power`` (the largest over the step's control periods, J and W),
  ``monitor_violations`` (the independent monitor's samples in violation, over the episode), of them
  ``rate_held_violations`` (on steps where a torque-rate limit had priority over P_max: the Panda preset's
  1000 N·m/s; ``seaic.invariants.rate_limit_had_priority``), ``fault``, ``distance``.
- An action of the wrong shape or not finite is refused with ValueError (nothing is sent).

Each step runs ``frame_skip`` control periods (default 10: the agent at 100 Hz). The goal is drawn in the
workspace box around the start at every reset, from the reset's seed.
"""

from __future__ import annotations

import warnings
from typing import Optional

import gymnasium
import numpy as np
from gymnasium import spaces

import seaic

from .. import robots
from ..invariants import rate_limit_had_priority
from ..sim import Simulation


class ReachEnv(gymnasium.Env):
    """See the module's comment. ``robot``: a preset name; ``workspace``: the half-widths of the box the reference
    and the goal are in, m. @throws ValueError naming a bad argument."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        robot: str = "lwr4",
        frame_skip: int = 10,
        workspace: tuple[float, float, float] = (0.15, 0.15, 0.1),
        goal_tolerance: float = 0.02,
        stiffness_action: bool = False,
        backend: str = "mujoco",
    ):
        if frame_skip < 1:
            raise ValueError(f"frame_skip: must be >= 1, got {frame_skip}")
        if not (len(workspace) == 3 and all(w > 0 for w in workspace)):
            raise ValueError(f"workspace: three half-widths > 0 m expected, got {workspace}")
        if not goal_tolerance > 0:
            raise ValueError(f"goal_tolerance: must be > 0 m, got {goal_tolerance}")
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="seaic.RobotModel: lumped")
            self.robot = robots.get(robot)
        self.model = self.robot.model
        self.params = self.robot.params.copy()
        self.frame_skip = int(frame_skip)
        self.workspace = np.asarray(workspace, dtype=float)
        self.goal_tolerance = float(goal_tolerance)
        self.stiffness_action = bool(stiffness_action)
        self.sim = Simulation(self.robot.simulation_config(backend=backend, time_step=self.params.period))
        self.controller = seaic.Controller(self.model, self.params)
        self.monitor = seaic.EnergyMonitor(self.model, seaic.MonitorConfig.from_params(self.params))
        self.start = np.asarray(self.model.forward_kinematics(self.robot.q0))
        n = self.model.dof
        self.action_space = spaces.Box(-1.0, 1.0, shape=(4 if stiffness_action else 3,), dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(2 * n + 13,), dtype=np.float64)
        self._K_t = np.asarray(self.params.K_t, dtype=float)
        self._stiffness = 1.0
        self.goal = self.start[:3, 3].copy()
        self.reference = self.start.copy()
        self.t = 0.0
        self._violations = self._rate_held = 0

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        self.goal = self.start[:3, 3] + self.np_random.uniform(-1.0, 1.0, size=3) * self.workspace
        self.reference = self.start.copy()
        self.sim.reset(self.robot.q0)
        if self._stiffness != 1.0:
            self._set_stiffness(1.0)
        self.controller.set_reference(self.reference)
        self.controller.reset(self.robot.q0)
        self.monitor.reset(self.robot.q0)
        self._violations = self._rate_held = 0
        self.t = 0.0
        q, qd = self.sim.joint_state()
        tip = self.sim.tip_state()[0]
        return self._observation(q, qd, tip), {"distance": float(np.linalg.norm(tip - self.goal))}

    def step(self, action):
        a = np.asarray(action, dtype=float)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action: expected shape {self.action_space.shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action: not finite: {a}")
        a = np.clip(a, -1.0, 1.0)
        self.reference = self.start.copy()
        self.reference[:3, 3] += a[:3] * self.workspace
        if self.stiffness_action:
            self._set_stiffness(0.625 + 0.375 * float(a[3]))
        self.controller.set_reference(self.reference)
        energy = power = 0.0
        fault = False
        for _ in range(self.frame_skip):
            q, qd = self.sim.joint_state()
            tau = self.controller.step(q, qd)
            tel = self.controller.telemetry
            if not self.monitor.update(self.t, q, qd, tau, tel.potential_energy):
                self._violations += 1
                self._rate_held += rate_limit_had_priority(self.params, tel.status)
            energy, power = max(energy, tel.total_energy), max(power, tel.controller_power)
            fault = fault or bool(tel.status.fault)
            self.sim.step(tau)
            self.t += self.params.period
        q, qd = self.sim.joint_state()
        tip = self.sim.tip_state()[0]
        distance = float(np.linalg.norm(tip - self.goal))
        info = {
            "total_energy": energy,
            "controller_power": power,
            "monitor_violations": self._violations,
            "rate_held_violations": self._rate_held,
            "fault": fault,
            "distance": distance,
        }
        return self._observation(q, qd, tip), -distance, bool(distance < self.goal_tolerance or fault), False, info

    def close(self) -> None:
        self.sim.close()

    def _set_stiffness(self, scale: float) -> None:
        self._stiffness = scale
        self.params.K_t = scale * self._K_t
        self.controller.set_params(self.params)

    def _observation(self, q: np.ndarray, qd: np.ndarray, tip: np.ndarray) -> np.ndarray:
        tel = self.controller.telemetry
        p = self.params
        scalars = (tel.total_energy / p.E_max, tel.controller_power / p.P_max, tel.energy_scale, tel.damping_scale)
        out = np.concatenate((q, qd, tip, self.goal, self.reference[:3, 3], scalars))
        return np.nan_to_num(out, copy=False)  # a fault step's NaN telemetry: 0 in the observation
