"""What an experiment returns (``ExperimentResult``) and how results are written: CSV, summary.json."""

from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass, field
from typing import Optional

import numpy as np


@dataclass
class ExperimentResult:
    """One run: its name, recorded columns, labelled parts, the external force's window and its summary."""

    name: str
    columns: dict[str, np.ndarray]  #: time series, one entry per column
    parts: list[tuple[str, float, float]]  #: (label, start, end), s
    force_window: Optional[tuple[float, float]]  #: (start, end) of the external force pulse, s
    summary: dict = field(default_factory=dict)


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
