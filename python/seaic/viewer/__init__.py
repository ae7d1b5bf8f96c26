"""Looking at runs: a Rerun recording of the arm, its frames, forces and time series (``seaic.viewer.rerun_log``;
``seaic run ... --rerun FILE.rrd``), the telemetry as MCAP for Foxglove and PlotJuggler
(``seaic.viewer.mcap_export``; ``seaic export-mcap RUN_DIR``), and the groups both show (``seaic.viewer.groups``).
See docs/viewer.md."""

from __future__ import annotations

from .groups import GROUPS, columns_from_csv, group_columns

__all__ = ["GROUPS", "columns_from_csv", "group_columns"]
