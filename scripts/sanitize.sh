#!/usr/bin/env bash
# Second CI stage: rebuild in build-asan with AddressSanitizer and
# UndefinedBehaviorSanitizer (g++, -O1, debug assertions armed) and run the unit
# tests under them. Any sanitizer report aborts the test (-fno-sanitize-recover=all
# in CMakeLists.txt), so it fails CTest. Tests too slow under the sanitizers
# carry the CTest label "slow" and are skipped here (they run in the normal build).
# Neither the benchmarks nor the Python module is built here (the normal build tests
# the module; its C++ is the libraries tested here), which keeps the stage's build short.
#
#   bash scripts/sanitize.sh              # configure, build, ctest -L "unit|integration" -LE slow
#   BUILD_DIR=/tmp/asan bash scripts/sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build-asan}
jobs=${JOBS:-$(nproc)}

cmake -S . -B "$build" \
  -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g1 -O1" \
  -DRAILVIB_SANITIZE=address,undefined -DRAILVIB_BUILD_BENCH=OFF -DRAILVIB_BUILD_PYTHON=OFF -DRAILVIB_BUILD_TESTS=ON
cmake --build "$build" -j"$jobs"

# detect_leaks: LeakSanitizer works as root on a plain machine but not under
# ptrace-restricting containers; keep it on and let a CI that cannot run it
# say so (ASAN_OPTIONS can be overridden from the environment).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# The FFTW plan caches live as long as the process (scripts/lsan.supp).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}
ctest --test-dir "$build" --output-on-failure -j"$jobs" -L "unit|integration" -LE slow --timeout 600
