#!/usr/bin/env bash
# Runs the tests. Default (the README's test command): the setup (scripts/setup.sh: an incremental build of the
# package into .venv), lint (scripts/lint.sh --no-tidy), the documentation site (mkdocs --strict), one Release build of the library and its C++ units
# (ctest), the check of the fast figures the docs quote (scripts/figures.py --check) and the Python suite (pytest,
# against the package in .venv). About 12 minutes from a fresh clone on a 2-core machine; --full about 38
# (README.md, "Two commands").
#   --full        also clang-tidy, the install/consumer examples, the sanitizer builds (ASan+UBSan, TSan) and the
#                 figures the docs quote from slow runs (scripts/figures.py --check --slow); .ci/run uses it
#   --under-load  the same with both cores kept busy by another process for the whole run (flakiness check)
# Any other argument is passed to pytest (e.g. -k campaign).
set -euo pipefail
cd "$(dirname "$0")/.."
full=0 under_load=0 pytest_args=()
for a in "$@"; do
  case "$a" in
    --full) full=1 ;;
    --under-load) under_load=1 ;;
    *) pytest_args+=("$a") ;;
  esac
done
start=$SECONDS
stage_start=$SECONDS
timings=()
stage() {  # stage NAME: closes the previous stage's clock
  if [ -n "${stage_name:-}" ]; then timings+=("$stage_name $((SECONDS - stage_start)) s"); fi
  stage_name="$1"
  stage_start=$SECONDS
  echo "== $1"
}

load_pids=()
if [ "$under_load" -eq 1 ]; then
  # Two busy processes at normal priority, one per core, for as long as the tests run.
  for _ in 1 2; do python3 -c 'while True: pass' & load_pids+=($!); done
  trap 'kill "${load_pids[@]}" 2>/dev/null || true' EXIT
  echo "== under load: busy processes ${load_pids[*]}"
fi

stage "setup (scripts/setup.sh)"
bash scripts/setup.sh
venv="${SEAIC_VENV:-.venv}"

lint_args=(--no-tidy)
[ "$full" -eq 1 ] && lint_args=()
stage "lint: ruff, mypy, stubs, clang-format$([ "$full" -eq 1 ] && echo ", clang-tidy") (scripts/lint.sh ${lint_args[*]:-})"
lint_status=0
bash scripts/lint.sh "${lint_args[@]}" 2> >(grep -v "warnings generated" >&2) || lint_status=$?

stage "docs site: mkdocs build --strict (warnings are errors; build/site)"
docs_status=0
NO_MKDOCS_2_WARNING=1 "$venv/bin/mkdocs" build --strict --quiet || docs_status=$?

stage "C++: configure, build, ctest"
cpp_status=0
{ cmake -S . -B build/cpp -G Ninja -DCMAKE_BUILD_TYPE=Release -DSEAIC_BUILD_TESTS=ON > /dev/null &&
  cmake --build build/cpp; } || cpp_status=$?
if [ "$cpp_status" -eq 0 ]; then
  (cd build/cpp && ctest --output-on-failure) || cpp_status=$?
fi

# Some of the fast figures come from the C++ suites (their summaries): checked once the build is done.
stage "figures the docs quote from fast runs (scripts/figures.py --check: the C++ suites' summaries, Fig. 7, Fig. 8)"
figures_status=0
"$venv/bin/python" scripts/figures.py --check || figures_status=$?

consumer_status=0 sanitizer_status=0 tsan_status=0
if [ "$full" -eq 1 ]; then
  stage "C++: install into a scratch prefix; build the examples against it with find_package(seaic)"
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

  stage "C++: the unit tests once more with AddressSanitizer and UndefinedBehaviorSanitizer"
  # -O1 with line tables only (the sanitizers ask for -O1 or more): about half the build time of -O2 -g.
  cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEAIC_BUILD_TESTS=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" > /dev/null
  cmake --build build/asan > /dev/null || sanitizer_status=$?
  if [ "$sanitizer_status" -eq 0 ]; then
    (cd build/asan && SEAIC_EPISODES=30 ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
       ctest --output-on-failure | tail -n 4) || sanitizer_status=$?
  fi

  stage "C++: the threaded tests (triple buffer, publish paths, FRI on loopback against a KRC thread) with ThreadSanitizer"
  cmake -S . -B build/tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEAIC_BUILD_TESTS=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DCMAKE_CXX_FLAGS="-fsanitize=thread -fno-omit-frame-pointer" > /dev/null
  cmake --build build/tsan --target seaic_tests > /dev/null || tsan_status=$?
  if [ "$tsan_status" -eq 0 ]; then
    TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" build/tsan/seaic_tests \
      --gtest_filter='*Thread*:*Published*:*Concurrent*:*FriRobot*:UdpSocket.*' | tail -n 3 || tsan_status=$?
  fi
fi

if [ "$full" -eq 1 ]; then
  stage "figures the docs quote from slow runs (scripts/figures.py --check --slow: the tank policies, the campaign)"
  "$venv/bin/python" scripts/figures.py --check --slow || figures_status=$?
fi

stage "Python: pytest"
py_status=0
(cd tests/python && "../../$venv/bin/python" -m pytest -q -rP --durations=12 -p no:cacheprovider "${pytest_args[@]}") ||
  py_status=$?
stage "done"

echo "== time per stage: $(IFS=';'; echo "${timings[*]}" | sed 's/;/; /g'); in all $((SECONDS - start)) s"
statuses=("$lint_status" "$docs_status" "$cpp_status" "$py_status" "$figures_status")
summary="lint exit $lint_status, docs site exit $docs_status, ctest exit $cpp_status, figures exit $figures_status"
if [ "$full" -eq 1 ]; then
  statuses+=("$consumer_status" "$sanitizer_status" "$tsan_status")
  summary+=", examples exit $consumer_status, sanitizers exit $sanitizer_status, thread sanitizer exit $tsan_status"
fi
echo "== summary: $summary, pytest exit $py_status"
passed=0 failed=0
for st in "${statuses[@]}"; do
  if [ "$st" -eq 0 ]; then passed=$((passed + 1)); else failed=$((failed + 1)); fi
done
echo "suites: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
