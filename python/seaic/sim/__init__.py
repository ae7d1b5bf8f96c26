"""Simulated arms for seaic's experiments: PyBullet (the default) and MuJoCo behind one interface.

``Simulation(config)`` loads the arm a ``SimulationConfig`` describes (``SimulationConfig.for_model`` for a model's
own arm; ``seaic.robots.get(name).simulation_config()`` for a preset) on the backend it names. The modules:
``config`` (what is loaded, the plant options' ranges, the hand and the phantom), ``urdf_edit`` (the URDF copy the
simulators load), ``backend`` (the interface), ``pybullet`` and ``mujoco`` (the backends).
"""

from __future__ import annotations

from .._lwr4 import LWR4_TIP
from .backend import SimulationBackend
from .config import BACKENDS, PLANT_RANGES, Hand, Phantom, SimulationConfig, check_plant_value
from .pybullet import PyBulletSimulation
from .urdf_edit import matrix_rpy, rpy_matrix, urdf_with_drive_inertia, write_urdf_copy

__all__ = [
    "BACKENDS",
    "LWR4_TIP",
    "PLANT_RANGES",
    "Hand",
    "Phantom",
    "PyBulletSimulation",
    "Simulation",
    "SimulationBackend",
    "SimulationConfig",
    "check_plant_value",
    "matrix_rpy",
    "rpy_matrix",
    "urdf_with_drive_inertia",
    "write_urdf_copy",
]


def Simulation(config: SimulationConfig | None = None, **overrides) -> SimulationBackend:  # noqa: N802
    """One simulated world with one fixed-base arm in torque control, on ``config.backend``: PyBullet
    (``PyBulletSimulation``, the default) or MuJoCo (``seaic.sim.mujoco.MujocoSimulation``), both with the
    interface of ``SimulationBackend``.

    Construct it from a ``SimulationConfig`` (``SimulationConfig.for_model`` for a model's own arm) and/or its
    fields as keywords. Raises ValueError naming what is wrong: an unknown backend, link or joint, a
    non-physical inertia the simulator would silently change, drive inertia on a joint that is not controlled.
    """
    backend = overrides.get("backend", config.backend if config is not None else "pybullet")
    if backend == "pybullet":
        return PyBulletSimulation(config, **overrides)
    if backend == "mujoco":
        from .mujoco import MujocoSimulation

        return MujocoSimulation(config, **overrides)
    raise ValueError(f"backend: '{backend}' is not one of {', '.join(BACKENDS)}")
