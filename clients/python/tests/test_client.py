"""The installed `guk` package against a real `guk serve` (GUK_BINARY) on a free port.

tests/clients/python_package.py installs the package into a fresh venv and runs this suite with
the venv's python; alone:

    GUK_BINARY=build/server/guk venv/bin/python -m unittest discover -s clients/python/tests
"""

import asyncio
import concurrent.futures
import os
import pydoc
import struct
import sys
import tempfile
import unittest

import numpy as np
import pandas as pd

import guk

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "..", "tests", "support"))
from guk_testing import SMALL, start_server as start_guk  # noqa: E402

LONG = dict(SMALL, sim={"t_end": 600, "dt_out": 0.1})  # a live run that lasts until stopped


def start_server(folder, *args):
    return start_guk(os.environ.get("GUK_BINARY", "build/server/guk"), folder, *args)


class Server(unittest.TestCase):
    """One server with a fresh database for the test class."""

    args = ()

    @classmethod
    def setUpClass(cls):
        cls.folder = tempfile.TemporaryDirectory()
        cls.proc, cls.url = start_server(cls.folder.name, *cls.args)
        cls.guk = guk.Client(cls.url, token="")

    @classmethod
    def tearDownClass(cls):
        cls.proc.terminate()
        cls.proc.wait(timeout=30)
        cls.folder.cleanup()

    def samples_json(self, run):
        """The samples through the other route, ?format=json, as a DataFrame."""
        body = self.guk.request("GET", f"/api/runs/{run}/samples?format=json")
        return pd.DataFrame(body["rows"], columns=body["columns"])


class PackageTest(unittest.TestCase):
    def test_the_suite_imports_the_installed_package_not_the_source_tree(self):
        source = os.path.realpath(os.path.join(here, "..", "src"))
        self.assertFalse(os.path.realpath(guk.__file__).startswith(source), guk.__file__)
        self.assertIn("site-packages", guk.__file__)

    def test_help_shows_a_docstring_for_every_public_name_and_method(self):
        for name in guk.__all__:
            value = getattr(guk, name)
            if callable(value):
                self.assertTrue(value.__doc__, name)
        for cls in (guk.Client, guk.LiveRun, guk.AsyncLiveRun):
            for name, member in vars(cls).items():
                if callable(member) and not name.startswith("_"):
                    self.assertTrue(member.__doc__, f"{cls.__name__}.{name}")
        text = pydoc.render_doc(guk.Client, renderer=pydoc.plaintext)
        self.assertIn("GUK_TOKEN", text)
        self.assertIn("wait_study(", text)

    def test_a_truncated_binary_frame_is_a_value_error(self):
        header = struct.pack("<BBBBIqqdII", 1, 8, 0, 0, 2, 1, 0, 0.0, 1, 0)
        # Two robots, one f64 field: 40 + 2·8 + 16 = 72 bytes; one robot's value is missing.
        with self.assertRaisesRegex(ValueError, "has 72 bytes, got 64"):
            guk.decode_frame(header + b"\0" * 8 + b"\0" * 16)

    def test_the_error_text_names_status_code_path_and_message_once(self):
        error = guk.GukError(400, "invalid_scenario", "/grid/alpha/1: must be > 0", "/grid/alpha/1")
        self.assertEqual(str(error), "400 invalid_scenario: /grid/alpha/1: must be > 0")
        error = guk.GukError(409, "invalid_command", "the robots are outside", "/region/outer")
        self.assertEqual(str(error), "409 invalid_command at /region/outer: the robots are outside")


class RunTest(Server):
    def test_a_batch_run_waits_with_progress_and_its_samples_are_a_dataframe(self):
        scenario_id = self.guk.store_scenario(SMALL, name="mine")
        run = self.guk.run(scenario_id=scenario_id)
        seen = []
        final = self.guk.wait(run, progress=lambda r: seen.append(r["status"]), interval=0.02)
        self.assertEqual(final["status"], "completed")
        self.assertEqual(seen[-1], "completed")
        samples = self.guk.samples(run)
        self.assertEqual(tuple(samples.columns), guk.SAMPLE_COLUMNS)
        self.assertEqual(samples["robot"].dtype, np.int32)
        self.assertEqual(samples["region_active"].dtype, np.uint8)
        self.assertEqual(len(samples), 21 * 2)  # t = 0, 0.1, …, 2 for the leader and robot 1
        # The CSV read with pandas holds the same doubles as the JSON route, bit for bit.
        reference = self.samples_json(run)
        for column in guk.SAMPLE_COLUMNS:
            np.testing.assert_array_equal(samples[column].to_numpy(np.float64),
                                          reference[column].to_numpy(np.float64), column)
        follower = samples[samples.robot == 1]
        self.assertLess(follower.e_norm.iloc[-1], follower.e_norm.iloc[0])  # it converges
        part = self.guk.samples(run, start=1, stop=1.5, stride=5)
        self.assertEqual(sorted(set(np.round(part.t, 9))), [1.0, 1.5])

    def test_a_preset_runs_by_name_and_lists_among_the_runs(self):
        run = self.guk.run("paper-fig3")
        self.assertEqual(self.guk.wait(run, interval=0.05)["status"], "completed")
        runs = self.guk.runs(limit=100)
        self.assertIsInstance(runs, pd.DataFrame)
        self.assertIn(run, list(runs.id))

    def test_bad_input_is_a_gukerror_with_status_code_and_path(self):
        bad = dict(SMALL, gains={"alpha": -1, "beta": 1})
        with self.assertRaises(guk.GukError) as caught:
            self.guk.run(bad)
        error = caught.exception
        self.assertEqual((error.status, error.code, error.path),
                         (400, "invalid_scenario", "/scenario/gains/alpha"))
        self.assertEqual(str(error).count("/scenario/gains/alpha"), 1)
        self.assertEqual(error.errors[0]["path"], "/scenario/gains/alpha")
        self.assertFalse(self.guk.validate(bad)["valid"])
        with self.assertRaises(guk.GukError) as missing:
            self.guk.get_run(999999)
        self.assertEqual((missing.exception.status, missing.exception.code), (404, "not_found"))


