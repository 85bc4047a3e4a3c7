#!/usr/bin/python3
"""The load figures of issue 7, against a fresh `guk serve` on 127.0.0.1 (by hand, not in CI).

    /usr/bin/python3 tests/load/load.py build/server/guk            # the targets, about 3 min

Starts the server itself (--workers 2, a database in a temporary folder) and measures:
  1. N concurrent live runs of paper-fig6 at speed 1, no viewers: each run's pace over the
     window (simulated / wall seconds, from two reads of GET /api/runs), /api/health latency
     meanwhile, and paper-fig3 batch runs submitted one after the other meanwhile, each from POST
     to completed, against the same on the idle server before (medians);
  2. V viewers of one 1 000-robot live run at ?fps=20&encoding=f32&fields=x,y,theta,e_norm:
     the frames each viewer got of those the run made in the window (counted by the frame index
     of the binary header), the run's pace, the server's RSS (sampled each second);
  3. the 5-robot and 1 000-robot frame sizes in each encoding.
and prints one summary table: each target, what was measured, whether it was met, and the load
average (1 min) of the machine when it was measured (the machine may be shared: say so with
the figures). The viewers are asyncio clients on one event loop per process (--viewer-processes,
default 1); the table gives the clients' CPU time, so a client that was the bottleneck shows.
Needs python3-websockets (docker/install-deps.sh installs it).
"""

import argparse
import asyncio
import json
import multiprocessing
import os
import re
import resource
import statistics
import struct
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request

import websockets

FIELDS = ["x", "y", "theta", "vx", "vy", "omega", "ex", "ey", "etheta", "e_norm",
          "uce_r", "uce_l", "uci_r", "uci_l"]
VIEW_QUERY = "fps=20&encoding=f32&fields=x,y,theta,e_norm"


class Server:
    """`guk serve --port 0 --workers 2` on a fresh database; its URL from the line it prints."""

    def __init__(self, guk, workers):
        self.folder = tempfile.mkdtemp(prefix="guk_load_")
        self.process = subprocess.Popen(
            [guk, "serve", "--port", "0", "--workers", str(workers),
             "--db", os.path.join(self.folder, "guk.db"), "--web", self.folder],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        for line in self.process.stdout:
            match = re.search(r"listening on http://([^/]+)/", line)
            if match:
                self.base, self.ws = f"http://{match.group(1)}", f"ws://{match.group(1)}"
                break
        else:
            raise RuntimeError("guk serve did not print its URL")
        # Keep reading its stdout so that a full pipe never blocks it.
        threading.Thread(target=lambda: [None for _ in self.process.stdout], daemon=True).start()

    def rss_kib(self):
        with open(f"/proc/{self.process.pid}/status") as status:
            return int(re.search(r"VmRSS:\s+(\d+)", status.read()).group(1))

    def cpu_seconds(self):
        with open(f"/proc/{self.process.pid}/stat") as stat:
            fields = stat.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def stop(self):
        self.process.terminate()
        self.process.wait(timeout=30)


SERVER = None


def http(method, path, body=None, timeout=60):
    data = json.dumps(body).encode() if body is not None else None
    request = urllib.request.Request(SERVER.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=timeout) as answer:
            return answer.status, json.loads(answer.read() or b"null")
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read() or b"null")


def load_average():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def percentile(values, p):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(p / 100 * (len(values) - 1))))]


def wait_until(condition, timeout, what):
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.02)
    raise RuntimeError(f"{what}: not within {timeout} s")


def finished(run_id):
    _, run = http("GET", f"/api/runs/{run_id}")
    return run if run["status"] not in ("queued", "running", "paused") else None


def batch_seconds():
    """POST of paper-fig3 to its completion, polled every 5 ms."""
    start = time.time()
    status, created = http("POST", "/api/runs", {"preset": "paper-fig3"})
    assert status == 201, created
    run = wait_until(lambda: finished(created["id"]), 600, "paper-fig3 batch run")
    assert run["status"] == "completed", run
    return time.time() - start


def live_times(count):
    """{id: t} of every live run, and the wall time of the read (the request's midpoint)."""
    start = time.time()
    _, page = http("GET", f"/api/runs?limit={count + 10}")
    end = time.time()
    return ({r["id"]: r["live"]["t"] for r in page["runs"]
             if r.get("live") and r["status"] == "running"}, (start + end) / 2, end - start)


