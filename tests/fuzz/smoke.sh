#!/usr/bin/env bash
# The fuzz smoke of CI (issue 8): a clang build of the six libFuzzer targets alone (no unit
# tests, -O1, no debug info; tests/fuzz/CMakeLists.txt), then each target for GUK_FUZZ_SECONDS
# (30 s) over its seed corpus as the ctest label `fuzz`. Fails when a target finds a crash, a
# leak or undefined behaviour (the input is left in build-fuzz/fuzz-artifacts/).
set -euo pipefail
cd "$(dirname "$0")/../.."

build_dir=${GUK_FUZZ_BUILD_DIR:-build-fuzz}
cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DGUK_FUZZ=ON \
  -DGUK_BUILD_TESTS=OFF
cmake --build "$build_dir" -j"$(nproc)" --target fuzz_expr fuzz_scenario fuzz_sweep fuzz_http \
  fuzz_closest_pair fuzz_ws_command fuzz_spool
ctest --test-dir "$build_dir" -L fuzz --output-on-failure --no-tests=error -j"$(nproc)"
