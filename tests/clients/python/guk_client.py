"""A Python client of `guk serve` for scripts and notebooks: the standard library plus numpy.

    from guk_client import GukClient
    guk = GukClient("http://127.0.0.1:8080", token=None)
    run = guk.run(preset="paper-fig3")                      # a batch run
    guk.wait(run, progress=lambda r: print(r["status"], r.get("live", {}).get("t")))
    samples = guk.samples(run)                              # numpy structured array, CSV columns
    print(samples["e_norm"][samples["robot"] == 1][-1])

Live runs are steered over the WebSocket (a minimal RFC 6455 client below):

    with guk.stream(guk.run(preset="paper-fig6", mode="live")) as live:
        hello = live.receive()                              # {"type": "hello", …}
        live.send({"cmd": "set", "alpha": 3})
        for message in live:                                # frames, status, then end
            if message["type"] == "frame" and message["t"] > 5:
                live.send({"cmd": "stop"})

Errors of the server become GukError with its status, code, message and JSON pointer path.
"""

import base64
import hashlib
import io
import json
import os
import socket
import struct
import time
import urllib.error
import urllib.parse
import urllib.request

import numpy as np

# The CSV of `guk run` and GET /api/runs/ID/samples?format=csv (DESIGN §5), with numpy types.
SAMPLE_DTYPE = np.dtype([
    ("t", "f8"), ("robot", "i4"), ("x", "f8"), ("y", "f8"), ("theta", "f8"), ("vx", "f8"),
    ("vy", "f8"), ("omega", "f8"), ("ex", "f8"), ("ey", "f8"), ("etheta", "f8"), ("e_norm", "f8"),
    ("uce_r", "f8"), ("uce_l", "f8"), ("uci_r", "f8"), ("uci_l", "f8"), ("region_active", "u1"),
])

FINISHED = {"completed", "failed", "breached", "cancelled", "interrupted"}
GAINS = ("alpha", "beta", "gamma1", "gamma2")


class GukError(Exception):
    """An error answer: {"error": {code, message, path}} and its HTTP status."""

    def __init__(self, status, code, message, path=""):
        super().__init__(f"{status} {code}: {message}" + (f" (at {path})" if path else ""))
        self.status, self.code, self.message, self.path = status, code, message, path


def _id(run):
    return run["id"] if isinstance(run, dict) else int(run)


