"""The figure markers of README.md and the pages of docs/ (<!--fig:NAME-->text<!--/fig-->, scripts/figures.py) and the
check that compares them with fresh runs. The check itself runs in scripts/test.sh after the C++ build (the fast groups,
some of which run the C++ suites), in scripts/test.sh --full (the slow ones), and in the tests that measure a figure
(the quote fixture of conftest.py)."""

from __future__ import annotations

import pathlib

import pytest
from conftest import figures

ROOT = pathlib.Path(__file__).resolve().parents[2]

pytest.importorskip("pybullet")


def test_every_marker_names_a_figure_of_a_known_group_and_every_group_is_quoted():
    docs = figures.quoted()
    assert docs, "no figure markers in the docs"
    unknown = [n for n in docs if figures.group_of(n) not in figures.GROUPS]
    assert not unknown, unknown
    assert {figures.group_of(n) for n in docs} == set(figures.GROUPS)


def test_every_marker_is_well_formed():
    """A marker whose name the pattern does not take (an upper-case letter, say) is invisible to the check: its text
    went unchecked and stale (the README's Fig. 7 table quoted '0' for the largest energy and power)."""
    assert not figures.malformed()


def test_a_malformed_marker_is_caught(monkeypatch, tmp_path):
    bad = "ok <!--fig:budget.example-->1<!--/fig--> bad <!--fig:fig7.off.E-->0<!--/fig-->"
    (tmp_path / "README.md").write_text(bad)
    monkeypatch.setattr(figures, "ROOT", tmp_path)
    monkeypatch.setattr(figures, "DOCS", ("README.md",))
    problems = figures.malformed()
    assert len(problems) == 1 and "README.md:1" in problems[0] and "fig7.off.E" in problems[0], problems


def test_a_changed_figure_is_caught(monkeypatch):
    """The check can fail: a doc whose quoted figure differs from the run's is reported."""
    monkeypatch.setattr(figures, "quoted", lambda: {"budget.example": [("README.md", "185.6")]})
    problems = figures.check(["budget"])
    assert len(problems) == 1 and "'185.6'" in problems[0] and "'185.25'" in problems[0], problems
