#!/usr/bin/env bash
# Runs every benchmark and prints the table (seaic, Pinocchio, NumPy, ratios):  bash bench/run.sh
# --update-readme writes the table into bench/README.md as well.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh > /dev/null
venv="${SEAIC_VENV:-.venv}"
"$venv/bin/python" -m pip install --disable-pip-version-check -q ".[sim]"
# pybind11's CMake package, for the benchmark-only module that pairs the C++ step with the Python one.
"$venv/bin/python" -m pip install --disable-pip-version-check -q "pybind11>=2.12"
pybind11_dir=$("$venv/bin/python" -c "import pybind11; print(pybind11.get_cmake_dir())")

# Pinocchio (PyPI's `pin`) in a venv of its own: only its headers are used, by bench_pinocchio.cpp.
pin_prefix=""
if [ ! -x build/bench/pin-venv/bin/python ]; then python3 -m venv build/bench/pin-venv; fi
if build/bench/pin-venv/bin/python -m pip install --disable-pip-version-check -q pin; then
  pin_prefix=$(build/bench/pin-venv/bin/python -c "import os, sysconfig; print(os.path.join(sysconfig.get_paths()['purelib'], 'cmeel.prefix'))")
else
  echo "note: could not install pin: the Pinocchio baseline is skipped"
fi

cmake -S . -B build/bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DSEAIC_BUILD_TESTS=OFF -DSEAIC_BUILD_BENCHMARKS=ON \
  -DSEAIC_PINOCCHIO_PREFIX="$pin_prefix" -Dpybind11_DIR="$pybind11_dir" -DPython_EXECUTABLE="$PWD/$venv/bin/python" \
  > /dev/null
cmake --build build/bench
out=build/bench/results
mkdir -p "$out"
# Random interleaving: the repetitions of all benchmarks in a binary run in a shuffled order, so that a slow
# spell of the VM does not fall on one benchmark's repetitions only (the seaic / Pinocchio ratio is taken in one run).
flags=(--benchmark_repetitions=9 --benchmark_min_time=0.2 --benchmark_report_aggregates_only=true
       --benchmark_enable_random_interleaving=true --benchmark_out_format=json)
build/bench/bench/seaic_bench "${flags[@]}" --benchmark_out="$out/seaic.json"
if [ -x build/bench/bench/seaic_bench_pinocchio ]; then
  build/bench/bench/seaic_bench_pinocchio "${flags[@]}" --benchmark_out="$out/pinocchio.json"
fi
"$venv/bin/python" bench/bench_python.py "$out/python.json" build/bench/bench > /dev/null
# A campaign of 1000 random 10 s episodes on a LocalCluster of one worker per core (episodes/min in the table).
rm -rf "$out/campaign"
"$venv/bin/seaic" campaign --episodes 1000 --seed 0 --duration 10 --workers "$(nproc)" --out "$out/campaign" > /dev/null
"$venv/bin/python" bench/report.py "$out" "$@"
