"""What the Python tests share: a small scenario and a real `guk serve` on a free port.

The tests put this folder on sys.path: sys.path.insert(0, <tests>/support).
"""

import os
import re
import subprocess

# Two robots (the leader and one follower) for two seconds: small enough for every test to run it.
SMALL = {
    "version": 1, "name": "small",
    "robots": {"initial": [{"x": 0, "y": 0}, {"x": 1, "y": 1, "vx": 0.5}]},
    "topology": {"leader": [{"to": 1, "weight": 1}]},
    "leader": {"q": ["0.2*t", "0", "0"]},
    "formation": {"h": [["2*cos(t)", "2*sin(t)", "t"]]},
    "gains": {"alpha": 2, "beta": 1},
    "sim": {"t_end": 2, "dt_out": 0.1},
}


def start_server(binary, folder, *args):
    """Starts `guk serve` on port 0 with a fresh database in folder; returns (process, base URL).

    The caller's GUK_* variables are dropped, so a token or limit set in the shell cannot change
    what the test sees; pass flags in args instead.
    """
    env = {k: v for k, v in os.environ.items() if not k.startswith("GUK_")}
    proc = subprocess.Popen([binary, "serve", "--port", "0", "--db", os.path.join(folder, "guk.db"),
                             *args], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                            env=env)
    for line in proc.stdout:
        match = re.search(r"listening on (http://[^/]+)/", line)
        if match:
            return proc, match.group(1)
    raise RuntimeError("guk serve did not start")
