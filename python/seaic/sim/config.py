"""What a simulation loads: the arm (``SimulationConfig``), the plant options' physical ranges, a simulated hand
and the collision phantom. The defaults are the paper's arm, the LWR 4+ with its drives."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

BACKENDS = ("pybullet", "mujoco")


@dataclass
class Hand:
    """A simulated human hand: a spring-damper between the tool tip and a grasp point.

    ``grasp(t)`` returns the grasp point (3,) in the base frame, m; the force on the tip is
    ``stiffness (g − p_tip) − damping (v_tip − ġ)``, N, with ġ by central differences of ``grasp``.
    ``max_force`` caps its magnitude (a person's push), N.
    """

    grasp: Callable[[float], np.ndarray]
    stiffness: float = 300.0
    damping: float = 20.0
    max_force: float = 40.0

    def force(self, t: float, p_tip: np.ndarray, v_tip: np.ndarray) -> np.ndarray:
        h = 1e-4
        g = self.grasp(t)
        g_dot = (self.grasp(t + h) - self.grasp(t - h)) / (2 * h)
        f = self.stiffness * (g - p_tip) - self.damping * (v_tip - g_dot)
        norm = np.linalg.norm(f)
        if norm > self.max_force:
            f *= self.max_force / norm
        return f


@dataclass
class Phantom:
    """A plate of ``mass`` (kg) on a prismatic joint along ``direction`` (unit, base frame), held against a rigid
    support by a spring ``stiffness`` (N/m) with ``damping`` (N s/m), its face centred at ``face_center`` (m, base
    frame) at rest; gravity along the joint is compensated, so the spring carries the contact alone. The
    collision bench's ISO/TS 15066-like measuring device (``seaic.collision``)."""

    face_center: Sequence[float]
    direction: Sequence[float]
    stiffness: float
    mass: float
    damping: float
    half_size: float = 0.08  #: m, half the plate's width
    thickness: float = 0.01  #: m


#: The physical range of each plant option (field: (lowest, highest, unit)). A value outside it is refused by name
#: (``check_plant_value``: every Simulation at load, the command line with exit 2): no one means it, and a run on
#: it only reports numbers of an impossible arm (1e300 N m of friction made a "tank balance error" of 2.5e5 J).
#: The upper ends are an order of magnitude above real arms: cobot joints have a few N m of Coulomb friction,
#: reflected rotor inertias of at most a few kg m² (``docs/robots.md``), and PyBullet's link damping is a
#: coefficient whose default is 0.04.
PLANT_RANGES: dict[str, tuple[float, float, str]] = {
    "joint_friction": (0.0, 100.0, "N m"),
    "joint_damping": (0.0, 1000.0, "N m s/rad"),
    "link_damping": (0.0, 1.0, ""),
    "drive_inertia": (0.0, 100.0, "kg m^2"),
    "drive_inertia_scale": (0.0, 10.0, ""),
}


def check_plant_value(name: str, value: float) -> None:
    """@throws ValueError naming ``name`` if ``value`` is not finite or outside ``PLANT_RANGES[name]``."""
    lo, hi, unit = PLANT_RANGES[name]
    if not (np.isfinite(value) and lo <= value <= hi):
        where = f"[{lo:g}, {hi:g}]" + (f" {unit}" if unit else "")
        raise ValueError(f"{name}: {value:g} is outside its physical range {where}")


@dataclass
class SimulationConfig:
    """What a ``Simulation`` loads and how. The defaults are the paper's arm: the LWR 4+ with its drives."""

    #: "pybullet" (the default) or "mujoco" (exact drive armature; ``seaic.sim_mujoco``)
    backend: str = "pybullet"
    urdf_path: Optional[str] = None  #: None: the LWR 4+ shipped with seaic (``seaic.LWR4_URDF``)
    tip_link: Optional[str] = None  #: the link the controller's tip is on; None: ``lwr_7_link`` (LWR only)
    #: the chain's first link; None: the URDF's root (the fixed base). Joints above it are held.
    base_link: Optional[str] = None
    time_step: float = 1e-3  #: s
    gui: bool = False
    #: reflected rotor inertia, kg m²: a mapping joint name -> value, or one value per ``joint_names`` entry.
    #: None: the LWR's drives (``LWR4_DRIVE_INERTIA``) when ``urdf_path`` is None, none for any other URDF.
    drive_inertia: Optional[Mapping[str, float] | Sequence[float]] = None
    #: the controlled joints in the controller's order; None: the movable joints from ``base_link`` to
    #: ``tip_link``, in chain order (what ``RobotModel`` controls)
    joint_names: Optional[Sequence[str]] = None
    #: positions, rad or m, at which movable joints outside ``joint_names`` are held (PyBullet position motors,
    #: so gripper fingers and other branches stay where the controller's model locked them); None or a missing
    #: name: 0 clamped into the joint's limits, as ``RobotModel`` locks them by default
    locked_joints: Optional[Mapping[str, float]] = None
    #: 4x4 pose of the controller's TCP in the tip link's frame (``RobotModel.tool``): forces and
    #: ``tip_state`` refer to it; None: the tip link's origin
    tool: Optional[np.ndarray] = None
    #: a ``seaic.Payload`` fixed to the tip (in the tip frame: the tip link moved by ``tool``), loaded with the
    #: arm; None: none. (The controller's payload can change at run time; the simulated one is fixed at load.)
    payload: Optional[object] = None
    #: radius of a sphere, m, put at the TCP as collision geometry (the contact point of the collision bench);
    #: 0: none (the URDF's own collision shapes only)
    collider_radius: float = 0.0
    phantom: Optional[Phantom] = None  #: a collision phantom in the world (the bench's), or None
    joint_damping: float = 0.0  #: N m s/rad, viscous damping in the controlled joints
    #: Coulomb joint friction, N m: −f tanh(q̇ / 0.01 rad/s) is added to the applied torque
    joint_friction: float = 0.0
    link_damping: float = 0.0  #: PyBullet's linear and angular link damping (its default 0.04; MuJoCo has none)
    gravity: Sequence[float] = (0.0, 0.0, -9.81)  #: m/s², world (= base) frame

    @classmethod
    def for_model(
        cls,
        model,
        urdf_path: str,
        drive_inertia: Optional[Sequence[float] | np.ndarray] = None,
        tip_link: Optional[str] = None,
        **fields,
    ) -> SimulationConfig:
        """The simulation of the arm a ``RobotModel`` was loaded from: its joints (by name, in chain order),
        its locked joints at their locked positions, its tool. ``drive_inertia`` (one value per model joint,
        kg m²; None: none) is put into the simulated links. ``tip_link``: the URDF link carrying the model's
        tip (None: ``model.tip_link``; give it when the model's tip is a tool added at load)."""
        names = list(model.joint_names)
        return cls(
            urdf_path=urdf_path,
            tip_link=tip_link if tip_link is not None else model.tip_link,
            base_link=model.base_link,
            joint_names=names,
            drive_inertia=dict(zip(names, drive_inertia)) if drive_inertia is not None else {},
            locked_joints=dict(model.locked_joints),
            tool=np.asarray(model.tool),
            **fields,
        )
