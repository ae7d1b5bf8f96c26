"""The figures README.md and docs/safety.md quote (between <!--fig:NAME--> markers) equal what a fresh run gives
(scripts/figures.py): the fast groups here, the slow ones (the tank policies over 600 s, the 10⁴-episode campaign) in
scripts/test.sh --full."""

from __future__ import annotations

import importlib.util
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("figures", ROOT / "scripts" / "figures.py")
assert spec is not None and spec.loader is not None
figures = importlib.util.module_from_spec(spec)
spec.loader.exec_module(figures)

pytest.importorskip("pybullet")


def test_every_marker_names_a_figure_of_a_known_group_and_every_group_is_quoted():
    docs = figures.quoted()
    assert docs, "no figure markers in the docs"
    unknown = [n for n in docs if figures.group_of(n) not in figures.GROUPS]
    assert not unknown, unknown
    assert {figures.group_of(n) for n in docs} == set(figures.GROUPS)


def test_a_changed_figure_is_caught(monkeypatch):
    """The check can fail: a doc whose quoted figure differs from the run's is reported."""
    monkeypatch.setattr(figures, "quoted", lambda: {"budget.example": [("README.md", "185.6")]})
    problems = figures.check(["budget"])
    assert len(problems) == 1 and "'185.6'" in problems[0] and "'185.25'" in problems[0], problems


@pytest.mark.skipif(not (ROOT / "build" / "cpp" / "seaic_tests").exists(), reason="scripts/test.sh builds it first")
def test_the_quoted_figures_of_the_fast_groups_are_what_a_fresh_run_gives():
    fast = [g for g, (is_fast, _) in figures.GROUPS.items() if is_fast]
    problems = figures.check(fast)
    assert not problems, "\n".join(problems) + "\n(python scripts/figures.py --write rewrites them)"
