#!/usr/bin/env bash
# The container image built from docker/Dockerfile and run, without a Docker engine: buildah
# builds it (chroot isolation, Docker format so that the HEALTHCHECK is kept), podman runs it with
# runc (tests/docker/containers.conf), on a Debian base image made by mmdebstrap.
#
# - the image runs as uid 10001 and keeps its HEALTHCHECK; its size is printed;
# - a container started with GUK_TOKEN answers `podman healthcheck run` healthy, refuses a POST
#   without the token, runs paper-fig3 on a POST with it, and that run's CSV equals the bytes of
#   `guk run paper-fig3` from the host's build; the server process runs as uid 10001;
# - `podman stop` (SIGTERM) ends it with exit code 0 within 5 s;
# - a second container on the same volume, with GUK_PORT=9000 and GUK_LOG_FORMAT=json, listens on
#   9000 (its health check too), logs JSON lines, and lists the run with the same CSV;
# - `guk run paper-fig3` in the image writes the same CSV into a mounted folder;
# - docker/compose.yaml resolves, through podman-compose, to a container with the token, the
#   volume at /data and the port on 127.0.0.1, and refuses to start without GUK_TOKEN.
# Its containers, volume and image are removed at the end; the base image (localhost/debian:bookworm)
# is kept for the next run, as making it takes minutes. GUK_IMAGE_TEST_NEW_BASE=1 makes it anew.
# GUK_IMAGE_TEST_IMAGE=NAME tests the image NAME, built before, instead of building one (and
# keeps it). GUK_IMAGE_TEST_LAYERS=1 builds with buildah's layer cache and keeps it (intermediate images), so
# that a run after a change of the sources alone recompiles without reinstalling the packages.
#
# usage: image_test.sh SOURCE_DIR GUK_BINARY   (as root; installs its tools with
#        docker/install-deps.sh --container)
set -euo pipefail

if [ "$(id -u)" -ne 0 ]; then
  exec sudo --preserve-env=GUK_IMAGE_TEST_NEW_BASE,GUK_IMAGE_TEST_LAYERS,GUK_IMAGE_TEST_IMAGE \
    bash "$0" "$@"
fi

source_dir=$(cd "$1" && pwd)
guk=$(realpath "$2")
started=$(date +%s)

bash "$source_dir/docker/install-deps.sh" --container
export CONTAINERS_CONF="$source_dir/tests/docker/containers.conf"

tag="image-test-$$"
image=${GUK_IMAGE_TEST_IMAGE:-"localhost/guk-formation:$tag"}
volume="guk-$tag"
first="guk-$tag-first"
second="guk-$tag-second"
compose_project="guk-$tag-compose"
work=$(mktemp -d)
failures=0

cleanup() {
  podman rm --force --ignore "$first" "$second" >/dev/null 2>&1 || true
  podman volume rm --force "$volume" "${compose_project}_guk-data" >/dev/null 2>&1 || true
  podman network rm --force "${compose_project}_default" >/dev/null 2>&1 || true
  [ -n "${GUK_IMAGE_TEST_IMAGE:-}" ] || podman rmi --force "$image" >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT

# What an earlier run that was killed (a ctest timeout) left behind, by this script's names.
for stale in $(podman ps --all --filter name=guk-image-test- --format '{{.Names}}'); do
  podman rm --force "$stale" >/dev/null
done
for stale in $(podman volume ls --filter name=guk-image-test- --format '{{.Name}}'); do
  podman volume rm --force "$stale" >/dev/null
done
for stale in $(podman network ls --filter name=guk-image-test- --format '{{.Name}}'); do
  podman network rm --force "$stale" >/dev/null
done
for stale in $(podman images --filter 'reference=localhost/guk-formation:image-test-*' \
    --format '{{.Repository}}:{{.Tag}}'); do
  podman rmi --force "$stale" >/dev/null
done

fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

check_equal() {  # WHAT EXPECTED ACTUAL
  if [ "$2" = "$3" ]; then
    echo "ok: $1 is $3"
  else
    fail "$1 is '$3', expected '$2'"
  fi
}

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

json_field() {  # FIELD < JSON: a top-level field of a JSON object
  python3 -c 'import json, sys; print(json.load(sys.stdin)[sys.argv[1]])' "$1"
}

# Until the server in CONTAINER answers on URL (the published port), at most 60 s.
wait_for_server() {
  local container=$1 url=$2
  for _ in $(seq 1 120); do
    if curl -sf "$url/api/health" >/dev/null 2>&1; then
      return 0
    fi
    if [ "$(podman inspect --format '{{.State.Running}}' "$container")" != "true" ]; then
      podman logs "$container" || true
      echo "FAIL: $container exited before answering"
      exit 1
    fi
    sleep 0.5
  done
  podman logs "$container" || true
  echo "FAIL: $container did not answer on $url within 60 s"
  exit 1
}

build_seconds=0
if [ -n "${GUK_IMAGE_TEST_IMAGE:-}" ]; then
  echo "image: $image, built before"
else
  # The base image, from Debian's own packages.
  if [ "${GUK_IMAGE_TEST_NEW_BASE:-0}" = 1 ] || ! podman image exists localhost/debian:bookworm; then
    base_started=$(date +%s)
    mmdebstrap --quiet --variant=minbase bookworm - | podman import --quiet - localhost/debian:bookworm
    echo "base image: mmdebstrap in $(($(date +%s) - base_started)) s"
  else
    echo "base image: localhost/debian:bookworm kept from an earlier run"
  fi

  # The build: npm's downloads inside it verify against the host's CA certificates, mounted
  # read-only (apt's are signed and checked by the image's own keyring).
  build_started=$(date +%s)
  layers=()
  [ "${GUK_IMAGE_TEST_LAYERS:-0}" = 1 ] && layers=(--layers)
  if ! buildah bud --isolation chroot --format docker --pull=never "${layers[@]}" \
      --volume /etc/ssl/certs:/etc/ssl/host-certs:ro \
      --build-arg NODE_EXTRA_CA_CERTS=/etc/ssl/host-certs/ca-certificates.crt \
      -f "$source_dir/docker/Dockerfile" -t "$image" "$source_dir" >"$work/build.log" 2>&1; then
    tail -50 "$work/build.log"
    echo "FAIL: the image does not build"
    exit 1
  fi
  build_seconds=$(($(date +%s) - build_started))
  echo "image build: $build_seconds s"
fi
size=$(podman image inspect --format '{{.Size}}' "$image")
echo "image size: $((size / 1000000)) MB ($size bytes)"

check_equal "the image's user" "10001:10001" "$(podman image inspect --format '{{.Config.User}}' "$image")"
# podman keeps a Docker-format image's health check beside its OCI config, as "Healthcheck".
health_test=$(podman image inspect "$image" | python3 -c '
import json, sys
image = json.load(sys.stdin)[0]
print(" ".join((image.get("Healthcheck") or image["Config"].get("Healthcheck") or {}).get("Test", [])))')
case "$health_test" in
  *"/api/health"*) echo "ok: the image has its HEALTHCHECK" ;;
  *) fail "the image has no HEALTHCHECK on /api/health ('$health_test')" ;;
