"""What an experiment returns (``ExperimentResult``) and how results are written: CSV, summary.json."""

from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Optional

import numpy as np


@dataclass
class Scene:
    """What a viewer needs besides the columns to draw an arm's run (``seaic.viewer``): the controller's model and
    the URDF it came from (its joints, in the order of the "q" column), the reference pose (4×4, base frame) at a
    time, the limits, and the phantom's plate if there is one. Nothing of it runs in the controller's step."""

    model: Any  #: seaic.RobotModel
    urdf_path: str
    reference: Optional[Callable[[float], np.ndarray]] = None
    E_max: float = float("nan")  #: J
    P_max: float = float("nan")  #: W
    phantom: Any = None  #: seaic.sim.Phantom, or None
    #: the simulated hand's grasp point (3,), base frame, at a time, or None while no hand holds the tool
    hand: Optional[Callable[[float], Optional[np.ndarray]]] = None


@dataclass
class ExperimentResult:
    """One run: its name, recorded columns, labelled parts, the external force's window and its summary; for an
    arm, the scene a viewer draws it in (``scene``)."""

    name: str
    columns: dict[str, np.ndarray]  #: time series, one entry per column
    parts: list[tuple[str, float, float]]  #: (label, start, end), s
    force_window: Optional[tuple[float, float]]  #: (start, end) of the external force pulse, s
    summary: dict = field(default_factory=dict)
    scene: Optional[Scene] = None


def write_csv(result: ExperimentResult, path: str) -> None:
    """Writes the result's columns as CSV: one column per scalar series, ``name_i`` per entry of a vector one."""
    cols = result.columns
    header, blocks = [], []
    for name, arr in cols.items():
        arr2 = arr.reshape(len(arr), -1) if arr.ndim > 1 else arr.reshape(-1, 1)
        if arr.ndim == 1:
            header.append(name)
        else:
            header += [f"{name}_{i}" for i in range(arr2.shape[1])]
        blocks.append(arr2.astype(float))
    table = np.hstack(blocks)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in table:
            w.writerow([f"{v:.9g}" for v in row])


def write_summary(results: list[ExperimentResult], out_dir: str, files: Optional[list[str]] = None) -> str:
    """Writes summary.json: one entry per experiment run, and under "_files" the names of the set's files."""
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "summary.json")
    content: dict = {r.name: r.summary for r in results}
    if files is not None:
        content["_files"] = [os.path.basename(f) for f in files] + ["summary.json"]
    with open(path, "w") as f:
        json.dump(content, f, indent=2, default=json_default)
    return path


def json_default(o):
    """``json.dump``'s ``default``: numpy arrays as lists, numpy scalars as Python numbers."""
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    raise TypeError(type(o))
