"""A PyBullet torque-control harness for any arm that seaic can load.

The simulated arm is loaded from the same URDF as the controller's model, optionally with the drives'
rotor inertia added (PyBullet has no armature parameter; see ``urdf_with_drive_inertia``). PyBullet's
defaults are overridden where they would falsify a torque-control experiment: its velocity motors are
disabled, link and joint damping are set to zero (or to what is asked), the time step is 1 ms, and the
inertia comes from the file (``URDF_USE_INERTIA_FROM_FILE``). Measured q and q̇ come from PyBullet's
joint states; forces can be applied at the tool tip, and a simulated human hand (a spring-damper between
the tip and a moving grasp point) can be attached.

Frames: the robot's base link is placed at the world origin, so world coordinates are base coordinates.
"""

from __future__ import annotations

import dataclasses
import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from . import LWR4_URDF

#: Reflected rotor inertia of the LWR 4+ drives, kg m², joints 1-7 (Jubien, Gautier, Janot 2014, identified base
#: parameters:
#: E1…A6 identified as 2.01, 1.92, 0.776, 0.391, 0.399; A1 and A2 are not separable in that
#: identification and are taken as 2.0, the same order as E1 and A3).
LWR4_DRIVE_INERTIA = (2.0, 2.0, 2.01, 1.92, 0.776, 0.391, 0.399)


def urdf_with_drive_inertia(urdf_path: str, drive_inertia: Sequence[float], out_path: str) -> str:
    """Writes a copy of a URDF whose movable joints' child links carry a rotor-like inertia.

    For joint i with axis a (in its child link's frame) the tensor gains ``I_a`` about a and ``I_a / 2``
    about the two perpendicular axes (``I_a (I + a aᵀ) / 2``): a rigid, axisymmetric rotor, so the tensor
    stays physical (adding ``I_a`` about the axis alone breaks the triangle inequality, and PyBullet then
    silently zeroes the link's inertia). Mass and centre of mass are unchanged, so gravity is too.
    Returns ``out_path``.
    """
    tree = ET.parse(urdf_path)
    root = tree.getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    movable = [j for j in root.findall("joint") if j.get("type") in ("revolute", "continuous", "prismatic")]
    if len(drive_inertia) != len(movable):
        raise ValueError(
            f"drive_inertia: expected {len(movable)} values (one per movable joint), got {len(drive_inertia)}"
        )
    for joint, ia in zip(movable, drive_inertia):
        if ia < 0 or not np.isfinite(ia):
            raise ValueError(f"drive_inertia: must be finite and >= 0, got {ia} for joint '{joint.get('name')}'")
        if ia == 0:
            continue
        axis_el = joint.find("axis")
        a = (
            np.array([float(v) for v in axis_el.get("xyz", "1 0 0").split()])
            if axis_el is not None
            else np.array([1.0, 0, 0])
        )
        a = a / np.linalg.norm(a)
        child_el = joint.find("child")
        if child_el is None or child_el.get("link") not in links:
            raise ValueError(f"joint '{joint.get('name')}' has no child link")
        child = links[str(child_el.get("link"))]
        inertial = child.find("inertial")
        if inertial is None:
            raise ValueError(f"link '{child.get('name')}' has no <inertial> to add the drive inertia to")
        origin = inertial.find("origin")
        rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()] if origin is not None else [0.0, 0.0, 0.0]
        R = _rpy_matrix(rpy)  # inertial frame -> link frame
        a_inertial = R.T @ a
        add = ia * 0.5 * (np.eye(3) + np.outer(a_inertial, a_inertial))
        tensor = inertial.find("inertia")
        if tensor is None:
            raise ValueError(f"link '{child.get('name')}' has no <inertia> to add the drive inertia to")
        names = {(0, 0): "ixx", (1, 1): "iyy", (2, 2): "izz", (0, 1): "ixy", (0, 2): "ixz", (1, 2): "iyz"}
        for (r, c), name in names.items():
            tensor.set(name, repr(float(float(tensor.get(name, "0")) + add[r, c])))
    tree.write(out_path)
    return out_path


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
class SimulationConfig:
    urdf_path: str = LWR4_URDF
    tip_link: str = "lwr_7_link"
    time_step: float = 1e-3  #: s
    gui: bool = False
    #: rotor inertia per movable joint, kg m² (None: the links only)
    drive_inertia: Optional[Sequence[float]] = LWR4_DRIVE_INERTIA
    joint_damping: float = 0.0  #: N m s/rad, PyBullet's jointDamping
    #: Coulomb joint friction, N m: −f tanh(q̇ / 0.01 rad/s) is added to the applied torque
    joint_friction: float = 0.0
    link_damping: float = 0.0  #: PyBullet's linear and angular link damping (default 0.04)
    gravity: Sequence[float] = (0.0, 0.0, -9.81)  #: m/s², world (= base) frame
    joint_names: Optional[Sequence[str]] = field(default=None)  #: the model's joints, in the model's order


