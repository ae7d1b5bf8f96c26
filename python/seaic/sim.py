"""A PyBullet torque-control harness for any arm that seaic can load.

The simulated arm is loaded from the same URDF as the controller's model, optionally with the drives'
rotor inertia added (PyBullet has no armature parameter; see ``urdf_with_drive_inertia``). PyBullet's
defaults are overridden where they would falsify a torque-control experiment: its velocity motors are
disabled, link and joint damping are set to zero (or to what is asked), the time step is 1 ms, and the
inertia comes from the file (``URDF_USE_INERTIA_FROM_FILE``), and a link without ``<inertial>`` weighs
nothing (PyBullet's default would be 1 kg). The controlled joints are the base→tip chain, by name in chain
order; every other movable joint (gripper fingers, other branches) is held where the controller's model
locks it. Measured q and q̇ come from PyBullet's
joint states; forces can be applied at the tool tip, and a simulated human hand (a spring-damper between
the tip and a moving grasp point) can be attached.

Frames: the robot's base link is placed at the world origin, so world coordinates are base coordinates.
"""

from __future__ import annotations

import dataclasses
import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from . import LWR4_URDF
from .robots import LWR4_DRIVE_INERTIA


def urdf_with_drive_inertia(urdf_path: str, drive_inertia: Mapping[str, float], out_path: str) -> str:
    """Writes a copy of a URDF whose named joints' child links carry a rotor-like inertia.

    ``drive_inertia`` maps joint names to the reflected rotor inertia I_a, kg m². For joint i with axis a (in
    its child link's frame) the tensor gains ``I_a`` about a and ``I_a / 2`` about the two perpendicular axes
    (``I_a (I + a aᵀ) / 2``): a rigid, axisymmetric rotor, so the tensor stays physical (adding ``I_a`` about
    the axis alone breaks the triangle inequality, and PyBullet then silently zeroes the link's inertia).
    Mass and centre of mass are unchanged, so gravity is too. A link without ``<inertial>`` gets an explicit
    zero one (PyBullet would give it 1 kg and 1 kg m²). Relative mesh and ``package://`` file names are
    rewritten as absolute paths, so the copy finds the original's meshes from anywhere. Returns ``out_path``.

    Raises ValueError naming the joint when a name is not a movable joint, a value is negative or not
    finite, or the child link has no inertial.
    """
    return _write_urdf_copy(urdf_path, drive_inertia, out_path)


def _write_urdf_copy(
    urdf_path: str,
    drive_inertia: Mapping[str, float],
    out_path: str,
    payload=None,
    payload_parent: Optional[str] = None,
    payload_frame: Optional[np.ndarray] = None,
    collider_radius: float = 0.0,
) -> str:
    """``urdf_with_drive_inertia``, and a payload (``seaic.Payload``) as a link fixed to ``payload_parent`` at
    ``payload_frame`` (4x4, in that link's frame: the controller's tip frame)."""
    tree = ET.parse(urdf_path)
    root = tree.getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    movable = {
        j.get("name"): j for j in root.findall("joint") if j.get("type") in ("revolute", "continuous", "prismatic")
    }
    unknown = [name for name in drive_inertia if name not in movable]
    if unknown:
        raise ValueError(f"drive_inertia: {unknown} are not movable joints of {urdf_path}")
    for name, ia in drive_inertia.items():
        if not np.isfinite(ia) or ia < 0:
            raise ValueError(f"drive_inertia: must be finite and >= 0, got {ia} for joint '{name}'")
        if ia > 0:
            _add_rotor(movable[name], links, float(ia))
    for link in root.findall("link"):  # PyBullet gives a link without <inertial> 1 kg and 1 kg m²: give it 0
        if link.find("inertial") is None:
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "mass", value="0")
            ET.SubElement(inertial, "inertia", ixx="0", iyy="0", izz="0", ixy="0", ixz="0", iyz="0")
    if payload is not None and payload.mass > 0.0:
        if payload_parent not in links:
            raise ValueError(f"payload: '{payload_parent}' is not a link of {urdf_path}")
        _add_payload_link(root, str(payload_parent), np.eye(4) if payload_frame is None else payload_frame, payload)
    if collider_radius > 0.0:
        if payload_parent not in links:
            raise ValueError(f"collider: '{payload_parent}' is not a link of {urdf_path}")
        _add_collider_link(
            root, str(payload_parent), np.eye(4) if payload_frame is None else payload_frame, collider_radius
        )
    _absolute_mesh_paths(root, os.path.dirname(os.path.abspath(urdf_path)))
    tree.write(out_path)
    return out_path


