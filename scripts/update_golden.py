#!/usr/bin/env python3
"""Update mode of the diagnostics golden files (tests/compiler/golden/*.mmca), as lit's and
Carbon's autoupdate: rewrites each sample's `% expect:` / `% expect-note:` lines from what
`mmca check --format json` reports now, so a changed message is one command, then a review of the
diff.

    scripts/update_golden.py [--mmca build/bin/mmca] [--check] [FILE.mmca ...]

The expectations are written as one block at the end of the sample, with absolute LINE:COL (the
format test_golden.cpp reads; hand-written ones may also use @+N / @-N, relative to their own
line). Other comment lines stay where they are. A diagnostic at the end of the file moves with
the block, so a sample is compiled again until its expectations are a fixed point. --check
changes nothing and exits 1 when some sample's expectations are not what the compiler says.
"""
import argparse
import json
import os
import re
import subprocess
import sys

ROOT = os.path.realpath(os.path.join(os.path.dirname(__file__), ".."))
GOLDEN = os.path.join(ROOT, "tests", "compiler", "golden")
EXPECT = re.compile(r"^% expect: (?:(\S+\.mmca):)?(@?[+-]?\d+):(\d+): (error|warning) \[(\w+)\]\s*(.*?)\s*$")
NOTE = re.compile(r"^% expect-note: (?:(@?[+-]?\d+):(\d+): )?(.*?)\s*$")


def resolve(ref, at):
    """LINE, or @+N / @-N relative to line `at` (1-based)."""
    return at + int(ref[1:]) if ref.startswith("@") else int(ref)


def read_expectations(text):
    """The sample's expectations as (file, line, col, severity, code, text, notes) tuples, and
    the text without its expectation lines."""
    out, kept = [], []
    for n, line in enumerate(text.splitlines(), start=1):
        m = EXPECT.match(line)
        if m:
            out.append([m[1] or "", resolve(m[2], n), int(m[3]), m[4], m[5], m[6], []])
            continue
        m = NOTE.match(line)
        if m and out:
            loc = (resolve(m[1], n), int(m[2])) if m[1] else None
            out[-1][6].append((loc, m[3]))
            continue
        if line.startswith("% expect"):
            raise ValueError(f"line {n}: malformed expectation: {line}")
        kept.append(line)
    return out, "\n".join(kept).rstrip("\n") + "\n"


def diagnostics(mmca, path):
    env = dict(os.environ, MMCA_PATH="")  # deterministic: the environment plays no part
    lib = os.path.join(os.path.dirname(path), "lib")  # the samples' library, as test_golden.cpp
    p = subprocess.run([mmca, "check", path, "--lib", lib, "--format", "json"],
                       capture_output=True, text=True, env=env)
    try:
        return json.loads(p.stdout)["diagnostics"]
    except (ValueError, KeyError):
        raise RuntimeError(f"{path}: mmca check gave no JSON (exit {p.returncode}): {p.stderr}")


def expectation_lines(diags, sample):
    lines = []
    for d in diags:
        same = os.path.realpath(d["file"]) == os.path.realpath(sample) if d["file"] else True
        prefix = "" if same else os.path.basename(d["file"]) + ":"
        lines.append(f"% expect: {prefix}{d['line']}:{d['column']}: {d['severity']} [{d['code']}] "
                     f"{d['message']}".rstrip())
        for note in d["notes"]:
            located = note.get("line", 0) > 0 and note.get("file") and \
                os.path.realpath(note["file"]) == os.path.realpath(sample)
            loc = f"{note['line']}:{note['column']}: " if located else ""
            lines.append(f"% expect-note: {loc}{note['message']}".rstrip())
    return lines


def regenerate(mmca, path):
    """The sample's text with its expectations regenerated (a fixed point: the block itself
    can move an end-of-file diagnostic)."""
    with open(path, encoding="utf-8") as f:
        original = f.read()
    _, body = read_expectations(original)
    text = original
    # The probe sits beside the sample (its IMPORTs are relative), named so that no *.mmca
    # listing (the golden test's) sees it.
    probe = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".probe")
    try:
        for _ in range(4):
            with open(probe, "w", encoding="utf-8") as f:
                f.write(text)
            block = expectation_lines(diagnostics(mmca, probe), probe)
            new = body + "".join(line + "\n" for line in block)
            if new == text:
                return new
            text = new
    finally:
        if os.path.exists(probe):
            os.remove(probe)
    raise RuntimeError(f"{path}: the expectations do not settle")


def satisfied(old, new):
    """True when the sample's expectations (`old`, texts may be parts of the messages, as the
    test reads them) state exactly the diagnostics `new` lists."""
    if len(old) != len(new):
        return False
    unused = list(old)
    for n in new:
        for o in unused:
            if (os.path.basename(o[0]), o[1:5]) == (os.path.basename(n[0]), n[1:5]) and o[5] in n[5] \
                    and all(any(t in nt and (loc is None or loc == nloc) for nloc, nt in n[6])
                            for loc, t in o[6]):
                unused.remove(o)
                break
        else:
            return False
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="*", help="samples (default: every tests/compiler/golden/*.mmca)")
    ap.add_argument("--mmca", default=os.path.join(ROOT, "build", "bin", "mmca"))
    ap.add_argument("--check", action="store_true", help="change nothing; exit 1 on a difference")
    args = ap.parse_args()
    args.mmca = os.path.abspath(args.mmca)
    files = [os.path.abspath(f) for f in args.files] or \
        sorted(os.path.join(GOLDEN, f) for f in os.listdir(GOLDEN) if f.endswith(".mmca"))
    stale = []
    for path in files:
        with open(path, encoding="utf-8") as f:
            old = f.read()
        new = regenerate(args.mmca, path)
        if satisfied(read_expectations(old)[0], read_expectations(new)[0]):
            continue
        stale.append(path)
        if not args.check:
            tmp = path + ".tmp"
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(new)
            os.replace(tmp, path)
            print(f"updated {os.path.relpath(path, ROOT)}")
    if args.check and stale:
        for p in stale:
            print(f"stale expectations: {os.path.relpath(p, ROOT)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
