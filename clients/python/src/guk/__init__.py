"""guk: the Python client of `guk serve`, formation control of wheeled mobile robots.

    import guk
    server = guk.Client("http://127.0.0.1:8080")        # token= or GUK_TOKEN
    run = server.run("paper-fig3")                        # a batch run of a preset
    server.wait(run, progress=lambda r: print(r["status"]))
    samples = server.samples(run)                         # pandas DataFrame, samples.csv's columns
    print(samples[samples.robot == 1].e_norm.iloc[-1])

    study = server.study(scenario="paper-fig6", random={"count": 20, "seed": 1,
                         "initial.position": {"uniform": [-1, 1]}})
    table = server.wait_study(study, progress=print)      # DataFrame, one row per point

    with server.live(server.run("paper-fig6", mode="live")) as live:   # or async with live_async
        for message in live:                              # hello, frame …, status, end
            if message["type"] == "frame" and message["t"] > 5:
                live.send({"cmd": "stop"})
                break

Errors of the server are raised as GukError(status, code, message, path).
"""

from .client import FINISHED, Client
from .errors import GukError
from .frames import DEFAULT_FIELDS, FRAME_FIELDS, SAMPLE_COLUMNS, decode_frame
from .live import AsyncLiveRun, LiveRun

__all__ = [
    "AsyncLiveRun", "Client", "DEFAULT_FIELDS", "FINISHED", "FRAME_FIELDS", "GukError",
    "LiveRun", "SAMPLE_COLUMNS", "decode_frame",
]
__version__ = "0.1.0"