def _add_payload_link(root: ET.Element, parent: str, frame: np.ndarray, payload) -> None:
    """A link ``seaic_payload`` fixed to ``parent`` at ``frame``, carrying the payload's mass, CoM and inertia."""
    R = np.asarray(frame)[:3, :3]
    link = ET.SubElement(root, "link", name="seaic_payload")
    inertial = ET.SubElement(link, "inertial")
    com = np.asarray(payload.com)
    ET.SubElement(inertial, "origin", xyz=" ".join(repr(float(v)) for v in com), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=repr(float(payload.mass)))
    I = np.asarray(payload.inertia)
    if np.max(np.abs(I)) == 0.0:  # a point mass: PyBullet wants a tensor it can invert (1e-9 kg m² is nothing)
        I = 1e-9 * np.eye(3)
    ET.SubElement(
        inertial,
        "inertia",
        ixx=repr(float(I[0, 0])),
        iyy=repr(float(I[1, 1])),
        izz=repr(float(I[2, 2])),
        ixy=repr(float(I[0, 1])),
        ixz=repr(float(I[0, 2])),
        iyz=repr(float(I[1, 2])),
    )
    joint = ET.SubElement(root, "joint", name="seaic_payload_joint", type="fixed")
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link="seaic_payload")
    rpy = _matrix_rpy(R)
    ET.SubElement(
        joint,
        "origin",
        xyz=" ".join(repr(float(v)) for v in np.asarray(frame)[:3, 3]),
        rpy=" ".join(repr(float(v)) for v in rpy),
    )


def _add_collider_link(root: ET.Element, parent: str, frame: np.ndarray, radius: float) -> None:
    """A massless link ``seaic_tool_collider``: a sphere of ``radius`` centred at ``frame`` (the TCP)."""
    link = ET.SubElement(root, "link", name="seaic_tool_collider")
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "mass", value="0")
    ET.SubElement(inertial, "inertia", ixx="0", iyy="0", izz="0", ixy="0", ixz="0", iyz="0")
    collision = ET.SubElement(link, "collision")
    geometry = ET.SubElement(collision, "geometry")
    ET.SubElement(geometry, "sphere", radius=repr(float(radius)))
    joint = ET.SubElement(root, "joint", name="seaic_tool_collider_joint", type="fixed")
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link="seaic_tool_collider")
    ET.SubElement(
        joint,
        "origin",
        xyz=" ".join(repr(float(v)) for v in np.asarray(frame)[:3, 3]),
        rpy=" ".join(repr(float(v)) for v in _matrix_rpy(np.asarray(frame)[:3, :3])),
    )


def _matrix_rpy(R: np.ndarray) -> np.ndarray:
    """URDF's roll-pitch-yaw (R = Rz(y) Ry(p) Rx(r)) of a rotation matrix."""
    pitch = np.arcsin(-np.clip(R[2, 0], -1.0, 1.0))
    if abs(np.cos(pitch)) > 1e-9:
        return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])
    return np.array([np.arctan2(-R[1, 2], R[1, 1]), pitch, 0.0])


def _add_rotor(joint: ET.Element, links: dict, ia: float) -> None:
    axis_el = joint.find("axis")
    a = np.array([float(v) for v in (axis_el.get("xyz", "1 0 0") if axis_el is not None else "1 0 0").split()])
    a = a / np.linalg.norm(a)
    child_el = joint.find("child")
    if child_el is None or child_el.get("link") not in links:
        raise ValueError(f"joint '{joint.get('name')}' has no child link")
    child = links[str(child_el.get("link"))]
    inertial = child.find("inertial")
    tensor = inertial.find("inertia") if inertial is not None else None
    if inertial is None or tensor is None:
        raise ValueError(f"link '{child.get('name')}' has no <inertial>/<inertia> to add the drive inertia to")
    origin = inertial.find("origin")
    rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()] if origin is not None else [0.0, 0.0, 0.0]
    a_inertial = _rpy_matrix(rpy).T @ a  # the axis in the inertial frame
    add = ia * 0.5 * (np.eye(3) + np.outer(a_inertial, a_inertial))
    names = {(0, 0): "ixx", (1, 1): "iyy", (2, 2): "izz", (0, 1): "ixy", (0, 2): "ixz", (1, 2): "iyz"}
    for (r, c), name in names.items():
        tensor.set(name, repr(float(float(tensor.get(name, "0")) + add[r, c])))


def _absolute_mesh_paths(root: ET.Element, directory: str) -> None:
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name.startswith("package://"):
            candidate = os.path.join(directory, name[len("package://") :])
            if os.path.exists(candidate):
                mesh.set("filename", candidate)
        elif name and "://" not in name and not os.path.isabs(name):
            mesh.set("filename", os.path.join(directory, name))


