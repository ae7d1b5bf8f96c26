"""Shared fixtures: the seaic LWR 4+ model, an independent PyBullet copy of the same URDF, and ``quote``, through
which a test hands the docs' quoted figures it measures to scripts/figures.py."""

from __future__ import annotations

import importlib.util
import json
import os
import pathlib

import numpy as np
import pytest

import seaic

_ROOT = pathlib.Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("seaic_figures", _ROOT / "scripts" / "figures.py")
assert _spec is not None and _spec.loader is not None
figures = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(figures)

_measured: dict[str, str] = {}  # what this session's tests quoted: figure name -> text


@pytest.fixture(scope="session")
def model():
    return seaic.lwr4()


@pytest.fixture(scope="session")
def bullet():
    """A PyBullet DIRECT client with the LWR 4+ (fixed base, inertia from the file, gravity -9.81 z)."""
    pb = pytest.importorskip("pybullet")
    client = pb.connect(pb.DIRECT)
    body = pb.loadURDF(seaic.LWR4_URDF, useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    yield pb, client, body
    pb.disconnect(client)


def random_configurations(model, count, seed):
    rng = np.random.default_rng(seed)
    return [rng.uniform(model.lower_limits, model.upper_limits) for _ in range(count)]


def pytest_addoption(parser):
    parser.addoption(
        "--episodes", type=int, default=60, help="episodes of the PyBullet invariant suite (seeds 1..N; default 60)"
    )
    parser.addoption("--seed", type=int, default=None, help="run the one PyBullet episode with this seed")


@pytest.fixture(scope="session")
def episode_seeds(request):
    seed = request.config.getoption("--seed")
    if seed is not None:
        return [seed]
    return list(range(1, request.config.getoption("--episodes") + 1))


@pytest.fixture(scope="session")
def quote():
    """``quote(name, text)``: this test measured the figure README.md or a page of docs/ quotes as
    ``<!--fig:name-->text<!--/fig-->`` (scripts/figures.py). The test fails where a quote differs from ``text`` or
    no doc quotes ``name``: the suite that measures a figure is the one that keeps its quote current, at no extra
    run. With ``SEAIC_FIGURES_OUT=FILE`` (``scripts/figures.py --write``) nothing is checked; the session writes
    every measured figure to FILE for the docs to be rewritten from. Call it after the test's own assertions."""
    docs = figures.quoted()
    writing = bool(os.environ.get("SEAIC_FIGURES_OUT"))

    def record(name: str, text: str) -> None:
        _measured[name] = text
        if writing:
            return
        places = docs.get(name)
        if not places:
            pytest.fail(f"{name} = {text!r} is measured here but quoted in none of {', '.join(figures.DOCS)}")
        wrong = [f"{doc} quotes {name} as {old!r}" for doc, old in places if old != text]
        if wrong:
            group = figures.group_of(name)
            pytest.fail(f"{'; '.join(wrong)}; this run gives {text!r} (scripts/figures.py --write --groups {group})")

    return record


_deselected: list[str] = []
_skipped: list[str] = []


def pytest_deselected(items):
    _deselected.extend(item.nodeid for item in items)


def pytest_runtest_logreport(report):
    if report.skipped:
        _skipped.append(report.nodeid)


def _unmeasured(session) -> list[str]:
    """The quoted figures of the suite's groups that no test measured, when every test of their files ran and passed
    (a quote whose test was removed or renamed would otherwise go unchecked; a skipped test measured nothing)."""
    files = {test_file for test_file, _ in figures.SUITES.values()}
    if session.testsfailed or _deselected or any(nodeid.split("::")[0].split("/")[-1] in files for nodeid in _skipped):
        return []
    ran = {pathlib.Path(str(item.path)).name for item in session.items}
    if not files <= ran:
        return []
    return sorted(n for n in figures.quoted() if figures.group_of(n) in figures.SUITES and n not in _measured)


def pytest_sessionfinish(session, exitstatus):
    out = os.environ.get("SEAIC_FIGURES_OUT")
    if out:
        pathlib.Path(out).write_text(json.dumps(_measured, indent=1, sort_keys=True))
        return
    missing = _unmeasured(session)
    if missing:
        print(f"\nquoted in the docs but measured by no test of the suite: {', '.join(missing)}")
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
