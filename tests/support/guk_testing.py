"""What the Python tests share: a small scenario and a real `guk serve` on a free port.

The tests put this folder on sys.path: sys.path.insert(0, <tests>/support).
"""

import json
import os
import re
import subprocess

# The two-robot scenario the tests share (tests/support/small_scenario.json, which the C++ tests
# read too).
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "small_scenario.json")) as f:
    SMALL = json.load(f)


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
