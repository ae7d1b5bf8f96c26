"""An experiment's files: its CSV and figures (summary.json: ``seaic.harness.write_summary``)."""

from __future__ import annotations

import os

from ..harness import ExperimentResult, write_csv


def write_outputs(result: ExperimentResult, out_dir: str) -> list[str]:
    """Writes <name>.csv (‖e_t‖, ‖e_o‖ are its position_error and orientation_error columns) and the PNG
    figures into out_dir; returns the paths. The summaries go to summary.json (see write_summary)."""
    from .. import plots

    os.makedirs(out_dir, exist_ok=True)
    paths = []
    csv_path = os.path.join(out_dir, f"{result.name}.csv")
    write_csv(result, csv_path)
    paths.append(csv_path)
    paths += plots.plot(result, out_dir)
    return paths