def many_live_runs(count, seconds, batch_repeats):
    results = {"idle_load": load_average()}
    results["idle_batch"] = statistics.median(batch_seconds() for _ in range(batch_repeats))
    ids = []
    for _ in range(count):
        status, created = http("POST", "/api/runs", {"preset": "paper-fig6", "mode": "live"})
        assert status == 201, created
        ids.append(created["id"])
    wait_until(lambda: len(live_times(count)[0]) >= count, 120, f"{count} live runs running")
    time.sleep(1)  # past the first frames of the last runs started
    cpu0 = SERVER.cpu_seconds()
    load0 = load_average()
    before, t0, list0 = live_times(count)
    health, batches = [], []
    batch_id, batch_start = None, None
    while time.time() - t0 < seconds:
        start = time.time()
        status, _ = http("GET", "/api/health")
        assert status == 200
        health.append(1000 * (time.time() - start))
        # paper-fig3 batch runs one after the other, each from POST to completed.
        if batch_id is not None and finished(batch_id):
            batches.append(time.time() - batch_start)
            batch_id = None
        if batch_id is None and len(batches) < batch_repeats:
            batch_start = time.time()
            status, created = http("POST", "/api/runs", {"preset": "paper-fig3"})
            assert status == 201, created
            batch_id = created["id"]
        time.sleep(0.05)
    after, t1, list1 = live_times(count)
    cpu1 = SERVER.cpu_seconds()
    if batch_id is not None:
        wait_until(lambda: finished(batch_id), 600, "paper-fig3 batch run")
        batches.append(time.time() - batch_start)
    paces = [(after[i] - before[i]) / (t1 - t0) for i in ids if i in before and i in after]
    results.update(
        runs=count, measured=len(paces), seconds=t1 - t0,
        within=sum(1 for p in paces if abs(p - 1) <= 0.05),
        pace_median=statistics.median(paces), pace_min=min(paces), pace_max=max(paces),
        list_seconds=max(list0, list1), health_median=statistics.median(health),
        health_p99=percentile(health, 99), health_n=len(health),
        batch=statistics.median(batches), batches=len(batches),
        cpu=(cpu1 - cpu0) / (t1 - t0), load=(load0 + load_average()) / 2)
    for i in ids:
        http("DELETE", f"/api/runs/{i}")
    for i in ids:
        wait_until(lambda: finished(i), 60, f"run {i} cancelled")
    return results


def big_scenario(robots):
    return {"version": 1, "name": f"circle-{robots}",
            "robots": {"initial": {"generator": {"kind": "circle", "followers": robots - 1,
                                                 "radius": 20}}},
            "topology": {"generator": {"kind": "ring", "leader": [1]}},
            "leader": {"q": ["0.1*t", "0", "0"]},
            "formation": {"h": {"generator": {"kind": "circle", "radius": 20,
                                              "angular_velocity": 0.1}}},
            "gains": {"alpha": 4, "beta": 0.5}, "sim": {"t_end": 1000, "dt_out": 0.1}}


def frame_index(message):
    return struct.unpack_from("<q", message, 16)[0]


async def view(ws_url, count, window, connected, out):
    """count viewers on this event loop: each puts the frame indices it got into out[k]."""
    got = [set() for _ in range(count)]
    ready = [asyncio.Event() for _ in range(count)]
    stop = asyncio.Event()

    async def viewer(k):
        async with websockets.connect(ws_url, max_size=None, max_queue=4) as ws:
            while not stop.is_set():
                try:
                    message = await asyncio.wait_for(ws.recv(), 1)
                except asyncio.TimeoutError:
                    continue
                if isinstance(message, bytes):
                    got[k].add(frame_index(message))
                    ready[k].set()

    tasks = [asyncio.create_task(viewer(k)) for k in range(count)]
    await asyncio.wait_for(asyncio.gather(*(r.wait() for r in ready)), 120)
    connected.set()
    await asyncio.get_running_loop().run_in_executor(None, window.wait)
    stop.set()
    await asyncio.gather(*tasks, return_exceptions=True)
    out.extend(sorted(g) for g in got)


