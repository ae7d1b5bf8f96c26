"""Repeats the two paired measurements of bench/README.md, to see how far this machine's speed moves them:
seaic's step / Pinocchio's faster step (BM_PairedStepRatio) and the bindings' overhead (bench_python.py's
paired rounds), N times, with the C++ step's time beside them as a gauge of the machine's speed at the time.

    .venv/bin/python bench/paired.py 10       # after bash bench/run.sh has built build/bench
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import seaic
from seaic.robots import ELBOW_LOW, LWR4_DRIVE_INERTIA

HERE = os.path.dirname(os.path.abspath(__file__))
BUILD = os.path.join(HERE, "..", "build", "bench", "bench")
sys.path.insert(0, HERE)
import bench_python  # noqa: E402  (bench/ is not a package)


def paired_ratio():
    out = subprocess.run(
        [
            os.path.join(BUILD, "seaic_bench_pinocchio"),
            "--benchmark_filter=^BM_PairedStepRatio$",
            "--benchmark_min_time=1",
            "--benchmark_format=json",
        ],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return json.loads(out)["benchmarks"][0]["ratio"]


def main(n=10):
    model = seaic.lwr4().with_armature(LWR4_DRIVE_INERTIA)
    params = seaic.ControllerParams.paper(7)
    params.tank_initial_energy = 1e9  # as BM_ControllerStep
    H = model.forward_kinematics(ELBOW_LOW)
    H[1, 3] += 0.1
    ctrl = seaic.Controller(model, params)
    ctrl.set_reference(H)
    ctrl.reset(ELBOW_LOW)
    ring, qd = bench_python._ring(), np.full(7, 0.2)
    rows = []
    for _ in range(int(n)):
        ratio = paired_ratio()
        r = bench_python._paired_overhead(ctrl, ring, qd, BUILD)
        rows.append((ratio, r["paired_overhead_us"], r["paired_cpp_step_us"]))
        print(
            f"{time.strftime('%H:%M:%S')}  ratio {ratio:.3f}  overhead {rows[-1][1]:.3f} µs  "
            f"C++ step {rows[-1][2]:.3f} µs",
            flush=True,
        )
    for k, name in enumerate(["ratio", "overhead µs", "C++ step µs"]):
        v = [r[k] for r in rows]
        print(f"{name}: median {statistics.median(v):.3f}, min {min(v):.3f}, max {max(v):.3f}")


if __name__ == "__main__":
    main(*sys.argv[1:])
