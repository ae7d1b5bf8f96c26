"""The telemetry groups a viewer shows: one list, for the Rerun recording's time series (``seaic.viewer.rerun_log``)
and the MCAP file's channels (``seaic.viewer.mcap_export``). Each group names result columns (``ExperimentResult``
and its CSV: a vector column ``x`` is ``x_0``, ``x_1``, ... there); a run has the ones its experiment records."""

from __future__ import annotations

import numpy as np

#: group: (column, what it is) in the order shown
GROUPS: dict[str, tuple[tuple[str, str], ...]] = {
    "energy": (
        ("total_energy", "J: E_tot = T + V, held to E_max"),
        ("kinetic_energy", "J: T"),
        ("potential_energy", "J: V, the scaled springs"),
        ("E_max", "J: the limit"),
    ),
    "power": (
        ("controller_power", "W: P_c, held to P_max"),
        ("delivered_power", "W: what was sent times q-dot"),
        ("damping_power", "W: what the damping removes"),
        ("P_max", "W: the limit"),
    ),
    "scales": (
        ("energy_scale", "lambda in [0, 1]"),
        ("damping_scale", "beta >= 1"),
        ("speed_scale", "sigma in [0, 1]"),
    ),
    "tanks": (
        ("tank_energy", "J: each tank"),
        ("total_tank_energy", "J"),
        ("total_tank_deficit", "J: what the tanks delivered beyond what they held"),
    ),
    "status": (
        ("fault", "a fault step"),
        ("energy_limit_active", "lambda < 1"),
        ("power_limit_active", "beta > 1"),
        ("contact", "a contact detected"),
        ("contact_reaction_active", "the contact reaction acts"),
        ("protective_stop", "a protective stop is in force"),
        ("monitor_violation", "the independent monitor found a violation"),
    ),
    "joints": (("q", "rad"), ("qd", "rad/s"), ("tau", "N m: the torque sent")),
    "tcp": (
        ("tip_position", "m, base frame"),
        ("reference_position", "m, base frame"),
        ("position_error", "m"),
        ("orientation_error", "rad"),
        ("tip_speed", "m/s"),
    ),
    "forces": (
        ("external_force", "N, base frame: the simulated push at the tip"),
        ("hand_force", "N, base frame: the simulated hand's"),
        ("estimated_force", "N, base frame: the observer's estimate at the tip"),
        ("spring_force", "N: the phantom's spring"),
    ),
}

#: the limits, constants of a run, given by its scene rather than recorded
LIMITS = ("E_max", "P_max")


def group_columns(columns: dict[str, np.ndarray], limits: dict[str, float]) -> dict[str, dict[str, np.ndarray]]:
    """The groups of ``columns`` (result columns, or a CSV's reassembled by ``columns_from_csv``): group → {column:
    (N,) or (N, k) array}, only the columns present (the limits from ``limits``, as constant series); groups with
    no column present are left out."""
    n = len(columns["time"])
    out: dict[str, dict[str, np.ndarray]] = {}
    for group, members in GROUPS.items():
        found = {}
        for name, _ in members:
            if name in columns:
                found[name] = np.asarray(columns[name], dtype=float)
            elif name in LIMITS and np.isfinite(limits.get(name, float("nan"))):
                found[name] = np.full(n, float(limits[name]))
        if found:
            out[group] = found
    return out


def columns_from_csv(path: str) -> dict[str, np.ndarray]:
    """A result CSV's columns, the vector ones (``x_0``, ``x_1``, ...) put back together as (N, k) arrays."""
    table = np.genfromtxt(path, delimiter=",", names=True, deletechars="")
    names = list(table.dtype.names or ())
    out: dict[str, np.ndarray] = {}
    vectors: dict[str, list[str]] = {}
    for name in names:
        stem, _, index = name.rpartition("_")
        if stem and index.isdigit():
            vectors.setdefault(stem, []).append(name)
        else:
            out[name] = np.atleast_1d(table[name])
    for stem, parts in vectors.items():
        if stem in out:  # a scalar column that happens to end in a number
            continue
        parts.sort(key=lambda s: int(s.rpartition("_")[2]))
        out[stem] = np.column_stack([np.atleast_1d(table[p]) for p in parts])
    return out
