#!/usr/bin/env bash
# Line coverage per component: build with the `coverage` preset (gcc --coverage -Og), run the
# whole suite, and print gcovr's line coverage of each component's own sources (include/ and src/;
# tests/, bench/ and examples/ are not counted), one line each, then the total.
#   scripts/coverage.sh            # configure, build, test, report
#   scripts/coverage.sh --report   # report only (after a run)
#   JOBS=1 scripts/coverage.sh     # build/test/gcov parallelism (default 2)
#   SUITES="dsl_tests compiler_tests" scripts/coverage.sh   # build and run only these suites
#                                  # (components they do not reach show "-")
# The suite's log is build-coverage/ctest.log; failing tests are listed (they still count: a
# coverage run reports what the suite executed) and the script then exits 1.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${JOBS:-2}"
out=build-coverage
status=0
if [[ "${1:-}" != "--report" ]]; then
  start=$(date +%s)
  # the commit the build compiles (the report may run later, at another HEAD)
  { git rev-parse --short HEAD; git status --porcelain --untracked-files=no | grep -q . && echo dirty; } \
    2>/dev/null | paste -sd+ >"$out.commit" || true
  cmake --preset coverage >/dev/null
  mv "$out.commit" "$out/built-at"
  suites="${SUITES:-}"
  cmake --build "$out" -j"$jobs" ${suites:+--target $suites}
  built=$(date +%s)
  find "$out" -name '*.gcda' -delete
  if ! ctest --test-dir "$out" -j"$jobs" --output-on-failure \
      ${suites:+-R "^($(tr ' ' '|' <<<"$suites")):"} >"$out/ctest.log" 2>&1; then
    status=1
  fi
  tested=$(date +%s)
  grep -E '^[0-9]+% tests passed|tests failed out of' "$out/ctest.log" || true
  sed -n '/The following tests FAILED/,$p' "$out/ctest.log"
  echo "build $((built - start)) s, tests $((tested - built)) s"
fi

# One gcovr pass over every .gcda (per-file summary), then sum per component. A file belongs to
# the longest component prefix (robots/sim/ is its own component, not part of robots/).
components="dsl compiler robots runtime robots/sim plot analysis simulation hardware report tools lsp python"
filter="($(tr ' ' '|' <<<"$components"))/(include|src)/"
gcovr -r . "$out" -j"$jobs" --filter "$filter" --json-summary "$out/coverage-summary.json" \
  2>"$out/gcovr.log" || { cat "$out/gcovr.log" >&2; exit 2; }
commit=$(cat "$out/built-at" 2>/dev/null || echo "unknown commit")
flags=$(sed -n 's/^CMAKE_CXX_FLAGS:STRING=//p' "$out/CMakeCache.txt")
/usr/bin/python3 - "$out/coverage-summary.json" "$commit" "$flags" $components <<'EOF'
import json, sys
summary, commit, flags, components = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
by_length = sorted(components, key=len, reverse=True)
rows = {c: [0, 0] for c in components}
for f in json.load(open(summary))["files"]:
    c = next(c for c in by_length if f["filename"].startswith(c + "/"))
    rows[c][0] += f["line_total"]
    rows[c][1] += f["line_covered"]
print(f"line coverage at {commit} (gcovr; gcc {flags})")
print(f"{'component':<12} {'lines':>8} {'covered':>8} {'percent':>8}")
total = [0, 0]
for c in components:
    lines, covered = rows[c]
    total[0] += lines
    total[1] += covered
    pct = f"{100.0 * covered / lines:7.1f}%" if lines else "      -"
    print(f"{c:<12} {lines:>8} {covered:>8} {pct:>8}")
print(f"{'total':<12} {total[0]:>8} {total[1]:>8} {100.0 * total[1] / total[0]:7.1f}%")
EOF
exit "$status"
