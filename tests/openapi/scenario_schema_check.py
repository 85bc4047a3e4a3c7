#!/usr/bin/env python3
"""The scenario and sweep JSON Schemas (server/api/openapi/) against the engine's own judgement.

Every preset must be accepted (engine/presets/*.json: scenarios by the scenario schema, sweeps by
the sweep schema), and the structural bad inputs of the CLI tests and of the scenario tests must be
rejected by the schema, as `guk validate` rejects them. What only the engine can judge (an
expression that does not compile, a graph without a spanning tree, h with the wrong count) is out
of a schema's reach; the engine stays the authority there.

With the `guk` binary as a second argument, `guk validate` must agree on every document: exit 0
for the accepted ones, exit 2 for the refused ones (so the schema is neither stricter nor looser
than the engine on these).

usage: scenario_schema_check.py SOURCE_DIR [GUK_BINARY]
"""

import copy
import glob
import json
import os
import subprocess
import sys
import tempfile

import jsonschema

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from guk_testing import SMALL  # noqa: E402

root = sys.argv[1]
folder = os.path.join(root, "server", "api", "openapi")
scenario_schema = json.load(open(os.path.join(folder, "scenario.schema.json")))
sweep_schema = json.load(open(os.path.join(folder, "sweep.schema.json")))
for schema in (scenario_schema, sweep_schema):
    jsonschema.Draft202012Validator.check_schema(schema)
store = {scenario_schema["$id"]: scenario_schema, sweep_schema["$id"]: sweep_schema}
scenario = jsonschema.Draft202012Validator(
    scenario_schema, resolver=jsonschema.RefResolver.from_schema(scenario_schema, store=store))
sweep = jsonschema.Draft202012Validator(
    sweep_schema, resolver=jsonschema.RefResolver.from_schema(sweep_schema, store=store))

failures = []
presets = sorted(glob.glob(os.path.join(root, "engine", "presets", "*.json")))
assert presets, "no presets found"
fig6 = None
for path in presets:
    doc = json.load(open(path))
    validator = sweep if doc.get("kind") == "sweep" else scenario
    errors = list(validator.iter_errors(doc))
    if errors:
        failures.append(f"{os.path.basename(path)} is refused: {errors[0].message}")
    if doc.get("name") == "paper-fig6":
        fig6 = doc

GENERATED = {
    "version": 1,
    "robots": {"initial": {"leader": {"x": 0}, "generator": {"kind": "circle", "followers": 8, "radius": 3}}},
    "topology": {"generator": {"kind": "ring", "leader": "all", "bidirectional": True}},
    "formation": {"h": {"generator": {"kind": "circle", "radius": "3", "angular_velocity": "0.2"}}},
    "gains": {"alpha": 2, "beta": 1},
    "region": {"outer": {"x": [-10, 10], "y": [-10, 10]}, "inner": {"x": [-9, 9], "y": [-9, 9]}},
    "sim": {"t_end": 1, "actuation": "wheels"},
}
ROBUST = dict(SMALL, sim=dict(SMALL["sim"], actuation="wheels"),
              plant={"params": {"m": 1.2}, "robots": [{"robot": 1, "J": 1.1}]},
              disturbance={"force": ["0.05*sin(t + i)", "0", "0.01"],
                           "noise": {"sigma": [0.02, 0.02, 0.005], "seed": 7}},
              actuation={"torque_limit": 2.0},
              sensing={"noise": {"position": 0.01, "heading": 0.002, "velocity": 0.01, "seed": 3},
                       "delay": 2})
for name, doc in (("a small scenario", SMALL), ("a generated scenario", GENERATED),
                  ("a scenario with plant, disturbance, sensing and torque limit", ROBUST)):
    errors = list(scenario.iter_errors(doc))
    if errors:
        failures.append(f"{name} is refused: {errors[0].message}")


def changed(doc, path, value):
    out = copy.deepcopy(doc)
    node = out
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return out


