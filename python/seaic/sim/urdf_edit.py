"""Rewriting a URDF for a simulator: the drives' rotor inertia added to the links, a payload and a TCP collider as
links, explicit massless inertials, absolute mesh paths; and URDF's roll-pitch-yaw convention."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from typing import Optional

import numpy as np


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
    return write_urdf_copy(urdf_path, drive_inertia, out_path)


def write_urdf_copy(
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
    rpy = matrix_rpy(R)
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
        rpy=" ".join(repr(float(v)) for v in matrix_rpy(np.asarray(frame)[:3, :3])),
    )


def matrix_rpy(R: np.ndarray) -> np.ndarray:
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
    a_inertial = rpy_matrix(rpy).T @ a  # the axis in the inertial frame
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


def rpy_matrix(rpy) -> np.ndarray:
    """The rotation matrix of URDF's roll-pitch-yaw (R = Rz(y) Ry(p) Rx(r)), rad."""
    r, p, y = rpy
    Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx
