"""Generates python/seaic/_core.pyi from the built extension (pybind11-stubgen), with the parameter structs'
field types written into their properties (the bindings keep them in ``_field_types``).

  python scripts/stubs.py            write python/seaic/_core.pyi
  python scripts/stubs.py --check    exit 1 if the checked-in stub differs from what the built module gives
"""

from __future__ import annotations

import difflib
import pathlib
import re
import subprocess
import sys
import tempfile

import seaic._core as core

STUB = pathlib.Path(__file__).resolve().parent.parent / "python" / "seaic" / "_core.pyi"


def generate() -> str:
    with tempfile.TemporaryDirectory() as out:
        subprocess.run(
            [sys.executable, "-m", "pybind11_stubgen", "seaic._core", "-o", out, "--exit-code"],
            check=True,
            capture_output=True,
            text=True,
        )
        text = (pathlib.Path(out) / "seaic" / "_core.pyi").read_text()
    # A class named like a builtin it derives from: name the builtin (the generator writes a cycle).
    text = text.replace(
        "class FileNotFoundError(Error, FileNotFoundError):",
        "class FileNotFoundError(Error, builtins.FileNotFoundError):",
    )
    text = text.replace(
        "from __future__ import annotations\n", "from __future__ import annotations\nimport builtins\n", 1
    )
    for name in dir(core):
        types = getattr(getattr(core, name), "_field_types", None)
        if not isinstance(types, dict):
            continue
        text = _type_fields(text, name, types)
    return text


def _type_fields(text: str, cls: str, types: dict) -> str:
    """In class `cls`, the property getters' and setters' `typing.Any` become the field's type."""
    start = text.index(f"\nclass {cls}:")
    end = text.find("\nclass ", start + 1)
    end = len(text) if end < 0 else end
    body = text[start:end]
    for field, annotation in types.items():
        body = re.sub(rf"(def {field}\(self\)) -> typing\.Any:", rf"\1 -> {annotation}:", body)
        body = re.sub(rf"(def {field}\(self, arg1:) typing\.Any\)", rf"\1 {annotation})", body)
    return text[:start] + body + text[end:]


def main() -> int:
    text = generate()
    if "--check" in sys.argv:
        current = STUB.read_text() if STUB.exists() else ""
        if current != text:
            sys.stdout.writelines(
                difflib.unified_diff(current.splitlines(True), text.splitlines(True), str(STUB), "generated", n=1)
            )
            print(f"\n{STUB} is out of date: run python scripts/stubs.py", file=sys.stderr)
            return 1
        return 0
    STUB.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
