"""The PyBullet backend of ``seaic.sim``: a torque-control harness for any arm that seaic can load.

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

from collections.abc import Mapping

import numpy as np

from .backend import SimulationBackend
from .config import Phantom, SimulationConfig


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
