"""What every seaic experiment's closed loop shares: the loop itself (``closed_loop``), the recorder, the progress
bar, per-part statistics, the result and its files. The experiments (``seaic.experiments``, ``seaic.collision``,
``seaic.contact``, ``seaic.safety``, ``seaic.autonomy``) build on it."""

from __future__ import annotations

from .loop import LoopStep, closed_loop
from .recorder import Recorder, part_stats, progress_bar
from .result import ExperimentResult, Scene, json_default, write_csv, write_summary

__all__ = [
    "ExperimentResult",
    "LoopStep",
    "Recorder",
    "Scene",
    "closed_loop",
    "json_default",
    "part_stats",
    "progress_bar",
    "write_csv",
    "write_summary",
]
