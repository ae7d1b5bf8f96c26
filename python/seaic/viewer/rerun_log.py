"""A run in Rerun (``rerun-sdk``): ``record(results, path, spawn)`` writes one recording with, per arm result,

- the arm: its URDF's geometry (meshes or shapes) through Rerun's own URDF loader (``rerun.urdf.UrdfTree``), each
  joint's transform at every recorded step, the locked joints held; links the URDF gives no geometry drawn as
  capsules from their frame to the next joint's;
- the TCP (forward kinematics of the recorded q) and the reference (the scene's reference pose at each time) as
  frames with axes, the phantom's plate where there is one;
- forces as arrows at the TCP (1 cm per N): the simulated push, the simulated hand's, the observer's estimate;
- the time series of ``seaic.viewer.groups.GROUPS`` (energy with E_max, power with P_max, λ, β, tanks, faults and
  contact flags, ...), one entity per series;

all on one timeline, ``sim_time``, the simulated time. Entity paths start with the result's name. It works on the
recorded columns after the run: nothing of it runs in the controller's step.
"""

from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Iterable
from typing import Optional

import numpy as np

from ..harness import ExperimentResult, Scene
from .groups import group_columns

TIMELINE = "sim_time"
FORCE_SCALE = 0.01  #: m of arrow per N
STICK_RADIUS = 0.035  #: m, the capsules drawn for links without geometry
_FORCES = ("external_force", "hand_force", "estimated_force")


def record(results: Iterable[ExperimentResult], path: Optional[str] = None, spawn: bool = False) -> int:
    """Writes the arm results among ``results`` (those with a ``scene``) to one Rerun recording: to ``path`` (an
    .rrd file) and/or a viewer it spawns (``spawn``). Returns how many results were recorded.
    @throws ValueError if neither a path nor spawn is given; ImportError if rerun-sdk is missing."""
    import rerun as rr

    if path is None and not spawn:
        raise ValueError("record: give a path (.rrd) or spawn=True")
    rec = rr.RecordingStream("seaic")
    if spawn:
        rec.spawn()
    if path is not None:
        if spawn:
            rec.set_sinks(rr.FileSink(path), rr.GrpcSink())
        else:
            rec.save(path)
    arms = [r for r in results if r.scene is not None and "q" in r.columns]
    if arms:
        rec.send_blueprint(blueprint([r.name for r in arms]))
    for result in arms:
        log_result(rec, result)
    rec.flush()
    rec.disconnect()
    return len(arms)


#: the time-series panels beside the 3D view: (title, groups' entity expressions)
PANELS = (
    ("energy: E_tot, T, V and E_max (J)", ("energy",)),
    ("power: P_c, delivered, damping and P_max (W)", ("power",)),
    ("scales: lambda, beta, sigma", ("scales",)),
    ("tanks (J)", ("tanks",)),
    ("status: faults, limits, contact, monitor", ("status",)),
)


def blueprint(names: list[str]):
    """The layout: one tab per result, each with the 3D scene on the left and the energy, power, scales, tanks and
    status panels on the right, under the one timeline."""
    import rerun.blueprint as rrb

    tabs = []
    for name in names:
        panels = [
            rrb.TimeSeriesView(
                name=title, origin=f"/{name}/series", contents=[f"/{name}/series/{g}/**" for g in groups]
            )
            for title, groups in PANELS
        ]
        scene = rrb.Spatial3DView(
            name=f"{name}: the arm, TCP, reference, forces", origin="/", contents=[f"/{name}/**", "/tf_static/**"]
        )
        tabs.append(rrb.Horizontal(scene, rrb.Vertical(*panels), column_shares=[3, 2], name=name))
    return rrb.Blueprint(
        rrb.Tabs(*tabs) if len(tabs) > 1 else tabs[0], rrb.TimePanel(timeline=TIMELINE), collapse_panels=True
    )


