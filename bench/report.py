"""Prints the benchmark table from bench/run.sh's results (and, with --update-readme, writes it into
bench/README.md between the bench-table markers)."""

from __future__ import annotations

import datetime
import json
import os
import platform
import re
import subprocess
import sys


def _medians(path):
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        data = json.load(f)
    out = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median" or ("aggregate_name" not in b and b["name"] not in out):
            name = b.get("run_name", b["name"]).replace("_median", "")
            scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
            out[name] = b["real_time"] * scale  # µs
            if "agreement" in b:
                out[name + ".agreement"] = b["agreement"]
            if "steps_per_s" in b:
                out[name + ".steps_per_s"] = b["steps_per_s"]
            if "ratio" in b:
                out[name + ".ratio"] = b["ratio"]
    return out


def _machine():
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        gxx = subprocess.run(["c++", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        gxx = "c++ unknown"
    return f"{cpu}, {os.cpu_count()} cores, {gxx}, -O3, {datetime.date.today().isoformat()}"


def table(results_dir):
    s = _medians(os.path.join(results_dir, "seaic.json"))
    p = _medians(os.path.join(results_dir, "pinocchio.json"))
    with open(os.path.join(results_dir, "python.json")) as f:
        py = json.load(f)
    rows = []

    def met(ok):
        return "met" if ok else "**not met**"

    step = s["BM_ControllerStep"]
    rows.append("| work (7-DOF LWR 4+, medians) | seaic | Pinocchio | NumPy | ratio | target | status |")
    rows.append("|---|---|---|---|---|---|---|")
    if p:
        # The faster of Pinocchio's two usages (three passes, or crba WORLD with its Jacobians + gravity).
        pin_step = min(p["BM_PinocchioStep"], p.get("BM_PinocchioStepFast", float("inf")))
        pin_dyn = min(p["BM_PinocchioDynamics"], p.get("BM_PinocchioDynamicsFast", float("inf")))
        r = p["BM_SeaicStep"] / pin_step
        # The paired ratio (BM_PairedStepRatio: 256 steps of each back to back, median of the rounds' ratios) is
        # the same quantity measured where this VM's speed changes cannot fall on one side only: it decides.
        paired = p.get("BM_PairedStepRatio.ratio")
        shown = f"{paired:.2f} paired ({r:.2f} from the medians)" if paired is not None else f"{r:.2f}"
        decisive = paired if paired is not None else r
        rows.append(
            f"| controller step, C++ (pose, J, M, G, spring, λ, β, 7 tanks) | {p['BM_SeaicStep']:.2f} µs | "
            f"{pin_step:.2f} µs (3 passes {p['BM_PinocchioStep']:.2f}, "
            f"crba WORLD {p.get('BM_PinocchioStepFast', float('nan')):.2f}) | | {shown} | ≤ 0.5 | "
            f"{met(decisive <= 0.5)} |"
        )
        r2 = p["BM_SeaicOnePass"] / pin_dyn
        rows.append(
            f"| pose + J + M + G | {p['BM_SeaicOnePass']:.2f} µs (one pass) | {pin_dyn:.2f} µs "
            f"(3 passes {p['BM_PinocchioDynamics']:.2f}, "
            f"crba WORLD {p.get('BM_PinocchioDynamicsFast', float('nan')):.2f}) "
            f"| | {r2:.2f} | | |"
        )
    else:
        rows.append(f"| controller step, C++ | {step:.2f} µs | not run (no `pin`) | | | ≤ 0.5 | not measured |")
    rows.append(
        f"| pose + J + M + G, KDL's separate solvers | {s['BM_KdlSeparateAll']:.2f} µs | | | "
        f"{s['BM_OnePass'] / s['BM_KdlSeparateAll']:.2f} (one pass / KDL) | | |"
    )
    if "paired_overhead_us" in py:
        # Paired rounds (bench_python.py): Python step, loop and C++ step back to back, median of the differences.
        py_step, cpp_step, overhead = py["paired_python_step_us"], py["paired_cpp_step_us"], py["paired_overhead_us"]
        how = f"median of {py['paired_rounds']} paired rounds"
    else:
        py_step = py["python_step_us"] - py["python_loop_overhead_us"]
        cpp_step, overhead, how = step, py_step - step, "unpaired"
    rows.append(
        "| controller step through the Python bindings | "
        f"{py_step:.2f} µs (C++ {cpp_step:.2f} µs: overhead {overhead:.2f} µs, {how}) | | "
        f"{py['numpy_step_us']:.1f} µs | {py_step / py['numpy_step_us']:.3f} (seaic / NumPy) | "
        f"overhead ≤ 0.5 µs | {met(overhead <= 0.5)} |"
    )
    for name, what in [
        ("BM_RunnerEpisode", "closed-loop runner, C++ (controller + monitor + exact plant, limits and tanks on)"),
        ("BM_RunnerEpisodeContact", "the same with the momentum observer and a reaction"),
        ("BM_RunnerEpisodeNoMonitor", "the same without the independent monitor"),
    ]:
        if name + ".steps_per_s" in s:
            rate = s[name + ".steps_per_s"]
            target = "≥ 250,000 steps/s" if name == "BM_RunnerEpisode" else ""
            status = met(rate >= 250000) if target else ""
            rows.append(f"| {what} | {rate:,.0f} steps/s | | | | {target} | {status} |")
    camp_path = os.path.join(results_dir, "campaign", "summary.json")
    if os.path.exists(camp_path):
        with open(camp_path) as f:
            camp = json.load(f)
        per_min = camp["episodes_per_min"]
        rows.append(
            f"| campaign, {camp['episodes']} random episodes × {camp['duration_s']:g} s on a LocalCluster of "
            f"{os.cpu_count()} workers (`seaic campaign`) | {per_min:,.0f} episodes/min "
            f"({camp['steps_per_s']:,.0f} steps/s; 10⁴ episodes in {1e4 / per_min:.1f} min) | | | | "
            f"10⁴ in ≤ 5 min | {met(1e4 / per_min <= 5.0)} |"
        )
    rows.append(
        f"| closed loop with PyBullet at 1 kHz (Python) | {py['closed_loop_steps_per_s']:,.0f} steps/s | | | | "
        f"≥ 30,000 steps/s | {met(py['closed_loop_steps_per_s'] >= 30000)} |"
    )
    rows.append("| heap allocations per step | 0 (test `Controller.StepAllocatesNothingOnAnyPath`) | | | | 0 | met |")
    rows.append("")
    rows.append("| call | median |")
    rows.append("|---|---|")
    for name in [
        "BM_KdlPose",
        "BM_KdlJacobian",
        "BM_KdlMassMatrix",
        "BM_KdlGravity",
        "BM_KdlCoriolis",
        "BM_KdlSeparateAll",
        "BM_OnePass",
        "BM_SpatialSpring",
        "BM_ControllerStep",
        "BM_ControllerStepLimitsOff",
        "BM_ControllerStepTanksOff",
        "BM_ControllerStepPlain",
        "BM_KdlEnergyTerms",
        "BM_Coriolis",
        "BM_OneDofStep",
    ]:
        if name in s:
            rows.append(f"| `{name[3:]}` | {s[name] * 1000:.0f} ns |")
    rows.append(f"| PyBullet `stepSimulation` (DIRECT, 1 ms) | {py['pybullet_step_us'] * 1000:.0f} ns |")
    rows.append("")
    pin_agree = (
        f"{p['BM_PinocchioStep.agreement']:.1e} (both usages)" if "BM_PinocchioStep.agreement" in p else "(not run)"
    )
    rows.append(
        f"Baselines agree with seaic before timing (largest relative torque difference; neither is timed "
        f"above 1e-9): NumPy {py['numpy_agreement_rel']:.1e}, Pinocchio {pin_agree}."
    )
    rows.append(f"Machine: {_machine()}.")
    return "\n".join(rows)


def main(argv):
    results = argv[1] if len(argv) > 1 else "build/bench/results"
    t = table(results)
    print(t)
    if "--update-readme" in argv:
        path = os.path.join(os.path.dirname(__file__), "README.md")
        with open(path) as f:
            text = f.read()
        text = re.sub(
            r"<!-- bench-table -->.*<!-- /bench-table -->",
            "<!-- bench-table -->\n" + t + "\n<!-- /bench-table -->",
            text,
            flags=re.S,
        )
        with open(path, "w") as f:
            f.write(text)
        print(f"\nwrote the table into {path}")


if __name__ == "__main__":
    main(sys.argv)