class LiveTest(Server):
    def test_a_live_run_is_an_iterator_steered_with_commands(self):
        run = self.guk.run(LONG, mode="live", speed=5)
        frames = []
        with self.guk.live(run, fps=20) as live:
            messages = iter(live)
            self.assertEqual(next(messages)["type"], "hello")
            for message in messages:
                if message["type"] == "frame":
                    frames.append(message)
                    if len(frames) == 3:
                        live.send({"cmd": "set", "alpha": 3.5})
                    if len(frames) == 6:
                        live.send({"cmd": "stop"})
            self.assertEqual(message["type"], "end")  # the iteration ends after `end`
        self.assertGreaterEqual(len(frames), 6)
        self.assertEqual(len(frames[0]["robots"]), 2)
        self.assertEqual(self.guk.wait(run, interval=0.02, timeout=60)["status"], "cancelled")
        sets = [e for e in self.guk.events(run) if e["cmd"] == "set"]
        self.assertEqual([e["params"]["alpha"] for e in sets], [3.5])

    def test_async_for_reads_f64_binary_frames_equal_to_the_stored_samples(self):
        run = self.guk.run(LONG, mode="live", speed=20)
        fields = ["x", "y", "theta", "e_norm", "uce_r", "uci_l"]

        async def watch():
            frames = []
            async with self.guk.live_async(run, fps=50, encoding="f64", fields=fields) as live:
                async for message in live:
                    if message["type"] == "frame":
                        frames.append(message)
                        if len(frames) == 5:
                            await live.send({"cmd": "stop"})
            return frames

        frames = asyncio.run(watch())
        self.assertGreaterEqual(len(frames), 5)
        self.assertEqual(self.guk.wait(run, interval=0.02, timeout=60)["status"], "cancelled")
        samples = self.guk.samples(run)
        for frame in frames:
            self.assertEqual(frame["run"], run)
            self.assertEqual(frame["closest_robots"], (0, 1))
            rows = samples[np.isclose(samples.t, frame["t"], rtol=0, atol=1e-9)]
            self.assertEqual(len(rows), 2, frame["t"])
            for name in fields:  # an f64 frame holds the stored doubles bit for bit
                self.assertEqual(frame[name].dtype, np.float64)
                np.testing.assert_array_equal(frame[name], rows[name].to_numpy(), name)
            distance = np.hypot(*(rows[["x", "y"]].to_numpy()[1] - rows[["x", "y"]].to_numpy()[0]))
            self.assertAlmostEqual(frame["min_robot_distance"], distance, delta=1e-12)

    def test_f32_binary_frames_are_the_doubles_rounded_to_float(self):
        run = self.guk.run(LONG, mode="live", speed=20)
        with self.guk.live(run, fps=50, encoding="f32") as live:
            frame = next(m for m in live if m["type"] == "frame")
            live.send({"cmd": "stop"})
        self.assertEqual(self.guk.wait(run, interval=0.02, timeout=60)["status"], "cancelled")
        self.assertEqual(set(guk.DEFAULT_FIELDS) & set(frame), set(guk.DEFAULT_FIELDS))
        rows = self.guk.samples(run)
        rows = rows[np.isclose(rows.t, frame["t"], rtol=0, atol=1e-9)]
        for name in guk.DEFAULT_FIELDS:
            self.assertEqual(frame[name].dtype, np.float32)
            np.testing.assert_array_equal(frame[name], rows[name].to_numpy().astype(np.float32))

    def test_a_receive_that_times_out_leaves_the_stream_usable_and_a_closed_one_refuses_commands(self):
        run = self.guk.run(LONG, mode="live", speed=1)
        with self.guk.live(run, fps=1) as live:
            self.assertEqual(live.receive()["type"], "hello")
            self.guk.control(run, "pause")
            with self.assertRaises(concurrent.futures.TimeoutError):
                while True:  # the frames sent before the pause, then nothing
                    live.receive(timeout=0.5)
            self.guk.control(run, "stop")
            self.assertEqual([m["type"] for m in live][-1], "end")
            with self.assertRaises(guk.GukError) as closed:
                live.send({"cmd": "resume"})
            self.assertEqual(closed.exception.code, "stream_closed")
        self.assertEqual(self.guk.wait(run, interval=0.02, timeout=60)["status"], "cancelled")

    def test_an_unknown_frame_field_is_refused_before_connecting(self):
        with self.assertRaisesRegex(ValueError, "unknown frame field 'speed'; valid fields: x, y"):
            self.guk.live(1, encoding="f32", fields=["x", "speed"])


