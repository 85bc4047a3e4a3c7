"""`guk run` against the independent dense reference (guk_reference.py), column by column.

For every case under cases/: run the real `guk` binary, compute the same frames with the
reference, and compare each column of samples.csv to TOLERANCE (CASE_TOLERANCE for a case
held closer) of that column's scale (its largest magnitude over the run, at least 1). region_active must match exactly.
Prints the worst relative difference per column and exits 1 when any exceeds the tolerance.

    python3 tests/reference/compare.py build/server/guk [case.json ...]
"""

import csv
import json
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

from guk_reference import Reference

TOLERANCE = 1e-5
# Cases held closer. switching-time: Fig. 3's set-up with R's kink moved to t = 3 s. Its vy was
# 1.7e-8 of its scale off before steps ended at the switching times of h (engine/switching_time.h),
# 2.1e-9 since; the other cases' worst column is 2.8e-9.
# plant-disturbance (a 20 % heavier plant, a sinusoidal force in every row of eq. (1)) and
# plant-saturation (the same under wheels with a torque limit that binds 5-20 % of the frames):
# 30 s each, within 1e-6; their worst columns are 2.3e-9 and 5.4e-9.
CASE_TOLERANCE = {"switching-time.json": 1e-8, "plant-disturbance.json": 1e-6,
                  "plant-saturation.json": 1e-6}
COLUMNS = ["t", "robot", "x", "y", "theta", "vx", "vy", "omega", "ex", "ey", "etheta", "e_norm",
           "uce_r", "uce_l", "uci_r", "uci_l", "region_active"]


TORQUE_LIMIT_COLUMNS = ["ua_r", "ua_l"]


def run_guk(guk, case, out, columns):
    result = subprocess.run([guk, "run", str(case), "--out", str(out)], capture_output=True,
                            text=True, check=False)
    if result.returncode != 0:
        raise RuntimeError(f"guk run {case.name} exited {result.returncode}: {result.stderr}")
    with open(out / "samples.csv", newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        if header != columns:
            raise RuntimeError(f"unexpected header {header}")
        return np.array([[float(v) for v in row] for row in reader])


def compare(guk, case):
    scenario = json.loads(case.read_text())
    columns = COLUMNS + (TORQUE_LIMIT_COLUMNS
                         if "torque_limit" in scenario.get("actuation", {}) else [])
    with tempfile.TemporaryDirectory() as tmp:
        engine = run_guk(guk, case, pathlib.Path(tmp) / "out", columns)
    reference = np.array(Reference(scenario).samples())
    if engine.shape != reference.shape:
        return [f"{case.name}: {engine.shape[0]} rows from guk, {reference.shape[0]} expected"]
    tolerance = CASE_TOLERANCE.get(case.name, TOLERANCE)
    failures = []
    worst = []
    for c, name in enumerate(columns):
        diff = np.abs(engine[:, c] - reference[:, c])
        if name == "region_active":
            mismatches = int(np.count_nonzero(diff))
            worst.append(f"{name} {mismatches} differ")
            if mismatches:
                first = int(np.flatnonzero(diff)[0])
                failures.append(f"{case.name}: region_active differs first at t = "
                                f"{reference[first, 0]}, robot {int(reference[first, 1])}")
            continue
        scale = max(1.0, float(np.max(np.abs(reference[:, c]))))
        relative = float(np.max(diff)) / scale
        worst.append(f"{name} {relative:.1e}")
        if relative > tolerance:
            row = int(np.argmax(diff))
            failures.append(f"{case.name}: {name} differs by {relative:.2e} of its scale {scale:.3g} "
                            f"at t = {reference[row, 0]}, robot {int(reference[row, 1])} "
                            f"(guk {engine[row, c]!r}, reference {reference[row, c]!r})")
    print(f"{case.name}: {len(reference)} rows; " + ", ".join(worst[2:]))
    return failures


def main(argv):
    guk = argv[1]
    here = pathlib.Path(__file__).resolve().parent
    cases = [pathlib.Path(a) for a in argv[2:]] or sorted((here / "cases").glob("*.json"))
    failures = []
    for case in cases:
        failures += compare(guk, case)
    for failure in failures:
        print("FAIL " + failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
