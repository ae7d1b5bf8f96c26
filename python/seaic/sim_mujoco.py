"""Deprecated: the MuJoCo backend moved to ``seaic.sim.mujoco`` (``seaic.sim.Simulation(..., backend="mujoco")``
picks it). This module re-exports its public names and will be removed in seaic 0.4."""

from __future__ import annotations

import warnings

from .sim.mujoco import CONTACT_SOLREF, MESH_FORMATS, MujocoSimulation

__all__ = ["CONTACT_SOLREF", "MESH_FORMATS", "MujocoSimulation"]

warnings.warn(
    "seaic.sim_mujoco moved to seaic.sim.mujoco; this module will be removed in seaic 0.4",
    DeprecationWarning,
    stacklevel=2,
)
