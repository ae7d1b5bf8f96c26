"""A campaign folder is the evidence of one campaign spec: resuming it with other options is refused (exit 2,
naming the option), --replay ID --out DIR replays DIR's episode, nonsense options exit 2 at once, Ctrl-C ends with
exit 130 and keeps every finished episode. Every wait here is on an event from the process (a row written, the
process's exit), never a fixed time."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from seaic import campaign

pytest.importorskip("distributed")

CLI = [sys.executable, "-m", "seaic", "campaign"]


def _run(args, timeout=600):
    return subprocess.run(CLI + args, capture_output=True, text=True, timeout=timeout)


def _rows(out) -> list[dict]:
    with open(os.path.join(out, "episodes.csv"), newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


@pytest.fixture(scope="module")
def seeded(tmp_path_factory):
    """A 4-episode, 1 s campaign of seed 1 (the folder the refusals below try to mix into)."""
    out = str(tmp_path_factory.mktemp("campaign") / "c")
    r = _run(["--episodes", "4", "--duration", "1", "--seed", "1", "--workers", "1", "--out", out])
    assert r.returncode == 0, r.stdout + r.stderr
    return out


@pytest.mark.parametrize(
    "change, option",
    [
        (["--seed", "2", "--duration", "1"], "--seed 1, not 2"),
        (["--seed", "1", "--duration", "2"], "--duration 1, not 2"),
        (["--seed", "1", "--duration", "1", "--robot", "iiwa14"], "--robot lwr4, not iiwa14"),
        (["--seed", "1", "--duration", "1", "--inject-fault", "3"], "--inject-fault (none), not 3"),
    ],
)
def test_resuming_with_another_spec_is_refused_naming_the_option(seeded, change, option):
    before = open(os.path.join(seeded, "episodes.csv")).read(), open(os.path.join(seeded, "summary.json")).read()
    r = _run(["--episodes", "8", "--workers", "1", "--out", seeded] + change, timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert lines[0].startswith("seaic campaign: error:") and option in lines[0] and "--force-new" in lines[0], lines
    after = open(os.path.join(seeded, "episodes.csv")).read(), open(os.path.join(seeded, "summary.json")).read()
    assert after == before  # nothing was run, nothing rewritten


def test_the_spec_and_its_hash_are_in_the_csv_and_the_summary(seeded):
    summary = json.load(open(os.path.join(seeded, "summary.json")))
    stored = campaign.stored_spec(seeded)
    assert (
        stored
        == summary["spec"]
        == {
            "randomization": campaign.RANDOMIZATION,
            "seed": 1,
            "robot": "lwr4",
            "duration": 1.0,
            "inject_fault": [],
        }
    )
    assert summary["spec_hash"] == campaign.spec_hash(stored) and len(summary["spec_hash"]) == 16
    first = open(os.path.join(seeded, "episodes.csv")).readline()
    assert first.startswith("# seaic campaign spec ") and first.rstrip().endswith("sha256=" + summary["spec_hash"])


def test_replay_with_out_takes_the_folders_spec(seeded):
    rows = {int(r["episode"]): r for r in _rows(seeded)}
    r = _run(["--replay", "2", "--out", seeded], timeout=120)
    assert r.returncode == 0, r.stderr
    replayed = json.loads(r.stdout)
    assert replayed["steps"] == 1000  # 1 s, the folder's duration, not the default 10 s
    assert replayed["lowest_tank_J"] == pytest.approx(float(rows[2]["lowest_tank_J"]), rel=1e-12)
    assert replayed["mean_position_error_m"] == pytest.approx(float(rows[2]["mean_position_error_m"]), rel=1e-12)
    # The default seed (0) would be another episode: a replay that ignored the folder would not match.
    other = campaign.run_episode(campaign.draw_spec(2, 0, "lwr4", 1.0))
    assert other["lowest_tank_J"] != pytest.approx(float(rows[2]["lowest_tank_J"]), rel=1e-6)
    r = _run(["--replay", "2", "--out", seeded, "--seed", "3"], timeout=120)
    assert r.returncode == 2 and "--seed 3: --out" in r.stderr and "--seed 1" in r.stderr, r.stderr


def test_force_new_starts_the_folder_over(tmp_path, seeded):
    out = str(tmp_path / "c")
    assert _run(["--episodes", "2", "--duration", "1", "--seed", "1", "--workers", "1", "--out", out]).returncode == 0
    r = _run(["--episodes", "3", "--duration", "0.5", "--seed", "2", "--workers", "1", "--out", out, "--force-new"])
    assert r.returncode == 0, r.stderr
    summary = json.load(open(os.path.join(out, "summary.json")))
    assert summary["spec"]["seed"] == 2 and summary["episodes"] == 3 and summary["steps"] == 3 * 500
    assert sorted(int(r["episode"]) for r in _rows(out)) == [0, 1, 2]
    assert "3 episodes x 0.5 s on lwr4 (seed 2)" in r.stdout


def test_a_folder_from_an_older_seaic_is_refused(tmp_path):
    out = tmp_path / "old"
    out.mkdir()
    (out / "episodes.csv").write_text(",".join(campaign.COLUMNS) + "\n" + ",".join(["0"] * len(campaign.COLUMNS)))
    r = _run(["--episodes", "2", "--out", str(out)], timeout=120)
    assert r.returncode == 2 and "no campaign spec line" in r.stderr, r.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["--episodes", "3", "--workers", "0"], "--workers: 0: must be >= 1"),
        (["--episodes", "3", "--workers", "-2"], "--workers: -2: must be >= 1"),
        (["--episodes", "3", "--batch", "-1"], "--batch: -1: must be >= 0"),
        (["--episodes", "3", "--seed", "-1"], "--seed: -1: must be >= 0"),
        (["--episodes", "0"], "--episodes: 0: must be >= 1"),
        (["--episodes", "x"], "is not a whole number"),
        (["--episodes", "3", "--duration", "nan"], "must be finite"),
        (["--episodes", "3", "--scheduler", "localhost"], "is not tcp://HOST:PORT"),
        (["--episodes", "3", "--scheduler", "tcp://127.0.0.1:1", "--workers", "2"], "--workers goes with"),
        (["--episodes", "3", "--inject-fault", "-1"], "must be >= 0"),
        (["--episodes", "3", "--json"], "--json goes with --replay"),
        (["--replay", "-1"], "--replay: -1: must be >= 0"),
        (["--replay", "1", "--out", "/nonexistent/x"], "holds no campaign"),
        (["--replay", "1", "--inject-fault", "2"], "only ID itself"),
    ],
)
def test_nonsense_exits_2_at_once_with_the_subcommands_name(tmp_path, args, message):
    out = tmp_path / "never"
    if "--out" not in args and "--replay" not in args:
        args = args + ["--out", str(out)]
    proc = subprocess.Popen(CLI + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _, err = proc.communicate(timeout=120)  # a campaign that started would not end in time: --episodes 3 x 10 s
    finally:
        proc.kill()
    lines = err.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, err
    assert lines[0].startswith("seaic campaign: error:") and message in lines[0], lines
    assert not out.exists()  # refused before anything was written


def _wait_for_rows(proc, out, n):
    """Waits until episodes.csv holds n data rows (the event), or the process ended."""
    path = os.path.join(out, "episodes.csv")
    while proc.poll() is None:
        if os.path.exists(path) and len(_rows(out)) >= n:
            return
        time.sleep(0.02)
    raise AssertionError(f"the campaign ended (exit {proc.returncode}) before {n} rows: {proc.stderr.read()}")


def test_ctrl_c_ends_cleanly_and_keeps_every_finished_episode(tmp_path):
    out = str(tmp_path / "c")
    # 2000 episodes x 10 s (about a minute here even when fast), in batches of 2: the first rows come early.
    args = ["--episodes", "2000", "--duration", "10", "--workers", "2", "--batch", "2", "--out", out]
    # SIGINT as a terminal sends it, whatever the test runner inherited (a background job ignores it, and a Python
    # started with it ignored never raises KeyboardInterrupt)
    proc = subprocess.Popen(
        CLI + args,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    _wait_for_rows(proc, out, 2)
    proc.send_signal(signal.SIGINT)
    code = proc.wait(timeout=300)
    err = proc.stderr.read()
    assert code == 130, err
    assert "KeyboardInterrupt" not in err, err  # no raw traceback of the interrupt
    kept = _rows(out)
    assert 2 <= len(kept) < 2000
    assert f"keeps the {len(kept)} episodes finished" in err.strip().splitlines()[-1], err
    summary = json.load(open(os.path.join(out, "summary.json")))
    assert summary["interrupted"] is True and summary["episodes"] == len(kept)
    # The same command resumes: the kept ids are not run again (a smaller campaign finishes at once).
    r = _run(args[:1] + [str(len(kept) + 2)] + args[2:], timeout=600)
    assert r.returncode == 0, r.stderr
    ids = sorted(int(r["episode"]) for r in _rows(out))
    assert ids == list(range(len(kept) + 2))
    assert json.load(open(os.path.join(out, "summary.json")))["ran_now"] == 2


def test_a_row_cut_off_by_a_kill_is_run_again(tmp_path):
    out = str(tmp_path / "c")
    base = ["--duration", "0.5", "--workers", "1", "--out", out]
    assert _run(["--episodes", "3"] + base).returncode == 0
    path = os.path.join(out, "episodes.csv")
    text = open(path).read()
    open(path, "w").write(text[: text.rstrip("\n").rfind("\n") + 1] + text.rstrip("\n").rsplit("\n", 1)[1][:9])
    assert len(_rows(out)) == 3 and not all(r["what"] is not None for r in _rows(out))  # the last row is cut
    r = _run(["--episodes", "3"] + base)
    assert r.returncode == 0, r.stderr
    summary = json.load(open(os.path.join(out, "summary.json")))
    assert summary["episodes"] == 3 and summary["ran_now"] == 1
    assert sorted(int(r["episode"]) for r in _rows(out)) == [0, 1, 2]
