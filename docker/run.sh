#!/usr/bin/env bash
# Sets up, builds and runs guk: the README's run command.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "$(id -u)" -eq 0 ]; then
  bash docker/install-deps.sh
else
  sudo bash docker/install-deps.sh
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGUK_BUILD_TESTS=OFF
cmake --build build -j"$(nproc)" --target guk
./build/server/guk run paper-fig3 --out out/paper-fig3 "$@"
