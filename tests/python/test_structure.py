"""The house's rules, read from the sources (no import of seaic needed):

- the Python package's modules import each other without a cycle (every import counts, a function's too: a lazy
  import is a dependency all the same) and no module imports another's private name;
- the C++ headers are in their layers (model, safety, control, sim over the shared vocabulary at the top) and no
  file includes a layer above its own.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "python" / "seaic"


def _modules() -> dict[str, Path]:
    """Every module of the package by dotted name (a package by its own name, for its __init__)."""
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _resolve(module: str, is_package: bool, level: int, name: str | None) -> str:
    """The absolute name of ``from <level dots><name> import ...`` written in ``module``."""
    if level == 0:
        return name or ""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return ".".join(base + ([name] if name else []))


def _imports(modules: dict[str, Path]):
    """Yields (importer, imported module, imported name or None, line) for every import of a seaic module."""
    for module, path in modules.items():
        is_package = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] == "seaic":
                        yield module, alias.name, None, node.lineno
            elif isinstance(node, ast.ImportFrom):
                target = _resolve(module, is_package, node.level, node.module)
                if target.split(".")[0] != "seaic":
                    continue
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    if sub in modules or sub == "seaic._core":
                        yield module, sub, None, node.lineno  # a module imported by name
                    else:
                        yield module, target, alias.name, node.lineno


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for importer, imported, _name, _line in _imports(modules):
        if imported in modules and imported != importer:
            graph[importer].add(imported)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle (its modules, the first repeated at the end), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                return stack[stack.index(n) :] + [n]
            if n not in state and (found := visit(n)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_the_package_has_no_import_cycle():
    graph = _graph()
    assert {"seaic.sim", "seaic.experiments", "seaic.harness", "seaic.sim.mujoco"} <= set(graph)
    assert "seaic.sim" in graph["seaic.experiments.common"]  # the graph sees imports
    cycle = _cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_no_module_imports_another_modules_private_name():
    modules = _modules()
    private = [
        f"{modules[importer].relative_to(ROOT)}:{line}: {name} from {imported}"
        for importer, imported, name, line in _imports(modules)
        if name is not None and name.startswith("_") and not name.startswith("__") and imported != "seaic._core"
    ]
    assert private == []


# ---------------------------------------------------------------- C++
#: The layers and what each may include besides itself: model at the bottom, then the independent safety checks,
#: then the control law; sim (plants, the episode runner) and hw (robots' interfaces) each stand on those three and
#: know nothing of each other.
LAYERS = {
    "model": (),
    "safety": ("model",),
    "control": ("model", "safety"),
    "sim": ("model", "safety", "control"),
    "hw": ("model", "safety", "control"),
}
INCLUDE = re.compile(r'#include [<"]seaic/(\w+)/')


@pytest.mark.parametrize("root", ["cpp/include/seaic", "cpp/src"])
def test_cpp_files_include_no_layer_above_their_own(root):
    base = ROOT / root
    assert sorted(p.name for p in base.iterdir() if p.is_dir() and p.name in LAYERS) == sorted(LAYERS)
    wrong = []
    for layer, below in LAYERS.items():
        for path in sorted((base / layer).rglob("*.[ch]pp")):
            for included in INCLUDE.findall(path.read_text()):
                if included != layer and included not in below:
                    wrong.append(f"{path.relative_to(ROOT)} includes seaic/{included}/")
    assert wrong == []


def test_the_top_level_headers_are_the_shared_vocabulary():
    """Only the vocabulary every layer uses lives at include/seaic/ itself, and it includes no layer."""
    top = sorted(p.name for p in (ROOT / "cpp/include/seaic").glob("*.hpp"))
    assert top == ["checks.hpp", "errors.hpp", "tank_policy.hpp", "triple_buffer.hpp", "types.hpp"]
    for name in top:
        assert INCLUDE.findall((ROOT / "cpp/include/seaic" / name).read_text()) == [], name


# ---------------------------------------------------------------- function size
LONG = "Longer than 60 lines:"  # the comment a function over 60 lines carries, with the reason after it


def _long_functions(path: Path):
    """(name, lines, has the reason comment) of every function of ``path`` longer than 60 lines."""
    text = path.read_text()
    lines = text.splitlines()
    for node in ast.walk(ast.parse(text, str(path))):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno is not None:
            length = node.end_lineno - node.lineno + 1
            if length > 60:
                body = "\n".join(lines[node.lineno - 1 : node.end_lineno])
                yield node.name, length, f"# {LONG}" in body


def test_no_python_function_is_over_60_lines_unless_it_says_why():
    found = [(p, *f) for p in sorted(PACKAGE.rglob("*.py")) for f in _long_functions(p)]
    assert found, "the scan finds the long functions that say why (it would find none if it were broken)"
    unexplained = [f"{p.relative_to(ROOT)}: {name} ({n} lines)" for p, name, n, why in found if not why]
    assert unexplained == []


def test_clang_tidy_holds_cpp_functions_to_60_lines():
    """The C++ side of the rule is clang-tidy's readability-function-size (scripts/lint.sh in --full and CI): a
    function over 60 lines fails unless it is marked NOLINTNEXTLINE(readability-function-size) under a comment
    "Longer than 60 lines: <why>"."""
    config = (ROOT / ".clang-tidy").read_text()
    assert "readability-function-size" in config
    assert re.search(r"readability-function-size\.LineThreshold,\s*value:\s*60\b", config), config
    exceptions = 0
    for path in sorted((ROOT / "cpp/src").rglob("*.cpp")):
        lines = path.read_text().splitlines()
        for i, line in enumerate(lines):
            if "NOLINTNEXTLINE(readability-function-size)" in line:
                exceptions += 1
                reason = "\n".join(lines[max(0, i - 3) : i])
                assert f"// {LONG}" in reason, f"{path.relative_to(ROOT)}:{i + 1}: a size exception without its reason"
    assert exceptions > 0, "the scan finds the exceptions (it would find none if it were broken)"


# ---------------------------------------------------------------- behaviour by a robot's name
PRESETS = {"lwr4", "iiwa14", "panda"}


def test_no_behaviour_is_keyed_on_a_presets_name():
    """No comparison with a preset's name outside the presets' own module: what differs between arms is a property
    of the Robot (``paper_arm``, ``absolute_reference``, its gains), so that a user's arm gets the same treatment."""
    keyed = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name == "robots.py":
            continue
        tree = ast.parse(path.read_text(), str(path))
        aliases = {  # module-level names bound to a preset's name (STOP_TARGET_ROBOT = "lwr4")
            target.id
            for node in tree.body
            if isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant) and node.value.value in PRESETS
            for target in node.targets
            if isinstance(target, ast.Name)
        }
        for node in ast.walk(tree):
            if isinstance(node, ast.Compare):
                for operand in [node.left, *node.comparators]:
                    literal = isinstance(operand, ast.Constant) and operand.value in PRESETS
                    if literal or (isinstance(operand, ast.Name) and operand.id in aliases):
                        keyed.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert keyed == []


def test_the_name_check_can_fail():
    tree = ast.parse('if robot.name == "lwr4":\n    pass\n')
    compares = [n for n in ast.walk(tree) if isinstance(n, ast.Compare)]
    assert compares and isinstance(compares[0].comparators[0], ast.Constant)
    assert compares[0].comparators[0].value in PRESETS
