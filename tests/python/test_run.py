"""mmca.run on the simulator: the door sample's transition times from its model's analytic
solution (as tests/sim), the Stay experiment against `mmca run --format json --trace` of the
same settings, the structured trace's shape, bad options."""
import csv
import math
import os
import tempfile
import unittest

import numpy as np

import mmca
from util import DOOR, SRC, cli_json

STAY = os.path.join(SRC, "examples", "stay", "stay.mmca")


class RunTest(unittest.TestCase):
    def test_door_times_are_the_models(self):
        r = mmca.run(DOOR, init={"ex": 0.004})
        self.assertEqual(r["stop_reason"], "all_ended")
        self.assertEqual(r["final_node"], "End")
        t = [x["t"] for x in r["transitions"]]
        self.assertEqual([x["to"] for x in r["transitions"]], ["Grasp", "Pull", "End"])
        # The servo error starts inside the 5 mm Tolerance: End_Position at the first jump,
        # 10 ms in; grasping at rate 1 takes 1 s; pulling 90 deg at 0.5 rad/s takes pi s, seen
        # at the next 10 ms cycle.
        self.assertAlmostEqual(t[0], 0.01, places=9)
        self.assertAlmostEqual(t[1], t[0] + 1.0, places=9)
        self.assertAlmostEqual(t[2], t[1] + math.ceil((math.pi / 2) / 0.5 / 0.01) * 0.01, places=9)
        # 0.3 m off, Visual_Servo's model run (inputs at 0) approaches at the nominal
        # ex' = -Min_Approach = -0.18 m/s: End_Position from (0.3 - 0.005) / 0.18 s, seen at the
        # next 10 ms cycle.
        f = mmca.run(DOOR, init={"ex": 0.3})
        self.assertEqual(f["stop_reason"], "all_ended")
        self.assertAlmostEqual(f["transitions"][0]["t"],
                               math.ceil((0.3 - 0.005) / 0.18 / 0.01) * 0.01, places=9)
        trace = r["trace"]
        self.assertEqual(trace.dtype.names[:2], ("t", "node"))
        self.assertEqual(len(trace), r["cycles"])
        np.testing.assert_allclose(np.diff(trace["t"]), 0.01, atol=1e-12)
        self.assertEqual(trace["node"][0], "Approach")
        self.assertEqual(set(trace["node"]), {"Approach", "Grasp", "Pull"})

    def test_stay_matches_the_cli(self):
        with tempfile.TemporaryDirectory() as d:
            csv_path = os.path.join(d, "t.csv")
            code, cli = cli_json("run", STAY, "--scenario", "translate", "--duration", "3",
                                 "--estimator", "predict", "--trace", csv_path)
            self.assertEqual(code, 0)
            with open(csv_path) as f:
                rows = list(csv.DictReader(f))
        r = mmca.run(STAY, scenario="translate", duration=3, estimator="predict")
        self.assertEqual(r["cycles"], cli["cycles"])
        self.assertEqual(len(r["trace"]), len(rows))
        self.assertAlmostEqual(r["deviation"]["peak_mm"], cli["peak_deviation_mm"], places=9)
        self.assertAlmostEqual(r["deviation"]["rms_mm"], cli["rms_deviation_mm"], places=9)
        tr = r["trace"]
        for i in (0, len(rows) // 2, len(rows) - 1):
            self.assertAlmostEqual(tr["t"][i], float(rows[i]["t"]), places=7)
            self.assertAlmostEqual(tr["ee_x"][i], float(rows[i]["ee_x"]), places=6)
            self.assertAlmostEqual(tr["base_x"][i], float(rows[i]["base_x"]), places=6)
            self.assertAlmostEqual(tr["dev_mm"][i] if "dev_mm" in tr.dtype.names else
                                   math.hypot(tr["dev_x_mm"][i], tr["dev_y_mm"][i], tr["dev_z_mm"][i]),
                                   float(rows[i]["dev_mm"]), places=5)

    def test_events_and_errors(self):
        r = mmca.run(DOOR, events=[("Lost_Grip", 0.5)])
        self.assertEqual(r["transitions"][1]["event"], "Lost_Grip")
        self.assertEqual(r["transitions"][1]["to"], "Approach")
        with self.assertRaises(ValueError):
            mmca.run(DOOR, scenario="spin")
        with self.assertRaises(ValueError):
            mmca.run(DOOR, duration=float("nan"))
        with self.assertRaises(ValueError):
            mmca.run(DOOR, events=[("Lost_Grip", -1)])
        with self.assertRaises(mmca.BindError):
            mmca.run(DOOR, backend="nowhere")


if __name__ == "__main__":
    unittest.main()
