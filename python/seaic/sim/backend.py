"""The interface every simulator backend offers (``SimulationBackend``), with what they share: the configuration
resolved and checked, the URDF copy they load, the drives by joint name, forces at the TCP."""

from __future__ import annotations

import dataclasses
import os
import tempfile
from collections.abc import Mapping
from typing import Optional

import numpy as np

from .. import _core
from .._lwr4 import LWR4_DRIVE_INERTIA, LWR4_TIP, LWR4_URDF
from .config import Hand, SimulationConfig, check_plant_value
from .urdf_edit import write_urdf_copy


class SimulationBackend:
    """What every backend offers: the controlled joints' state, the simulator's own mass matrix, the TCP's
    state, forces at the TCP (a constant force and a simulated hand), stepping, the collision phantom."""

    joint_names: list[str]
    n: int

    def __init__(self, config: SimulationConfig | None, overrides: dict):
        self.config = dataclasses.replace(config) if config is not None else SimulationConfig()
        for k, v in overrides.items():
            if not hasattr(self.config, k):
                raise TypeError(f"unexpected keyword argument '{k}'")
            setattr(self.config, k, v)
        for name in ("joint_friction", "joint_damping", "link_damping"):
            check_plant_value(name, float(getattr(self.config, name)))
        self._tmpdir: Optional[tempfile.TemporaryDirectory] = None
        self._resolve_defaults()
        self.time = 0.0
        self.tip_force = np.zeros(3)
        self.hand: Optional[Hand] = None
        self.last_hand_force = np.zeros(3)
        c = self.config
        tool = np.eye(4) if c.tool is None else np.asarray(c.tool, dtype=float).reshape(4, 4)
        self.tool_offset = tool[:3, 3].copy()

    def _load_or_close(self) -> None:
        """Loads the scene (the backend's ``_load``); on any error releases what was made, then re-raises."""
        try:
            self._load()
        except Exception:
            self.close()
            raise

    def _load(self) -> None:
        raise NotImplementedError

    # ------------------------------------------------------------------ what a backend implements
    def reset(self, q, qd=None) -> None:
        """Puts the controlled joints at (q, q̇) (q̇ default 0), the held ones where they are held; time 0."""
        raise NotImplementedError

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured (q, q̇) of the controlled joints, rad and rad/s."""
        raise NotImplementedError

    def mass_matrix(self, q) -> np.ndarray:
        """The simulator's own joint-space mass matrix at q (the controlled joints), kg m²."""
        raise NotImplementedError

    def tip_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The TCP's position and velocity in the world (= base) frame, m and m/s."""
        raise NotImplementedError

    def phantom_state(self) -> tuple[float, float]:
        """The phantom plate's displacement (> 0: pushed away from its rest) and speed, m and m/s."""
        raise NotImplementedError

    def distance_to_robot(self, point, direction, length: float = 0.5) -> float:
        """How far from ``point`` along ``direction`` the robot's surface reaches (a ray cast from ``length``
        ahead back towards ``point``), m. Raises ValueError if the robot has no surface on that line."""
        raise NotImplementedError

    def _advance(self, torque: np.ndarray, force: np.ndarray) -> None:
        """One time step with the joint torques and the force at the TCP (base frame)."""
        raise NotImplementedError

    # ------------------------------------------------------------------ shared
    def set_tip_force(self, force) -> None:
        """A force (3,), N, in the base frame, applied at the TCP (``tip_state``) at every step until changed."""
        self.tip_force = np.asarray(force, dtype=float).reshape(3)

    def attach_hand(self, hand: Optional[Hand]) -> None:
        self.hand = hand

    def external_force(self) -> np.ndarray:
        """The total force (3,), N, that the next step applies at the tip (tip force plus hand)."""
        f = self.tip_force.copy()
        if self.hand is not None:
            p, v = self.tip_state()
            self.last_hand_force = self.hand.force(self.time, p, v)
            f += self.last_hand_force
        else:
            self.last_hand_force = np.zeros(3)
        return f

    def step(self, torque, external_force=None) -> None:
        """Applies the joint torque (n,), N m (less the configured Coulomb friction), and the external force at
        the TCP for one time step."""
        f = self.external_force() if external_force is None else np.asarray(external_force, dtype=float).reshape(3)
        torque = np.asarray(torque, dtype=float)
        if self.config.joint_friction > 0.0:
            _, qd = self.joint_state()
            torque = torque - self.config.joint_friction * np.tanh(qd / 0.01)
        self._advance(torque, f)
        self.time += self.config.time_step

    def close(self) -> None:
        if self._tmpdir is not None:
            self._tmpdir.cleanup()
            self._tmpdir = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def _resolve_defaults(self) -> None:
        c = self.config
        if c.urdf_path is None:
            c.urdf_path = LWR4_URDF
            c.tip_link = LWR4_TIP if c.tip_link is None else c.tip_link
            if c.drive_inertia is None:  # by name (the URDF's joints from base to tip), whatever joint_names says
                joints = _core.RobotModel.from_urdf_file(LWR4_URDF, "lwr_base_link", LWR4_TIP).joint_names
                c.drive_inertia = dict(zip(joints, LWR4_DRIVE_INERTIA))
        if c.tip_link is None:
            raise ValueError(f"tip_link: required for {c.urdf_path} (the link the controller's tip is on)")

    def _urdf_copy(self, drives: Mapping[str, float], **extra) -> str:
        """The URDF as this backend loads it (see ``write_urdf_copy``), in a temporary folder of its own."""
        c = self.config
        self._tmpdir = tempfile.TemporaryDirectory(prefix="seaic-sim-")
        return write_urdf_copy(
            str(c.urdf_path),
            drives,
            os.path.join(self._tmpdir.name, "arm.urdf"),
            payload=c.payload,
            payload_parent=c.tip_link,
            payload_frame=None if c.tool is None else np.asarray(c.tool, dtype=float).reshape(4, 4),
            collider_radius=c.collider_radius,
            **extra,
        )

    def _drives_by_name(self) -> dict[str, float]:
        c = self.config
        drives = c.drive_inertia if c.drive_inertia is not None else {}
        if not isinstance(drives, Mapping):
            if c.joint_names is None:
                raise ValueError("drive_inertia: a sequence needs joint_names (or give a mapping joint -> value)")
            if len(drives) != len(c.joint_names):
                raise ValueError(
                    f"drive_inertia: expected {len(c.joint_names)} values (one per joint of joint_names), "
                    f"got {len(drives)}"
                )
            drives = dict(zip(c.joint_names, drives))
        out = {str(k): float(v) for k, v in drives.items()}
        for name, value in out.items():
            try:
                check_plant_value("drive_inertia", value)
            except ValueError as e:
                raise ValueError(f"{e} (joint '{name}')") from None
        return out