# (what, document): each must be refused. The first ones are tests/cli/cli_test.cc's.
bad_scenarios = [
    ("version 1e400 (CliTest.ANumberNoDoubleHolds…)", changed(SMALL, ["version"], float("inf"))),
    ("version 2", changed(SMALL, ["version"], 2)),
    ("no version", changed(SMALL, ["version"], KeyError)),
    ("an unknown top-level key", changed(SMALL, ["gainz"], {})),
    ("an unknown gain", changed(SMALL, ["gains", "gama1"], 1)),
    ("a negative alpha", changed(SMALL, ["gains", "alpha"], -1)),
    ("a zero beta", changed(SMALL, ["gains", "beta"], 0)),
    ("alpha as a string", changed(SMALL, ["gains", "alpha"], "4")),
    ("no gains.beta", changed(SMALL, ["gains", "beta"], KeyError)),
    ("one robot only", changed(SMALL, ["robots", "initial"], [{"x": 0}])),
    ("a robot with a string x", changed(SMALL, ["robots", "initial", 1, "x"], "1")),
    ("a negative mass", changed(SMALL, ["robots", "params"], {"m": -1})),
    ("an edge with weight 0", changed(SMALL, ["topology", "edges"], [{"from": 0, "to": 1, "weight": 0}])),
    ("an edge to the leader", changed(SMALL, ["topology", "edges"], [{"from": 1, "to": 0, "weight": 1}])),
    ("an edge without weight", changed(SMALL, ["topology", "edges"], [{"from": 0, "to": 1}])),
    ("an unknown leader mode", changed(SMALL, ["leader", "mode"], "chase")),
    ("a reference leader without q", changed(SMALL, ["leader"], {"mode": "reference"})),
    ("h of two entries", changed(SMALL, ["formation", "h", 0], ["t", "t"])),
    ("h as a number", changed(SMALL, ["formation", "h"], 3)),
    ("an expression that is an object", changed(SMALL, ["formation", "h", 0, 0], {"x": 1})),
    ("no sim.t_end", changed(SMALL, ["sim", "t_end"], KeyError)),
    ("a negative dt_out", changed(SMALL, ["sim", "dt_out"], -0.1)),
    ("an unknown actuation", changed(SMALL, ["sim", "actuation"], "jets")),
    ("a region without inner", changed(SMALL, ["region"], {"outer": {"x": [0, 1], "y": [0, 1]}})),
    ("a region box of three numbers", changed(SMALL, ["region"], {"outer": {"x": [0, 1, 2], "y": [0, 1]}, "inner": {"x": [0, 1], "y": [0, 1]}})),
    ("a name with a slash", changed(SMALL, ["name"], "a/b")),
    ("a name starting with a dot", changed(SMALL, ["name"], ".hidden")),
    ("a generator of an unknown kind", changed(GENERATED, ["topology", "generator", "kind"], "mesh")),
    ("a circle generator without radius", changed(GENERATED, ["robots", "initial", "generator"], {"kind": "circle", "followers": 3})),
    ("a topology generator with edges", changed(GENERATED, ["topology", "edges"], [])),
    ("a scenario that is an array", [SMALL]),
    ("a plant mass of 0", changed(SMALL, ["plant"], {"params": {"m": 0}})),
    ("a plant robot entry without robot", changed(SMALL, ["plant"], {"robots": [{"m": 2}]})),
    ("a disturbance of two expressions", changed(SMALL, ["disturbance"], {"force": ["0", "0"]})),
    ("a negative noise sigma", changed(SMALL, ["disturbance"],
                                       {"noise": {"sigma": [0.1, -0.1, 0], "seed": 1}})),
    ("a negative torque limit", changed(changed(SMALL, ["sim", "actuation"], "wheels"),
                                        ["actuation"], {"torque_limit": -1})),
    ("a negative sensing sigma", changed(SMALL, ["sensing"],
                                         {"noise": {"position": -0.1, "seed": 1}})),
    ("a fractional sensing delay", changed(SMALL, ["sensing"], {"delay": 1.5})),
    ("a negative sensing delay", changed(SMALL, ["sensing"], {"delay": -1})),
    ("sensing noise without a seed", changed(SMALL, ["sensing"], {"noise": {"position": 0.1}})),
]
for what, doc in bad_scenarios:
    if scenario.is_valid(doc):
        failures.append(f"the scenario schema accepts {what}")

