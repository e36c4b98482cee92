#!/usr/bin/env bash
# Installs what is missing, builds everything (library, CLI, tests, benchmarks) and runs
# the whole test suite with CTest; then the sanitized suite and the fuzz targets
# (scripts/run-sanitized-tests.sh; HINFLOW_SKIP_SANITIZED=1 skips them).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${HINFLOW_BUILD_DIR:-$here/build}
bash "$here/scripts/install-deps.sh"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHINFLOW_BUILD_TESTS=ON -DHINFLOW_BUILD_BENCH=ON >/dev/null
cmake --build "$build" -j"$(nproc)"
cd "$build"
ctest --output-on-failure -j"$(nproc)" --timeout 1800
if [ "${HINFLOW_SKIP_SANITIZED:-0}" != 1 ]; then
  bash "$here/scripts/run-sanitized-tests.sh"
fi
