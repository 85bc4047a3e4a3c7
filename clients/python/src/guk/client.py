"""The REST side of `guk serve`: scenarios, runs, samples and studies."""

from __future__ import annotations

import io
import json
import os
import time
import urllib.error
import urllib.parse
import urllib.request
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np
import pandas as pd

from .errors import GukError
from .frames import SAMPLE_COLUMNS, fields_query
from .live import AsyncLiveRun, LiveRun

#: A run or a study: its id, or the dict the server answered with (its ``id`` is taken).
Ref = Union[int, Mapping[str, Any]]
Json = Any

#: The run states after which nothing changes.
FINISHED = frozenset({"completed", "failed", "breached", "cancelled", "interrupted"})

_SAMPLE_DTYPES: Dict[str, Any] = {name: np.float64 for name in SAMPLE_COLUMNS}
_SAMPLE_DTYPES.update(robot=np.int32, region_active=np.uint8)


def _id(ref: Ref) -> int:
    return int(ref["id"]) if isinstance(ref, Mapping) else int(ref)


class Client:
    """A client of one `guk serve`.

    Args:
        url: the server's base URL.
        token: the server's access token (``guk serve --token``); None reads ``GUK_TOKEN`` from
            the environment, ``""`` sends none.
        timeout: seconds for one HTTP request and for opening a WebSocket.

    Every method that talks to the server raises :class:`guk.GukError` for an error answer.
    Runs and studies are named by their id (an int) or by the dict the server gave for them.
    """

    def __init__(self, url: str = "http://127.0.0.1:8080", token: Optional[str] = None,
                 timeout: float = 60.0) -> None:
        self.url = url.rstrip("/")
        self.token = os.environ.get("GUK_TOKEN", "") if token is None else token
        self.timeout = timeout

    def __repr__(self) -> str:
        return f"guk.Client({self.url!r}, token={'set' if self.token else 'none'})"

    # --- HTTP ------------------------------------------------------------------------------
    def request(self, method: str, path: str, body: Json = None, raw: bool = False) -> Json:
        """One request: ``body`` is sent as JSON; the answer is parsed JSON, or bytes with raw."""
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(self.url + path, data=data, method=method)
        if data is not None:
            request.add_header("Content-Type", "application/json")
        if self.token:
            request.add_header("Authorization", "Bearer " + self.token)
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                payload = response.read()
        except urllib.error.HTTPError as error:
            raise GukError.from_body(error.code, error.read()) from None
        return payload if raw else json.loads(payload or b"null")

    def health(self) -> Dict[str, Any]:
        """``GET /api/health``: status, version, workers, running and queued runs."""
        return self.request("GET", "/api/health")

    def presets(self) -> List[Dict[str, str]]:
        """The server's presets: ``[{"name", "title", "kind"}]`` (kind scenario or sweep)."""
        return self.request("GET", "/api/presets")

    def preset(self, name: str) -> Dict[str, Any]:
        """A preset's document (a scenario or a sweep)."""
        return self.request("GET", "/api/presets/" + urllib.parse.quote(name, safe=""))

    # --- scenarios -------------------------------------------------------------------------
    def validate(self, scenario: Mapping[str, Any]) -> Dict[str, Any]:
        """The diagnostics of ``guk validate``: valid, errors[].path, eigenvalues, theorem1, …"""
        return self.request("POST", "/api/scenarios/validate", dict(scenario))

    def store_scenario(self, scenario: Mapping[str, Any], name: Optional[str] = None) -> int:
        """Stores a valid scenario and returns its id (for ``run(scenario_id=…)``)."""
        body: Dict[str, Any] = {"scenario": dict(scenario)}
        if name is not None:
            body["name"] = name
        return int(self.request("POST", "/api/scenarios", body)["id"])

    # --- runs ------------------------------------------------------------------------------
    def run(self, scenario: Union[Mapping[str, Any], str, None] = None, *,
            scenario_id: Optional[int] = None, replay_of: Optional[Ref] = None,
            mode: str = "batch", speed: Optional[float] = None) -> int:
        """Starts a run and returns its id.

        Args:
            scenario: a scenario dict, or a preset name such as ``"paper-fig6"``.
            scenario_id: a stored scenario instead.
            replay_of: a stored run to run again with its events (the same samples).
            mode: ``"batch"`` (as fast as it computes) or ``"live"`` (paced, steerable).
            speed: a live run's pace, × real time.
        """
        body: Dict[str, Any] = {"mode": mode}
        if scenario is not None:
            body["scenario"] = scenario if isinstance(scenario, str) else dict(scenario)
        elif scenario_id is not None:
            body["scenario_id"] = int(scenario_id)
        elif replay_of is not None:
            body["replay_of"] = _id(replay_of)
        else:
            raise ValueError("give a scenario (a dict or a preset name), a scenario_id or replay_of")
        if speed is not None:
            body["speed"] = speed
        return int(self.request("POST", "/api/runs", body)["id"])

    def get_run(self, run: Ref) -> Dict[str, Any]:
        """The run: status, mode, scenario, summary, error and, while active, ``live``."""
        return self.request("GET", f"/api/runs/{_id(run)}")

    def runs(self, limit: int = 50, offset: int = 0) -> pd.DataFrame:
        """A page of runs, newest first, one row per run (id, name, status, mode, created_at, …)."""
        page = self.request("GET", f"/api/runs?limit={int(limit)}&offset={int(offset)}")
        return pd.DataFrame(page["runs"])

    def wait(self, run: Ref, progress: Optional[Callable[[Dict[str, Any]], None]] = None,
             interval: float = 0.1, timeout: Optional[float] = None) -> Dict[str, Any]:
        """Polls the run until it has finished and returns it; ``progress(run)`` after each poll.

        Raises:
            TimeoutError: the run has not finished within ``timeout`` seconds.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            state = self.get_run(run)
            if progress is not None:
                progress(state)
            if state["status"] in FINISHED:
                return state
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f"run {_id(run)} is still {state['status']} after {timeout} s")
            time.sleep(interval)

    def samples(self, run: Ref, start: Optional[float] = None, stop: Optional[float] = None,
                stride: Optional[int] = None) -> pd.DataFrame:
        """The run's samples: one row per (frame, robot), the columns of ``samples.csv``.

        ``start``/``stop`` bound the simulated time, ``stride`` takes every stride-th frame.
        ``robot`` is int32 (0 is the leader), ``region_active`` uint8, the rest float64 — the
        CSV's doubles exactly. ``.to_numpy()`` or ``df["x"].to_numpy()`` give numpy arrays.
        """
        query: Dict[str, Any] = {"format": "csv"}
        for key, value in (("from", start), ("to", stop), ("stride", stride)):
            if value is not None:
                query[key] = value
        text = self.request("GET", f"/api/runs/{_id(run)}/samples?" +
                            urllib.parse.urlencode(query), raw=True)
        frame = pd.read_csv(io.BytesIO(text), dtype=_SAMPLE_DTYPES, float_precision="round_trip")
        if tuple(frame.columns) != SAMPLE_COLUMNS:
            raise GukError(0, "unexpected_columns", "samples with columns " + ",".join(frame.columns))
        return frame

    def events(self, run: Ref) -> List[Dict[str, Any]]:
        """The commands applied to the run, by t: ``[{"t", "cmd", "params"}]``."""
        return self.request("GET", f"/api/runs/{_id(run)}/events")

    def control(self, run: Ref, cmd: str, **params: Any) -> Dict[str, Any]:
        """Sends a command over REST: ``control(run, "set", alpha=3)``, ``control(run, "stop")``."""
        return self.request("POST", f"/api/runs/{_id(run)}/control", {"cmd": cmd, **params})

    def delete_run(self, run: Ref) -> Dict[str, Any]:
        """Cancels an active run or deletes a finished one with its samples and events."""
        return self.request("DELETE", f"/api/runs/{_id(run)}")

    # --- live streams ----------------------------------------------------------------------
    def _stream_url(self, run: Ref, fps: int, encoding: str,
                    fields: Optional[Sequence[str]]) -> str:
        if encoding not in ("json", "f32", "f64"):
            raise ValueError(f"encoding must be json, f32 or f64, got {encoding!r}")
        query: Dict[str, Any] = {"fps": int(fps)}
        if encoding != "json":
            query["encoding"] = encoding
            names = fields_query(fields)
            if names is not None:
                query["fields"] = names
        base = urllib.parse.urlsplit(self.url)
        scheme = "wss" if base.scheme == "https" else "ws"
        return (f"{scheme}://{base.netloc}{base.path}/api/runs/{_id(run)}/stream?" +
                urllib.parse.urlencode(query))

    def _headers(self) -> Dict[str, str]:
        return {"Authorization": "Bearer " + self.token} if self.token else {}

    def live(self, run: Ref, fps: int = 30, encoding: str = "json",
             fields: Optional[Sequence[str]] = None) -> LiveRun:
        """The run's WebSocket as an iterator (``with guk.live(run) as live: for m in live``).

        Args:
            fps: at most this many frames a second (1…120); a slow reader gets the newest.
            encoding: ``"json"`` frames as dicts, or ``"f32"``/``"f64"`` binary frames decoded
                into numpy arrays per field (see :func:`guk.decode_frame`).
            fields: the per-robot fields of a binary stream (default x, y, theta, e_norm).
        """
        return LiveRun(self._stream_url(run, fps, encoding, fields), self._headers(), self.timeout)

    def live_async(self, run: Ref, fps: int = 30, encoding: str = "json",
                   fields: Optional[Sequence[str]] = None) -> AsyncLiveRun:
        """The run's WebSocket for asyncio (``async with guk.live_async(run) as live``);
        the arguments are those of :meth:`live`."""
        return AsyncLiveRun(self._stream_url(run, fps, encoding, fields), self._headers(),
                            self.timeout)

    # --- studies ---------------------------------------------------------------------------
    def study(self, study: Optional[Mapping[str, Any]] = None, **keys: Any) -> int:
        """Starts a study (``POST /api/sweeps``) and returns its id.

        The study is the server's sweep document, passed through as written: a dict, or its keys
        as arguments. ``scenario`` (a dict or a preset name) or ``scenario_id``, then one of
        ``points`` (a list of parameter dicts), ``grid`` (``{PARAMETER: [values]}``), ``random``
        (``{"count", "seed", PARAMETER: {"uniform": [a, b]} | {"normal": [μ, σ]}}``) or whatever
        else the server takes (JSON-pointer parameters, ``optimize``), and ``executor``,
        ``name``. A refused study raises GukError with the path into it (``/grid/alpha/2``).

        Example::

            guk.study(scenario="paper-fig6", grid={"alpha": [2, 4, 8], "beta": [0.5, 1]})
        """
        body = dict(study or {})
        body.update(keys)
        return int(self.request("POST", "/api/sweeps", body)["id"])

    def get_study(self, study: Ref) -> Dict[str, Any]:
        """The study: its scenario, points and each point's run with its status and summary."""
        return self.request("GET", f"/api/sweeps/{_id(study)}")

    def study_progress(self, study: Ref) -> Dict[str, Any]:
        """``{"points", "finished", "counts": {status: n}}`` from the study's summary."""
        summary = self.request("GET", f"/api/sweeps/{_id(study)}/summary")
        return {key: summary[key] for key in ("points", "finished", "counts")}

    def wait_study(self, study: Ref, progress: Optional[Callable[[Dict[str, Any]], None]] = None,
                   interval: float = 0.2, timeout: Optional[float] = None) -> pd.DataFrame:
        """Waits until every point has finished and returns :meth:`study_table`.

        ``progress({"points", "finished", "counts"})`` is called after each poll, e.g.
        ``progress=lambda p: print(p["finished"], "/", p["points"])``.

        Raises:
            TimeoutError: points are still running after ``timeout`` seconds.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            state = self.study_progress(study)
            if progress is not None:
                progress(state)
            if state["finished"] >= state["points"]:
                return self.study_table(study)
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f"study {_id(study)}: {state['finished']} of {state['points']} "
                                   f"points finished after {timeout} s")
            time.sleep(interval)

    def study_table(self, study: Ref) -> pd.DataFrame:
        """The study's summary table, one row per point (``GET /api/sweeps/ID/summary``).

        Columns: ``point``, one column per parameter as the study writes it (a list value,
        such as a drawn ``initial.position``, stays a list), ``run``, ``status``, then the
        figures (``final_e_norm_total``, ``max_e_norm_total``, ``settling_time``, …; NaN where a
        point has none). Indexed by ``point``.
        """
        summary = self.request("GET", f"/api/sweeps/{_id(study)}/summary")
        parameters = list(summary["parameters"])
        rows = []
        for row in summary["rows"]:
            flat = {key: value for key, value in row.items() if key != "params"}
            params = row.get("params") or {}
            flat.update({name: params.get(name) for name in parameters})
            rows.append(flat)
        columns = ["point", *parameters] + [c for c in summary["columns"]
                                            if c not in parameters and c != "point"]
        table = pd.DataFrame(rows, columns=columns)
        for column in columns[1 + len(parameters):]:
            if column not in ("run", "status") and table[column].dtype == object:
                converted = pd.to_numeric(table[column], errors="coerce")
                if converted.notna().sum() == table[column].notna().sum():
                    table[column] = converted
        return table.set_index("point")

    def cancel_study(self, study: Ref) -> Dict[str, Any]:
        """Cancels the points that have not finished."""
        return self.request("POST", f"/api/sweeps/{_id(study)}/cancel", {})
