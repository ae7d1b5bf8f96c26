"""The command line against bad arguments, concurrent runs and Ctrl-C: one line and exit code 2 for every bad
argument, before any simulation; a folder that never holds a mixed or truncated set of outputs."""

from __future__ import annotations

import csv
import hashlib
import json
import os
import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip("pybullet")

CLI = [sys.executable, "-m", "seaic", "run"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--duration", "inf"], "must be finite"),
        (["--duration", "0.0004"], "at least one control period"),
        (["--duration", "1e-9"], "at least one control period"),
        (["--duration", "1e9"], "GiB of time series"),
        (["--duration", "-1"], "must be > 0"),
        (["--duration", "abc"], "is not a number"),
        (["--joint-friction", "inf"], "must be finite"),
        (["--joint-friction", "-1"], "must be >= 0"),
        (["--drive-inertia-scale", "nan"], "must be finite"),
        (["--out", ""], "empty path"),
        (["--out", "/proc/x"], "cannot write there"),
        (["--out", __file__], "is not a directory"),
        (["nonsense"], "invalid choice"),
    ],
)
def test_bad_arguments_exit_2_at_once_with_one_line(args, message):
    if args[0] != "nonsense":
        args = ["all"] + args
    t0 = time.perf_counter()
    proc = subprocess.run(CLI + args, capture_output=True, text=True, timeout=60)
    elapsed = time.perf_counter() - t0
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in proc.stderr, proc.stderr
    assert elapsed < 2.0, elapsed


def _hashes(folder):
    return {
        n: hashlib.sha256(open(os.path.join(folder, n), "rb").read()).hexdigest()
        for n in sorted(os.listdir(folder))
        if not n.startswith(".")
    }


def _consistent(folder):
    """Every CSV row has the header's number of fields, and summary.json lists exactly the files there."""
    summary = json.load(open(os.path.join(folder, "summary.json")))
    files = set(summary["_files"])
    assert files == {n for n in os.listdir(folder) if not n.startswith(".")}, (files, os.listdir(folder))
    for name in files:
        if name.endswith(".csv"):
            rows = list(csv.reader(open(os.path.join(folder, name))))
            assert len(rows) > 1 and all(len(r) == len(rows[0]) for r in rows), name
            assert name[:-4] in summary
    return summary


def test_a_second_run_into_a_folder_in_use_fails_at_once(tmp_path):
    out = str(tmp_path / "out")
    first = subprocess.Popen(
        CLI + ["comanipulation", "--duration", "6", "--out", out],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + 60
    while time.time() < deadline and not (
        os.path.isdir(out) and any(n.startswith(".seaic-staging") for n in os.listdir(out))
    ):
        time.sleep(0.05)
    second = subprocess.run(
        CLI + ["tanks", "--duration", "2", "--out", out], capture_output=True, text=True, timeout=60
    )
    assert second.returncode == 2 and "in use by another seaic run" in second.stderr, second.stderr
    assert first.wait(timeout=300) == 0, first.stderr.read()
    summary = _consistent(out)
    assert set(summary) == {"comanipulation", "_files"}


def test_a_new_set_replaces_the_previous_one_whole(tmp_path):
    out = str(tmp_path / "out")
    assert (
        subprocess.run(CLI + ["all", "--duration", "1", "--out", out], capture_output=True, timeout=300).returncode == 0
    )
    assert {"comanipulation.csv", "tanks.csv", "onedof.csv"} <= set(os.listdir(out))
    assert (
        subprocess.run(CLI + ["onedof", "--duration", "1", "--out", out], capture_output=True, timeout=300).returncode
        == 0
    )
    summary = _consistent(out)
    assert set(summary) == {"onedof", "_files"} and not os.path.exists(os.path.join(out, "comanipulation.csv"))


def test_ctrl_c_leaves_the_previous_complete_set(tmp_path):
    out = str(tmp_path / "out")
    assert (
        subprocess.run(CLI + ["onedof", "--duration", "1", "--out", out], capture_output=True, timeout=300).returncode
        == 0
    )
    before = _hashes(out)
    run = subprocess.Popen(
        CLI + ["comanipulation", "--duration", "30", "--out", out],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(3.0)
    run.send_signal(signal.SIGINT)
    code = run.wait(timeout=120)
    assert code == 130, run.stderr.read()
    assert _hashes(out) == before
    assert not any(n.startswith(".seaic-staging") for n in os.listdir(out))
    _consistent(out)