esac

test_started=$(date +%s)
token=$(python3 -c 'import secrets; print(secrets.token_hex(16))')
podman volume create "$volume" >/dev/null

# The first container: the image's defaults and a token.
port=$(free_port)
podman run --detach --name "$first" -e GUK_TOKEN="$token" -v "$volume:/data" \
  -p "127.0.0.1:$port:8080" "$image" >/dev/null
url="http://127.0.0.1:$port"
wait_for_server "$first" "$url"

if podman healthcheck run "$first"; then
  echo "ok: podman healthcheck run reports healthy"
else
  fail "podman healthcheck run reports unhealthy"
fi
check_equal "the health status" "healthy" "$(podman inspect --format '{{.State.Health.Status}}' "$first")"

server_pid=$(podman inspect --format '{{.State.Pid}}' "$first")
check_equal "the server process" "guk" "$(cat "/proc/$server_pid/comm")"
check_equal "the server process's uid" "10001" "$(stat -c %u "/proc/$server_pid")"

status=$(curl -s -o /dev/null -w '%{http_code}' "$url/api/runs" \
  --json '{"scenario": "paper-fig3", "mode": "batch"}')
check_equal "a POST without the token's status" "401" "$status"

run_id=$(curl -sf -H "Authorization: Bearer $token" "$url/api/runs" \
  --json '{"scenario": "paper-fig3", "mode": "batch"}' | json_field id)
run_status=queued
for _ in $(seq 1 240); do
  run_status=$(curl -sf "$url/api/runs/$run_id" | json_field status)
  case "$run_status" in queued | running) sleep 0.5 ;; *) break ;; esac
done
check_equal "run $run_id's status" "completed" "$run_status"
curl -sf "$url/api/runs/$run_id/samples?format=csv" -o "$work/served.csv"
"$guk" run paper-fig3 --out "$work/cli" >/dev/null
if cmp "$work/cli/samples.csv" "$work/served.csv"; then
  echo "ok: the container's CSV of paper-fig3 equals guk run's bytes ($(wc -c <"$work/served.csv") bytes)"
else
  fail "the container's CSV of paper-fig3 differs from guk run's"
fi

# The README's `guk run` in the image, as the calling user into a folder of theirs.
mkdir -p "$work/out"
podman run --rm --user "$(id -u):$(id -g)" -v "$work/out:/out" "$image" \
  run paper-fig3 --out /out/paper-fig3 >/dev/null
if cmp "$work/cli/samples.csv" "$work/out/paper-fig3/samples.csv"; then
  echo "ok: guk run in the image writes the same CSV into a mounted folder"
else
  fail "guk run in the image writes no CSV, or another one, into the mounted folder"
fi

# SIGTERM: podman stop waits 10 s before SIGKILL, so a slow stop shows as time, a killed one as 137.
stop_started=$(date +%s%N)
podman stop --time 10 "$first" >/dev/null
stop_ms=$((($(date +%s%N) - stop_started) / 1000000))
check_equal "the exit code after podman stop" "0" "$(podman inspect --format '{{.State.ExitCode}}' "$first")"
if [ "$stop_ms" -le 5000 ]; then
  echo "ok: podman stop took $stop_ms ms"
