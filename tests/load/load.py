#!/usr/bin/python3
"""Load figures of issue 7, against a fresh `guk serve` on 127.0.0.1 (run by hand, not in CI).

    python3 tests/load/load.py build/server/guk [--live-runs 500] [--viewers 200] [--seconds 30]

Starts the server itself (--workers 2, a database in a temporary folder) and prints:
  1. N concurrent live runs of paper-fig6 at speed 1, no viewers: each run's pace over the
     window (simulated / wall seconds; median, min, max, how many within 5 %), /api/health
     latency (median, p99) meanwhile, and a paper-fig3 batch run's time beside them against
     its time on the idle server;
  2. V viewers of one 1 000-robot live run at ?fps=20&encoding=f32&fields=x,y,theta,e_norm:
     frames each viewer got against frames the run made (min, median), the run's pace, the
     server's RSS before and after;
  3. frame sizes of the 5-robot and the 1 000-robot run in each encoding.
Needs python3-websockets (docker/install-deps.sh installs it).
"""

import argparse
import asyncio
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

import websockets

BASE = None


def http(method, path, body=None):
    data = json.dumps(body).encode() if body is not None else None
    request = urllib.request.Request(BASE + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=60) as answer:
            return answer.status, json.loads(answer.read() or b"null")
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read() or b"null")


def wait_finished(run_id, timeout=600):
    deadline = time.time() + timeout
    while time.time() < deadline:
        _, run = http("GET", f"/api/runs/{run_id}")
        if run["status"] not in ("queued", "running", "paused"):
            return run
        time.sleep(0.02)
    raise RuntimeError(f"run {run_id} did not finish")


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as status:
        return int(re.search(r"VmRSS:\s+(\d+)", status.read()).group(1))


def percentile(values, p):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(p / 100 * (len(values) - 1))))]


def batch_seconds():
    start = time.time()
    _, created = http("POST", "/api/runs", {"preset": "paper-fig3"})
    wait_finished(created["id"])
    return time.time() - start


def many_live_runs(count, seconds):
    idle = statistics.median(batch_seconds() for _ in range(3))
    ids = []
    for _ in range(count):
        status, created = http("POST", "/api/runs", {"preset": "paper-fig6", "mode": "live"})
        assert status == 201, created
        ids.append(created["id"])
    time.sleep(2)  # every run has started

    def live_t():
        _, page = http("GET", f"/api/runs?limit={count + 10}")
        return {r["id"]: r["live"]["t"] for r in page["runs"] if r.get("live")}, time.time()

    before, t0 = live_t()
    health = []
    batch = None
    batch_start = time.time()
    _, created = http("POST", "/api/runs", {"preset": "paper-fig3"})
    while time.time() - t0 < seconds:
        start = time.time()
        http("GET", "/api/health")
        health.append(1000 * (time.time() - start))
        if batch is None:
            _, run = http("GET", f"/api/runs/{created['id']}")
            if run["status"] == "completed":
                batch = time.time() - batch_start
        time.sleep(0.05)
    after, t1 = live_t()
    paces = [(after[i] - before[i]) / (t1 - t0) for i in ids if i in before and i in after]
    within = sum(1 for p in paces if abs(p - 1) <= 0.05)
    print(f"{count} live paper-fig6 runs at speed 1, {seconds} s: pace median "
          f"{statistics.median(paces):.3f}, min {min(paces):.3f}, max {max(paces):.3f}; "
          f"{within} of {len(paces)} within 5 %")
    print(f"  /api/health meanwhile: median {statistics.median(health):.1f} ms, "
          f"p99 {percentile(health, 99):.1f} ms over {len(health)} requests")
    if batch is None:
        batch = wait_finished(created["id"]) and time.time() - batch_start
    print(f"  paper-fig3 batch run beside them: {batch:.2f} s; idle server: {idle:.2f} s "
          f"(ratio {batch / idle:.2f})")
    for i in ids:
        http("DELETE", f"/api/runs/{i}")
    for i in ids:
        wait_finished(i)


def big_scenario(robots):
    return {"version": 1, "name": f"circle-{robots}",
            "robots": {"initial": {"generator": {"kind": "circle", "followers": robots - 1,
                                                 "radius": 20}}},
            "topology": {"generator": {"kind": "ring", "leader": [1]}},
            "leader": {"q": ["0.1*t", "0", "0"]},
            "formation": {"h": {"generator": {"kind": "circle", "radius": 20,
                                              "angular_velocity": 0.1}}},
            "gains": {"alpha": 4, "beta": 0.5}, "sim": {"t_end": 400, "dt_out": 0.1}}


