"""What the docs show a user works as shown: every Python block of README.md and docs/*.md runs (the blocks of one
file in order, in one namespace, as a reader pastes them), every `seaic ...` command they quote parses with the
command line's own parser, and every repository path they cite exists."""

from __future__ import annotations

import pathlib
import re
import shlex
import warnings

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", ROOT / "bench" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def _blocks(doc: pathlib.Path, language: str) -> list[str]:
    return [m.group(2) for m in FENCE.finditer(doc.read_text()) if m.group(1) == language]


@pytest.mark.parametrize("doc", [d for d in DOCS if _blocks(d, "python")], ids=lambda d: d.name)
def test_every_python_block_runs(doc, tmp_path, monkeypatch):
    pytest.importorskip("pybullet")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "__doc_example__"}
    for i, code in enumerate(_blocks(doc, "python"), 1):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a preset's lumped-link notice is not what the example shows
            try:
                exec(compile(code, f"{doc.name}, python block {i}", "exec"), namespace)
            except Exception as e:  # the block's own error, named
                pytest.fail(f"{doc.relative_to(ROOT)}: python block {i} raised {type(e).__name__}: {e}\n{code}")
    for value in namespace.values():  # a block that opened a simulator leaves it to the test to close
        if hasattr(value, "close") and type(value).__module__.startswith("seaic.sim"):
            value.close()


def _quoted_commands() -> list[tuple[str, str]]:
    """(doc, command) for every `seaic ...` in a code span or a bash block that is a command, not a synopsis
    (no placeholders in capitals, alternatives or brackets)."""
    found = []
    for doc in DOCS:
        text = doc.read_text()
        spans = re.findall(r"`([^`\n]+)`", FENCE.sub("", text))
        lines = [line for block in _blocks(doc, "bash") for line in block.splitlines()]
        lines += re.findall(r"^    (\S*seaic\s.*)$", FENCE.sub("", text), re.M)  # indented code blocks
        for candidate in spans + lines:
            candidate = candidate.split("#")[0].strip()
            m = re.search(r"(?:^|\s|/)seaic\s+(\S.*)$", candidate)
            if m is None or "seaic." in candidate.split()[0]:
                continue
            command = m.group(1).split("&&")[0].split("|")[0].split(";")[0].strip()
            if len(command.split()) == 1 and command in ("run", "campaign"):
                continue  # the subcommand named in prose ("a `seaic run`-style check")
            if re.search(r"\[|\||…|\.\.\.|\b[A-Z][A-Z_]*\b", m.group(1)):
                continue  # a synopsis: `seaic run comanipulation|tanks [--out DIR]`
            found.append((doc.relative_to(ROOT).as_posix(), command))
    return list(dict.fromkeys(found))


COMMANDS = _quoted_commands()


def test_the_docs_quote_commands():
    assert len(COMMANDS) >= 15, COMMANDS  # the scan finds them: a scan that finds nothing checks nothing


@pytest.mark.parametrize("doc, command", COMMANDS, ids=[f"{d}: {c}" for d, c in COMMANDS])
def test_every_quoted_command_parses(doc, command, capsys):
    from seaic.__main__ import parser

    try:
        parser().parse_args(shlex.split(command))
    except SystemExit:
        pytest.fail(f"{doc} quotes `seaic {command}`, which the command line refuses: {capsys.readouterr().err}")


PATH = re.compile(r"(?<![\w/.-])((?:tests|python|scripts|bench|examples|cpp|docs|urdf|\.ci)/[\w./-]*\w)")


def test_every_cited_repository_path_exists():
    missing = [
        f"{doc.relative_to(ROOT)}: {path}"
        for doc in DOCS
        for path in sorted(set(PATH.findall(doc.read_text())))
        if not (ROOT / path.split("::")[0]).exists()
    ]
    assert not missing, missing


def test_the_path_check_can_fail(tmp_path):
    assert PATH.findall("see `tests/python/test_nothing_here.py` and python/seaic/sim.py") == [
        "tests/python/test_nothing_here.py",
        "python/seaic/sim.py",
    ]
    assert not (ROOT / "tests/python/test_nothing_here.py").exists()


def test_a_stale_command_is_refused(capsys):
    """The command check can fail: an option the command line does not have exits 2."""
    from seaic.__main__ import parser

    with pytest.raises(SystemExit) as e:
        parser().parse_args(shlex.split("run tanks --friction 1.0"))
    assert e.value.code == 2 and "--friction" in capsys.readouterr().err
