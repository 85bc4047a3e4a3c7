#!/usr/bin/env bash
# Installs every Debian package guk-formation needs to build, test and run.
# Run as root on Debian bookworm; does nothing when everything is present.
# The README, .ci/run and docker/Dockerfile all call this script.
#   --runtime: only the shared libraries the built `guk` links (the container's runtime stage);
#              tests/docker/container_check.py checks that `ldd guk` needs nothing else.
#   --build:   only what building `guk` itself needs (compilers, cmake, the libraries' headers,
#              Node.js for web/node_modules), without the test tools: the image's build stage.
#   --container: only the tools that build and run the image without a Docker engine (buildah,
#              podman with runc, mmdebstrap for the Debian base image, podman-compose) and curl:
#              what tests/docker/image_test.sh uses.
set -euo pipefail

runtime_packages=(libc6 libgcc-s1 libstdc++6 libsqlite3-0 libzstd1 libnlopt-cxx0)
container_packages=(buildah podman runc mmdebstrap podman-compose curl)
build_packages=(
  build-essential cmake pkg-config ca-certificates
  libeigen3-dev libboost-dev libboost-system-dev
  nlohmann-json3-dev libsqlite3-dev libcli11-dev libzstd-dev libnlopt-cxx-dev
)

packages=(
  build-essential cmake pkg-config git ca-certificates
  libeigen3-dev libboost-dev libboost-system-dev
  nlohmann-json3-dev libsqlite3-dev sqlite3 libcli11-dev libzstd-dev libnlopt-cxx-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  clang-format
  python3 python3-numpy python3-scipy python3-sympy python3-jsonschema
  chromium fonts-dejavu-core
  stress-ng python3-websockets slurm-wlm munge
  clang libclang-rt-dev
  python3-venv python3-pip python3-setuptools python3-wheel python3-pandas python3-matplotlib
  python3-nbconvert jupyter-nbconvert python3-ipykernel
)

# Node.js and npm for the web client (web/): Debian's nodejs and npm, unless a node and an npm are
# already on the PATH (a machine may carry a newer Node.js whose npm is built in).
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
  build_packages+=(nodejs npm)
fi

case "${1:-}" in
  --runtime) packages=("${runtime_packages[@]}") ;;
  --build) packages=("${build_packages[@]}") ;;
  --container) packages=("${container_packages[@]}") ;;
esac

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: missing packages: ${missing[*]}; run this script as root" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

[ -n "${1:-}" ] && exit 0

# The web client's npm packages (uPlot; playwright-core for the browser tests; @foxglove/ws-protocol,
# @mcap/core, @foxglove/schemas, ajv and ws for the Foxglove tests), exactly as the
# committed lock file says, when node_modules is missing or older than the lock file.
web_dir="$(cd "$(dirname "$0")/.." && pwd)/web"
if [ -f "$web_dir/package-lock.json" ]; then
  stamp="$web_dir/node_modules/.package-lock.json"
  if [ ! -f "$stamp" ] || [ "$web_dir/package-lock.json" -nt "$stamp" ]; then
    (cd "$web_dir" && npm ci --no-audit --no-fund)
  fi
fi