bad_sweeps = [
    ("a point with alpha -1 (CliTest.ASweepPointWithABadGainValue…)",
     {"kind": "sweep", "scenario": "paper-fig6", "points": [{"alpha": 2, "beta": 1}, {"alpha": -1}]}),
    ("an unknown gain kappa (CliTest.ASweepWithAnUnknownGain…)",
     {"kind": "sweep", "scenario": "paper-fig3", "points": [{"alpha": 2, "kappa": 1}]}),
    ("no points", {"kind": "sweep", "scenario": "paper-fig6"}),
    ("empty points", {"kind": "sweep", "scenario": "paper-fig6", "points": []}),
    ("a point that is a number", {"kind": "sweep", "scenario": "paper-fig6", "points": [2]}),
    ("an invalid inline scenario", {"scenario": changed(SMALL, ["gains", "alpha"], -1), "points": [{"beta": 1}]}),
    ("another kind", {"kind": "scenario", "scenario": "paper-fig6", "points": [{"alpha": 1}]}),
]
for what, doc in bad_sweeps:
    if sweep.is_valid(doc):
        failures.append(f"the sweep schema accepts {what}")
good_sweep = {"scenario": fig6, "points": [{"alpha": 2, "gamma1": 3}]}
if not sweep.is_valid(good_sweep):
    failures.append("the sweep schema refuses an inline paper-fig6 sweep")
for what, doc in (
    ("a grid over JSON pointers (SweepPointers.*)",
     {"kind": "sweep", "scenario": "paper-fig6",
      "grid": {"alpha": [2, 4], "/formation/params/w": [0.2, 0.4], "/topology/edges/2/weight": [0.5, 1]}}),
    ("a Monte Carlo study over a pointer",
     {"kind": "sweep", "scenario": "paper-fig6",
      "random": {"count": 3, "seed": 1, "/region/outer/x/1": {"uniform": [40, 60]}}}),
    ("an optimisation study (docs/sweeps.md)",
     {"kind": "sweep", "scenario": "paper-fig6",
      "optimize": {"parameters": {"alpha": [0.5, 12], "beta": [0.05, 4]},
                   "objective": "settling_time + 0.2*max_abs_uce",
                   "constraints": ["min_boundary_distance >= 0.2"],
                   "algorithm": "cobyla", "budget": 150, "starts": 4, "seed": 1}})):
    if not sweep.is_valid(doc):
        failures.append(f"the sweep schema refuses {what}")
for what, doc in (
    ("an optimisation over initial.theta",
     {"kind": "sweep", "scenario": "paper-fig6",
      "optimize": {"parameters": {"initial.theta": [0, 1]}, "objective": "settling_time"}}),
    ("an optimisation with an unknown algorithm",
     {"kind": "sweep", "scenario": "paper-fig6",
      "optimize": {"parameters": {"alpha": [1, 2]}, "objective": "settling_time", "algorithm": "lbfgs"}})):
    if sweep.is_valid(doc):
        failures.append(f"the sweep schema accepts {what}")

if len(sys.argv) > 2:
    def validate_exit(doc):
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            f.write(json.dumps(doc).replace("Infinity", "1e400"))
        try:
            return subprocess.run([sys.argv[2], "validate", f.name], capture_output=True).returncode
        finally:
            os.unlink(f.name)
    for name, doc in (("a small scenario", SMALL), ("a generated scenario", GENERATED),
                  ("a scenario with plant, disturbance, sensing and torque limit", ROBUST)):
        if validate_exit(doc) != 0:
            failures.append(f"guk validate refuses {name} that the schema accepts")
    for what, doc in bad_scenarios:
        if validate_exit(doc) != 2:
            failures.append(f"guk validate accepts {what}, which the schema refuses")

for failure in failures:
    print("FAIL:", failure)
print(f"{len(presets)} presets, {len(bad_scenarios)} bad scenarios, {len(bad_sweeps)} bad sweeps")
sys.exit(1 if failures else 0)
