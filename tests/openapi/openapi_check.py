#!/usr/bin/env python3
"""The OpenAPI contract against the real `guk serve`.

Starts the server on a free port with a fresh database, fetches GET /api/openapi.json and calls
every documented operation (and the error cases it documents): each answer's status must be one
the document lists for that operation, and its body must validate against the schema documented
for that status and content type (python3-jsonschema, Draft 2020-12). An operation without a case
here fails the check, so a route documented later must be exercised too. (That every route of the
server's table is documented is checked by serve_tests' OpenApiTest, which reads the table.)

usage: openapi_check.py GUK_BINARY
"""

import base64
import json
import os
import socket
import sys
import tempfile
import time
import urllib.error
import urllib.request

import jsonschema

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from guk_testing import SMALL, start_server  # noqa: E402




class Client:
    def __init__(self, base):
        self.base = base

    def call(self, method, path, body=None, content_type="application/json"):
        data = None if body is None else (body if isinstance(body, bytes) else json.dumps(body).encode())
        request = urllib.request.Request(self.base + path, data=data, method=method)
        if data is not None:
            request.add_header("Content-Type", content_type)
        try:
            with urllib.request.urlopen(request, timeout=60) as response:
                return response.status, response.headers.get("Content-Type", ""), response.read()
        except urllib.error.HTTPError as error:
            return error.code, error.headers.get("Content-Type", ""), error.read()

    def upgrade_status(self, path):
        host, port = self.base[len("http://"):].split(":")
        with socket.create_connection((host, int(port)), timeout=30) as s:
            key = base64.b64encode(os.urandom(16)).decode()
            s.sendall((f"GET {path} HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
                       f"Connection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
                       f"Sec-WebSocket-Key: {key}\r\n\r\n").encode())
            return int(s.recv(4096).split(b" ")[1])


def wait_finished(client, run_id):
    for _ in range(3000):
        status, _, body = client.call("GET", f"/api/runs/{run_id}")
        if json.loads(body)["status"] not in ("queued", "running", "paused"):
            return
        time.sleep(0.01)
    raise SystemExit(f"run {run_id} did not finish")


