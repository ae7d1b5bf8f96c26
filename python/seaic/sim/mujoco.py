"""The MuJoCo backend of ``seaic.sim``: the same arm, joints and forces as the PyBullet one, with the drives'
reflected inertia simulated exactly, as MuJoCo's joint ``armature`` (M(q) + diag(I_a)).

MuJoCo (PyPI's ``mujoco``) loads the same URDF copy as PyBullet (massless links explicit, payload and tool
collider as links, absolute mesh paths), with visuals discarded and no inertia balancing, fusing or inference
from geometry (so the file's inertials are what is simulated; ``tests/python/test_mujoco.py`` checks M, G and
C·q̇ against ``RobotModel`` to 1e-12). Joints outside the controlled chain are locked by folding them, at their
locked positions, into fixed joints. Torques go through ``qfrc_applied``, the TCP force through
``xfrc_applied``; the step is ``mj_step2`` then ``mj_step1`` (the control pattern: kinematics are current when
the controller reads the state). The robot does not collide with itself (PyBullet's default too); the collision
phantom is a slide joint with MuJoCo's own spring and damper, gravity compensated (``gravcomp``), whose contacts
with the robot use a 2 ms constraint time constant. Link damping (a PyBullet notion) does not exist here.
"""

from __future__ import annotations

import os
import warnings
import xml.etree.ElementTree as ET

import numpy as np

from .backend import SimulationBackend
from .config import Phantom, SimulationConfig
from .urdf_edit import matrix_rpy, rpy_matrix

MESH_FORMATS = (".stl", ".obj", ".msh")
CONTACT_SOLREF = (0.002, 1.0)  #: s, damping ratio: the phantom's contacts (MuJoCo needs >= 2 time steps)