async def frame_size(run_id, query):
    async with websockets.connect(f"{WS}/api/runs/{run_id}/stream?fps=20&{query}",
                                  max_size=None) as ws:
        while True:
            message = await ws.recv()
            if isinstance(message, bytes) or json.loads(message)["type"] == "frame":
                return len(message)


async def viewers_of_big_run(count, seconds, pid):
    _, created = http("POST", "/api/runs", {"scenario": big_scenario(1000), "mode": "live"})
    run_id = created["id"]
    await asyncio.sleep(1)
    rss_before = rss_kib(pid)
    got = [0] * count
    stop = asyncio.Event()

    async def viewer(k):
        query = "fps=20&encoding=f32&fields=x,y,theta,e_norm"
        async with websockets.connect(f"{WS}/api/runs/{run_id}/stream?{query}",
                                      max_size=None) as ws:
            while not stop.is_set():
                try:
                    message = await asyncio.wait_for(ws.recv(), 1)
                except asyncio.TimeoutError:
                    continue
                if isinstance(message, bytes):
                    got[k] += 1

    tasks = [asyncio.create_task(viewer(k)) for k in range(count)]
    await asyncio.sleep(2)  # all connected
    got[:] = [0] * count
    _, run = http("GET", f"/api/runs/{run_id}")
    frames0, t0, wall0 = run["live"]["frames"], run["live"]["t"], time.time()
    await asyncio.sleep(seconds)
    _, run = http("GET", f"/api/runs/{run_id}")
    frames1, t1, wall1 = run["live"]["frames"], run["live"]["t"], time.time()
    counts = list(got)
    stop.set()
    await asyncio.gather(*tasks, return_exceptions=True)
    made = frames1 - frames0
    print(f"{count} viewers of a 1000-robot live run (f32, x,y,theta,e_norm, fps 20), "
          f"{seconds} s: the run made {made} frames, pace {(t1 - t0) / (wall1 - wall0):.3f}; "
          f"per viewer min {min(counts)}, median {statistics.median(counts)} "
          f"({100 * min(counts) / max(made, 1):.1f} % at least); "
          f"RSS {rss_before} -> {rss_kib(pid)} KiB")
    sizes = {q: await frame_size(run_id, q) for q in
             ("encoding=json", "encoding=f32", "encoding=f64&fields=" + ",".join(FIELDS))}
    http("DELETE", f"/api/runs/{run_id}")
    _, small = http("POST", "/api/runs", {"preset": "paper-fig6", "mode": "live"})
    small_sizes = {q: await frame_size(small["id"], q) for q in sizes}
    http("DELETE", f"/api/runs/{small['id']}")
    for q in sizes:
        print(f"  frame size {q}: 5 robots {small_sizes[q]} B, 1000 robots {sizes[q]} B")


FIELDS = ["x", "y", "theta", "vx", "vy", "omega", "ex", "ey", "etheta", "e_norm",
          "uce_r", "uce_l", "uci_r", "uci_l"]


def main():
    global BASE, WS
    parser = argparse.ArgumentParser()
    parser.add_argument("guk")
    parser.add_argument("--live-runs", type=int, default=500)
    parser.add_argument("--viewers", type=int, default=200)
    parser.add_argument("--seconds", type=float, default=30)
    args = parser.parse_args()
    folder = tempfile.mkdtemp(prefix="guk_load_")
    server = subprocess.Popen([args.guk, "serve", "--port", "0", "--workers", "2",
                               "--db", os.path.join(folder, "guk.db"), "--web", folder],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    for line in server.stdout:
        match = re.search(r"listening on http://([^/]+)/", line)
        if match:
            BASE = f"http://{match.group(1)}"
            WS = f"ws://{match.group(1)}"
            break
    try:
        many_live_runs(args.live_runs, args.seconds)
        asyncio.run(viewers_of_big_run(args.viewers, min(args.seconds, 10), server.pid))
    finally:
        server.terminate()
        server.wait(timeout=30)


WS = None

if __name__ == "__main__":
    sys.exit(main())
