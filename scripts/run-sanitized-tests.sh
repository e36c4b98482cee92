#!/usr/bin/env bash
# The sanitized half of the test suite (called by scripts/run-tests.sh; runs on its own too):
#  1. builds the libraries, the CLI and every test with clang-14, AddressSanitizer and
#     UndefinedBehaviorSanitizer (any report aborts the test that hits it), in build-asan/;
#  2. runs the CTest suite there (without the tests over 20 s in Release, see below);
#  3. runs each libFuzzer target of tests/fuzz for HINFLOW_FUZZ_SECONDS (default 25) from the
#     seed corpus: no crash, leak, undefined behaviour, uncaught exception or hang allowed.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${HINFLOW_ASAN_BUILD_DIR:-$here/build-asan}
jobs=$(nproc)
CC=clang-14 CXX=clang++-14 cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHINFLOW_SANITIZE=ON \
  -DHINFLOW_BUILD_FUZZ=ON -DHINFLOW_BUILD_TESTS=ON -DHINFLOW_BUILD_BENCH=OFF -DHINFLOW_BUILD_PYTHON=OFF \
  -DHINFLOW_FUZZ_SECONDS="${HINFLOW_FUZZ_SECONDS:-25}" >/dev/null
cmake --build "$build" -j"$jobs"
# abort at the first report; leaks are errors; symbolised stacks
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=1:suppressions=$here/tests/sanitizers/asan.supp}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$here/tests/sanitizers/lsan.supp:print_suppressions=0}
export HINFLOW_SANITIZED=1
cd "$build"
# The tests that take more than 20 s in Release (ASan + UBSan cost 2-4x) are left out here: the
# paper-size design pipeline, the CLI design/study/fault runs and the large-amplitude DNS; the
# same code runs sanitized on smaller cases in the other tests (design unit tests, short DNS,
# study specs and tables). Measured Release times: scripts/run-tests.sh output.
slow='^(design\.DesignPipeline|cli\.test_study|cli\.test_study_cascade|cli\.test_design|cli\.test_simulate_faults|cli\.test_os|cli\.test_simulate|cli\.test_results_page|cfd\.LargeAmplitude\..*)$'
ctest --output-on-failure -j"$jobs" --timeout 1800 -LE fuzz -E "$slow"
# the fuzz targets one after the other (each already uses the machine fully)
ctest --output-on-failure -L fuzz --timeout 600
