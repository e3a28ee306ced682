#!/usr/bin/env python3
"""clang-tidy over the whole tree in unity batches: what `cmake --build build-tidy` checks, faster.

The tidy preset runs clang-tidy once per compile command (5-45 s each, mostly parsing Eigen, CGAL
and nlohmann/json). This script reads the preset's compile database, groups the sources of each
target that share one command line (same flags, include paths and defines), and checks up to
--batch of them in one translation unit that #includes them, with that command line:

* .clang-tidy is the configuration (passed explicitly), so the checks, WarningsAsErrors and
  HeaderFilterRegex are the preset's; the filter matches every component's src/ and tests/, so a
  finding inside an included source is reported at its own file and line.
* A source compiled by several targets is checked once for each distinct set of the -D macros
  that its own text names (tests/hardware/driver_lib.cpp with and without MMCA_TEST_BAD_ABI),
  otherwise once.
* A batch that does not compile as one TU (two sources defining the same internal name) is
  checked again file by file with each file's own command, and the clash is reported: nothing is
  skipped.
* The one suppression is on the batch file's own `#include "x.cpp"` lines
  (bugprone-suspicious-include fires on them; they are this script's, not the tree's).

Usage: scripts/tidy.py [-p BUILD_DIR] [--batch N] [--jobs J] [REGEX]
  REGEX selects sources by path (re.search); default all. Exit 0 when there is no finding, 1 when
  there are findings, 2 on a usage or setup error. Findings are printed as clang-tidy prints them
  (deduplicated), then a count per check, the time and the number of sources checked.
"""
import argparse
import collections
import fcntl
import json
import os
import re
import resource
import shlex
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

DIAG = re.compile(r"^(/[^:]+):(\d+):(\d+): (warning|error): (.*) \[([^\]]+)\]$")


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("-p", dest="build", default="build-tidy", help="tidy preset's build dir")
    p.add_argument("--batch", type=int, default=8, help="sources per translation unit (1 = per file)")
    p.add_argument("--jobs", type=int, default=2, help="clang-tidy processes at once")
    p.add_argument("--clang-tidy", default="clang-tidy-14")
    p.add_argument("regex", nargs="?", default="", help="only sources whose path matches")
    return p.parse_args()


def split_entry(e):
    """(argv without the source, -c and -o, the source path) of a compile database entry."""
    argv = e["arguments"] if "arguments" in e else shlex.split(e["command"])
    src = os.path.normpath(os.path.join(e["directory"], e["file"]))
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a == "-o":
            skip = True
        elif a == "-c" or os.path.normpath(os.path.join(e["directory"], a)) == src:
            continue
        else:
            out.append(a)
    return out, src


def target_of(e):
    m = re.search(r"CMakeFiles/([^/]+)\.dir/", e.get("output", "") or e.get("command", ""))
    return m.group(1) if m else "target"


def plan(db, regex, batch):
    """Batches: (name, directory, argv, [sources]); and the single-file entry of each source."""
    seen, groups, single = set(), collections.OrderedDict(), {}
    text_cache = {}
    for e in db:
        argv, src = split_entry(e)
        if regex and not re.search(regex, src):
            continue
        if src not in text_cache:
            with open(src, encoding="utf-8", errors="replace") as f:
                text_cache[src] = f.read()
        named = tuple(sorted(a for a in argv if a.startswith("-D") and
                             re.split("[=]", a[2:])[0] in text_cache[src]))
        if (src, named) in seen:
            continue
        seen.add((src, named))
        key = (e["directory"], tuple(argv))
        groups.setdefault(key, (target_of(e), []))[1].append(src)
        single.setdefault((src, key), None)
    batches, count = [], collections.Counter()
    for (directory, argv), (target, srcs) in groups.items():
        for i in range(0, len(srcs), batch):
            count[target] += 1
            name = f"{target}_{count[target]}"
            batches.append((name, directory, list(argv), srcs[i:i + batch]))
    return batches


def write_batch(tidy_dir, name, directory, argv, srcs):
    path = os.path.join(tidy_dir, name + ".cpp")
    lines = ["// A clang-tidy batch of scripts/tidy.py (generated): these sources as one TU.\n"]
    for s in srcs:
        lines.append("// NOLINTNEXTLINE(bugprone-suspicious-include): the batch includes its sources\n")
        lines.append(f'#include "{s}"\n')
    with open(path, "w", encoding="utf-8") as f:
        f.writelines(lines)
    return {"directory": directory, "file": path, "arguments": argv + ["-c", path]}


