"""What ``seaic run`` prints for the paper's experiments: the errors per part beside the paper's."""

from __future__ import annotations

from ..harness import ExperimentResult


def paper_table(results: list[ExperimentResult]) -> str:
    """Ours against the paper's numbers, one row per part of each run, then one line per run: its duration and
    wall time, the tank balance error, the deficit, the monitor's violations and the faults."""
    lines = []
    head = (
        f"{'experiment / part':<42} {'|e_t| mean (SD) m':>22} {'paper':>18} {'|e_o| mean (SD) rad':>22} "
        f"{'paper':>18} {'max E J':>8} {'max P W':>8} {'min tank J':>10}"
    )
    lines.append(head)
    lines.append("-" * len(head))
    for r in results:
        for label, s in r.summary["parts"].items():
            et = f"{s['position_error_mean_m']:.4f} ({s['position_error_sd_m']:.4f})"
            eo = (
                f"{s['orientation_error_mean_rad']:.4f} ({s['orientation_error_sd_rad']:.4f})"
                if "orientation_error_mean_rad" in s
                else "-"
            )
            pet = (
                f"{s['paper_position_error_mean_m']:.4f} ({s['paper_position_error_sd_m']:.4f})"
                if "paper_position_error_mean_m" in s
                else "-"
            )
            peo = (
                f"{s['paper_orientation_error_mean_rad']:.4f} ({s['paper_orientation_error_sd_rad']:.4f})"
                if "paper_orientation_error_mean_rad" in s
                else "-"
            )
            lines.append(
                f"{r.name + ' / ' + label:<42} {et:>22} {pet:>18} {eo:>22} {peo:>18} "
                f"{s['max_total_energy_J']:>8.3f} {s['max_controller_power_W']:>8.3f} {s['min_tank_energy_J']:>10.3f}"
            )
    lines.append("")
    for r in results:
        s = r.summary
        extra = ""
        if "monitor" in s:
            m = s["monitor"]
            extra = (
                f", tank deficit {s['tank_deficit_J']:.1e} J, monitor violations "
                f"{m['energy']['count']}/{m['power']['count']}/{m['tank']['count']} (energy/power/tank)"
            )
        lines.append(
            f"{r.name}: {s['duration_s']:.1f} s simulated in {s['wall_time_s']:.2f} s "
            f"(real-time factor {s['real_time_factor']:.1f}), tank balance error "
            f"{s['tank_balance_error_J']:.1e} J, faults {s['faults']}{extra}"
        )
    return "\n".join(lines)