class MujocoSimulation(SimulationBackend):
    """One MuJoCo world with one fixed-base arm in torque control (see the module's docstring)."""

    def __init__(self, config: SimulationConfig | None = None, **overrides):
        try:
            import mujoco
        except ImportError as e:  # pragma: no cover - the setup script installs it
            raise RuntimeError("the MuJoCo backend needs PyPI's mujoco (pip install mujoco)") from e
        self.mj = mujoco
        super().__init__(config, overrides)
        if self.config.gui:
            raise ValueError("gui: the MuJoCo backend runs headless (use backend='pybullet' for a window)")
        self._load_or_close()

    # ------------------------------------------------------------------ loading
    def _load(self) -> None:
        mj, c = self.mj, self.config
        root = ET.parse(self._urdf_copy({})).getroot()  # drives: as armature below, not as link tensors
        links = {link.get("name") for link in root.findall("link")}
        for role, name in (("tip_link", c.tip_link), ("base_link", c.base_link)):
            if name is not None and name not in links:
                raise ValueError(f"{role} '{name}' is not a link of {c.urdf_path}")
        movable = {
            j.get("name"): j for j in root.findall("joint") if j.get("type") in ("revolute", "continuous", "prismatic")
        }
        names = list(c.joint_names) if c.joint_names is not None else _chain(root, str(c.tip_link), c.base_link)
        missing = [n for n in names if n not in movable]
        if missing:
            raise ValueError(f"joints {missing} are not movable joints of {c.urdf_path}")
        self.held = self._lock_the_others(root, movable, names)
        drives = self._drives_by_name()
        stray = [n for n, v in drives.items() if n not in names and v > 0]
        if stray:
            raise ValueError(f"drive_inertia: {stray} are not controlled joints")
        _drop_unloadable_meshes(root)
        compiler = ET.SubElement(ET.SubElement(root, "mujoco"), "compiler")
        for key, value in (
            ("discardvisual", "true"),
            ("fusestatic", "false"),
            ("balanceinertia", "false"),
            ("inertiafromgeom", "false"),
            ("strippath", "false"),
        ):
            compiler.set(key, value)
        spec = mj.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
        spec.option.timestep = c.time_step
        spec.option.gravity = [float(v) for v in c.gravity]
        for name in names:
            joint = spec.joint(name)
            joint.armature = float(drives.get(name, 0.0))
            _set_coefficient(joint, "damping", float(c.joint_damping))
            joint.frictionloss = 0.0
        for geom in spec.geoms:  # the robot touches the phantom, never itself
            geom.contype, geom.conaffinity = 1, 0
        if c.phantom is not None:
            _add_phantom(mj, spec, c.phantom)
        try:
            self.model = spec.compile()
        except Exception as e:
            raise ValueError(f"MuJoCo could not compile {c.urdf_path}: {e}") from None
        self.data = mj.MjData(self.model)
        self._scratch = mj.MjData(self.model)
        m = self.model
        self.joint_names = names
        self.n = len(names)
        self.qpos = np.array([m.joint(n).qposadr[0] for n in names])
        self.dofs = np.array([m.joint(n).dofadr[0] for n in names])
        self.tip = m.body(str(c.tip_link)).id
        self.phantom_qpos = m.joint("seaic_phantom").qposadr[0] if c.phantom is not None else -1
        self.phantom_dof = m.joint("seaic_phantom").dofadr[0] if c.phantom is not None else -1
        self._jacp = np.zeros((3, m.nv))
        self._full = np.zeros((m.nv, m.nv))
        mj.mj_forward(m, self.data)

    def _lock_the_others(self, root: ET.Element, movable: dict, controlled: list[str]) -> dict[str, float]:
        """Every movable joint outside ``controlled`` becomes a fixed joint at its locked position."""
        given = dict(self.config.locked_joints or {})
        held: dict[str, float] = {}
        for name, joint in movable.items():
            if name in controlled:
                continue
            limit = joint.find("limit")
            lower = float(limit.get("lower", "0")) if limit is not None else 0.0
            upper = float(limit.get("upper", "0")) if limit is not None else 0.0
            q = float(given.pop(name)) if name in given else (min(max(0.0, lower), upper) if lower <= upper else 0.0)
            _fold(joint, q)
            held[name] = q
        if given:
            raise ValueError(f"locked_joints: {sorted(given)} are not movable joints outside the controlled ones")
        return held

    # ------------------------------------------------------------------ state
    def reset(self, q, qd=None) -> None:
        qd = np.zeros(self.n) if qd is None else np.asarray(qd, dtype=float)
        self.data.qpos[:] = self.model.qpos0
        self.data.qvel[:] = 0.0
        self.data.qpos[self.qpos] = np.asarray(q, dtype=float)
        self.data.qvel[self.dofs] = qd
        self.mj.mj_forward(self.model, self.data)
        self.time = 0.0

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.qpos[self.qpos].copy(), self.data.qvel[self.dofs].copy()

    def mass_matrix(self, q) -> np.ndarray:
        """MuJoCo's joint-space mass matrix at q, kg m²: the links plus the armature, exactly."""
        s = self._scratch
        s.qpos[:] = self.data.qpos
        s.qpos[self.qpos] = np.asarray(q, dtype=float)
        self.mj.mj_kinematics(self.model, s)
        self.mj.mj_comPos(self.model, s)
        self.mj.mj_crb(self.model, s)
        self.mj.mj_fullM(self.model, s, self._full)
        return self._full[np.ix_(self.dofs, self.dofs)].copy()

    def tip_state(self) -> tuple[np.ndarray, np.ndarray]:
        d = self.data
        R = d.xmat[self.tip].reshape(3, 3)
        p = d.xpos[self.tip] + R @ self.tool_offset
        self.mj.mj_jac(self.model, d, self._jacp, None, p, self.tip)
        return p.copy(), self._jacp @ d.qvel

    def phantom_state(self) -> tuple[float, float]:
        if self.phantom_qpos < 0:
            raise ValueError("phantom_state: this simulation has no phantom (SimulationConfig.phantom)")
        return float(self.data.qpos[self.phantom_qpos]), float(self.data.qvel[self.phantom_dof])

    def distance_to_robot(self, point, direction, length: float = 0.5) -> float:
        point, direction = np.asarray(point, dtype=float), np.asarray(direction, dtype=float)
        geom = np.array([-1], dtype=np.int32)
        hit = self.mj.mj_ray(self.model, self.data, point + length * direction, -direction, None, 1, -1, geom)
        if hit < 0 or geom[0] < 0:
            raise ValueError("the robot has no collision geometry on that line (give collider_radius > 0)")
        return length - float(hit)

    # ------------------------------------------------------------------ stepping
    def _advance(self, torque: np.ndarray, force: np.ndarray) -> None:
        mj, m, d = self.mj, self.model, self.data
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[self.dofs] = torque
        d.xfrc_applied[:] = 0.0
        if np.any(force != 0.0):
            p, _ = self.tip_state()
            d.xfrc_applied[self.tip, :3] = force
            d.xfrc_applied[self.tip, 3:] = np.cross(p - d.xipos[self.tip], force)  # applied at the body's CoM
        mj.mj_step2(m, d)
        mj.mj_step1(m, d)  # positions and velocities of the new state, for the next read

    def close(self) -> None:
        super().close()


def _set_coefficient(joint, name: str, value: float) -> None:
    """A joint's linear stiffness or damping: a scalar before MuJoCo 4, [linear, higher orders] from it."""
    try:
        setattr(joint, name, [value, 0.0, 0.0])
    except TypeError:
        setattr(joint, name, value)


