"""The golden files' update mode (scripts/update_golden.py) against the hand-written
expectations: every sample of a copy of tests/compiler/golden is stripped of its expectations
and regenerated; the regenerated ones must state what the hand-written ones state (same file,
line, column, severity, code; the hand-written text part of the message; the notes), a second
run must change nothing, and --check must pass on the result and fail on a stale sample."""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

SRC = os.environ["MMCA_SOURCE_DIR"]
EXE = os.environ["MMCA_EXE"]
SCRIPT = os.path.join(SRC, "scripts", "update_golden.py")
sys.path.insert(0, os.path.join(SRC, "scripts"))
import update_golden  # noqa: E402


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, "--mmca", EXE, *args], capture_output=True, text=True)


class UpdateGoldenTest(unittest.TestCase):
    def test_regenerated_expectations_are_the_hand_written_ones(self):
        with tempfile.TemporaryDirectory() as tmp:
            golden = os.path.join(tmp, "golden")
            shutil.copytree(os.path.join(SRC, "tests", "compiler", "golden"), golden)
            samples = sorted(os.path.join(golden, f) for f in os.listdir(golden) if f.endswith(".mmca"))
            self.assertGreaterEqual(len(samples), 20)
            originals = {}
            for path in samples:
                with open(path, encoding="utf-8") as f:
                    text = f.read()
                originals[path], body = update_golden.read_expectations(text)
                with open(path, "w", encoding="utf-8") as f:
                    f.write(body)
            p = run(*samples)
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertEqual(p.stdout.count("updated "), len(samples))
            for path in samples:
                with open(path, encoding="utf-8") as f:
                    regenerated, _ = update_golden.read_expectations(f.read())
                self.assertTrue(update_golden.satisfied(originals[path], regenerated),
                                f"{os.path.basename(path)}: {originals[path]} vs {regenerated}")
            before = {p: open(p, encoding="utf-8").read() for p in samples}
            p = run(*samples)
            self.assertEqual(p.stdout, "")
            self.assertEqual(before, {p: open(p, encoding="utf-8").read() for p in samples})
            self.assertEqual(run("--check", *samples).returncode, 0)
            # A stale expectation (a wrong column) is found by --check and left alone.
            stale = samples[0]
            lines = before[stale].splitlines(keepends=True)
            i = next(k for k, line in enumerate(lines) if line.startswith("% expect: "))
            lines[i] = re.sub(r"(\d+):(\d+): ", lambda m: f"{m[1]}:{int(m[2]) + 90}: ", lines[i], count=1)
            with open(stale, "w", encoding="utf-8") as f:
                f.write("".join(lines))
            p = run("--check", stale)
            self.assertEqual(p.returncode, 1)
            self.assertIn("stale expectations", p.stderr)

    def test_relative_line_references(self):
        exp, _ = update_golden.read_expectations(
            "a\nb\n% expect: @-1:3: error [E0001] x\n% expect-note: @-3:1: first\n")
        self.assertEqual(exp[0][1], 2)
        self.assertEqual(exp[0][6], [((1, 1), "first")])


if __name__ == "__main__":
    unittest.main()