def _rpy_matrix(rpy):
    r, p, y = rpy
    Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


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


LWR4_TIP = "lwr_7_link"
BACKENDS = ("pybullet", "mujoco")


def Simulation(config: SimulationConfig | None = None, **overrides) -> SimulationBackend:  # noqa: N802
    """One simulated world with one fixed-base arm in torque control, on ``config.backend``: PyBullet
    (``PyBulletSimulation``, the default) or MuJoCo (``seaic.sim_mujoco.MujocoSimulation``), both with the
    interface of ``SimulationBackend``.

    Construct it from a ``SimulationConfig`` (``SimulationConfig.for_model`` for a model's own arm) and/or its
    fields as keywords. Raises ValueError naming what is wrong: an unknown backend, link or joint, a
    non-physical inertia the simulator would silently change, drive inertia on a joint that is not controlled.
    """
    backend = overrides.get("backend", config.backend if config is not None else "pybullet")
    if backend == "pybullet":
        return PyBulletSimulation(config, **overrides)
    if backend == "mujoco":
        from .sim_mujoco import MujocoSimulation

        return MujocoSimulation(config, **overrides)
    raise ValueError(f"backend: '{backend}' is not one of {', '.join(BACKENDS)}")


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
            if c.drive_inertia is None:
                c.drive_inertia = LWR4_DRIVE_INERTIA
        if c.tip_link is None:
            raise ValueError(f"tip_link: required for {c.urdf_path} (the link the controller's tip is on)")

    def _urdf_copy(self, drives: Mapping[str, float], **extra) -> str:
        """The URDF as this backend loads it (see ``_write_urdf_copy``), in a temporary folder of its own."""
        c = self.config
        self._tmpdir = tempfile.TemporaryDirectory(prefix="seaic-sim-")
        return _write_urdf_copy(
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


class PyBulletSimulation(SimulationBackend):
    """One PyBullet world with one fixed-base arm in torque control (see the module's docstring)."""

    def __init__(self, config: SimulationConfig | None = None, **overrides):
        import pybullet as pb

        self.pb = pb
        self.client = -1
        self.phantom_body = -1
        super().__init__(config, overrides)
        self.client = pb.connect(pb.GUI if self.config.gui else pb.DIRECT)
        if self.client < 0:
            raise RuntimeError("could not connect to PyBullet" + (" (GUI needs a display)" if self.config.gui else ""))
        self._load_or_close()

    def _load(self) -> None:
        pb, c = self.pb, self.config
        urdf = self._urdf_to_load()
        pb.resetSimulation(physicsClientId=self.client)
        pb.setTimeStep(c.time_step, physicsClientId=self.client)
        pb.setGravity(*c.gravity, physicsClientId=self.client)
        self.body = pb.loadURDF(
            urdf, useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self.client
        )
        self._find_joints()
        self._configure_dynamics()
        self._hold_locked_joints()
        # PyBullet replaces a non-physical inertia tensor by zero with only a warning: refuse to run then.
        for j, name in zip(self.joints, self.joint_names):
            if min(pb.getDynamicsInfo(self.body, j, physicsClientId=self.client)[2]) <= 0.0:
                raise ValueError(
                    f"PyBullet zeroed the inertia of the link moved by joint '{name}' (non-physical tensor)"
                )
        if c.phantom is not None:
            self._add_phantom(c.phantom)

    def _urdf_to_load(self) -> str:
        # Always a copy: it also gives links without <inertial> an explicit zero (PyBullet's default is 1 kg).
        return self._urdf_copy(self._drives_by_name())

    def _find_joints(self) -> None:
        """The controlled joints (by name; default: the base→tip chain in chain order) and the held ones."""
        pb, c = self.pb, self.config
        info = [
            pb.getJointInfo(self.body, i, physicsClientId=self.client)
            for i in range(pb.getNumJoints(self.body, physicsClientId=self.client))
        ]
        self._info = info
        movable = {j[1].decode(): j[0] for j in info if j[2] in (pb.JOINT_REVOLUTE, pb.JOINT_PRISMATIC)}
        links = {j[12].decode(): j[0] for j in info}
        root = pb.getBodyInfo(self.body, physicsClientId=self.client)[0].decode()
        links[root] = -1
        for role, name in (("tip_link", c.tip_link), ("base_link", c.base_link)):
            if name is not None and name not in links:
                raise ValueError(f"{role} '{name}' is not a link of {c.urdf_path}")
        self.tip = links[str(c.tip_link)]
        if c.joint_names is not None:
            names = list(c.joint_names)
            missing = [n for n in names if n not in movable]
            if missing:
                raise ValueError(f"joints {missing} are not movable joints of {c.urdf_path}")
        else:
            names = self._chain_joints(info, links[c.base_link] if c.base_link is not None else -1)
        if isinstance(c.drive_inertia, Mapping):
            stray = [n for n in c.drive_inertia if n not in names and c.drive_inertia[n] > 0]
            if stray:
                raise ValueError(f"drive_inertia: {stray} are not controlled joints")
        self.joint_names = names
        self.joints = [movable[n] for n in names]
        self.n = len(self.joints)
        given = dict(c.locked_joints or {})
        self.held: dict[int, float] = {}
        for name, index in movable.items():
            if name in names:
                continue
            lower, upper = info[index][8], info[index][9]
            q = float(given.pop(name)) if name in given else (min(max(0.0, lower), upper) if lower <= upper else 0.0)
            self.held[index] = q
        if given:
            raise ValueError(f"locked_joints: {sorted(given)} are not movable joints outside the controlled ones")

    def _chain_joints(self, info, base: int) -> list[str]:
        chain, link = [], self.tip
        while link != base:
            if link == -1:
                raise ValueError(f"tip_link '{self.config.tip_link}' is not below base_link '{self.config.base_link}'")
            j = info[link]
            if j[2] in (self.pb.JOINT_REVOLUTE, self.pb.JOINT_PRISMATIC):
                chain.append(j[1].decode())
            link = j[16]
        return chain[::-1]

    def _configure_dynamics(self) -> None:
        pb, c = self.pb, self.config
        for i in range(-1, len(self._info)):
            pb.changeDynamics(
                self.body, i, linearDamping=c.link_damping, angularDamping=c.link_damping, physicsClientId=self.client
            )
        for j in self.joints:
            pb.changeDynamics(self.body, j, jointDamping=c.joint_damping, physicsClientId=self.client)
        # PyBullet drives every joint with a velocity motor by default: switch it off.
        pb.setJointMotorControlArray(
            self.body,
            self.joints,
            pb.VELOCITY_CONTROL,
            targetVelocities=[0.0] * self.n,
            forces=[0.0] * self.n,
            physicsClientId=self.client,
        )

    def _hold_locked_joints(self) -> None:
        for index, q in self.held.items():
            self.pb.resetJointState(self.body, index, q, 0.0, physicsClientId=self.client)
            self.pb.setJointMotorControl2(
                self.body,
                index,
                self.pb.POSITION_CONTROL,
                targetPosition=q,
                positionGain=1.0,
                velocityGain=1.0,
                force=1e4,
                physicsClientId=self.client,
            )

    # ------------------------------------------------------------------ state
    def reset(self, q, qd=None) -> None:
        qd = np.zeros(self.n) if qd is None else qd
        for j, qi, vi in zip(self.joints, q, qd):
            self.pb.resetJointState(self.body, j, float(qi), float(vi), physicsClientId=self.client)
        for index, qi in self.held.items():
            self.pb.resetJointState(self.body, index, qi, 0.0, physicsClientId=self.client)
        self.time = 0.0

    def joint_state(self):
        """Measured (q, q̇) from PyBullet's joint states, rad and rad/s."""
        states = self.pb.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def mass_matrix(self, q) -> np.ndarray:
        """PyBullet's own joint-space mass matrix at q (the controlled joints; the others at their current
        positions), kg m²: the simulated arm's inertia, drive rotors included when attached."""
        pb = self.pb
        movable = [
            i
            for i in range(pb.getNumJoints(self.body, physicsClientId=self.client))
            if pb.getJointInfo(self.body, i, physicsClientId=self.client)[2] in (pb.JOINT_REVOLUTE, pb.JOINT_PRISMATIC)
        ]
        positions = {i: pb.getJointState(self.body, i, physicsClientId=self.client)[0] for i in movable}
        for j, qi in zip(self.joints, q):
            positions[j] = float(qi)
        M = np.array(pb.calculateMassMatrix(self.body, [positions[i] for i in movable], physicsClientId=self.client))
        index = [movable.index(j) for j in self.joints]
        return M[np.ix_(index, index)]

    def tip_state(self):
        """PyBullet's TCP position and velocity in the world (= base) frame (position good to ~2e-7 m): the tip
        link's origin moved by the tool offset."""
        s = self.pb.getLinkState(
            self.body, self.tip, computeLinkVelocity=1, computeForwardKinematics=1, physicsClientId=self.client
        )
        p_com, p_frame = np.array(s[0]), np.array(s[4])
        R = np.array(self.pb.getMatrixFromQuaternion(s[5])).reshape(3, 3)
        p_tcp = p_frame + R @ self.tool_offset
        v_com, w = np.array(s[6]), np.array(s[7])
        return p_tcp, v_com + np.cross(w, p_tcp - p_com)

    def phantom_state(self) -> tuple[float, float]:
        if self.phantom_body < 0:
            raise ValueError("phantom_state: this simulation has no phantom (SimulationConfig.phantom)")
        s = self.pb.getJointState(self.phantom_body, 0, physicsClientId=self.client)
        return float(s[0]), float(s[1])

    def distance_to_robot(self, point, direction, length: float = 0.5) -> float:
        point, direction = np.asarray(point, dtype=float), np.asarray(direction, dtype=float)
        start = point + length * direction
        hit = self.pb.rayTest([float(v) for v in start], [float(v) for v in point], physicsClientId=self.client)[0]
        if hit[0] != self.body:
            raise ValueError("the robot has no collision geometry on that line (give collider_radius > 0)")
        return length * (1.0 - hit[2])

    def _add_phantom(self, ph: Phantom) -> None:
        pb, client = self.pb, self.client
        d = np.asarray(ph.direction, dtype=float)
        d = d / np.linalg.norm(d)
        box = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=[ph.half_size, ph.half_size, ph.thickness / 2], physicsClientId=client
        )
        anchor = np.asarray(ph.face_center, dtype=float) + d * ph.thickness / 2
        self.phantom_body = pb.createMultiBody(
            baseMass=0.0,
            basePosition=[float(v) for v in anchor],
            baseOrientation=_quaternion_z_to(d),
            linkMasses=[ph.mass],
            linkCollisionShapeIndices=[box],
            linkVisualShapeIndices=[-1],
            linkPositions=[[0.0, 0.0, 0.0]],
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkInertialFramePositions=[[0.0, 0.0, 0.0]],
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkParentIndices=[0],
            linkJointTypes=[pb.JOINT_PRISMATIC],
            linkJointAxis=[[0.0, 0.0, 1.0]],
            physicsClientId=client,
        )
        pb.changeDynamics(
            self.phantom_body, 0, linearDamping=0.0, angularDamping=0.0, restitution=0.0, physicsClientId=client
        )
        pb.setJointMotorControl2(self.phantom_body, 0, pb.VELOCITY_CONTROL, force=0.0, physicsClientId=client)
        self._phantom_gravity = ph.mass * float(np.dot(self.config.gravity, d))

    def _advance(self, torque: np.ndarray, force: np.ndarray) -> None:
        pb = self.pb
        # Plain lists for PyBullet (it takes sequences of floats); the zero test on the list, not through NumPy
        # (np.any on a 3-vector cost 4 µs of a 40 µs closed-loop period).
        f = force.tolist()
        if f[0] != 0.0 or f[1] != 0.0 or f[2] != 0.0:
            p, _ = self.tip_state()
            pb.applyExternalForce(
                self.body,
                self.tip,
                f,
                p.tolist(),
                pb.WORLD_FRAME,
                physicsClientId=self.client,
            )
        if self.phantom_body >= 0:  # the phantom's spring and damper, gravity along the joint compensated
            ph = self.config.phantom
            assert ph is not None
            x, v = self.phantom_state()
            f = -ph.stiffness * x - ph.damping * v - self._phantom_gravity
            pb.setJointMotorControl2(self.phantom_body, 0, pb.TORQUE_CONTROL, force=f, physicsClientId=self.client)
        pb.setJointMotorControlArray(
            self.body, self.joints, pb.TORQUE_CONTROL, forces=torque.tolist(), physicsClientId=self.client
        )
        pb.stepSimulation(physicsClientId=self.client)

    def close(self) -> None:
        if self.client is not None and self.client >= 0:
            try:
                self.pb.disconnect(self.client)
            except Exception:  # already disconnected
                pass
            self.client = -1
        super().close()


def _quaternion_z_to(d: np.ndarray) -> list[float]:
    """The rotation taking the z axis to the unit vector d, as PyBullet's [x, y, z, w]."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, d)
    s, c = np.linalg.norm(axis), float(np.dot(z, d))
    if s < 1e-12:
        return [0.0, 0.0, 0.0, 1.0] if c > 0 else [1.0, 0.0, 0.0, 0.0]
    half = 0.5 * np.arctan2(s, c)
    a = axis / s * np.sin(half)
    return [float(a[0]), float(a[1]), float(a[2]), float(np.cos(half))]
