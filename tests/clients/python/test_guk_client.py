"""The Python client against a real `guk serve` (GUK_BINARY) on a free port with a fresh database.

    GUK_BINARY=build/server/guk python3 -m unittest discover -s tests/clients/python
"""

import os
import sys
import tempfile
import unittest

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
sys.path.insert(0, os.path.join(here, "..", "..", "support"))
from guk_client import GukClient, GukError, SAMPLE_DTYPE  # noqa: E402
from guk_testing import SMALL, start_server as start_guk  # noqa: E402


def start_server(folder, *args):
    return start_guk(os.environ.get("GUK_BINARY", "build/server/guk"), folder, *args)




class ClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.folder = tempfile.TemporaryDirectory()
        cls.proc, cls.url = start_server(cls.folder.name)
        cls.guk = GukClient(cls.url, token="")

    @classmethod
    def tearDownClass(cls):
        cls.proc.terminate()
        cls.proc.wait(timeout=30)
        cls.folder.cleanup()

    def test_a_batch_run_waits_with_progress_and_loads_its_samples(self):
        scenario_id = self.guk.create_scenario(SMALL, name="mine")
        run = self.guk.run(scenario_id=scenario_id)
        seen = []
        final = self.guk.wait(run, progress=lambda r: seen.append(r["status"]), interval=0.02)
        self.assertEqual(final["status"], "completed")
        self.assertEqual(seen[-1], "completed")
        samples = self.guk.samples(run)
        self.assertEqual(samples.dtype, SAMPLE_DTYPE)
        self.assertEqual(len(samples), 21 * 2)  # t = 0, 0.1, …, 2 for the leader and robot 1
        self.assertTrue(np.all(samples["e_norm"][samples["robot"] == 0] == 0))
        follower = samples[samples["robot"] == 1]
        self.assertAlmostEqual(follower["t"][-1], 2.0)
        self.assertTrue(np.all(np.isfinite(follower["x"])))
        self.assertLess(follower["e_norm"][-1], follower["e_norm"][0])  # the formation converges
        part = self.guk.samples(run, start=1, stop=1.5, stride=5)
        self.assertEqual(sorted(set(np.round(part["t"], 9))), [1.0, 1.5])

    def test_bad_input_is_a_gukerror_with_the_path(self):
        bad = dict(SMALL, gains={"alpha": -1, "beta": 1})
        with self.assertRaises(GukError) as caught:
            self.guk.run(bad)
        self.assertEqual(caught.exception.status, 400)
        self.assertEqual(caught.exception.code, "invalid_scenario")
        self.assertEqual(caught.exception.path, "/scenario/gains/alpha")
        diagnostics = self.guk.validate(bad)
        self.assertFalse(diagnostics["valid"])

    def test_a_live_run_is_steered_over_the_websocket(self):
        live_scenario = dict(SMALL, sim={"t_end": 600, "dt_out": 0.1})
        run = self.guk.run(live_scenario, mode="live", speed=5)
        with self.guk.stream(run, fps=20) as live:
            hello = live.receive()
            self.assertEqual(hello["type"], "hello")
            frames = []
            for message in live:
                if message["type"] == "frame":
                    frames.append(message)
                    if len(frames) == 3:
                        live.send({"cmd": "set", "alpha": 3.5})
                    if len(frames) == 6:
                        live.send({"cmd": "stop"})
                if message["type"] == "end":
                    break
            self.assertGreaterEqual(len(frames), 6)
            self.assertEqual(len(frames[0]["robots"]), 2)
        final = self.guk.wait(run, interval=0.02, timeout=60)
        self.assertEqual(final["status"], "cancelled")
        sets = [e for e in self.guk.events(run) if e["cmd"] == "set"]
        self.assertEqual(len(sets), 1)
        self.assertEqual(sets[0]["params"]["alpha"], 3.5)

    def test_a_sweep_gives_its_summary_table(self):
        sweep = self.guk.sweep([{"alpha": 2, "beta": 1}, {"alpha": 4}], scenario=SMALL)
        table = self.guk.sweep_summary(sweep, interval=0.02)
        self.assertEqual(len(table), 2)
        self.assertEqual(list(table["status"]), ["completed", "completed"])
        self.assertEqual(list(table["alpha"]), [2, 4])
        self.assertEqual(table["beta"][0], 1)
        self.assertTrue(np.isnan(table["beta"][1]))  # that point keeps the scenario's beta
        self.assertTrue(np.all(np.isfinite(table["final_e_norm_total"])))


class TokenTest(unittest.TestCase):
    def test_the_token_is_sent_on_http_and_on_the_websocket(self):
        with tempfile.TemporaryDirectory() as folder:
            proc, url = start_server(folder, "--token", "tok", "--token-reads")
            try:
                with self.assertRaises(GukError) as caught:
                    GukClient(url, token="").presets()
                self.assertEqual(caught.exception.status, 401)
                guk = GukClient(url, token="tok")
                self.assertTrue(guk.presets())
                run = guk.run(dict(SMALL, sim={"t_end": 600, "dt_out": 0.1}), mode="live")
                with self.assertRaises(GukError) as refused:
                    GukClient(url, token="wrong").stream(run)
                self.assertEqual(refused.exception.status, 401)
                with guk.stream(run) as live:
                    self.assertEqual(live.receive()["type"], "hello")
                    live.send({"cmd": "stop"})
                self.assertEqual(guk.wait(run, interval=0.02, timeout=60)["status"], "cancelled")
            finally:
                proc.terminate()
                proc.wait(timeout=30)


if __name__ == "__main__":
    unittest.main()
