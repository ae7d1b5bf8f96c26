#!/usr/bin/env bash
# Runs every test: the C++ units (gtest, through ctest) and the Python suite (pytest, against the
# package installed in .venv by scripts/setup.sh, which this script runs first).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
venv="${SEAIC_VENV:-.venv}"

echo "== lint: ruff, mypy, stubs, clang-format, clang-tidy (scripts/lint.sh)"
lint_status=0
bash scripts/lint.sh 2> >(grep -v "warnings generated" >&2) || lint_status=$?

echo "== C++: configure, build, ctest"
cmake -S . -B build/cpp -G Ninja -DCMAKE_BUILD_TYPE=Release -DSEAIC_BUILD_TESTS=ON
cmake --build build/cpp
cpp_status=0
(cd build/cpp && ctest --output-on-failure) || cpp_status=$?
build/cpp/seaic_tests --gtest_filter='Invariants.*' | grep '^\[invariants' || true

echo "== C++: install into a scratch prefix; build the examples against it with find_package(seaic)"
consumer_status=0
prefix="$PWD/build/install"
rm -rf "$prefix" build/consumer build/rt_host build/subproject
{ cmake --install build/cpp --prefix "$prefix" > /dev/null &&
  cmake -S examples/print_dynamics -B build/consumer -G Ninja -DCMAKE_PREFIX_PATH="$prefix" > /dev/null &&
  cmake --build build/consumer > /dev/null &&
  build/consumer/print_dynamics | tail -n 1 &&
  cmake -S examples/add_subdirectory -B build/subproject -G Ninja > /dev/null &&
  cmake --build build/subproject > /dev/null &&
  echo "-- seaic as a subproject (add_subdirectory):" && build/subproject/print_dynamics | tail -n 1 &&
  cmake -S examples/rt_host -B build/rt_host -G Ninja -DCMAKE_PREFIX_PATH="$prefix" > /dev/null &&
  cmake --build build/rt_host > /dev/null &&
  echo "-- rt_host: 2 s of the 1 kHz loop" && build/rt_host/rt_host 2; } || consumer_status=$?

echo "== C++: the unit tests once more with AddressSanitizer and UndefinedBehaviorSanitizer"
sanitizer_status=0
cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEAIC_BUILD_TESTS=ON \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" > /dev/null
cmake --build build/asan > /dev/null || sanitizer_status=$?
if [ "$sanitizer_status" -eq 0 ]; then
  (cd build/asan && SEAIC_EPISODES=30 ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
     ctest --output-on-failure | tail -n 4) || sanitizer_status=$?
fi

echo "== C++: the threaded tests (triple buffer, publish paths) with ThreadSanitizer"
tsan_status=0
cmake -S . -B build/tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEAIC_BUILD_TESTS=ON \
  -DCMAKE_CXX_FLAGS="-fsanitize=thread -fno-omit-frame-pointer" > /dev/null
cmake --build build/tsan --target seaic_tests > /dev/null || tsan_status=$?
if [ "$tsan_status" -eq 0 ]; then
  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" build/tsan/seaic_tests \
    --gtest_filter='*Thread*:*Published*:*Concurrent*' | tail -n 3 || tsan_status=$?
fi

echo "== Python: pytest"
py_status=0
(cd tests/python && "../../$venv/bin/python" -m pytest -q -rP -p no:cacheprovider "$@") || py_status=$?

echo "== summary: lint exit $lint_status, ctest exit $cpp_status, examples exit $consumer_status," \
     "sanitizers exit $sanitizer_status, thread sanitizer exit $tsan_status, pytest exit $py_status"
passed=0 failed=0
for st in "$lint_status" "$cpp_status" "$consumer_status" "$sanitizer_status" "$tsan_status" "$py_status"; do
  if [ "$st" -eq 0 ]; then passed=$((passed + 1)); else failed=$((failed + 1)); fi
done
echo "suites: $passed passed, $failed failed"
[ "$lint_status" -eq 0 ] && [ "$cpp_status" -eq 0 ] && [ "$consumer_status" -eq 0 ] && [ "$sanitizer_status" -eq 0 ] && [ "$tsan_status" -eq 0 ] &&
  [ "$py_status" -eq 0 ]