def _chain(root: ET.Element, tip: str, base) -> list[str]:
    """The movable joints from base (None: the root link) to tip, in chain order."""
    parent_joint: dict[str, ET.Element] = {}
    parent_of: dict[str, str] = {}
    for j in root.findall("joint"):
        child, parent = j.find("child"), j.find("parent")
        if child is not None and parent is not None:
            parent_joint[str(child.get("link"))] = j
            parent_of[str(child.get("link"))] = str(parent.get("link"))
    chain: list[str] = []
    link = tip
    while link in parent_joint and link != base:
        j = parent_joint[link]
        if j.get("type") in ("revolute", "continuous", "prismatic"):
            chain.append(str(j.get("name")))
        link = parent_of[link]
    if base is not None and link != base:
        raise ValueError(f"tip_link '{tip}' is not below base_link '{base}'")
    return chain[::-1]


def _fold(joint: ET.Element, q: float) -> None:
    """Turns a movable joint into a fixed one whose origin includes the motion q (rad or m) along its axis."""
    origin = joint.find("origin")
    xyz = np.array([float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()])
    rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
    axis_el = joint.find("axis")
    a = np.array([float(v) for v in (axis_el.get("xyz", "1 0 0") if axis_el is not None else "1 0 0").split()])
    a = a / np.linalg.norm(a)
    R = rpy_matrix(rpy)
    if joint.get("type") == "prismatic":
        xyz = xyz + R @ (a * q)
    else:
        K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        R = R @ (np.eye(3) + np.sin(q) * K + (1 - np.cos(q)) * K @ K)
    for tag in ("axis", "limit", "mimic", "dynamics", "calibration", "safety_controller"):
        for e in joint.findall(tag):
            joint.remove(e)
    joint.set("type", "fixed")
    if origin is None:
        origin = ET.SubElement(joint, "origin")
    origin.set("xyz", " ".join(repr(float(v)) for v in xyz))
    origin.set("rpy", " ".join(repr(float(v)) for v in matrix_rpy(R)))


def _drop_unloadable_meshes(root: ET.Element) -> None:
    """MuJoCo reads STL, OBJ and MSH meshes: a collision of another format (a COLLADA file, say) is dropped,
    with a warning naming it (contacts with that link then do not happen)."""
    for link in root.findall("link"):
        for collision in link.findall("collision"):
            mesh = collision.find("geometry/mesh")
            if mesh is not None and os.path.splitext(mesh.get("filename", ""))[1].lower() not in MESH_FORMATS:
                warnings.warn(
                    f"seaic.sim (mujoco): link '{link.get('name')}': collision mesh {mesh.get('filename')} is not "
                    f"STL, OBJ or MSH; dropped",
                    stacklevel=3,
                )
                link.remove(collision)


def _add_phantom(mj, spec, ph: Phantom) -> None:
    d = np.asarray(ph.direction, dtype=float)
    d = d / np.linalg.norm(d)
    z = np.array([0.0, 0.0, 1.0])
    axis, c = np.cross(z, d), float(np.dot(z, d))
    s = np.linalg.norm(axis)
    if s < 1e-12:
        quat = [1.0, 0.0, 0.0, 0.0] if c > 0 else [0.0, 1.0, 0.0, 0.0]
    else:
        half = 0.5 * np.arctan2(s, c)
        quat = [float(np.cos(half))] + [float(v) for v in axis / s * np.sin(half)]
    anchor = np.asarray(ph.face_center, dtype=float) + d * ph.thickness / 2
    body = spec.worldbody.add_body(name="seaic_phantom_plate", pos=[float(v) for v in anchor], quat=quat)
    body.mass = float(ph.mass)
    w, t = 2 * ph.half_size, ph.thickness
    body.inertia = [ph.mass * (w * w + t * t) / 12, ph.mass * (w * w + t * t) / 12, ph.mass * 2 * w * w / 12]
    body.explicitinertial = True
    body.gravcomp = 1.0
    joint = body.add_joint(name="seaic_phantom", type=mj.mjtJoint.mjJNT_SLIDE, axis=[0.0, 0.0, 1.0])
    _set_coefficient(joint, "stiffness", float(ph.stiffness))
    _set_coefficient(joint, "damping", float(ph.damping))
    body.add_geom(
        type=mj.mjtGeom.mjGEOM_BOX,
        size=[ph.half_size, ph.half_size, ph.thickness / 2],
        contype=0,
        conaffinity=1,
        solref=list(CONTACT_SOLREF),
        # The plate's contact parameters decide every contact with it (MuJoCo's geom priority: the higher one's
        # solref, solimp, friction and condim are used). MuJoCo 4 removed the solmix weight used before.
        priority=1,
    )
