"""A run's telemetry as MCAP (``mcap``), for Foxglove and PlotJuggler: ``export(run_dir, path)`` reads the run's
CSVs (the ones its summary.json lists) and writes one channel per telemetry group and experiment,
``/<experiment>/<group>`` (the groups: ``seaic.viewer.groups.GROUPS``), JSON-encoded with a JSON schema, one
message per recorded step, its log time the simulated time in ns. A vector column (q, the tanks, a force) is one
array field; the limits (E_max, P_max) come from summary.json's gains."""

from __future__ import annotations

import json
import os
from typing import Optional

import numpy as np

from .groups import GROUPS, columns_from_csv, group_columns


def run_csvs(run_dir: str) -> list[str]:
    """The CSVs of a ``seaic run`` output folder, from its summary.json's file list.
    @throws ValueError naming the folder if it holds no run."""
    summary = os.path.join(run_dir, "summary.json")
    if not os.path.exists(summary):
        raise ValueError(f"{run_dir}: no summary.json (not the output of seaic run)")
    with open(summary) as f:
        files = json.load(f).get("_files", [])
    csvs = [os.path.join(run_dir, name) for name in files if name.endswith(".csv")]
    if not csvs:
        raise ValueError(f"{run_dir}: its summary.json lists no CSV")
    return csvs


def _limits(run_dir: str, experiment: str) -> dict[str, float]:
    with open(os.path.join(run_dir, "summary.json")) as f:
        gains = json.load(f).get(experiment, {}).get("gains", {})
    return {"E_max": float(gains.get("E_max_J", "nan")), "P_max": float(gains.get("P_max_W", "nan"))}


def _json_value(value):
    """JSON has no NaN: a non-finite number is null (in an array, that entry)."""
    if isinstance(value, list):
        return [v if np.isfinite(v) else None for v in value]
    return value if np.isfinite(value) else None


def _schema(group: str, series: dict[str, np.ndarray]) -> dict:
    described = dict(GROUPS[group])
    properties: dict = {"time": {"type": "number", "description": "s, simulated"}}
    for name, values in series.items():
        if values.ndim == 1:
            properties[name] = {"type": "number", "description": described[name]}
        else:
            properties[name] = {"type": "array", "items": {"type": "number"}, "description": described[name]}
    return {"title": f"seaic.{group}", "type": "object", "properties": properties}


def export(run_dir: str, path: Optional[str] = None) -> tuple[str, dict[str, int]]:
    """Writes ``path`` (default RUN_DIR/telemetry.mcap) from the run in ``run_dir``; returns the path and the
    number of messages per channel. @throws ValueError naming the folder if it holds no run."""
    from mcap.writer import Writer

    csvs = run_csvs(run_dir)  # before the file is opened: a folder without a run writes nothing
    path = path or os.path.join(run_dir, "telemetry.mcap")
    counts: dict[str, int] = {}
    with open(path, "wb") as f:
        writer = Writer(f)
        writer.start(profile="", library="seaic")
        for csv_path in csvs:
            experiment = os.path.splitext(os.path.basename(csv_path))[0]
            cols = columns_from_csv(csv_path)
            if "time" not in cols:
                continue
            t = np.atleast_1d(cols["time"])
            stamps = np.round(t * 1e9).astype(np.int64)
            for group, series in group_columns(cols, _limits(run_dir, experiment)).items():
                schema = writer.register_schema(
                    f"seaic.{group}", "jsonschema", json.dumps(_schema(group, series)).encode()
                )
                topic = f"/{experiment}/{group}"
                channel = writer.register_channel(topic, "json", schema)
                rows = [dict(time=float(tk)) for tk in t]
                for name, values in series.items():
                    listed = values.tolist()
                    for row, value in zip(rows, listed):
                        row[name] = _json_value(value)
                for k, (row, stamp) in enumerate(zip(rows, stamps)):
                    writer.add_message(channel, int(stamp), json.dumps(row).encode(), int(stamp), sequence=k)
                counts[topic] = len(rows)
        writer.finish()
    return path, counts
