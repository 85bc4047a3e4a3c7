#!/usr/bin/env python3
"""Measures a Monte Carlo sweep of paper-fig6 (every follower's start displaced uniformly in
[-1, 1] m in x and y, seed 1) through a real `guk serve` on 127.0.0.1: with the local executor
(--workers W) and with the slurm executor on the cluster SLURM_CONF names (run it inside
tests/slurm/cluster.sh run). Not a test: it asserts nothing and is run by hand (README, Sweeps).

  tests/slurm/cluster.sh run /usr/bin/python3 tests/slurm/measure_sweep.py build/server/guk 1000
  python3 tests/slurm/measure_sweep.py build/server/guk 200 --executors local

For each executor it prints one JSON line, then a summary table:
- points/s and robot-samples/s into SQLite over the whole sweep (POST to the last import), and
  the server's CPU time (user + sys) per point: for local that is the computing and storing, for
  slurm the import only (the tasks' CPU is not counted: the test cluster keeps no accounting);
- database bytes per point (guk.db after the server stopped, so the WAL is checkpointed);
- each point's own compute time (its summary's wall_s) and the slot time around it:
  overhead per point = (slots × sweep wall − Σ compute) / points, the time a slot spends on a
  point beyond its simulation;
- for slurm, per point from the spool and database timestamps (medians): task start (birth time of
  logs/K.out, which slurmd creates when the task starts) to summary.json (the task's whole life
  minus compute: process start, reading the sweep, writing the CSV), summary.json to the end of
  its import (the watcher's poll interval, reading the CSV, the batches into SQLite), and the
  import itself (the run's created_at to finished_at).
The machine's load average is printed before and after each executor: the runs share the
machine, so compare the executors by their ratio, measured on the same load.
"""
import argparse
import datetime
import json
import os
import re
import shutil
import sqlite3
import statistics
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
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    raise RuntimeError("guk serve printed no URL; see " + os.path.join(folder, "serve.log"))


def cpu_seconds(pid):
    # utime and stime, fields 14 and 15 of /proc/PID/stat, after the ")" of the command name.
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def iso_seconds(text):
    # "2026-12-16T11:20:00.123Z" as seconds since the epoch.
    return datetime.datetime.fromisoformat(text.replace("Z", "+00:00")).timestamp()


def birth_times(paths):
    # GNU stat's %W: the birth time (statx), 0 where the file system keeps none.
    if not paths:
        return {}
    out = subprocess.run(["stat", "--format=%n %.9W"] + paths, capture_output=True, text=True)
    times = {}
    for line in out.stdout.splitlines():
        name, _, value = line.rpartition(" ")
        if float(value) > 0:
            times[name] = float(value)
    return times


def median(values):
    return round(statistics.median(values), 4) if values else None


def load():
    return [round(x, 2) for x in os.getloadavg()]


