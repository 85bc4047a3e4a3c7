#!/usr/bin/env python3
"""What a stored run costs: database bytes and the time to read its samples back as CSV, through
a real `guk serve` on 127.0.0.1. For each guk binary given (e.g. this build and another one to
compare with) and each preset, one batch run in a fresh database; then the CSV is fetched
--reads times (the median is printed) and the server stopped, so that guk.db holds everything
(the WAL checkpointed). Prints one JSON line per binary and preset: db_bytes (the file minus an
empty database's), read_s_median and the CSV's sha256, so two binaries can be compared byte for
byte. Not a test: it asserts nothing and is run by hand (docs/performance.md).

  python3 tests/bench/storage_bench.py build/server/guk
  python3 tests/bench/storage_bench.py build/server/guk /path/to/other/guk --presets paper-fig6
"""
import argparse
import hashlib
import json
import os
import re
import statistics
import subprocess
import tempfile
import time
import urllib.request


def call(url, method="GET", body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method,
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=300) as r:
        return r.read()


def serve(guk, folder):
    log_path = os.path.join(folder, "serve.log")
    log = open(log_path, "w")
    proc = subprocess.Popen([guk, "serve", "--port", "0", "--db", os.path.join(folder, "guk.db"),
                             "--web", folder, "--workers", "1"],
                            stdout=log, stderr=subprocess.STDOUT)
    for _ in range(600):
        with open(log_path) as text:
            m = re.search(r"http://127\.0\.0\.1:(\d+)/", text.read())
        if m:
            return proc, f"http://127.0.0.1:{m.group(1)}"
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    raise RuntimeError("guk serve printed no URL; see " + log_path)


def stop(proc):
    proc.terminate()
    proc.wait(timeout=120)


def measure(guk, preset, reads):
    with tempfile.TemporaryDirectory() as folder:
        db = os.path.join(folder, "guk.db")
        proc, url = serve(guk, folder)
        stop(proc)
        empty = os.path.getsize(db)
        proc, url = serve(guk, folder)
        try:
            run = json.loads(call(url + "/api/runs", "POST", {"scenario": preset, "mode": "batch"}))
            while True:
                status = json.loads(call(f"{url}/api/runs/{run['id']}"))["status"]
                if status not in ("queued", "running"):
                    break
                time.sleep(0.1)
            times, csv = [], b""
            for _ in range(reads):
                start = time.perf_counter()
                csv = call(f"{url}/api/runs/{run['id']}/samples?format=csv")
                times.append(time.perf_counter() - start)
        finally:
            stop(proc)
        return {"guk": guk, "preset": preset, "status": status,
                "db_bytes": os.path.getsize(db) - empty,
                "read_s_median": round(statistics.median(times), 4),
                "csv_bytes": len(csv), "csv_sha256": hashlib.sha256(csv).hexdigest()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("guk", nargs="+", help="guk binaries to measure")
    parser.add_argument("--presets", default="paper-fig6", help="comma-separated preset names")
    parser.add_argument("--reads", type=int, default=9, help="CSV reads per run (median)")
    args = parser.parse_args()
    for preset in args.presets.split(","):
        for guk in args.guk:
            print(json.dumps(measure(guk, preset, args.reads)), flush=True)


if __name__ == "__main__":
    main()
