#!/bin/sh
# Screenshots of `mmca report` and of the live view (`mmca run --monitor`) in headless Chromium.
#
#   scripts/report_screenshots.sh shot URL OUT.png [WIDTH,HEIGHT] [WAIT_MS]
#       one screenshot of a page (a file:// or http:// URL); WAIT_MS of virtual time
#       (--virtual-time-budget) lets the page's timers run first. It does not wait for network
#       frames, so it cannot show the live view running (see docs). The report's browser test
#       (tests/report/test_cli.cpp) calls this.
#   scripts/report_screenshots.sh docs [BUILD_DIR]
#       regenerates docs/img/report.png (the door sample's report, with a run) and
#       docs/img/live.png (the door sample running with --monitor, after Pull was entered) by
#       running BUILD_DIR/bin/report_tests "[browser]" (default build/), which takes them.
#
# Exit status: 0 written, 1 Chromium or the tests failed (the message says which), 2 usage.
# Chromium runs with the flags a root container needs, bounded by `timeout`, with a profile
# of its own in a temporary directory (removed on exit).
set -eu

CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
ROOT=$(cd "$(dirname "$0")/.." && pwd)

usage() {
  sed -n '2,15p' "$0" >&2
  exit 2
}

# shot URL OUT [W,H] [WAIT_MS]
shot() {
  url=$1 out=$2 size=${3:-1200,1800} wait_ms=${4:-0}
  [ -x "$CHROMIUM" ] || { echo "report_screenshots: $CHROMIUM is missing (scripts/bootstrap.sh installs it)" >&2; exit 1; }
  profile=$(mktemp -d /tmp/mmca-shot-XXXXXX)
  budget=""
  [ "$wait_ms" -gt 0 ] && budget="--virtual-time-budget=$wait_ms"
  tmp="$out.tmp.$$.png"
  if ! timeout -k 5 90 "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-quic \
      --no-first-run --disable-background-networking --disable-component-update --disable-sync \
      --hide-scrollbars --user-data-dir="$profile" --window-size="$size" $budget \
      --screenshot="$tmp" "$url" >/dev/null 2>&1 || [ ! -s "$tmp" ]; then
    rm -rf "$profile" "$tmp"
    echo "report_screenshots: chromium could not take a screenshot of $url" >&2
    exit 1
  fi
  rm -rf "$profile"
  mv "$tmp" "$out"  # same directory: the PNG appears whole or not at all
  echo "wrote $out"
}

# Both pictures come from the browser tests: the report's through `shot` above, the live
# view's over the DevTools protocol while the door sample runs (`--screenshot` fires at the
# page's load, before the first WebSocket frame, so it cannot show a running automaton).
docs() {
  build=${1:-$ROOT/build}
  tests="$build/bin/report_tests"
  [ -x "$tests" ] || { echo "report_screenshots: $tests is missing (build first)" >&2; exit 1; }
  rm -f "$build/report.png" "$build/live.png"
  (cd "$build" && "$tests" "[browser]") >&2 ||
    { echo "report_screenshots: the browser tests failed" >&2; exit 1; }
  for f in report.png live.png; do
    [ -s "$build/$f" ] || { echo "report_screenshots: no $build/$f" >&2; exit 1; }
    cp "$build/$f" "$ROOT/docs/img/$f.tmp.$$" && mv "$ROOT/docs/img/$f.tmp.$$" "$ROOT/docs/img/$f"
    echo "wrote $ROOT/docs/img/$f"
  done
}

[ $# -ge 1 ] || usage
cmd=$1
shift
case "$cmd" in
  shot) [ $# -ge 2 ] || usage; shot "$@" ;;
  docs) docs "$@" ;;
  *) usage ;;
esac