def log_result(rec, result: ExperimentResult) -> None:
    """One arm result into the recording ``rec`` (see the module's comment)."""
    import rerun as rr

    scene = result.scene
    assert scene is not None
    cols = result.columns
    t = np.asarray(cols["time"], dtype=float)
    index = [rr.TimeColumn(TIMELINE, duration=t)]
    prefix = result.name
    _log_arm(rec, scene, prefix, index, np.asarray(cols["q"], dtype=float))
    tcp = _log_frames(rec, scene, prefix, index, t, np.asarray(cols["q"], dtype=float))
    _log_forces(rec, prefix, index, cols, tcp)
    if scene.hand is not None:
        _log_hand(rec, scene, prefix, t)
    if scene.phantom is not None and "plate_position" in cols:
        _log_phantom(rec, scene.phantom, prefix, index, np.asarray(cols["plate_position"], dtype=float))
    for group, series in group_columns(cols, {"E_max": scene.E_max, "P_max": scene.P_max}).items():
        for name, values in series.items():
            if values.ndim == 1:
                rec.send_columns(
                    f"{prefix}/series/{group}/{name}", indexes=index, columns=rr.Scalars.columns(scalars=values)
                )
            else:
                for i in range(values.shape[1]):
                    rec.send_columns(
                        f"{prefix}/series/{group}/{name}/{i}",
                        indexes=index,
                        columns=rr.Scalars.columns(scalars=values[:, i]),
                    )


def _resolved_urdf(path: str) -> str:
    """The URDF's text with its mesh files as absolute paths: ``package://X`` and relative names from the file's own
    folder, as PyBullet reads them (Rerun would look for a ROS package)."""
    folder = os.path.dirname(os.path.abspath(path))
    with open(path) as f:
        text = f.read()

    def absolute(m: re.Match) -> str:
        name = m.group(2)
        if name.startswith("package://"):
            name = name[len("package://") :]
        elif name.startswith("file://") or os.path.isabs(name):
            return m.group(0)
        return f'{m.group(1)}"{os.path.join(folder, name)}"'

    return re.sub(r'(filename\s*=\s*)"([^"]+)"', absolute, text)


def _rotation_to(direction: np.ndarray) -> list[float]:
    """The quaternion (x, y, z, w) turning +z onto ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    d = direction / np.linalg.norm(direction)
    axis = np.cross(z, d)
    s, c = np.linalg.norm(axis), float(z @ d)
    if s < 1e-12:
        return [0.0, 0.0, 0.0, 1.0] if c > 0 else [1.0, 0.0, 0.0, 0.0]
    half = 0.5 * np.arctan2(s, c)
    return [*(np.sin(half) * axis / s), float(np.cos(half))]


def _log_arm(rec, scene: Scene, prefix: str, index, q: np.ndarray) -> None:
    """The URDF's geometry and static transforms, each actuated joint's transform over time, the locked joints."""
    import rerun as rr
    from rerun.urdf import UrdfTree

    with tempfile.TemporaryDirectory() as tmp:
        copy = os.path.join(tmp, os.path.basename(scene.urdf_path))
        with open(copy, "w") as f:
            f.write(_resolved_urdf(scene.urdf_path))
        tree = UrdfTree.from_file_path(copy, entity_path_prefix=f"{prefix}/arm", frame_prefix=f"{prefix}/")
        tree.log_to_recording(rec)
    joints = {j.name: j for j in tree.joints()}
    for i, name in enumerate(scene.model.joint_names):
        rec.send_columns(
            f"{prefix}/joints/{name}",
            indexes=index,
            columns=joints[name].compute_transform_columns(q[:, i], clamp=False),
        )
    for name, value in scene.model.locked_joints:
        rec.log(f"{prefix}/joints/{name}", joints[name].compute_transform(value, clamp=False), static=True)
    root = tree.root_link().name
    rec.log(
        f"{prefix}/arm_root",
        rr.Transform3D(parent_frame=f"tf#/{prefix}/world", child_frame=f"{prefix}/{root}"),
        static=True,
    )
    for joint in joints.values():  # links without geometry: a capsule to each child joint's origin
        link = joint.parent_link
        if tree.get_visual_geometry_paths(link) or tree.get_collision_geometry_paths(link):
            continue
        offset = np.asarray(joint.origin_xyz, dtype=float)
        if np.linalg.norm(offset) < 1e-4:
            continue
        entity = f"{prefix}/sticks/{joint.name}"
        rec.log(entity, rr.CoordinateFrame(f"{prefix}/{link}"), static=True)
        rec.log(
            entity,
            rr.Capsules3D(
                lengths=[float(np.linalg.norm(offset))], radii=[STICK_RADIUS], quaternions=[_rotation_to(offset)]
            ),
            static=True,
        )


def _log_frames(rec, scene: Scene, prefix: str, index, t: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The TCP (forward kinematics of q) and the reference pose, base frame, as frames with axes; returns the TCP's
    poses (N, 4, 4)."""
    import rerun as rr

    poses = {"tcp": np.array([scene.model.forward_kinematics(qk) for qk in q])}
    if scene.reference is not None:
        poses["reference"] = np.array([scene.reference(float(tk)) for tk in t])
    for name, H in poses.items():
        entity = f"{prefix}/world/{name}"
        rec.log(entity, rr.TransformAxes3D(axis_length=0.1), static=True)
        rec.send_columns(
            entity, indexes=index, columns=rr.Transform3D.columns(translation=H[:, :3, 3], mat3x3=H[:, :3, :3])
        )
    return poses["tcp"]