def viewer_process(ws_url, count, connected, window, queue):
    out = []
    asyncio.run(view(ws_url, count, window, connected, out))
    usage = resource.getrusage(resource.RUSAGE_SELF)
    queue.put((out, usage.ru_utime + usage.ru_stime))


def viewers_of_big_run(count, seconds, robots, processes):
    status, created = http("POST", "/api/runs", {"scenario": big_scenario(robots), "mode": "live"})
    assert status == 201, created
    run_id = created["id"]
    wait_until(lambda: (http("GET", f"/api/runs/{run_id}")[1].get("live") or {}).get("frames"),
               120, "the big live run's first frame")
    rss_before = SERVER.rss_kib()
    ws_url = f"{SERVER.ws}/api/runs/{run_id}/stream?{VIEW_QUERY}"
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    window = context.Event()
    workers = []
    for p in range(processes):
        share = count // processes + (1 if p < count % processes else 0)
        connected = context.Event()
        worker = context.Process(target=viewer_process,
                                 args=(ws_url, share, connected, window, queue))
        worker.start()
        workers.append((worker, connected))
    for _, connected in workers:
        if not connected.wait(180):
            raise RuntimeError("the viewers did not all get a frame within 180 s")
    load0 = load_average()
    _, run = http("GET", f"/api/runs/{run_id}")
    frames0, t0, wall0 = run["live"]["frames"], run["live"]["t"], time.time()
    rss = [SERVER.rss_kib()]
    while time.time() - wall0 < seconds:
        time.sleep(1)
        rss.append(SERVER.rss_kib())
    _, run = http("GET", f"/api/runs/{run_id}")
    frames1, t1, wall1 = run["live"]["frames"], run["live"]["t"], time.time()
    window.set()
    indices, client_cpu = [], 0.0
    for _ in workers:
        out, cpu = queue.get(timeout=120)
        indices.extend(out)
        client_cpu += cpu
    for worker, _ in workers:
        worker.join(30)
    # Frames the run made in the window: indices frames0 .. frames1 - 1.
    made = frames1 - frames0
    counts = [sum(1 for i in got if frames0 <= i < frames1) for got in indices]
    results = dict(viewers=count, processes=processes, robots=robots, made=made,
                   seconds=wall1 - wall0, pace=(t1 - t0) / (wall1 - wall0),
                   share_min=min(counts) / max(made, 1),
                   share_median=statistics.median(counts) / max(made, 1),
                   rss_before=rss_before, rss_peak=max(rss), rss_after=SERVER.rss_kib(),
                   client_cpu=client_cpu / (wall1 - wall0), load=(load0 + load_average()) / 2)
    results["sizes_big"] = asyncio.run(frame_sizes(run_id))
    http("DELETE", f"/api/runs/{run_id}")
    return results


SIZE_QUERIES = [("json", "encoding=json"),
                ("f32, x,y,theta,e_norm", "encoding=f32"),
                ("f64, x,y,theta,e_norm", "encoding=f64"),
                ("f32, all 14 fields", "encoding=f32&fields=" + ",".join(FIELDS)),
                ("f64, all 14 fields", "encoding=f64&fields=" + ",".join(FIELDS))]


async def frame_size(run_id, query):
    async with websockets.connect(f"{SERVER.ws}/api/runs/{run_id}/stream?fps=20&{query}",
                                  max_size=None) as ws:
        while True:
            message = await asyncio.wait_for(ws.recv(), 60)
            if isinstance(message, bytes) or json.loads(message)["type"] == "frame":
                return len(message)


async def frame_sizes(run_id):
    return {name: await frame_size(run_id, query) for name, query in SIZE_QUERIES}


def small_frame_sizes():
    _, created = http("POST", "/api/runs", {"preset": "paper-fig6", "mode": "live"})
    sizes = asyncio.run(frame_sizes(created["id"]))
    http("DELETE", f"/api/runs/{created['id']}")
    return sizes


def table(rows):
    widths = [max(len(str(row[c])) for row in rows) for c in range(len(rows[0]))]
    for k, row in enumerate(rows):
        print(" | ".join(str(cell).ljust(w) for cell, w in zip(row, widths)).rstrip())
        if k == 0:
            print("-+-".join("-" * w for w in widths))


