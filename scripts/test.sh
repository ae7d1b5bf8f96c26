#!/usr/bin/env bash
# Runs every test: the C++ units (gtest, through ctest) and the Python suite (pytest, against the
# package installed in .venv by scripts/setup.sh, which this script runs first).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
venv="${SEAIC_VENV:-.venv}"

echo "== C++: configure, build, ctest"
cmake -S . -B build/cpp -G Ninja -DCMAKE_BUILD_TYPE=Release -DSEAIC_BUILD_TESTS=ON
cmake --build build/cpp
cpp_status=0
(cd build/cpp && ctest --output-on-failure) || cpp_status=$?

echo "== C++: install into a scratch prefix and build a consumer with find_package(seaic)"
consumer_status=0
prefix="$PWD/build/install"
rm -rf "$prefix" build/consumer
{ cmake --install build/cpp --prefix "$prefix" > /dev/null &&
  cmake -S examples/print_dynamics -B build/consumer -G Ninja -DCMAKE_PREFIX_PATH="$prefix" > /dev/null &&
  cmake --build build/consumer > /dev/null &&
  build/consumer/print_dynamics | tail -n 1; } || consumer_status=$?

echo "== Python: pytest"
py_status=0
(cd tests/python && "../../$venv/bin/python" -m pytest -q -p no:cacheprovider) || py_status=$?

echo "== summary: ctest exit $cpp_status, consumer build exit $consumer_status, pytest exit $py_status"
[ "$cpp_status" -eq 0 ] && [ "$consumer_status" -eq 0 ] && [ "$py_status" -eq 0 ]
