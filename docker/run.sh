#!/usr/bin/env bash
# Sets up, builds and starts the server: the README's run command.
# Arguments go to `guk serve` (defaults: http://127.0.0.1:8080/, ./data/guk.db, ./web).
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "$(id -u)" -eq 0 ]; then
  bash docker/install-deps.sh
else
  sudo bash docker/install-deps.sh
fi

build_dir=${GUK_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DGUK_BUILD_TESTS=OFF
cmake --build "$build_dir" -j"$(nproc)" --target guk
exec "./$build_dir/server/guk" serve "$@"
