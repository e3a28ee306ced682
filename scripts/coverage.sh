#!/usr/bin/env bash
# Line coverage per component: build with the `coverage` preset, run the whole suite, and print
# gcovr's line coverage of each component's sources (one line each, then the total).
#   scripts/coverage.sh            # configure, build, test, report
#   scripts/coverage.sh --report   # report only (after a run)
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ "${1:-}" != "--report" ]]; then
  cmake --preset coverage >/dev/null
  cmake --build build-coverage -j2
  find build-coverage -name '*.gcda' -delete
  ctest --test-dir build-coverage -j2 --output-on-failure || true
fi
printf '%-12s %8s %8s %7s\n' component lines covered percent
for c in dsl compiler analysis runtime robots tools sim reach simulation hardware plot report lsp; do
  [[ -d "$c" ]] || continue
  gcovr -r . build-coverage --filter "$c/" --exclude '.*tests/.*' --json-summary - 2>/dev/null |
    /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); print("%-12s %8d %8d %6.1f%%" % (sys.argv[1], d["line_total"], d["line_covered"], d["line_percent"]))' "$c"
done
gcovr -r . build-coverage --exclude '.*tests/.*' --exclude '.*bench/.*' --print-summary -o /dev/null 2>/dev/null | grep -i '^lines'