def run(guk, points, executor, workers, keep):
    folder = tempfile.mkdtemp(prefix=f"guk-measure-{executor}-")
    extra = ["--workers", str(workers), "--max-queued", str(points + 10)]
    if executor == "slurm":
        extra += ["--slurm-spool", os.path.join(folder, "spool"), "--slurm-max-parallel",
                  str(workers)]
    load_before = load()
    proc, url = serve(guk, folder, extra)
    try:
        body = {"scenario": "paper-fig6", "name": f"mc{points}", "executor": executor,
                "random": {"count": points, "seed": 1,
                           "initial.position": {"uniform": [-1, 1]}}}
        start = time.monotonic()
        sweep = call(url + "/api/sweeps", "POST", body)
        submit_s = time.monotonic() - start
        sweep_id = sweep["id"]
        last_report = start
        while True:
            s = call(f"{url}/api/sweeps/{sweep_id}/summary")
            ended = s["finished"] + s["counts"].get("failed", 0) + s["counts"].get("cancelled", 0)
            if ended >= points:
                break
            if time.monotonic() - last_report > 60:
                last_report = time.monotonic()
                print(f"# {executor}: {ended}/{points} after {last_report - start:.0f} s, "
                      f"load {load()}", file=sys.stderr, flush=True)
            time.sleep(0.5)
        wall = time.monotonic() - start
        server_cpu = cpu_seconds(proc.pid)
    finally:
        proc.terminate()
        proc.wait(timeout=120)
    load_after = load()
    db = os.path.join(folder, "guk.db")
    size = sum(os.path.getsize(db + ext) for ext in ("", "-wal") if os.path.exists(db + ext))
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    rows = con.execute("SELECT id, created_at, finished_at, frames, robots, summary FROM runs "
                       "WHERE sweep_id = ?", (sweep_id,)).fetchall()
    con.close()
    compute = [json.loads(r[5])["wall_s"] for r in rows if r[5]]
    robot_samples = sum(r[3] * r[4] for r in rows)
    result = {
        "executor": executor, "points": points, "workers": workers, "stored_runs": len(rows),
        "counts": s["counts"], "inside_fraction": s["inside_fraction"],
        "wall_s": round(wall, 2), "submit_s": round(submit_s, 3),
        "points_per_s": round(points / wall, 3),
        "robot_samples_per_s": round(robot_samples / wall),
        "server_cpu_s_per_point": round(server_cpu / points, 4),
        "db_bytes_per_point": round(size / points),
        "median_compute_s": median(compute),
        "sum_compute_s": round(sum(compute), 2),
        "slot_overhead_s_per_point": round((workers * wall - sum(compute)) / points, 4),
        "load_before": load_before, "load_after": load_after,
    }
    if executor == "slurm":
        spool = os.path.join(folder, "spool", str(sweep_id))
        by_point = {r["point"]: r["run"] for r in s["rows"]}
        runs = {r[0]: r for r in rows}
        logs = [os.path.join(spool, "logs", f"{k}.out") for k in range(points)]
        births = birth_times([p for p in logs if os.path.exists(p)])
        task_extra, lag, imports, starts, ends = [], [], [], [], []
        for k in range(points):
            summary = os.path.join(spool, "points", str(k), "summary.json")
            run_row = runs.get(by_point.get(k))
            if not os.path.exists(summary) or not run_row or not run_row[5]:
                continue
            written = os.stat(summary).st_mtime
            compute_s = json.loads(run_row[5])["wall_s"]
            ends.append(written)
            if logs[k] in births:
                starts.append(births[logs[k]])
                task_extra.append(written - births[logs[k]] - compute_s)
            lag.append(iso_seconds(run_row[2]) - written)
            imports.append(iso_seconds(run_row[2]) - iso_seconds(run_row[1]))
        # Every start after the first slots' ones waited for a slot: the latest end before it.
        ends.sort()
        gaps = []
        for start in sorted(starts)[workers:]:
            before = [e for e in ends if e <= start]
            if before:
                gaps.append(start - before[-1])
        result.update({
            "median_dispatch_gap_s": median(gaps),
            "median_task_minus_compute_s": median(task_extra),
            "median_summary_to_imported_s": median(lag),
            "median_import_s": median(imports),
            "timed_points": len(lag),
        })
    if keep:
        result["folder"] = folder
    else:
        shutil.rmtree(folder, ignore_errors=True)
    return result


def table(results):
    keys = ["points", "wall_s", "points_per_s", "robot_samples_per_s", "server_cpu_s_per_point",
            "db_bytes_per_point", "median_compute_s", "slot_overhead_s_per_point",
            "median_dispatch_gap_s", "median_task_minus_compute_s",
            "median_summary_to_imported_s", "median_import_s",
            "inside_fraction", "load_before", "load_after"]
    width = max(len(k) for k in keys)
    lines = ["", "summary".ljust(width) + "".join(f"{r['executor']:>22}" for r in results)]
    for k in keys:
        cells = "".join(f"{str(r.get(k, '')):>22}" for r in results)
        lines.append(k.ljust(width) + cells)
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("guk")
    parser.add_argument("points", type=int, nargs="?", default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--executors", default=None,
                        help="comma-separated: local,slurm (default: slurm too when SLURM_CONF "
                             "is set)")
    parser.add_argument("--keep", action="store_true", help="keep the temp folders")
    args = parser.parse_args()
    guk = os.path.abspath(args.guk)
    executors = (args.executors.split(",") if args.executors else
                 ["local", "slurm"] if os.environ.get("SLURM_CONF") else ["local"])
    results = []
    for executor in executors:
        results.append(run(guk, args.points, executor, args.workers, args.keep))
        print(json.dumps(results[-1]), flush=True)
    print(table(results), flush=True)
    by = {r["executor"]: r for r in results}
    if "local" in by and "slurm" in by:
        local, slurm = by["local"], by["slurm"]
        print(json.dumps({
            "slurm_over_local_points_per_s": round(slurm["points_per_s"] / local["points_per_s"], 3),
            "slurm_extra_wall_s_per_point": round((slurm["wall_s"] - local["wall_s"]) / args.points, 4),
            "slurm_extra_slot_s_per_point": round(slurm["slot_overhead_s_per_point"] -
                                                  local["slot_overhead_s_per_point"], 4),
        }), flush=True)


if __name__ == "__main__":
    main()