class GukClient:
    def __init__(self, base_url="http://127.0.0.1:8080", token=None, timeout=60):
        self.base_url = base_url.rstrip("/")
        self.token = token if token is not None else os.environ.get("GUK_TOKEN") or None
        self.timeout = timeout

    # --- HTTP ---------------------------------------------------------------------------------
    def request(self, method, path, body=None, raw=False):
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(self.base_url + path, data=data, method=method)
        if data is not None:
            request.add_header("Content-Type", "application/json")
        if self.token:
            request.add_header("Authorization", "Bearer " + self.token)
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                payload = response.read()
        except urllib.error.HTTPError as error:
            payload = error.read()
            try:
                e = json.loads(payload)["error"]
                raise GukError(error.code, e.get("code", "error"), e.get("message", ""),
                               e.get("path", "")) from None
            except (ValueError, KeyError, TypeError):
                raise GukError(error.code, "http_error", payload[:300].decode(errors="replace")) from None
        return payload if raw else json.loads(payload or b"null")

    def health(self):
        return self.request("GET", "/api/health")

    def presets(self):
        return self.request("GET", "/api/presets")

    def preset(self, name):
        return self.request("GET", "/api/presets/" + urllib.parse.quote(name))

    def validate(self, scenario):
        """The diagnostics of `guk validate` (valid, errors[].path, eigenvalues, theorem1, …)."""
        return self.request("POST", "/api/scenarios/validate", scenario)

    def create_scenario(self, scenario, name=None):
        body = {"scenario": scenario} if name is None else {"scenario": scenario, "name": name}
        return self.request("POST", "/api/scenarios", body)["id"]

    # --- runs ---------------------------------------------------------------------------------
    def run(self, scenario=None, *, preset=None, scenario_id=None, mode="batch", speed=None):
        """Starts a run and returns its id; give a scenario dict, a preset name or a stored id."""
        body = {"mode": mode}
        if scenario is not None:
            body["scenario"] = scenario
        elif preset is not None:
            body["preset"] = preset
        elif scenario_id is not None:
            body["scenario_id"] = scenario_id
        else:
            raise ValueError("give a scenario, a preset or a scenario_id")
        if speed is not None:
            body["speed"] = speed
        return self.request("POST", "/api/runs", body)["id"]

    def get_run(self, run):
        return self.request("GET", f"/api/runs/{_id(run)}")

    def runs(self, limit=50, offset=0):
        return self.request("GET", f"/api/runs?limit={limit}&offset={offset}")

    def wait(self, run, progress=None, interval=0.1, timeout=None):
        """Polls until the run has finished; progress(run) is called after each poll."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            state = self.get_run(run)
            if progress is not None:
                progress(state)
            if state["status"] in FINISHED:
                return state
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f"run {_id(run)} is still {state['status']}")
            time.sleep(interval)

    def samples(self, run, start=None, stop=None, stride=None):
        """One row per (frame, robot) as a numpy structured array of SAMPLE_DTYPE."""
        query = {"format": "csv"}
        for key, value in (("from", start), ("to", stop), ("stride", stride)):
            if value is not None:
                query[key] = value
        text = self.request("GET", f"/api/runs/{_id(run)}/samples?" +
                            urllib.parse.urlencode(query), raw=True).decode()
        header, _, body = text.partition("\n")
        if header.split(",") != list(SAMPLE_DTYPE.names):
            raise GukError(0, "unexpected_csv", "unexpected columns: " + header)
        if not body.strip():
            return np.zeros(0, dtype=SAMPLE_DTYPE)
        return np.loadtxt(io.StringIO(body), delimiter=",", dtype=SAMPLE_DTYPE, ndmin=1)

    def events(self, run):
        return self.request("GET", f"/api/runs/{_id(run)}/events")

    def control(self, run, cmd, **params):
        return self.request("POST", f"/api/runs/{_id(run)}/control", {"cmd": cmd, **params})

    def delete_run(self, run):
        return self.request("DELETE", f"/api/runs/{_id(run)}")

    def stream(self, run, fps=30):
        """The run's WebSocket: receive() messages as dicts, send() commands."""
        url = urllib.parse.urlsplit(self.base_url)
        target = f"/api/runs/{_id(run)}/stream?fps={fps}"
        if self.token:
            target += "&token=" + urllib.parse.quote(self.token)
        return WebSocket(url.hostname, url.port or 80, target, self.timeout)

    # --- sweeps -------------------------------------------------------------------------------
    def sweep(self, points=None, scenario=None, *, preset=None, scenario_id=None):
        """Starts one batch run per gain point; returns the sweep id. A sweep preset
        (preset="paper-fig9") brings its own scenario and points."""
        body = {} if points is None else {"points": points}
        if scenario is not None:
            body["scenario"] = scenario
        elif scenario_id is not None:
            body["scenario_id"] = scenario_id
        elif preset is not None:
            body["preset"] = preset
        return self.request("POST", "/api/sweeps", body)["id"]

    def sweep_summary(self, sweep, wait=True, progress=None, interval=0.1):
        """One row per point: run id, status, the gains (NaN where the point keeps the
        scenario's), the final total error Σ‖eᵢ‖, the peak total error, the settling time."""
        while True:
            detail = self.request("GET", f"/api/sweeps/{sweep}")
            done = all(r["status"] in FINISHED for r in detail["runs"])
            if progress is not None:
                progress(detail)
            if done or not wait:
                break
            time.sleep(interval)
        dtype = np.dtype([("run", "i8"), ("status", "U12")] + [(g, "f8") for g in GAINS] +
                         [("final_e_norm_total", "f8"), ("max_e_norm_total", "f8"),
                          ("settling_time", "f8")])
        rows = []
        for run in detail["runs"]:
            gains = run.get("gains") or {}
            summary = run.get("summary") or {}
            final = summary.get("final_e_norm")
            rows.append((run["id"], run["status"], *[gains.get(g, np.nan) for g in GAINS],
                         float(np.sum(final)) if final else np.nan,
                         _number(summary.get("max_e_norm_total")),
                         _number(summary.get("settling_time"))))
        return np.array(rows, dtype=dtype)


def _number(value):
    return np.nan if value is None else float(value)


