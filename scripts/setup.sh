#!/usr/bin/env bash
# Installs everything seaic needs on Debian 12 (apt packages, a virtual environment in .venv with the
# Python dependencies) and builds and installs seaic into that environment. Safe to run again.
# Environment: SEAIC_VENV (default .venv) to put the environment elsewhere.
set -euo pipefail
cd "$(dirname "$0")/.."

apt_packages=(g++ cmake ninja-build pkg-config python3-venv python3-dev
              libeigen3-dev liborocos-kdl-dev liburdfdom-dev libtinyxml-dev libconsole-bridge-dev libgtest-dev
              libbenchmark-dev nlohmann-json3-dev clang-format clang-tidy)
missing=()
for p in "${apt_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing Debian packages: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

venv="${SEAIC_VENV:-.venv}"
if [ ! -x "$venv/bin/python" ]; then
  echo "== creating the virtual environment $venv"
  python3 -m venv "$venv"
fi
echo "== installing seaic's Python dependencies and build tools into $venv"
pip=("$venv/bin/python" -m pip install --disable-pip-version-check)
# The build tools live in the environment and the package is built without pip's isolated build environment,
# so the build folder (pyproject.toml: build-dir = build/{wheel_tag}) keeps its CMake cache from run to run and
# a second setup recompiles only what changed.
"${pip[@]}" -q "scikit-build-core>=0.10" "pybind11>=2.12" cmake ninja
"${pip[@]}" -q -c scripts/constraints.txt -r <("$venv/bin/python" - <<'PY'
import tomllib
project = tomllib.load(open("pyproject.toml", "rb"))["project"]
extras = project["optional-dependencies"]
print("\n".join(project["dependencies"] + extras["test"] + extras["dev"] + extras["docs"]))
PY
)
echo "== building and installing seaic (incremental: build/, one line per compiled file)"
"${pip[@]}" --no-deps --no-build-isolation -v . 2>&1 | grep --line-buffered -E '^ *\[[0-9]+/[0-9]+\]|^ *(error|ERROR)|Successfully installed' || {
  echo "== the build failed; again with its whole output:"
  "${pip[@]}" --no-deps --no-build-isolation -v .
  exit 1
}
echo "== seaic installed: $("$venv/bin/python" -c 'import seaic; print(seaic.__version__, seaic.__file__)')"
