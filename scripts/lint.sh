#!/usr/bin/env bash
# The lint stage (scripts/test.sh runs it; it fails on any violation): ruff (lint and format), mypy on the
# package and on a typed user script, the checked-in stubs against the built module, clang-format, and
# clang-tidy on the library's sources (naming, bugprone, performance; .clang-tidy).
#   --no-tidy   everything but clang-tidy (scripts/test.sh's quick run; --full and CI run it all)
set -euo pipefail
cd "$(dirname "$0")/.."
tidy_too=1
for a in "$@"; do
  case "$a" in
    --no-tidy) tidy_too=0 ;;
    *) echo "lint.sh: unknown argument $a (--no-tidy)" >&2; exit 2 ;;
  esac
done
venv="${SEAIC_VENV:-.venv}"
status=0
step() { echo "-- $1"; shift; "$@" || { echo "   FAILED: $*"; status=1; }; }
step "ruff check" "$venv/bin/ruff" check python tests bench scripts
step "ruff format --check" "$venv/bin/ruff" format --check python tests bench scripts
step "mypy (python/seaic)" "$venv/bin/mypy"
step "mypy (a typed user script)" "$venv/bin/mypy" tests/typing/user_script.py
step "stubs match the built module" "$venv/bin/python" scripts/stubs.py --check
mapfile -t cxx < <(git ls-files '*.cpp' '*.hpp')
step "clang-format" clang-format --dry-run --Werror "${cxx[@]}"
if [ "$tidy_too" -eq 0 ]; then
  echo "-- clang-tidy: skipped (--no-tidy)"
  exit $status
fi
cmake -S . -B build/lint -G Ninja -DCMAKE_BUILD_TYPE=Release -DSEAIC_BUILD_TESTS=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON > /dev/null
# One clang-tidy per core (each file is independent; the checks are the same as one call over all of them).
tidy() { printf '%s\n' cpp/src/*/*.cpp cpp/apps/*.cpp | xargs -P "$(nproc)" -n 1 clang-tidy -p build/lint --quiet; }
step "clang-tidy (cpp/src, $(nproc) at a time)" tidy
exit $status
