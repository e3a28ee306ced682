#!/bin/sh
# Fails when a Catch2 test case name holds a ';' (tests/CMakeLists.txt says why), naming it.
status=0
for suite in "$@"; do
  bad=$("$suite" --list-test-names-only | grep -F ';')
  if [ -n "$bad" ]; then
    echo "$(basename "$suite"): test case name with ';' (ctest splits it and runs nothing): $bad"
    status=1
  fi
done
[ $# -gt 0 ] || { echo "no suites given"; exit 1; }
exit $status
