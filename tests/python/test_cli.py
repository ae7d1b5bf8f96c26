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
        (["--joint-friction", "1e300"], "outside the physical range [0, 100] N m"),
        (["--drive-inertia-scale", "1e6"], "outside the physical range [0, 10]"),
        (["--out", ""], "empty path"),
        (["--out", "/proc/x"], "cannot write there"),
        (["--out", __file__], "is not a directory"),
        (["nonsense"], "invalid choice"),
    ],
)
def test_bad_arguments_exit_2_at_once_with_one_line(args, message, tmp_path):
    if args[0] != "nonsense":
        args = ["all"] + args
    if "--out" not in args:
        args = args + ["--out", str(tmp_path / "never")]
    proc = subprocess.run(CLI + args, capture_output=True, text=True, timeout=300)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in proc.stderr, proc.stderr
    # "At once": refused before any simulation, so nothing was written (no output folder, no staging, no CSV).
    assert not (tmp_path / "never").exists() and proc.stdout == "", proc.stdout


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
    _wait_for_staging(first, out)
    second = subprocess.run(
        CLI + ["tanks", "--duration", "2", "--out", out], capture_output=True, text=True, timeout=60
    )
    assert second.returncode == 2 and "in use by another seaic run" in second.stderr, second.stderr
    assert first.wait(timeout=300) == 0, first.stderr.read()
    summary = _consistent(out)
    assert set(summary) == {"comanipulation", "_files"}


def _wait_for_staging(proc, out):
    """Waits for the event "the run holds the folder" (its staging folder exists), or for the process to end."""
    while proc.poll() is None:
        if os.path.isdir(out) and any(n.startswith(".seaic-staging") for n in os.listdir(out)):
            return
        time.sleep(0.02)
    raise AssertionError(f"the run ended (exit {proc.returncode}) before it held {out}: {proc.stderr.read()}")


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
    # 20 min of simulated time (over a minute of wall time even on a fast machine): the signal arrives mid-run,
    # sent on the event that the run holds the folder, not after a guessed delay.
    run = subprocess.Popen(
        CLI + ["comanipulation", "--duration", "1200", "--out", out],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # SIGINT as a terminal sends it, whatever the test runner inherited (a background job ignores it)
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    _wait_for_staging(run, out)
    run.send_signal(signal.SIGINT)
    code = run.wait(timeout=300)
    err = run.stderr.read()
    assert code == 130, err
    assert "keeps its previous set" in err and "Traceback" not in err, err
    assert _hashes(out) == before
    assert not any(n.startswith(".seaic-staging") for n in os.listdir(out))
    _consistent(out)


def test_ctrl_c_while_the_new_set_moves_in_says_so(tmp_path, monkeypatch):
    """SIGINT during the final renames: the new set is installed whole, and the message says the new one is there."""
    from seaic import outputs

    out = str(tmp_path / "out")
    with outputs.OutputSet(out) as first:
        for name in ("a.csv", "summary.json"):
            open(os.path.join(first.staging, name), "w").write('{"_files": ["a.csv"]}' if name[0] == "s" else "old")
        first.commit(["a.csv", "summary.json"])
    real_replace = os.replace
    calls = []

    def replace_then_interrupt(src, dst):
        real_replace(src, dst)
        if not calls:
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C after the first file moved
        calls.append(dst)

    monkeypatch.setattr(os, "replace", replace_then_interrupt)
    with outputs.OutputSet(out) as second:
        for name in ("b.csv", "summary.json"):
            open(os.path.join(second.staging, name), "w").write('{"_files": ["b.csv"]}' if name[0] == "s" else "new")
        with pytest.raises(outputs.InterruptedAfterCommit):
            second.commit(["b.csv", "summary.json"])
    assert len(calls) == 2  # both moved: the interrupt waited
    assert sorted(n for n in os.listdir(out) if not n.startswith(".")) == ["b.csv", "summary.json"]

    import seaic.__main__ as cli

    def run_interrupted_at_commit(args):
        raise outputs.InterruptedAfterCommit

    monkeypatch.setattr(cli, "_run", run_interrupted_at_commit)
    import io

    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    assert cli.main(["run", "onedof", "--out", out]) == 130
    assert "holds the new, complete set" in err.getvalue() and "previous" not in err.getvalue(), err.getvalue()
