"""The Python blocks of docs/python.md and of the README's package section run against a real server.

The blocks of one page run in order in one namespace, as a reader would paste them into a
notebook (a block with a top-level ``await`` runs as a notebook cell does); the server's address
http://127.0.0.1:8080 becomes the test server's.
"""

import ast
import asyncio
import contextlib
import io
import os
import re
import sys
import tempfile
import unittest

here = os.path.dirname(os.path.abspath(__file__))
source = os.path.join(here, "..", "..", "..")
sys.path.insert(0, os.path.join(source, "tests", "support"))
from guk_testing import start_server  # noqa: E402

DOCS_URL = "http://127.0.0.1:8080"


def python_blocks(path, section=None):
    """The ```python blocks of a Markdown file, of one "## " section when given."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    if section is not None:
        start = text.index("\n## " + section)
        end = text.find("\n## ", start + 1)
        text = text[start:end if end >= 0 else None]
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def run_blocks(blocks, url):
    """Runs the blocks in order in one namespace; returns what they printed."""
    namespace = {"__name__": "__doc__"}
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        for block in blocks:
            code = compile(block.replace(DOCS_URL, url), "<doc>", "exec",
                           flags=ast.PyCF_ALLOW_TOP_LEVEL_AWAIT)
            result = eval(code, namespace)  # a coroutine when the block awaits at top level
            if asyncio.iscoroutine(result):
                asyncio.run(result)
    return printed.getvalue(), namespace


class DocsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.folder = tempfile.TemporaryDirectory()
        cls.proc, cls.url = start_server(os.environ.get("GUK_BINARY", "build/server/guk"),
                                         cls.folder.name)

    @classmethod
    def tearDownClass(cls):
        cls.proc.terminate()
        cls.proc.wait(timeout=30)
        cls.folder.cleanup()

    def test_the_readme_example_prints_the_followers_final_error(self):
        blocks = python_blocks(os.path.join(source, "README.md"), "Python: the `guk` package")
        self.assertEqual(len(blocks), 1)
        printed, _ = run_blocks(blocks, self.url)
        self.assertEqual(printed.splitlines()[-2], "completed")
        self.assertLess(float(printed.splitlines()[-1]), 1e-3)  # ‖e₁‖ at t_end of paper-fig3

    def test_every_block_of_the_guide_runs_in_order(self):
        blocks = python_blocks(os.path.join(source, "docs", "python.md"))
        self.assertGreaterEqual(len(blocks), 4)
        printed, namespace = run_blocks(blocks, self.url)
        self.assertIn("completed", printed)
        self.assertEqual(len(namespace["table"]), 6)  # the 3 × 2 grid
        self.assertTrue((namespace["table"].status == "completed").all())
        self.assertEqual(namespace["server"].get_run(namespace["run"])["status"], "cancelled")


if __name__ == "__main__":
    unittest.main()