def main():
    guk = sys.argv[1]
    failures = []
    with tempfile.TemporaryDirectory() as folder:
        os.makedirs(os.path.join(folder, "web"))
        # Three events per run: the live run's third command is refused (409 too_many_events).
        proc, base = start_server(guk, folder, "--web", os.path.join(folder, "web"),
                                  "--max-events-per-run", "3")
        try:
            client = Client(base)
            status, _, text = client.call("GET", "/api/openapi.json")
            assert status == 200, status
            doc = json.loads(text)
            assert doc["openapi"].startswith("3.1"), doc["openapi"]
            resolver = jsonschema.RefResolver("", doc)

            def deref(node):
                while isinstance(node, dict) and "$ref" in node and len(node) == 1:
                    node = resolver.resolve(node["$ref"])[1]
                return node

            # The data the cases use, made through the API itself.
            _, _, created = client.call("POST", "/api/scenarios", {"scenario": SMALL})
            scenario_id = json.loads(created)["id"]
            _, _, created = client.call("POST", "/api/runs", {"scenario": SMALL})
            batch = json.loads(created)["id"]
            wait_finished(client, batch)
            live_doc = dict(SMALL, sim={"t_end": 500, "dt_out": 0.1})
            _, _, created = client.call("POST", "/api/runs", {"scenario": live_doc, "mode": "live"})
            live = json.loads(created)["id"]
            _, _, created = client.call("POST", "/api/sweeps",
                                        {"scenario": SMALL, "points": [{"alpha": 2}, {"alpha": 3}]})
            sweep = json.loads(created)["id"]

            # (method, documented path, concrete target, body) in an order that works.
            cases = [
                ("get", "/api/health", "/api/health", None),
                ("get", "/api/openapi.json", "/api/openapi.json", None),
                ("get", "/api/metrics", "/api/metrics", None),
                ("get", "/api/presets", "/api/presets", None),
                ("get", "/api/presets/{name}", "/api/presets/paper-fig6", None),
                ("get", "/api/presets/{name}", "/api/presets/paper-fig9", None),
                ("get", "/api/presets/{name}", "/api/presets/nope", None),
                ("post", "/api/scenarios/validate", "/api/scenarios/validate", SMALL),
                ("post", "/api/scenarios/validate", "/api/scenarios/validate", {"version": 1}),
                ("post", "/api/scenarios/validate", "/api/scenarios/validate", b"{\"version\": "),
                ("post", "/api/scenarios/trajectory", "/api/scenarios/trajectory",
                 {"scenario": SMALL, "samples": 11}),
                ("post", "/api/scenarios/trajectory", "/api/scenarios/trajectory",
                 {"preset": "paper-fig6", "samples": 0}),
                ("post", "/api/scenarios", "/api/scenarios", SMALL),
                ("post", "/api/scenarios", "/api/scenarios", {"scenario": {"version": 1}}),
                ("get", "/api/scenarios", "/api/scenarios?limit=5", None),
                ("get", "/api/scenarios/{id}", f"/api/scenarios/{scenario_id}", None),
                ("get", "/api/scenarios/{id}", "/api/scenarios/999999", None),
                ("post", "/api/runs", "/api/runs", {"scenario_id": scenario_id}),
                ("post", "/api/runs", "/api/runs", {"scenario_id": 999999}),
                ("post", "/api/runs", "/api/runs", {"mode": "sideways", "scenario": SMALL}),
                ("get", "/api/runs", "/api/runs?limit=2&offset=0", None),
                ("get", "/api/runs/{id}", f"/api/runs/{batch}", None),
                ("get", "/api/runs/{id}", f"/api/runs/{live}", None),
                ("get", "/api/runs/{id}", f"/api/runs/{batch}?expanded=true", None),
                ("get", "/api/runs/{id}", f"/api/runs/{batch}?expanded=maybe", None),
                ("get", "/api/runs/{id}", "/api/runs/999999", None),
                ("get", "/api/runs/{id}/samples", f"/api/runs/{batch}/samples?format=json&stride=5", None),
                ("get", "/api/runs/{id}/samples", f"/api/runs/{batch}/samples?format=csv", None),
                ("get", "/api/runs/{id}/samples", f"/api/runs/{batch}/samples?format=xml", None),
                ("get", "/api/runs/{id}/events", f"/api/runs/{live}/events", None),
                ("get", "/api/runs/{id}/events", "/api/runs/999999/events", None),
                ("get", "/api/runs/{id}/stream", f"/api/runs/{live}/stream", None),
                ("get", "/api/runs/{id}/export.mcap", f"/api/runs/{batch}/export.mcap", None),
                ("get", "/api/runs/{id}/export.mcap", "/api/runs/999999/export.mcap", None),
                ("post", "/api/runs/{id}/control", f"/api/runs/{live}/control", {"cmd": "speed", "value": 2}),
                ("post", "/api/runs/{id}/control", f"/api/runs/{live}/control", {"cmd": "fly"}),
                ("post", "/api/runs/{id}/control", f"/api/runs/{live}/control", {"cmd": "step"}),
                ("post", "/api/runs/{id}/control", f"/api/runs/{live}/control", {"cmd": "pause"}),
                ("post", "/api/runs/{id}/control", f"/api/runs/{live}/control", {"cmd": "resume"}),
                ("post", "/api/runs/{id}/control", f"/api/runs/{live}/control", {"cmd": "stop"}),
                ("post", "/api/runs/{id}/control", f"/api/runs/{batch}/control", {"cmd": "pause"}),
                ("get", "/api/sweeps", "/api/sweeps", None),
                ("post", "/api/sweeps", "/api/sweeps", {"scenario": SMALL, "points": [{"kappa": 1}]}),
                ("get", "/api/sweeps/{id}", f"/api/sweeps/{sweep}", None),
                ("get", "/api/sweeps/{id}", "/api/sweeps/999999", None),
                ("get", "/api/sweeps/{id}/summary", f"/api/sweeps/{sweep}/summary", None),
                ("get", "/api/sweeps/{id}/summary", f"/api/sweeps/{sweep}/summary?format=csv", None),
                ("get", "/api/sweeps/{id}/summary", f"/api/sweeps/{sweep}/summary?format=xml", None),
                ("get", "/api/sweeps/{id}/summary", "/api/sweeps/999999/summary", None),
                ("post", "/api/sweeps/{id}/cancel", f"/api/sweeps/{sweep}/cancel", {}),
                ("post", "/api/sweeps/{id}/cancel", "/api/sweeps/999999/cancel", {}),
                ("post", "/api/sweeps", "/api/sweeps", {"scenario": SMALL, "points": [{"beta": 2}]}),
                ("delete", "/api/runs/{id}", "/api/runs/999999", None),
                ("delete", "/api/runs/{id}", f"/api/runs/{batch}", None),
            ]
            covered = set()
            for method, template, target, body in cases:
                operation = doc["paths"].get(template, {}).get(method)
                where = f"{method.upper()} {target}"
                if operation is None:
                    failures.append(f"{where}: {method.upper()} {template} is not documented")
                    continue
                covered.add((method, template))
                status, content_type, raw = client.call(method.upper(), target, body)
                responses = operation["responses"]
                if str(status) not in responses:
                    failures.append(f"{where}: status {status} is not documented "
                                    f"(documented: {', '.join(responses)}): {raw[:200]!r}")
                    continue
                response = deref(responses[str(status)])
                media = content_type.split(";")[0].strip()
                content = response.get("content")
                if not content:
                    continue
                if media not in content:
                    failures.append(f"{where}: {status} came as {media}, documented {list(content)}")
                    continue
                # A binary body is checked as the string of its bytes (Latin-1: one character each).
                instance = (json.loads(raw) if media == "application/json" else
                            raw.decode("latin-1") if media == "application/octet-stream" else
                            raw.decode())
                schema = dict(content[media]["schema"])
                try:
                    jsonschema.Draft202012Validator(schema, resolver=resolver).validate(instance)
                except jsonschema.ValidationError as error:
                    failures.append(f"{where}: {status} does not match its schema at "
                                    f"{'/'.join(map(str, error.absolute_path))}: {error.message}")
            # The WebSocket upgrade itself is documented as 101.
            if client.upgrade_status(f"/api/runs/{live}/stream") != 101 and \
                    "101" in doc["paths"]["/api/runs/{id}/stream"]["get"]["responses"]:
                failures.append("the WebSocket upgrade did not answer 101")
            for template, item in doc["paths"].items():
                for method in item:
                    if method in ("get", "post", "put", "delete", "patch") and \
                            (method, template) not in covered:
                        failures.append(f"{method.upper()} {template}: documented but not checked")
            print(f"{len(cases)} calls over {len(covered)} documented operations")
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
