"""mmca.compile / check / verify against `mmca check|verify --format json`."""
import os
import tempfile
import unittest

import mmca
from util import DOOR, DOOR_VERIFIED, SRC, cli_json, read


class CompileTest(unittest.TestCase):
    def test_door_program(self):
        p = mmca.compile(DOOR)
        code, cli = cli_json("check", DOOR)
        self.assertEqual(code, 0)
        self.assertEqual(len(p.nodes), cli["nodes"])
        self.assertEqual(len(p.variables), cli["variables"])
        self.assertEqual(len(p.types), cli["types"])
        self.assertEqual([n.name for n in p.nodes], ["Approach", "Grasp", "Pull"])
        self.assertEqual(p.initial_node, "Approach")
        self.assertEqual(p.interface, "Puma560_XR4000")
        grasp = p.nodes[1]
        self.assertEqual(grasp.type, "Grasp_Object")
        self.assertEqual(grasp.transitions, {"Got_Grip": "Pull", "Lost_Grip": "Approach"})
        pull = p.nodes[2].params
        self.assertAlmostEqual(pull["Angle"], 3.141592653589793 / 2, places=15)  # 90 deg in SI
        self.assertEqual(pull["Radius"], 0.8)
        self.assertEqual(p.nodes[0].params["Object"], "Door_Handle")
        servo = next(t for t in p.types if t.name == "Visual_Servo")
        gain = next(d for d in servo.params if d.name == "Gain")
        self.assertEqual((gain.unit, gain.range, gain.has_default), ("1/s", (0.1, 20.0), True))
        self.assertEqual(servo.events, ["End_Position", "Out_Of_Reach"])
        self.assertEqual(servo.fault_events, ["Out_Of_Reach"])
        self.assertEqual({c["name"]: c["rate_hz"] for c in p.channels}, {"arm": 100.0, "platform": 10.0})
        self.assertTrue(mmca.robot_lib_dir.endswith(os.path.join("share", "mmca", "lib")) or
                        os.path.isfile(os.path.join(mmca.robot_lib_dir, "Puma560_XR4000.mmca")))

    def test_text_and_ir_round_trip(self):
        text = read(DOOR)
        from_text = mmca.compile(text, name="door.mmca")
        self.assertEqual(len(from_text.nodes), 3)
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "door.ir.json")
            from_text.write(out)
            again = mmca.load_ir(out)
            self.assertEqual(again.to_dict()["nodes"], from_text.to_dict()["nodes"])
            self.assertEqual([n.name for n in mmca.compile(out).nodes], ["Approach", "Grasp", "Pull"])
            with open(os.path.join(d, "bad.ir.json"), "w") as f:
                f.write("{\"schema_version\": 99}")
            with self.assertRaises(ValueError):
                mmca.load_ir(os.path.join(d, "bad.ir.json"))

    def test_diagnostics_match_the_cli(self):
        text = read(DOOR).replace("= Pull;", "= Pul;").replace("[Ready]", "[Redy]")
        with tempfile.TemporaryDirectory() as d:
            bad = os.path.join(d, "bad.mmca")
            with open(bad, "w", encoding="utf-8") as f:
                f.write(text)
            code, cli = cli_json("check", bad)
            self.assertEqual(code, 1)
            with self.assertRaises(mmca.CompileError) as caught:
                mmca.compile(bad)
            got = caught.exception.diagnostics
            want = cli["diagnostics"]
            self.assertEqual(len(got), len(want))
            for g, w in zip(got, want):
                self.assertIsInstance(g, mmca.Diagnostic)
                self.assertEqual((g.severity, g.code, g.message, g.file, g.line, g.column, g.end_line, g.end_column),
                                 (w["severity"], w["code"], w["message"], w["file"], w["line"], w["column"],
                                  w["end_line"], w["end_column"]))
                self.assertEqual([n.message for n in g.notes], [n["message"] for n in w["notes"]])
            self.assertIn("Redy", str(caught.exception))
            self.assertEqual(len(mmca.check(bad)), len(want))

    def test_bad_input(self):
        with self.assertRaises(mmca.CompileError) as caught:
            mmca.compile(os.path.join(SRC, "no", "such.mmca"))
        self.assertTrue(caught.exception.diagnostics[0].is_error)
        with self.assertRaises(TypeError):
            mmca.compile(42)
        missing = mmca.check("INTERFACE = Nowhere; INITNODE = A;\n", use_mmca_path=False)
        self.assertIn("E0301", [d.code for d in missing])

    def test_verify_matches_the_cli(self):
        for spec in (DOOR, DOOR_VERIFIED):
            report = mmca.verify(spec)
            code, cli = cli_json("verify", spec)
            self.assertEqual(report["gate"], cli["gate"], spec)
            self.assertEqual(report["gate"] == "passed", code == 0)
            self.assertEqual(report["findings"], cli["findings"])
            self.assertEqual(report["properties"], cli["properties"])
            self.assertEqual([p["name"] for p in report["passes"]], [p["name"] for p in cli["passes"]])
        with self.assertRaises(ValueError):
            mmca.verify(DOOR, rate=-1)


if __name__ == "__main__":
    unittest.main()
