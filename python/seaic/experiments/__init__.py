"""The paper's experiments (Section V) in PyBullet, and the 1-DOF case.

- ``comanipulation``: Fig. 7. Reference (30), the gains of Section V, three parts of equal length: limits
  off; limits on; limits on while a simulated hand pushes the end effector in changing directions.
- ``tanks``: Fig. 8. Limits on (after an initialisation phase with them off, as in the figure), a force of
  −10 N along the base y axis at the tool tip for 1 s from t = 15 s, tanks starting at 12 J.
- ``onedof``: the 1-DOF controller (eqs. 1-5, 24-26) on a mass, with reference steps and a push that make
  both limits and the tank act.

Each returns an ``ExperimentResult`` (time series, parts, summary); ``write_outputs`` writes the CSV and the
PNG plots, ``write_summary`` ``summary.json``.

Choices, documented here and in the README: the initial joint configuration is the well-conditioned
"elbow-low" inverse-kinematics solution [0, 101.29, 0, 81.86, 0, 70.57, 0] deg, which puts the flange exactly on
the reference at t = 0;
the simulated arm carries the drives' reflected rotor inertia (``seaic.robots.LWR4_DRIVE_INERTIA``, scaled by
``drive_inertia_scale``) because the paper's damping of 50 N m s/rad on the bare links is unstable at
1 kHz (b·Δt/I ≈ 700 on the last joint); the controller's model is the links only, as in the paper (its KDL
chain came from the URDF of the links), so its kinetic energy does not include the drives.

One module per experiment (``comanipulation``, ``tanks``, ``crosscheck``, ``onedof``) over ``common`` (the arm's
setup, the closed loop, the summary and the verdict) and ``seaic.harness`` (recorder, result, files).
"""

from __future__ import annotations

from ..harness import ExperimentResult, json_default, write_csv, write_summary
from ..robots import ELBOW_LOW, LWR4_DRIVE_INERTIA
from .comanipulation import PUSH_AMPLITUDE, PUSH_DIRECTIONS, PUSH_INTERVAL, run_comanipulation
from .common import (
    PAPER_FIG7,
    PAPER_LIMITS,
    REFERENCE_PERIOD,
    RunConfig,
    experiment_params,
    lwr4_paper_setup,
    paper_reference,
    reference_for,
    verdict,
)
from .crosscheck import crosscheck_table, run_crosscheck
from .files import write_outputs
from .onedof import ONEDOF, run_onedof
from .tanks import run_tanks

__all__ = [
    "ELBOW_LOW",
    "LWR4_DRIVE_INERTIA",
    "ONEDOF",
    "PAPER_FIG7",
    "PAPER_LIMITS",
    "PUSH_AMPLITUDE",
    "PUSH_DIRECTIONS",
    "PUSH_INTERVAL",
    "REFERENCE_PERIOD",
    "ExperimentResult",
    "RunConfig",
    "crosscheck_table",
    "experiment_params",
    "json_default",
    "lwr4_paper_setup",
    "paper_reference",
    "reference_for",
    "run_comanipulation",
    "run_crosscheck",
    "run_onedof",
    "run_tanks",
    "verdict",
    "write_csv",
    "write_outputs",
    "write_summary",
]
