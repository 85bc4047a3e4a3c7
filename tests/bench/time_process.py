#!/usr/bin/env python3
"""Times a whole process (issue 11 item 11: `guk run paper-fig3` as a whole process).

Runs the command N times and prints the median wall time and the median CPU time (user + sys of
the child, from wait4's rusage), with the load average before and after: on a shared machine the
CPU time is the figure to compare, the wall time only says how busy the machine was.

  python3 tests/bench/time_process.py [-n 11] -- build/server/guk run paper-fig3 --out /tmp/fig3
"""

import argparse
import os
import statistics
import subprocess
import sys
import time


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=11, help="runs (default 11)")
    parser.add_argument("command", nargs=argparse.REMAINDER)
    args = parser.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("no command given")
    load_before = os.getloadavg()
    walls, cpus = [], []
    for _ in range(args.n):
        start = time.perf_counter()
        child = subprocess.Popen(command, stdout=subprocess.DEVNULL)
        _, status, usage = os.wait4(child.pid, 0)
        walls.append(time.perf_counter() - start)
        if os.waitstatus_to_exitcode(status) not in (0, 1):  # 1: a breached run is still a run
            print(f"command failed with status {status}", file=sys.stderr)
            return 2
        cpus.append(usage.ru_utime + usage.ru_stime)
    load_after = os.getloadavg()
    print(f"runs {args.n}: median wall {statistics.median(walls) * 1e3:.1f} ms, "
          f"median cpu (user+sys) {statistics.median(cpus) * 1e3:.1f} ms, "
          f"min cpu {min(cpus) * 1e3:.1f} ms, "
          f"load average {load_before[0]:.2f} -> {load_after[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
