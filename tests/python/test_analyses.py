"""mmca.reach, mmca.simulate and mmca.sweep on the thermostat example: the switching times and
the heating curve against the analytic solution T(t) = 30 - (30 - T0) e^{-K t}, the simulated
trace inside the reachability flowpipe (CVODE and zonotopes: two independent computations of
one semantics), the documents equal to the CLI's JSON of the same settings, bad arguments."""
import math
import os
import unittest

import numpy as np

import mmca
from util import SRC, cli_json

THERMOSTAT = os.path.join(SRC, "examples", "simulation", "thermostat.mmca")
# Heating from the INIT midpoint 18 to 22 at K = 0.2 1/s: ln((30 - 18) / (30 - 22)) / K.
T_HOT = math.log(12 / 8) / 0.2
CYCLE = 0.01  # the spec's 100 Hz channel: a sampled run switches at most one cycle later


class SimulateTest(unittest.TestCase):
    def test_heating_curve_and_switch_times(self):
        r = mmca.simulate(THERMOSTAT, horizon=10, trace_dt=0.05)
        trace = r["trace"]
        self.assertEqual(trace.dtype.names, ("t", "node", "T"))
        first = r["events"][0]
        self.assertEqual((first["from"], first["to"]), ("Heat", "Cool"))
        self.assertGreaterEqual(first["time"], T_HOT - 1e-6)
        self.assertLessEqual(first["time"], T_HOT + CYCLE + 1e-6)
        heat = (trace["node"] == "Heat") & (trace["t"] < T_HOT)
        self.assertGreater(heat.sum(), 10)
        np.testing.assert_allclose(trace["T"][heat], 30 - 12 * np.exp(-0.2 * trace["t"][heat]),
                                   rtol=1e-6)

    def test_continuous_time_switches_at_the_crossing(self):
        for method in ("auto", "dopri5", "bdf", "adams", "rodas", "ros4"):
            r = mmca.simulate(THERMOSTAT, horizon=5, rate=0, method=method)
            self.assertAlmostEqual(r["events"][0]["time"], T_HOT, places=6, msg=method)
            self.assertIsNone(r["stats"]["stiff_switch"])  # not stiff: auto stays explicit

    def test_params_rebind_the_spec(self):
        r = mmca.simulate(THERMOSTAT, params={"Heat.K": 0.4}, horizon=5)
        t = r["events"][0]["time"]
        self.assertGreaterEqual(t, T_HOT / 2 - 1e-6)
        self.assertLessEqual(t, T_HOT / 2 + CYCLE + 1e-6)

    def test_bad_arguments(self):
        with self.assertRaises(ValueError):
            mmca.simulate(THERMOSTAT, init={"nope": 1.0})
        with self.assertRaises(ValueError):
            mmca.simulate(THERMOSTAT, method="rk4")
        with self.assertRaises(ValueError):
            mmca.simulate(THERMOSTAT, horizon=float("nan"))
        with self.assertRaises(ValueError):
            mmca.simulate(THERMOSTAT, rate=1e9)
        with self.assertRaises(ValueError):
            mmca.simulate(THERMOSTAT, params={"Heat.K": 99.0})  # outside K's declared range
        with open(THERMOSTAT, encoding="utf-8") as f:
            text = f.read()
        with self.assertRaises(ValueError):  # params need the spec file
            mmca.simulate(mmca.compile(text), params={"Heat.K": 0.4})


class ReachTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.r = mmca.reach(THERMOSTAT, horizon=10)

    def test_verdict_and_the_cli(self):
        self.assertEqual([p["verdict"] for p in self.r["properties"]], ["safe"])
        code, cli = cli_json("reach", THERMOSTAT, "--horizon", "10")
        self.assertEqual(code, 0)
        self.assertEqual(cli["properties"], self.r["properties"])
        self.assertEqual(cli["nodes"], self.r["nodes"])

    def test_segments_hull_is_the_node_bounds(self):
        seg = self.r["segments"]
        self.assertEqual(seg["columns"], ["T", "t"])
        self.assertEqual(seg["lo"].shape, seg["hi"].shape)
        self.assertTrue(np.all(seg["lo"] <= seg["hi"]))
        for k, name in enumerate(seg["node_names"]):
            mine = seg["node"] == k
            bounds = self.r["nodes"][name]["bounds"]
            self.assertAlmostEqual(seg["lo"][mine, 0].min(), bounds["T"][0], places=12)
            self.assertAlmostEqual(seg["hi"][mine, 0].max(), bounds["T"][1], places=12)

    def test_simulated_trace_lies_in_the_flowpipe(self):
        # Every simulated state lies in a segment of its node. The state only, not (t, state):
        # a loop whose entry set is contained in an earlier one is closed by that containment
        # (docs/analysis.md), so later turns have no segments of their own.
        sim = mmca.simulate(THERMOSTAT, horizon=10, trace_dt=0.05)["trace"]
        seg = self.r["segments"]
        names = seg["node_names"]
        self.assertEqual(set(sim["node"]), {"Heat", "Cool"})
        for row in sim:
            mine = seg["node"] == names.index(row["node"])
            inside = (seg["lo"][mine, 0] <= row["T"] + 1e-9) & (row["T"] - 1e-9 <= seg["hi"][mine, 0])
            self.assertTrue(inside.any(), f"T={row['T']} at t={row['t']} in {row['node']}")

    def test_bad_arguments(self):
        with self.assertRaises(ValueError):
            mmca.reach(THERMOSTAT, horizon=-1)
        with self.assertRaises(ValueError):
            mmca.reach(THERMOSTAT, max_segments=0)


class SweepTest(unittest.TestCase):
    def test_parameter_axis_against_the_cli(self):
        r = mmca.sweep(THERMOSTAT, axes=["Heat.K=0.1:0.4:4"], horizon=20)
        self.assertEqual(r["points"].shape, (4, 1))
        np.testing.assert_allclose(r["points"][:, 0], [0.1, 0.2, 0.3, 0.4])
        self.assertEqual(len(r["classes"]), 4)
        self.assertEqual(sum(r["summary"]["classes"].values()), 4)
        code, cli = cli_json("sweep", THERMOSTAT, "--axis", "Heat.K=0.1:0.4:4", "--horizon", "20")
        self.assertEqual(code, 0)
        self.assertEqual([x["class"] for x in cli["runs"]], r["classes"])
        self.assertEqual(cli["summary"], r["summary"])

    def test_bad_arguments(self):
        with self.assertRaises(ValueError):
            mmca.sweep(THERMOSTAT, sampling="random")
        with self.assertRaises(ValueError):
            mmca.sweep(THERMOSTAT, axes=["Nope.K=0:1:2"])
        with open(THERMOSTAT, encoding="utf-8") as f:
            text = f.read()
        with self.assertRaises(ValueError):
            mmca.sweep(mmca.compile(text), axes=["Heat.K=0.1:0.4:4"])


if __name__ == "__main__":
    unittest.main()