def run_tidy(args, tidy_dir, src_dir, path):
    cmd = ["nice", "-n", "15", args.clang_tidy, "-p", tidy_dir, "--quiet",
           f"--config-file={os.path.join(src_dir, '.clang-tidy')}",
           "--extra-arg=-Wno-unknown-warning-option", path]
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) as p:
        out = p.stdout.read()
        _, status, usage = os.wait4(p.pid, 0)  # this child's own CPU time, whatever the load
        p.returncode = os.waitstatus_to_exitcode(status)
    return p.returncode, out, usage.ru_utime + usage.ru_stime


def diagnostics(output):
    """[(file, line, col, check, full text of the diagnostic with its notes)]"""
    found, current = [], None
    for line in output.splitlines():
        m = DIAG.match(line)
        if m:
            check = m.group(6).split(",")[0]
            current = [m.group(1), int(m.group(2)), int(m.group(3)), check, line]
            found.append(current)
        elif current is not None and not re.match(r"^\d+ (warnings?|errors?) ", line) \
                and not line.startswith(("Suppressed ", "Use -header-filter", "Error while")):
            current[4] += "\n" + line
    return [tuple(f) for f in found]


def main():
    args = parse_args()
    src_dir = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    build = os.path.abspath(args.build)
    db_path = os.path.join(build, "compile_commands.json")
    if not os.path.exists(db_path):
        print(f"tidy.py: {db_path} missing: run `cmake --preset tidy` first", file=sys.stderr)
        return 2
    with open(db_path, encoding="utf-8") as f:
        db = json.load(f)
    tidy_dir = os.path.join(build, "tidy-batches")
    os.makedirs(tidy_dir, exist_ok=True)
    lock = open(os.path.join(tidy_dir, ".lock"), "w")  # noqa: SIM115 (held until exit)
    try:  # one run per build dir: a second one would rewrite the batches under the first
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        print(f"tidy.py: another run uses {tidy_dir}", file=sys.stderr)
        return 2
    batches = plan(db, args.regex, max(1, args.batch))
    if not batches:
        print("tidy.py: no source matches", file=sys.stderr)
        return 2
    entries, singles = [], {}
    for name, directory, argv, srcs in batches:
        entries.append(write_batch(tidy_dir, name, directory, argv, srcs))
        for k, s in enumerate(srcs):  # each source's own entry, for the file-by-file fallback
            single = f"{name}.{k}"
            entries.append(write_batch(tidy_dir, single, directory, argv, [s]))
            singles.setdefault(name, []).append(single)
    with open(os.path.join(tidy_dir, "compile_commands.json"), "w", encoding="utf-8") as f:
        json.dump(entries, f, indent=1)

    n_src = sum(len(b[3]) for b in batches)
    print(f"tidy.py: {n_src} sources in {len(batches)} batches (up to {args.batch} each), "
          f"{args.jobs} at once", file=sys.stderr)
    t0 = time.time()
    done = [0]
    clashes = []

    def check(batch):
        name, _, _, srcs = batch
        s = time.time()
        _, out, cpu = run_tidy(args, tidy_dir, src_dir, os.path.join(tidy_dir, name + ".cpp"))
        found = diagnostics(out)
        if any(d[3] == "clang-diagnostic-error" for d in found) and len(srcs) > 1:
            first = next(d for d in found if d[3] == "clang-diagnostic-error")
            clashes.append(f"{name}: does not compile as one TU ({first[4].splitlines()[0]}); "
                           "checked file by file")
            found = []
            for single in singles[name]:
                _, o, c = run_tidy(args, tidy_dir, src_dir, os.path.join(tidy_dir, single + ".cpp"))
                found += diagnostics(o)
                cpu += c
        done[0] += 1
        with open(os.path.join(tidy_dir, name + ".log"), "w", encoding="utf-8") as f:
            f.write(out)
        print(f"[{done[0]}/{len(batches)}] {name} ({len(srcs)} sources) {time.time() - s:.0f} s "
              f"wall, {cpu:.0f} s CPU, "
              f"{len(found)} diagnostics, {time.time() - t0:.0f} s so far", file=sys.stderr,
              flush=True)
        return found

    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        results = list(pool.map(check, batches))
    unique = {}
    for found in results:
        for d in found:
            unique.setdefault(d[:4], d[4])
    for key in sorted(unique):
        print(unique[key])
    per_check = collections.Counter(k[3] for k in unique)
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    for c in clashes:
        print(f"note: {c}", file=sys.stderr)
    for check_name, n in per_check.most_common():
        print(f"{n:5d} {check_name}")
    print(f"tidy.py: {len(unique)} findings in {n_src} sources ({len(batches)} batches, "
          f"{len(clashes)} checked file by file); {time.time() - t0:.0f} s wall, "
          f"{cpu.ru_utime + cpu.ru_stime:.0f} s CPU")
    return 1 if unique else 0


if __name__ == "__main__":
    sys.exit(main())