else
  fail "podman stop took $stop_ms ms, more than 5 s"
fi

# The second container: the same volume, the port and log format from GUK_* variables.
port=$(free_port)
podman run --detach --name "$second" -e GUK_TOKEN="$token" -e GUK_PORT=9000 \
  -e GUK_LOG_FORMAT=json -v "$volume:/data" -p "127.0.0.1:$port:9000" "$image" >/dev/null
url="http://127.0.0.1:$port"
wait_for_server "$second" "$url"
if podman healthcheck run "$second"; then
  echo "ok: the health check follows GUK_PORT=9000"
else
  fail "the health check does not follow GUK_PORT=9000"
fi
listed=$(curl -sf "$url/api/runs" | python3 -c '
import json, sys
print(" ".join("%s:%s" % (r["id"], r["status"]) for r in json.load(sys.stdin)["runs"]))')
check_equal "the runs the second container lists" "$run_id:completed" "$listed"
curl -sf "$url/api/runs/$run_id/samples?format=csv" -o "$work/second.csv"
if cmp "$work/cli/samples.csv" "$work/second.csv"; then
  echo "ok: the second container serves the same CSV"
else
  fail "the second container's CSV differs"
fi
for _ in $(seq 1 10); do  # the request log line is written once the answer is sent
  podman logs "$second" >"$work/second.log" 2>&1
  grep -q '"path":"/api/runs"' "$work/second.log" && break
  sleep 0.2
done
if grep -q '^guk serve: listening on http://0.0.0.0:9000/' "$work/second.log"; then
  echo "ok: GUK_PORT=9000: listening on http://0.0.0.0:9000/"
else
  fail "GUK_PORT=9000: the log does not say it listens on 9000: $(head -3 "$work/second.log")"
fi
if grep -q '^{.*"path":"/api/runs"' "$work/second.log"; then
  echo "ok: GUK_LOG_FORMAT=json: the request log is JSON lines"
else
  fail "GUK_LOG_FORMAT=json: no JSON line for GET /api/runs in the log"
fi
podman stop --time 10 "$second" >/dev/null
check_equal "the second container's exit code" "0" "$(podman inspect --format '{{.State.ExitCode}}' "$second")"

# docker/compose.yaml as podman-compose resolves it (this podman-compose has no `config`; its
# --dry-run prints the podman commands `up` would run, and creates the project's volume and
# network), and `docker compose config` where present.
compose=("podman-compose" "-f" "$source_dir/docker/compose.yaml" "-p" "$compose_project")
resolved=$(cd "$work" && env -u GUK_PUBLISH -u GUK_HOST_PORT -u GUK_ALLOWED_HOSTS GUK_TOKEN="$token" \
  "${compose[@]}" --dry-run up --detach 2>&1 | grep '^podman run ')
for expected in "-e GUK_TOKEN=$token" "-v ${compose_project}_guk-data:/data" \
    "-p 127.0.0.1:8080:8080" "-e GUK_ALLOWED_HOSTS " "-e GUK_RETAIN_DAYS=0 "; do
  case "$resolved" in
    *"$expected"*) echo "ok: compose runs the service with $expected" ;;
    *) fail "compose does not run the service with '$expected': $resolved" ;;
  esac
done
case "$resolved" in
  *'${'*) fail "compose leaves a variable unresolved: $resolved" ;;
esac
resolved=$(cd "$work" && GUK_TOKEN="$token" GUK_PUBLISH=0.0.0.0 GUK_HOST_PORT=9000 \
  "${compose[@]}" --dry-run up --detach 2>&1 | grep '^podman run ')
case "$resolved" in
  *"-p 0.0.0.0:9000:8080"*) echo "ok: compose publishes on GUK_PUBLISH:GUK_HOST_PORT" ;;
  *) fail "compose ignores GUK_PUBLISH and GUK_HOST_PORT: $resolved" ;;
esac
if (cd "$work" && env -u GUK_TOKEN "${compose[@]}" --dry-run up --detach >"$work/compose.log" 2>&1); then
  fail "compose starts without GUK_TOKEN"
elif grep -q "set GUK_TOKEN" "$work/compose.log"; then
  echo "ok: compose refuses to start without GUK_TOKEN"
else
  fail "compose fails without GUK_TOKEN, but not for the token: $(tail -3 "$work/compose.log")"
fi
if docker compose version >/dev/null 2>&1; then
  if GUK_TOKEN="$token" docker compose -f "$source_dir/docker/compose.yaml" config --quiet; then
    echo "ok: docker compose config accepts compose.yaml"
  else
    fail "docker compose config refuses compose.yaml"
  fi
fi

echo "image test: build $build_seconds s, containers and compose $(($(date +%s) - test_started)) s," \
  "all $(($(date +%s) - started)) s"
if [ "$failures" -ne 0 ]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "image test: every check passed"
