"""Typed Python: the installed package carries py.typed and the stubs, the bindings have typed signatures, and
mypy reports mistyped calls through the stubs."""

from __future__ import annotations

import importlib.resources
import pathlib
import shutil
import subprocess
import sys

import pytest

import seaic

TYPING = pathlib.Path(__file__).resolve().parent.parent / "typing"


def test_the_installed_package_is_typed():
    files = importlib.resources.files("seaic")
    assert files.joinpath("py.typed").is_file()
    stub = files.joinpath("_core.pyi").read_text()
    assert "def step(self, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike)" in stub
    assert seaic.__version__.count(".") == 2


def test_help_shows_typed_parameters():
    doc = seaic.Controller.step.__doc__
    assert "step(self: seaic._core.Controller, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike)" in doc
    assert "E_max: float | None = None" in seaic.ControllerParams.__init__.__doc__


@pytest.mark.skipif(shutil.which("mypy", path=str(pathlib.Path(sys.executable).parent)) is None, reason="no mypy")
def test_mypy_reports_mistyped_calls_through_the_stubs():
    mypy = pathlib.Path(sys.executable).parent / "mypy"
    good = subprocess.run([str(mypy), str(TYPING / "user_script.py")], capture_output=True, text=True)
    assert good.returncode == 0, good.stdout
    bad = subprocess.run([str(mypy), str(TYPING / "mistyped.py")], capture_output=True, text=True)
    assert bad.returncode == 1
    for line in (8, 9, 10, 11, 12):
        assert f"mistyped.py:{line}: error" in bad.stdout, bad.stdout
