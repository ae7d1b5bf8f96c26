"""Limits from ISO/TS 15066 (power and force limiting): body regions, transferred energy, robot effective mass.

The figures are ISO/TS 15066:2016, Annex A, Tables A.2 and A.3 (permissible quasi-static force and pressure,
effective spring constant k, effective mass m_H), held by the C++ library (``seaic/iso15066.hpp``, which
names how they were verified). The standard calls them preliminary; pass your own ``table`` (a list of
``BodyRegion``) wherever one is accepted. docs/safety.md ("From a body region to E_max and P_max") gives the
procedure and what it does not cover.

Example::

    import numpy as np
    from seaic import iso15066, robots
    iso15066.transferred_energy_limit("chest")   # 1.568 J, transient: (2 x 140 N)^2 / (2 x 25 N/mm)
    print(iso15066.limits_for("hand", robots.get("lwr4"), K_t=1000 * np.eye(3)))   # E_max, P_max and why
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Optional, Union

import numpy as np

from . import _core
from ._core import BodyRegion, RobotModel
from ._core import Iso15066Limits as Limits

__all__ = [
    "BodyRegion",
    "Limits",
    "table",
    "body_regions",
    "region",
    "permissible_force",
    "transferred_energy_limit",
    "reduced_mass",
    "max_relative_speed",
    "contact_force",
    "robot_effective_mass",
    "limits_for",
]

RegionLike = Union[str, BodyRegion]


def table() -> list[BodyRegion]:
    """ISO/TS 15066:2016 Annex A's 12 body regions."""
    return list(_core.iso15066_table())


def body_regions(table: Optional[Sequence[BodyRegion]] = None) -> list[str]:
    """The region names (snake_case: ``skull``, ``face``, …, ``chest``, ``hand``, …, ``lower_leg``)."""
    return [r.name for r in (table if table is not None else _core.iso15066_table())]


def region(name: RegionLike, table: Optional[Sequence[BodyRegion]] = None) -> BodyRegion:
    """The region of that name (a ``BodyRegion`` is returned as it is).

    Raises seaic.InvalidParameter naming the unknown name and listing the table's."""
    if isinstance(name, BodyRegion):
        return name
    return _core.iso15066_region(name, list(table) if table is not None else None)


def permissible_force(r: RegionLike, contact: str = "transient") -> float:
    """N: F_qs quasi-static; transient_factor · F_qs transient (2, or 1 where transient contact is not permitted)."""
    return _core.iso15066_permissible_force(region(r), contact)


def transferred_energy_limit(r: RegionLike, contact: str = "transient") -> float:
    """E = F² / (2k) at the permissible force, J (``contact``: "transient" or "quasi_static")."""
    return _core.iso15066_transferred_energy_limit(region(r), contact)


def reduced_mass(r: RegionLike, robot_effective_mass: float) -> float:
    """μ = (1/m_H + 1/m_R)⁻¹, kg."""
    return _core.iso15066_reduced_mass(region(r), robot_effective_mass)


def max_relative_speed(r: RegionLike, robot_effective_mass: float) -> float:
    """v_rel,max = F_t / √(μ k): the fastest relative speed whose transient contact stays permissible, m/s."""
    return _core.iso15066_max_relative_speed(region(r), robot_effective_mass)


def contact_force(r: RegionLike, energy: float) -> float:
    """√(2 k E): the transient force a contact transferring ``energy`` J produces on the region, N."""
    return _core.iso15066_contact_force(region(r), energy)


def robot_effective_mass(model: RobotModel, q) -> float:
    """The arm's largest reflected mass at the tip at q over all directions, kg: 1 / λ_min(J_v M⁻¹ J_vᵀ) (M with
    the armature). The worst case for ISO's two-body model (a larger m_R lowers the permitted speed)."""
    q = np.asarray(q, dtype=float)
    J_v = np.asarray(model.jacobian(q))[:3]
    inverse_lambda = J_v @ np.linalg.solve(np.asarray(model.mass_matrix(q)), J_v.T)
    return float(1.0 / np.linalg.eigvalsh(inverse_lambda)[0])


def limits_for(
    r: RegionLike,
    robot,
    K_t,
    safety_factor: float = 0.5,
    contact_area_cm2: float = 0.0,
    q=None,
) -> Limits:
    """E_max and P_max for contacts with one body region, with the reasoning in ``.report`` (``print`` it).

    ``robot``: the robot's effective mass m_R in kg, or a ``RobotModel`` (with ``q``), or a ``seaic.robots.Robot``
    (``q`` defaults to its ``q0``): m_R is then its largest reflected mass at q (``robot_effective_mass``).
    E_max = safety_factor · min(F_t²/(2k), F_qs²/(2 k_max(K_t))); P_max = F_qs · √(2 E_max / m_R); with a contact
    area the forces are also bounded by p · A (see ``seaic/iso15066.hpp``).

    Raises seaic.InvalidParameter naming what is wrong (robot_effective_mass, K_t, safety_factor,
    contact_area_cm2, region), ValueError when a model is given without q."""
    if isinstance(robot, RobotModel):
        if q is None:
            raise ValueError("limits_for: give q with a RobotModel (the configuration its reflected mass is taken at)")
        m_R = robot_effective_mass(robot, q)
    elif hasattr(robot, "model") and hasattr(robot, "q0"):
        m_R = robot_effective_mass(robot.model, robot.q0 if q is None else q)
    else:
        m_R = robot
    return _core.iso15066_limits_for(region(r), m_R, K_t, safety_factor, contact_area_cm2)
