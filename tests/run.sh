#!/usr/bin/env bash
# Sets up, builds and runs every test: the README's test command, and what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "$(id -u)" -eq 0 ]; then
  bash docker/install-deps.sh
else
  sudo bash docker/install-deps.sh
fi

build_dir=${GUK_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DGUK_BUILD_TESTS=ON
cmake --build "$build_dir" -j"$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -j"$(nproc)"
