#!/usr/bin/env python3
"""The OpenAPI contract against the real `guk serve`.

Starts the server on a free port with a fresh database, fetches GET /api/openapi.json and calls
every documented operation (and the error cases it documents): each answer's status must be one
the document lists for that operation, and its body must validate against the schema documented
for that status and content type (python3-jsonschema, Draft 2020-12). An operation without a case
here fails the check, so a route documented later must be exercised too. Every operation must
also carry examples (each parameter, its request body, at least one response), and every example
must validate against the schema beside it; the request examples of the operations that create
something are sent to the server, which must accept them. (That every route of the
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


def check_examples(doc, resolver, deref):
    """The examples of every operation against the schemas beside them: each parameter has one,
    each request body has one, each operation has at least one response example, every example
    of components/examples is used. Returns the failures."""
    failures, used = [], set()

    def values(media):
        """(name, value) of a media or parameter object's example and examples."""
        found = [("example", media["example"])] if "example" in media else []
        for name, example in media.get("examples", {}).items():
            if "$ref" in example:
                used.add(example["$ref"].rsplit("/", 1)[-1])
            found.append((name, deref(example)["value"]))
        return found

    def validate(where, schema, found):
        for name, value in found:
            try:
                jsonschema.Draft202012Validator(schema, resolver=resolver).validate(value)
            except jsonschema.ValidationError as error:
                failures.append(f"{where}: example {name} does not match its schema at "
                                f"{'/'.join(map(str, error.absolute_path))}: {error.message}")

    for template, item in doc["paths"].items():
        for method, operation in item.items():
            if method not in ("get", "post", "put", "delete", "patch"):
                continue
            where = f"{method.upper()} {template}"
            if len(operation.get("summary", "").split()) < 4:
                failures.append(f"{where}: the summary does not say what the operation does")
            for parameter in item.get("parameters", []) + operation.get("parameters", []):
                parameter = deref(parameter)
                found = values(parameter)
                if not found:
                    failures.append(f"{where}: parameter {parameter['name']} has no example")
                validate(f"{where} parameter {parameter['name']}", parameter["schema"], found)
            body = operation.get("requestBody")
            if body is not None:
                for media_type, media in deref(body)["content"].items():
                    found = values(media)
                    if not found:
                        failures.append(f"{where}: request body {media_type} has no example")
                    validate(f"{where} request {media_type}", media["schema"], found)
            response_examples = 0
            for status, response in operation["responses"].items():
                for media_type, media in deref(response).get("content", {}).items():
                    found = values(media)
                    response_examples += len(found)
                    validate(f"{where} {status} {media_type}", media["schema"], found)
            if response_examples == 0:
                failures.append(f"{where}: no response example")
    for name in doc["components"].get("examples", {}):
        if name not in used:
            failures.append(f"components/examples/{name} is not used by any operation")
    return failures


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

            failures += check_examples(doc, resolver, deref)
            if doc.get("servers") != [{"url": "/", "description": doc["servers"][0].get("description")}]:
                failures.append(f"servers is not the relative URL /: {doc.get('servers')}")

            # The data the cases use, made through the API itself.
            _, _, created = client.call("POST", "/api/scenarios", {"scenario": SMALL})
            scenario_id = json.loads(created)["id"]
            _, _, created = client.call("POST", "/api/runs", {"scenario": SMALL})
            batch = json.loads(created)["id"]
            wait_finished(client, batch)
            _, _, created = client.call("POST", "/api/runs", {"scenario": SMALL})
            deleted = json.loads(created)["id"]  # the DELETE case's; run 1 stays for replay_of 1
            wait_finished(client, deleted)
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
                ("delete", "/api/runs/{id}", f"/api/runs/{deleted}", None),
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
            # The request examples of the operations that create something are accepted by the
            # real server (scenario 1 and run 1 exist by now; a control example would change
            # the live run the cases above steer, so those are checked against the schema only).
            for template in ("/api/scenarios/validate", "/api/scenarios/trajectory",
                             "/api/scenarios", "/api/runs", "/api/sweeps"):
                media = doc["paths"][template]["post"]["requestBody"]["content"]["application/json"]
                for name, example in media["examples"].items():
                    status, _, raw = client.call("POST", template, deref(example)["value"])
                    if status not in (200, 201):
                        failures.append(f"POST {template}: example {name} answered {status}: "
                                        f"{raw[:200]!r}")
            # The WebSocket upgrade itself is documented as 101, a bad ?encoding as 400.
            stream_responses = doc["paths"]["/api/runs/{id}/stream"]["get"]["responses"]
            for query, expected in (("", 101), ("?encoding=xml", 400)):
                status = client.upgrade_status(f"/api/runs/{live}/stream{query}")
                if status != expected or str(expected) not in stream_responses:
                    failures.append(f"the WebSocket upgrade{query} answered {status}, expected "
                                    f"{expected} (documented: {', '.join(stream_responses)})")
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
