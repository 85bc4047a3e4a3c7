#!/usr/bin/env python3
"""The `guk` package (clients/python) installed into a fresh venv, then checked against `guk serve`.

    python_package.py SOURCE_DIR GUK suite       # the package's tests (clients/python/tests)
    python_package.py SOURCE_DIR GUK notebook    # docs/examples/study.ipynb executed by nbconvert

The venv is Debian's python3-venv with --system-site-packages (numpy, pandas, websockets,
setuptools, nbconvert and ipykernel come from Debian), and pip installs with --no-index and
--no-build-isolation, so nothing is downloaded. The package is copied first: pip builds in the
folder it is given and would leave build/ and *.egg-info in the source tree.
"""

import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from guk_testing import start_server  # noqa: E402


def run(*command, **options):
    print("+", " ".join(command), flush=True)
    subprocess.run(command, check=True, **options)


def install(source, folder):
    """A venv in folder with the package installed; returns its python."""
    package = os.path.join(folder, "package")
    shutil.copytree(os.path.join(source, "clients", "python"), package)
    venv = os.path.join(folder, "venv")
    run("/usr/bin/python3", "-m", "venv", "--system-site-packages", venv)
    python = os.path.join(venv, "bin", "python")
    run(python, "-m", "pip", "install", "--quiet", "--no-index", "--no-build-isolation", package)
    return python


def notebook(source, guk, python, folder):
    """Executes the notebook with the venv's kernel against a server of its own and checks that
    every cell ran and the figure came out."""
    # The notebook's kernel "python3" as the venv's python: installed into the venv's share/jupyter,
    # which Jupyter searches before the system's (Debian's kernel runs /usr/bin/python3).
    venv = os.path.dirname(os.path.dirname(python))
    run(python, "-m", "ipykernel", "install", "--prefix", venv, "--name", "python3")
    proc, url = start_server(guk, folder)
    try:
        out = os.path.join(folder, "study.ipynb")
        env = dict(os.environ, GUK_URL=url, PYDEVD_DISABLE_FILE_VALIDATION="1")
        for name in ("GUK_TOKEN", "MPLBACKEND"):  # the kernel's own inline backend draws the figure
            env.pop(name, None)
        run(python, "-m", "nbconvert", "--to", "notebook", "--execute",
            "--ExecutePreprocessor.timeout=600", "--ExecutePreprocessor.kernel_name=python3",
            "--output", out, os.path.join(source, "docs", "examples", "study.ipynb"), env=env)
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    with open(out, encoding="utf-8") as f:
        cells = [c for c in json.load(f)["cells"] if c["cell_type"] == "code"]
    failures = [c for c in cells if c.get("execution_count") is None or
                any(o.get("output_type") == "error" for o in c.get("outputs", []))]
    if failures:
        raise SystemExit(f"{len(failures)} code cells did not run cleanly")
    images = [o for c in cells for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
    if not images:
        raise SystemExit("the notebook drew no figure")
    for cell in cells:
        for output in cell.get("outputs", []):
            if output.get("output_type") == "stream":
                print("".join(output["text"]), end="")
    print(f"{len(cells)} code cells executed, {len(images)} figure(s)")
    if os.environ.get("GUK_NOTEBOOK_FIGURE"):  # where to keep the figure, to look at it
        with open(os.environ["GUK_NOTEBOOK_FIGURE"], "wb") as f:
            f.write(base64.b64decode(images[-1]["data"]["image/png"]))


def main():
    source, guk, what = sys.argv[1], sys.argv[2], sys.argv[3]
    with tempfile.TemporaryDirectory() as folder:
        python = install(source, folder)
        if what == "suite":
            env = dict(os.environ, GUK_BINARY=guk)
            run(python, "-m", "unittest", "discover", "-v", "-s",
                os.path.join(source, "clients", "python", "tests"), env=env, cwd=folder)
        elif what == "notebook":
            notebook(source, guk, python, folder)
        else:
            raise SystemExit(f"unknown check {what!r}: suite or notebook")
    return 0


if __name__ == "__main__":
    sys.exit(main())
