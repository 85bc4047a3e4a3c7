#!/usr/bin/env python3
"""What can be checked of docker/Dockerfile and docker/compose.yaml without a Docker engine.

- every path the Dockerfile COPYs from the build context exists in the repository;
- there are a build and a runtime stage, and both install through docker/install-deps.sh (the
  build one with --build, the runtime one with --runtime), and the build stage builds guk;
- the runtime stage runs as uid 10001, keeps /data as a volume, exposes 8080 and has a
  HEALTHCHECK on /api/health at the port GUK_PORT names;
- the runtime command, with the image's GUK_* environment, is one `guk serve` accepts
  (`guk serve … --check-config`), and it names the volume's database;
- the runtime command passes no flag, since a flag wins over its GUK_* variable: with the image's
  environment changed by `-e`, `guk serve --check-config` reports the changed values;
- `ldd` of the built guk resolves only to files of the packages `install-deps.sh --runtime`
  installs (dpkg -S), so the runtime image has every library it needs;
- compose.yaml keeps the database in a volume, takes the token from the environment and publishes
  on 127.0.0.1 unless told otherwise.

usage: container_check.py SOURCE_DIR GUK_BINARY
"""

import json
import os
import re
import shlex
import subprocess
import sys

root, guk = sys.argv[1], sys.argv[2]
failures = []


def fail(message):
    failures.append(message)


dockerfile = open(os.path.join(root, "docker", "Dockerfile")).read()
# Joined continuation lines, comments dropped.
lines = []
for raw in re.sub(r"\\\n", " ", dockerfile).splitlines():
    if raw.strip() and not raw.lstrip().startswith("#"):
        lines.append(raw.strip())

stages = []  # [(name, [instructions])]
for line in lines:
    word, _, rest = line.partition(" ")
    if word.upper() == "FROM":
        match = re.match(r"(\S+)(?:\s+AS\s+(\S+))?", rest, re.I)
        if not match.group(1).startswith("debian:bookworm"):
            fail(f"stage {rest}: not Debian bookworm")
        stages.append((match.group(2) or "", []))
    elif stages:
        stages[-1][1].append((word.upper(), rest))
if len(stages) < 2:
    fail(f"{len(stages)} stage(s); a build and a runtime stage are needed")
build, runtime = stages[0][1], stages[-1][1]

for word, rest in build + runtime:
    if word != "COPY" or rest.startswith("--from"):
        continue
    parts = shlex.split(rest)
    for source in parts[:-1]:
        if not os.path.exists(os.path.join(root, source)):
            fail(f"COPY {source}: no such path in the repository")


def runs(stage):
    return " ".join(rest for word, rest in stage if word == "RUN")


def installs(stage):
    """The argument lists of each `bash …install-deps.sh ARGS` the stage runs."""
    return [m.group(1).split() for m in
            re.finditer(r"bash\s+\S*install-deps\.sh((?:\s+--[a-z]+)*)", runs(stage))]


if installs(build) != [["--build"]]:
    fail(f"the build stage must run install-deps.sh --build once, runs {installs(build)}")
if "--target guk" not in runs(build):
    fail("the build stage does not build guk")
if installs(runtime) != [["--runtime"]]:
    fail(f"the runtime stage must run install-deps.sh --runtime once, runs {installs(runtime)}")

instructions = dict()
for word, rest in runtime:
    instructions.setdefault(word, []).append(rest)
user = instructions.get("USER", ["root"])[-1]
if user.split(":")[0] != "10001":
    fail(f"the runtime stage runs as {user}, not as uid 10001")
if not any("/data" in v for v in instructions.get("VOLUME", [])):
    fail("no VOLUME /data")
if not any("8080" in v for v in instructions.get("EXPOSE", [])):
    fail("no EXPOSE 8080")
if not any("/api/health" in v and "${GUK_PORT" in v for v in instructions.get("HEALTHCHECK", [])):
    fail("no HEALTHCHECK on /api/health at ${GUK_PORT}")