def _log_forces(rec, prefix: str, index, cols: dict, tcp: np.ndarray) -> None:
    """Arrows at the TCP: the recorded forces (base frame), and the observer's estimate from the telemetry's
    external wrench (tip coordinates [m; f]) where the run did not record it in the base frame."""
    import rerun as rr

    origins = tcp[:, :3, 3]
    forces = {name: np.asarray(cols[name], dtype=float) for name in _FORCES if name in cols and cols[name].ndim == 2}
    if "estimated_force" not in forces and "external_wrench" in cols:
        wrench = np.asarray(cols["external_wrench"], dtype=float)
        forces["estimated_force"] = np.einsum("kij,kj->ki", tcp[:, :3, :3], wrench[:, 3:])
    for name, force in forces.items():
        rec.send_columns(
            f"{prefix}/world/forces/{name}",
            indexes=index,
            columns=rr.Arrows3D.columns(origins=origins, vectors=FORCE_SCALE * np.nan_to_num(force)),
        )


def _log_hand(rec, scene: Scene, prefix: str, t: np.ndarray) -> None:
    """The simulated hand's grasp point while it holds the tool (a sphere), logged where it is."""
    import rerun as rr

    assert scene.hand is not None
    held = [(float(tk), scene.hand(float(tk))) for tk in t]
    held = [(tk, g) for tk, g in held if g is not None]
    if not held:
        return
    times = np.array([tk for tk, _ in held])
    points = np.array([np.asarray(g, dtype=float) for _, g in held])
    rec.send_columns(
        f"{prefix}/world/hand",
        indexes=[rr.TimeColumn(TIMELINE, duration=times)],
        columns=rr.Points3D.columns(positions=points, radii=np.full(len(points), 0.03)),
    )


def _log_phantom(rec, phantom, prefix: str, index, x: np.ndarray) -> None:
    """The phantom's plate: a box at its face, moving along its joint by the recorded plate position."""
    import rerun as rr

    d = np.asarray(phantom.direction, dtype=float)
    entity = f"{prefix}/world/phantom"
    rec.send_columns(entity, indexes=index, columns=rr.Transform3D.columns(translation=np.outer(x, d)))
    centre = np.asarray(phantom.face_center, dtype=float) + 0.5 * phantom.thickness * d
    rec.log(
        f"{entity}/plate",
        rr.Boxes3D(
            centers=[centre],
            half_sizes=[[phantom.half_size, phantom.half_size, 0.5 * phantom.thickness]],
            quaternions=[_rotation_to(d)],
        ),
        static=True,
    )


def recording_in(target: str) -> str:
    """The .rrd ``seaic view`` opens: ``target`` itself, or the newest .rrd in a run's output folder.
    @throws ValueError naming what is missing."""
    if os.path.isdir(target):
        found = sorted(
            (os.path.join(target, f) for f in os.listdir(target) if f.endswith(".rrd")), key=os.path.getmtime
        )
        if not found:
            raise ValueError(
                f"{target}: no .rrd in it; record one with seaic run ... --out {target} --rerun {target}/run.rrd"
            )
        return found[-1]
    if not os.path.exists(target):
        raise ValueError(f"{target}: no such file or folder")
    if not target.endswith(".rrd"):
        raise ValueError(f"{target}: not a Rerun recording (.rrd) or a folder")
    return target


def viewer_command(path: str, screenshot: Optional[str] = None) -> list[str]:
    """The Rerun viewer (rerun-sdk's own, ``python -m rerun``) on ``path``; with ``screenshot``, it saves one
    (1600×1000) and quits."""
    import sys

    command = [sys.executable, "-m", "rerun", path]
    if screenshot is not None:
        command += ["--screenshot-to", screenshot, "--window-size", "1600x1000"]
    return command