class Simulation:
    """One PyBullet world with one fixed-base arm in torque control."""

    def __init__(self, config: SimulationConfig | None = None, **overrides):
        import pybullet as pb

        self.config = dataclasses.replace(config) if config is not None else SimulationConfig()
        for k, v in overrides.items():
            if not hasattr(self.config, k):
                raise TypeError(f"unexpected keyword argument '{k}'")
            setattr(self.config, k, v)
        c = self.config
        self.pb = pb
        self._tmpdir = None
        self.client = pb.connect(pb.GUI if c.gui else pb.DIRECT)
        if self.client < 0:
            raise RuntimeError("could not connect to PyBullet" + (" (GUI needs a display)" if c.gui else ""))
        urdf = c.urdf_path
        if c.drive_inertia is not None and any(v > 0 for v in c.drive_inertia):
            self._tmpdir = tempfile.TemporaryDirectory(prefix="seaic-sim-")
            urdf = urdf_with_drive_inertia(c.urdf_path, c.drive_inertia, os.path.join(self._tmpdir.name, "arm.urdf"))
        pb.resetSimulation(physicsClientId=self.client)
        pb.setTimeStep(c.time_step, physicsClientId=self.client)
        pb.setGravity(*c.gravity, physicsClientId=self.client)
        self.body = pb.loadURDF(
            urdf, useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self.client
        )
        # Joints: the model's order (by name) when given, else PyBullet's movable joints in order.
        info = [
            pb.getJointInfo(self.body, i, physicsClientId=self.client)
            for i in range(pb.getNumJoints(self.body, physicsClientId=self.client))
        ]
        movable = {j[1].decode(): j[0] for j in info if j[2] in (pb.JOINT_REVOLUTE, pb.JOINT_PRISMATIC)}
        names = list(c.joint_names) if c.joint_names is not None else list(movable)
        missing = [n for n in names if n not in movable]
        if missing:
            raise ValueError(f"joints {missing} are not movable joints of {c.urdf_path}")
        self.joints = [movable[n] for n in names]
        self.joint_names = names
        links = {j[12].decode(): j[0] for j in info}
        if c.tip_link not in links:
            raise ValueError(f"tip link '{c.tip_link}' is not a link of {c.urdf_path}")
        self.tip = links[c.tip_link]
        n = len(self.joints)
        for i in range(-1, len(info)):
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
            targetVelocities=[0.0] * n,
            forces=[0.0] * n,
            physicsClientId=self.client,
        )
        # PyBullet replaces a non-physical inertia tensor by zero with only a warning: refuse to run then.
        for j, name in zip(self.joints, names):
            if min(pb.getDynamicsInfo(self.body, j, physicsClientId=self.client)[2]) <= 0.0:
                self.close()
                raise ValueError(
                    f"PyBullet zeroed the inertia of the link moved by joint '{name}' (non-physical tensor)"
                )
        self.n = n
        self.time = 0.0
        self.tip_force = np.zeros(3)
        self.hand: Optional[Hand] = None
        self.last_hand_force = np.zeros(3)

    # ------------------------------------------------------------------ state
    def reset(self, q, qd=None) -> None:
        qd = np.zeros(self.n) if qd is None else qd
        for j, qi, vi in zip(self.joints, q, qd):
            self.pb.resetJointState(self.body, j, float(qi), float(vi), physicsClientId=self.client)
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
        """PyBullet's tip position and velocity in the world (= base) frame (position good to ~2e-7 m)."""
        s = self.pb.getLinkState(
            self.body, self.tip, computeLinkVelocity=1, computeForwardKinematics=1, physicsClientId=self.client
        )
        p_com, p_frame = np.array(s[0]), np.array(s[4])
        v_com, w = np.array(s[6]), np.array(s[7])
        return p_frame, v_com + np.cross(w, p_frame - p_com)

    # ------------------------------------------------------------------ stepping
    def set_tip_force(self, force) -> None:
        """A force (3,), N, in the base frame, applied at the tip origin at every step until changed."""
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
        """Applies the joint torque (n,), N m, and the external force for one time step."""
        pb = self.pb
        f = self.external_force() if external_force is None else np.asarray(external_force, dtype=float)
        if np.any(f != 0.0):
            p, _ = self.tip_state()
            pb.applyExternalForce(
                self.body,
                self.tip,
                [float(v) for v in f],
                [float(v) for v in p],
                pb.WORLD_FRAME,
                physicsClientId=self.client,
            )
        torque = np.asarray(torque, dtype=float)
        if self.config.joint_friction > 0.0:
            _, qd = self.joint_state()
            torque = torque - self.config.joint_friction * np.tanh(qd / 0.01)
        pb.setJointMotorControlArray(
            self.body, self.joints, pb.TORQUE_CONTROL, forces=[float(t) for t in torque], physicsClientId=self.client
        )
        pb.stepSimulation(physicsClientId=self.client)
        self.time += self.config.time_step

    def close(self) -> None:
        if self.client is not None and self.client >= 0:
            try:
                self.pb.disconnect(self.client)
            except Exception:  # already disconnected
                pass
            self.client = -1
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
