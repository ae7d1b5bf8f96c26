"""Figures in the manner of the paper's Fig. 7 and Fig. 8, and of the 1-DOF experiment (matplotlib, Agg)."""

from __future__ import annotations

import os

import numpy as np

PART_COLOURS = ["#dddddd", "#cfe3f5", "#f8dcc4", "#d9f0d3"]


def figure_grid(rows):
    """A matplotlib figure (Agg) of ``rows`` axes stacked on one time axis: ``(plt, fig, axes)``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(rows, 1, figsize=(10, 2.1 * rows), sharex=True)
    return plt, fig, axes


def save_figure(plt, fig, axes, path: str) -> str:
    """Grid on every axis, tight layout, written to ``path`` (110 dpi) and closed; returns ``path``."""
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _shade(axes, result):
    for ax in axes:
        for i, (_label, a, b) in enumerate(result.parts):
            ax.axvspan(a, b, color=PART_COLOURS[i % len(PART_COLOURS)], alpha=0.5, lw=0)
        if result.force_window:
            ax.axvspan(*result.force_window, color="#e06666", alpha=0.35, lw=0)
        ax.grid(alpha=0.3)


def _label_parts(ax, result):
    top = ax.get_ylim()[1]
    for label, a, b in result.parts:
        ax.text(0.5 * (a + b), top, label, ha="center", va="bottom", fontsize=8)


def plot(result, out_dir: str) -> list[str]:
    if result.name == "comanipulation":
        return [_fig7(result, os.path.join(out_dir, "comanipulation.png"))]
    if result.name == "tanks":
        return [_fig8(result, os.path.join(out_dir, "tanks.png"))]
    if result.name == "onedof":
        return [_onedof(result, os.path.join(out_dir, "onedof.png"))]
    raise ValueError(result.name)


def _fig7(result, path):
    c, E_max, P_max = result.columns, result.summary["gains"]["E_max_J"], result.summary["gains"]["P_max_W"]
    t = c["time"]
    plt, fig, ax = figure_grid(4)
    ax[0].plot(t, c["total_energy"], lw=0.8, label="total energy")
    ax[0].axhline(E_max, color="r", ls="--", lw=1, label="E_max")
    ax[0].set_ylabel("E_tot (J)")
    ax[0].set_ylim(0, max(3 * E_max, 1.05 * float(np.percentile(c["total_energy"], 99))))
    ax[1].plot(t, c["controller_power"], lw=0.8, label="controller power")
    ax[1].axhline(P_max, color="r", ls="--", lw=1, label="P_max")
    ax[1].set_ylabel("P_c (W)")
    lo, hi = np.percentile(c["controller_power"], [0.5, 99.5])
    ax[1].set_ylim(min(lo, -P_max) * 1.1, max(hi, P_max) * 1.1)
    ax[2].plot(t, c["position_error"], lw=0.8)
    ax[2].set_ylabel("‖e_t‖ (m)")
    ax[3].plot(t, c["orientation_error"], lw=0.8)
    ax[3].set_ylabel("‖e_o‖ (rad)")
    ax[3].set_xlabel("time (s)")
    _shade(ax, result)
    for a in ax[:2]:
        a.legend(loc="upper right", fontsize=8)
    _label_parts(ax[0], result)
    fig.suptitle("Co-manipulation (cf. Fig. 7): energy and power limits, tracking errors", y=0.995)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _fig8(result, path):
    c, P_max = result.columns, result.summary["gains"]["P_max_W"]
    t = c["time"]
    plt, fig, ax = figure_grid(4)
    ax[0].plot(t, c["controller_power"], lw=0.8)
    ax[0].axhline(P_max, color="r", ls="--", lw=1, label="P_max")
    ax[0].set_ylabel("P_c (W)")
    lo, hi = np.percentile(c["controller_power"], [0.5, 99.5])
    ax[0].set_ylim(min(lo, -P_max) * 1.1, max(hi, P_max) * 1.1)
    ax[0].legend(loc="upper right", fontsize=8)
    ax[1].plot(t, c["damping_scale"], lw=0.8)
    ax[1].set_ylabel("β")
    for j in range(3):
        ax[2].plot(t, c["tank_energy"][:, j], lw=1, label=f"tank {j + 1}")
    ax[2].set_ylabel("tank energy (J)")
    ax[2].legend(loc="lower left", fontsize=8)
    ax[3].plot(t, c["reference_position"][:, 1], "k--", lw=0.8, label="reference y")
    ax[3].plot(t, c["tip_position"][:, 1], lw=0.9, label="tip y")
    ax[3].set_ylabel("y (m)")
    ax[3].set_xlabel("time (s)")
    ax[3].legend(loc="upper right", fontsize=8)
    _shade(ax, result)
    _label_parts(ax[0], result)
    fig.suptitle("Energy tanks (cf. Fig. 8): −10 N along y at the tip (red)", y=0.995)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _onedof(result, path):
    c, s = result.columns, result.summary["setup"]
    t = c["time"]
    plt, fig, ax = figure_grid(5)
    ax[0].plot(t, c["reference"], "k--", lw=0.8, label="x_d")
    ax[0].plot(t, c["x"], lw=0.9, label="x")
    ax[0].set_ylabel("x (m)")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[1].plot(t, c["total_energy"], lw=0.8)
    ax[1].axhline(s["E_max"], color="r", ls="--", lw=1, label="E_max")
    ax[1].set_ylabel("E_tot (J)")
    ax[1].legend(loc="upper right", fontsize=8)
    ax[2].plot(t, c["controller_power"], lw=0.8)
    ax[2].axhline(s["P_max"], color="r", ls="--", lw=1, label="P_max")
    ax[2].set_ylabel("P_c (W)")
    ax[2].legend(loc="upper right", fontsize=8)
    ax[3].plot(t, c["energy_scale"], lw=0.8, label="k / k0")
    ax[3].plot(t, np.minimum(c["damping_scale"], 10), lw=0.8, label="b / b0 (≤ 10 shown)")
    ax[3].legend(loc="upper right", fontsize=8)
    ax[4].plot(t, c["tank_energy"], lw=1)
    ax[4].axhline(s["tank_epsilon"], color="r", ls="--", lw=1, label="ε")
    ax[4].set_ylabel("tank (J)")
    ax[4].set_xlabel("time (s)")
    ax[4].legend(loc="upper right", fontsize=8)
    _shade(ax, result)
    fig.suptitle("1-DOF safety- and energy-aware impedance control (eqs. 1-5, 24-26)", y=0.995)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def collision_figure(region: str, cases: dict, path: str) -> str:
    """The collision bench for one body region: the phantom's spring force against the permissible transient
    and quasi-static forces, and the energy the phantom took and the arm's true kinetic energy, per case."""
    plt, fig, ax = figure_grid(2)
    colours = {"limits_off": "#c0392b", "limits_link_only": "#e69f00", "limits_with_armature": "#0072b2"}
    any_summary = next(iter(cases.values())).summary
    for case, r in cases.items():
        c = r.columns
        ax[0].plot(c["time"], c["spring_force"], lw=0.9, color=colours.get(case), label=case)
        ax[1].plot(c["time"], c["plate_energy"], lw=0.9, color=colours.get(case), label=f"{case}: phantom")
        ax[1].plot(c["time"], c["arm_kinetic_energy"], lw=0.7, ls=":", color=colours.get(case), label=f"{case}: arm T")
    ax[0].axhline(any_summary["permissible_transient_N"], color="k", ls="--", lw=1, label="permissible transient")
    ax[0].axhline(any_summary["permissible_quasi_static_N"], color="k", ls=":", lw=1, label="permissible quasi-static")
    ax[0].set_ylabel("force (N)")
    ax[0].set_title(f"collision bench: {region}")
    ax[0].legend(fontsize=7, loc="upper right")
    ax[1].set_ylabel("energy (J)")
    ax[1].set_xlabel("time (s)")
    ax[1].legend(fontsize=6, loc="upper right", ncol=2)
    return save_figure(plt, fig, ax, path)
