#!/usr/bin/env python3
"""Measures a Monte Carlo sweep of paper-fig6 (every follower's start displaced uniformly in
[-1, 1] m in x and y) through guk serve: with the local executor (--workers W) and with the
slurm executor on the cluster SLURM_CONF names (run it inside tests/slurm/cluster.sh run).
Prints points/s, robot-samples/s into SQLite, database bytes per point and the Slurm path's
extra wall time per point. Not a test: it asserts nothing and is run by hand (README).

  tests/slurm/cluster.sh run /usr/bin/python3 tests/slurm/measure_sweep.py build/server/guk 1000
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request


def call(url, method="GET", body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method,
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=120) as r:
        return json.loads(r.read())


def serve(guk, folder, extra):
    # Its output goes to a file: a pipe nobody drains fills after ~900 run lines and blocks the
    # server's workers on the write (the first 1000-point attempt stalled at point 888 so).
    log = open(os.path.join(folder, "serve.log"), "w")
    proc = subprocess.Popen([guk, "serve", "--port", "0", "--db", os.path.join(folder, "guk.db"),
                             "--web", folder] + extra, stdout=log, stderr=subprocess.STDOUT)
    for _ in range(600):
        with open(os.path.join(folder, "serve.log")) as text:
            m = re.search(r"http://127\.0\.0\.1:(\d+)/", text.read())
        if m:
            return proc, f"http://127.0.0.1:{m.group(1)}"
        time.sleep(0.1)
    raise RuntimeError("guk serve printed no URL")


def run(guk, points, executor, workers):
    folder = tempfile.mkdtemp(prefix=f"guk-measure-{executor}-")
    extra = ["--workers", str(workers), "--max-queued", str(points + 10)]
    if executor == "slurm":
        extra += ["--slurm-spool", os.path.join(folder, "spool"), "--slurm-max-parallel",
                  str(workers)]
    proc, url = serve(guk, folder, extra)
    try:
        body = {"scenario": "paper-fig6", "name": f"mc{points}", "executor": executor,
                "random": {"count": points, "seed": 1,
                           "initial.position": {"uniform": [-1, 1]}}}
        start = time.monotonic()
        sweep = call(url + "/api/sweeps", "POST", body)
        submitted = time.monotonic() - start
        while True:
            s = call(f"{url}/api/sweeps/{sweep['id']}/summary")
            if s["finished"] + s["counts"].get("failed", 0) + s["counts"].get("cancelled", 0) >= points:
                break
            time.sleep(0.5)
        wall = time.monotonic() - start
        walls = sorted(r["wall_s"] for r in s["rows"] if r["wall_s"] is not None)
        robots = 5
        frames = 4701
        db = os.path.join(folder, "guk.db")
        size = sum(os.path.getsize(db + ext) for ext in ("", "-wal") if os.path.exists(db + ext))
        return {"executor": executor, "points": points, "finished": s["finished"],
                "counts": s["counts"], "inside_fraction": s["inside_fraction"],
                "wall_s": round(wall, 2), "submit_s": round(submitted, 3),
                "points_per_s": round(points / wall, 3),
                "robot_samples_per_s": round(points * frames * robots / wall),
                "db_bytes_per_point": round(size / points),
                "median_point_wall_s": walls[len(walls) // 2] if walls else None}
    finally:
        proc.terminate()
        proc.wait(timeout=60)
        shutil.rmtree(folder, ignore_errors=True)


def main():
    guk = os.path.abspath(sys.argv[1])
    points = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    workers = 2
    local = run(guk, points, "local", workers)
    print(json.dumps(local), flush=True)
    if os.environ.get("SLURM_CONF"):
        slurm = run(guk, points, "slurm", workers)
        print(json.dumps(slurm), flush=True)
        extra = (slurm["wall_s"] - local["wall_s"]) / points
        print(json.dumps({"slurm_extra_wall_s_per_point": round(extra, 4),
                          "slurm_overhead_per_point_per_slot_s": round(extra * workers, 4)}))


if __name__ == "__main__":
    main()