class StudyTest(Server):
    def test_a_grid_study_reports_progress_and_gives_its_table_in_grid_order(self):
        study = self.guk.study(scenario=SMALL, grid={"beta": [1, 2], "alpha": [2, 4]})
        seen = []
        table = self.guk.wait_study(study, progress=seen.append, interval=0.02)
        self.assertEqual(seen[-1]["finished"], 4)
        self.assertEqual(seen[-1]["counts"], {"completed": 4})
        self.assertEqual(list(table.index), [0, 1, 2, 3])
        # The first parameter in canonical order (alpha) varies slowest.
        self.assertEqual(list(zip(table.alpha, table.beta)), [(2, 1), (2, 2), (4, 1), (4, 2)])
        self.assertTrue((table.status == "completed").all())
        self.assertEqual(table.final_e_norm_total.dtype, np.float64)
        runs = self.guk.get_study(study)["runs"]
        self.assertEqual(list(table.run), [r["id"] for r in runs])
        # Each row's figure is its run's own summary.
        first = self.guk.get_run(int(table.run.iloc[0]))["summary"]
        self.assertAlmostEqual(table.final_e_norm_total.iloc[0], sum(first["final_e_norm"]),
                               delta=1e-12)

    def test_a_monte_carlo_study_keeps_each_points_draws(self):
        random = {"count": 3, "seed": 7, "initial.position": {"uniform": [-0.5, 0.5]}}
        table = self.guk.wait_study(self.guk.study({"scenario": SMALL, "random": random}),
                                    interval=0.02)
        self.assertEqual(len(table), 3)
        draws = np.array(table["initial.position"].tolist())
        self.assertEqual(draws.shape, (3, 1, 2))  # one [dx, dy] per follower
        self.assertTrue(np.all(np.abs(draws) <= 0.5))
        again = self.guk.wait_study(self.guk.study({"scenario": SMALL, "random": random}),
                                    interval=0.02)
        np.testing.assert_array_equal(np.array(again["initial.position"].tolist()), draws)

    def test_keys_the_client_does_not_know_go_to_the_server_as_written(self):
        with self.assertRaises(guk.GukError) as caught:
            self.guk.study(scenario=SMALL, grid={"alpha": [2, -3]})
        self.assertEqual((caught.exception.status, caught.exception.path), (400, "/grid/alpha/1"))
        with self.assertRaises(guk.GukError) as unknown:
            self.guk.study(scenario=SMALL, grid={"/gains/kappa": [1]})
        self.assertEqual(unknown.exception.status, 400)
        self.assertTrue(unknown.exception.path.startswith("/grid/"), unknown.exception.path)


class TokenTest(unittest.TestCase):
    def test_the_token_comes_from_the_argument_or_guk_token_on_http_and_websocket(self):
        with tempfile.TemporaryDirectory() as folder:
            proc, url = start_server(folder, "--token", "tok", "--token-reads")
            saved = os.environ.get("GUK_TOKEN")
            try:
                with self.assertRaises(guk.GukError) as caught:
                    guk.Client(url, token="").presets()
                self.assertEqual((caught.exception.status, caught.exception.code),
                                 (401, "unauthorized"))
                os.environ["GUK_TOKEN"] = "tok"
                from_environment = guk.Client(url)
                self.assertTrue(from_environment.presets())
                os.environ["GUK_TOKEN"] = "wrong"
                server = guk.Client(url, token="tok")  # the argument wins over GUK_TOKEN
                run = server.run(LONG, mode="live")
                with self.assertRaises(guk.GukError) as refused:
                    guk.Client(url).live(run).open()
                self.assertEqual((refused.exception.status, refused.exception.code),
                                 (401, "unauthorized"))
                with server.live(run) as live:
                    self.assertEqual(live.receive()["type"], "hello")
                    live.send({"cmd": "stop"})
                self.assertEqual(server.wait(run, interval=0.02, timeout=60)["status"], "cancelled")
            finally:
                if saved is None:
                    os.environ.pop("GUK_TOKEN", None)
                else:
                    os.environ["GUK_TOKEN"] = saved
                proc.terminate()
                proc.wait(timeout=30)


if __name__ == "__main__":
    unittest.main()