env = {}
for rest in instructions.get("ENV", []):
    for item in shlex.split(rest):
        key, _, value = item.partition("=")
        env[key] = value
entrypoint = json.loads(instructions["ENTRYPOINT"][-1])
command = json.loads(instructions["CMD"][-1])
if entrypoint != ["guk"] or command[:1] != ["serve"]:
    fail(f"the image runs {entrypoint + command}, not guk serve")
if "/data/guk.db" not in command + list(env.values()):
    fail("the database is not in the /data volume")
child_env = {k: v for k, v in os.environ.items() if not k.startswith("GUK_")}
child_env.update(env)
child_env["GUK_TOKEN"] = "from-the-environment"
checked = subprocess.run([guk, *command, "--check-config"],
                         capture_output=True, text=True, env=child_env)
if checked.returncode != 0:
    fail(f"guk serve refuses the image's command: {checked.stdout}{checked.stderr}")
elif "GUK_TOKEN=(set)" not in checked.stdout:
    fail("the token from the environment is not used: " + checked.stdout)
flags = [word for word in command if word.startswith("-")]
if flags:
    fail(f"the image's command passes {flags}, which win over their GUK_* variables")
# What `docker run -e` would change, with values unlike the image's.
changed = {"GUK_HOST": "127.0.0.2", "GUK_PORT": "9000", "GUK_DB": "/elsewhere/guk.db",
           "GUK_WEB": "/elsewhere/web", "GUK_WORKERS": "3", "GUK_LOG_FORMAT": "json"}
checked = subprocess.run([guk, *command, "--check-config"], capture_output=True, text=True,
                         env={**child_env, **changed})
reported = dict(line.partition("=")[::2] for line in checked.stdout.splitlines())
for key, value in changed.items():
    if reported.get(key) != value:
        fail(f"-e {key}={value}: the image's command runs with {key}={reported.get(key)}")

# The runtime packages, as the script lists them.
script = open(os.path.join(root, "docker", "install-deps.sh")).read()
match = re.search(r"runtime_packages=\(([^)]*)\)", script)
runtime_packages = set(match.group(1).split()) if match else set()
if not runtime_packages:
    fail("install-deps.sh lists no runtime_packages")
ldd = subprocess.run(["ldd", guk], capture_output=True, text=True, check=True).stdout
libraries = re.findall(r"(?:=>\s*)?(/\S+)\s+\(0x", ldd)
if not libraries:
    fail("ldd found no libraries: " + ldd)


def owner(path):
    for candidate in (path, os.path.realpath(path), re.sub(r"^/usr", "", path),
                      "/usr" + path if not path.startswith("/usr") else path):
        result = subprocess.run(["dpkg", "-S", candidate], capture_output=True, text=True)
        if result.returncode == 0:
            return result.stdout.split(":")[0].strip()
    return None


for library in libraries:
    package = owner(library)
    if package is None:
        fail(f"{library}: no Debian package owns it")
    elif package not in runtime_packages:
        fail(f"{library} comes from {package}, which install-deps.sh --runtime does not install")

compose = open(os.path.join(root, "docker", "compose.yaml")).read()
if "/data" not in compose or "volumes:" not in compose:
    fail("compose.yaml keeps no volume at /data")
if not re.search(r"GUK_TOKEN:\s*\$\{GUK_TOKEN", compose):
    fail("compose.yaml does not take GUK_TOKEN from the environment")
ports = re.findall(r'-\s*"([^"]+)"', compose[compose.find("ports:"):])
if not ports or not all(p.startswith("${GUK_PUBLISH:-127.0.0.1}:") or p.startswith("127.0.0.1:")
                        for p in ports):
    fail(f"compose.yaml publishes {ports}, not on 127.0.0.1 by default")

for failure in failures:
    print("FAIL:", failure)
print(f"{len(stages)} stages, {len(libraries)} libraries from {sorted(runtime_packages)}")
sys.exit(1 if failures else 0)