def summary(live, view, small, args):
    rows = [("target (2 cores, --workers 2)", "measured", "met", "load avg")]
    if live:
        n = live["runs"]
        rows.append((f"{n} live paper-fig6 runs, speed 1, no viewers: each within 5 % "
                     f"over {live['seconds']:.0f} s",
                     f"{live['within']} of {live['measured']} within 5 %; pace median "
                     f"{live['pace_median']:.3f}, min {live['pace_min']:.3f}, max "
                     f"{live['pace_max']:.3f} (runs list read in ≤ {live['list_seconds']:.2f} s); "
                     f"server CPU {live['cpu']:.2f} cores",
                     "yes" if live["within"] == n and live["measured"] == n else "NO",
                     f"{live['load']:.1f}"))
        rows.append(("  /api/health p99 < 50 ms meanwhile",
                     f"p99 {live['health_p99']:.1f} ms, median {live['health_median']:.1f} ms "
                     f"over {live['health_n']} requests",
                     "yes" if live["health_p99"] < 50 else "NO", f"{live['load']:.1f}"))
        ratio = live["batch"] / live["idle_batch"]
        rows.append(("  paper-fig3 batch run meanwhile < 3x its idle time",
                     f"{live['batch']:.3f} s beside (median of {live['batches']}), "
                     f"{live['idle_batch']:.3f} s idle: {ratio:.2f}x",
                     "yes" if ratio < 3 else "NO",
                     f"{live['load']:.1f} ({live['idle_load']:.1f} idle)"))
    if view:
        rows.append((f"{view['viewers']} viewers of a {view['robots']}-robot live run: "
                     f"each ≥ 90 % of the frames",
                     f"the run made {view['made']} frames in {view['seconds']:.0f} s; per viewer "
                     f"min {100 * view['share_min']:.1f} %, median "
                     f"{100 * view['share_median']:.1f} %; clients {view['processes']} "
                     f"process(es), {view['client_cpu']:.2f} cores",
                     "yes" if view["share_min"] >= 0.9 else "NO", f"{view['load']:.1f}"))
        rows.append(("  the run keeps its pace (within 5 %)", f"pace {view['pace']:.3f}",
                     "yes" if abs(view["pace"] - 1) <= 0.05 else "NO", f"{view['load']:.1f}"))
        rows.append(("  server RSS bounded",
                     f"{view['rss_before'] / 1024:.1f} MiB before the viewers, peak "
                     f"{view['rss_peak'] / 1024:.1f}, after {view['rss_after'] / 1024:.1f}",
                     "printed", f"{view['load']:.1f}"))
    if small and view:
        for name, _ in SIZE_QUERIES:
            rows.append((f"frame size, {name}",
                         f"5 robots {small[name]} B, {view['robots']} robots "
                         f"{view['sizes_big'][name]} B", "", ""))
    print()
    print(f"load.py --live-runs {args.live_runs} --seconds {args.seconds:g} --viewers "
          f"{args.viewers} --view-seconds {args.view_seconds:g} --robots {args.robots}; "
          f"{os.cpu_count()} cores; viewers at ?{VIEW_QUERY}")
    table(rows)
    return all(row[2] != "NO" for row in rows[1:])


def main():
    global SERVER
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("guk", help="the guk binary (build/server/guk)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--live-runs", type=int, default=500)
    parser.add_argument("--seconds", type=float, default=30, help="window of the live runs")
    parser.add_argument("--batch-repeats", type=int, default=3)
    parser.add_argument("--viewers", type=int, default=200)
    parser.add_argument("--view-seconds", type=float, default=30, help="window of the viewers")
    parser.add_argument("--robots", type=int, default=1000, help="robots of the watched run")
    parser.add_argument("--viewer-processes", type=int, default=1)
    parser.add_argument("--only", choices=["live", "viewers"], help="one part and the sizes")
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args()
    SERVER = Server(args.guk, args.workers)
    live = view = small = None
    try:
        if args.only != "viewers":
            live = many_live_runs(args.live_runs, args.seconds, args.batch_repeats)
        if args.only != "live":
            view = viewers_of_big_run(args.viewers, args.view_seconds, args.robots,
                                      args.viewer_processes)
            small = small_frame_sizes()
    finally:
        SERVER.stop()
    ok = summary(live, view, small, args)
    if args.json:
        with open(args.json, "w") as out:
            json.dump({"live": live, "viewers": view, "sizes_5": small}, out, indent=1)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