class WebSocket:
    """A minimal RFC 6455 client: the opening handshake, masked client frames, fragmented
    messages, ping/pong and the closing handshake. Enough for guk's JSON messages."""

    GUID = b"258EAFA5-E914-47DA-95CA-C5AB0DC85B11"

    def __init__(self, host, port, target, timeout=60):
        self.sock = socket.create_connection((host, port), timeout=timeout)
        self.buffer = b""
        self.closed = False
        self.close_sent = False
        try:
            self._handshake(host, port, target)
        except BaseException:
            self.sock.close()
            raise

    def _handshake(self, host, port, target):
        key = base64.b64encode(os.urandom(16))
        self.sock.sendall(b"GET " + target.encode() + b" HTTP/1.1\r\nHost: " +
                          f"{host}:{port}".encode() + b"\r\nUpgrade: websocket\r\n"
                          b"Connection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
                          b"Sec-WebSocket-Key: " + key + b"\r\n\r\n")
        while b"\r\n\r\n" not in self.buffer:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise GukError(0, "websocket", "the server closed during the handshake")
            self.buffer += chunk
        head, self.buffer = self.buffer.split(b"\r\n\r\n", 1)
        status_line, *fields = head.decode(errors="replace").split("\r\n")
        status = int(status_line.split(" ")[1])
        if status != 101:
            body = self.buffer.decode(errors="replace")
            try:
                e = json.loads(body)["error"]
                raise GukError(status, e["code"], e["message"], e.get("path", ""))
            except (ValueError, KeyError):
                raise GukError(status, "websocket", status_line + " " + body[:200]) from None
        headers = {k.strip().lower(): v.strip() for k, _, v in (f.partition(":") for f in fields)}
        expected = base64.b64encode(hashlib.sha1(key + self.GUID).digest()).decode()
        if headers.get("sec-websocket-accept") != expected:
            raise GukError(status, "websocket", "wrong Sec-WebSocket-Accept")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __iter__(self):
        while True:
            message = self.receive()
            if message is None:
                return
            yield message

    def _read(self, n):
        while len(self.buffer) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise EOFError("the connection closed")
            self.buffer += chunk
        data, self.buffer = self.buffer[:n], self.buffer[n:]
        return data

    def _send_frame(self, opcode, payload):
        header = bytes([0x80 | opcode])
        n = len(payload)
        if n < 126:
            header += bytes([0x80 | n])
        elif n < 1 << 16:
            header += bytes([0x80 | 126]) + struct.pack("!H", n)
        else:
            header += bytes([0x80 | 127]) + struct.pack("!Q", n)
        mask = os.urandom(4)  # a client masks every frame (RFC 6455 §5.3)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.sock.sendall(header + mask + masked)

    def send(self, message):
        """Sends a command: a dict (as JSON) or a text."""
        text = message if isinstance(message, str) else json.dumps(message)
        self._send_frame(0x1, text.encode())

    def receive_raw(self):
        """The next data message as (opcode, bytes), or None once the server has closed."""
        parts, opcode = [], None
        while not self.closed:
            try:
                first, second = self._read(2)
            except EOFError:
                self.closed = True
                return None
            fin, frame_opcode = first & 0x80, first & 0x0F
            n = second & 0x7F
            if n == 126:
                n = struct.unpack("!H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack("!Q", self._read(8))[0]
            mask = self._read(4) if second & 0x80 else None
            payload = self._read(n)
            if mask:
                payload = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
            if frame_opcode == 0x8:  # close: answer it (unless we began), then report the end
                if not self.closed and not self.close_sent:
                    try:
                        self._send_frame(0x8, payload[:2])
                    except OSError:
                        pass
                self.closed = True
                self.close_code = struct.unpack("!H", payload[:2])[0] if len(payload) >= 2 else None
                return None
            if frame_opcode == 0x9:
                self._send_frame(0xA, payload)
                continue
            if frame_opcode == 0xA:
                continue
            if frame_opcode != 0x0:
                opcode = frame_opcode
            parts.append(payload)
            if fin:
                return opcode, b"".join(parts)
        return None

    def receive(self):
        """The next message: a dict for JSON text, bytes for a binary frame, None at the end."""
        message = self.receive_raw()
        if message is None:
            return None
        opcode, payload = message
        return json.loads(payload) if opcode == 0x1 else payload

    def close(self, wait=5.0):
        """The closing handshake (RFC 6455 §7): a close frame, then what the server still sends
        until its close frame, at most `wait` seconds. Closing the socket with frames unread would
        reset the connection, and the server could then lose a command sent just before."""
        if not self.closed:
            try:
                self._send_frame(0x8, struct.pack("!H", 1000))
                self.close_sent = True
                self.sock.settimeout(wait)
                while self.receive_raw() is not None:
                    pass
            except (OSError, EOFError):
                pass
            self.closed = True
        self.sock.close()
