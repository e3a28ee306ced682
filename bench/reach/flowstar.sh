#!/usr/bin/env bash
# Builds Flow* (github chenxin415/flowstar, its flowstar-toolbox library) from a source folder
# and runs the benchmark models of bench/reach/ in its C++ API, printing one line per model:
#   flowstar <model> <seconds> <segments> <width of the final bound of the first variable> <verdict>
#   bench/reach/flowstar.sh SRC_DIR [WORK_DIR]
# SRC_DIR holds flowstar-toolbox/ (e.g. `git --git-dir=.../flowstar/.git archive HEAD
# flowstar-toolbox | tar -x -C SRC_DIR`). Needs Debian's libmpfr-dev libgsl-dev libglpk-dev
# bison flex (scripts/bootstrap.sh). Nothing is committed or installed: the build goes to WORK_DIR.
set -euo pipefail
src=$(cd "${1:?usage: flowstar.sh SRC_DIR [WORK_DIR]}" && pwd)
work=${2:-/tmp/mmca-flowstar}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"
if [[ ! -f "$work/toolbox/libflowstar.a" ]]; then
  rm -rf "$work/toolbox" && cp -r "$src/flowstar-toolbox" "$work/toolbox"
  printf 'GMP_HOME = /usr/include\nGMP_LIB_HOME = /usr/lib/x86_64-linux-gnu\n' > "$work/toolbox/makefile.local"
  echo "flowstar.sh: building Flow* in $work/toolbox" >&2
  make -C "$work/toolbox" -j2 lib CXX="g++ -w" >"$work/build.log" 2>&1 ||
    { tail -20 "$work/build.log" >&2; exit 2; }
fi
for model in "$here"/flowstar_*.cpp; do
  name=$(basename "$model" .cpp)
  exe="$work/$name"
  if [[ ! -x "$exe" || "$model" -nt "$exe" ]]; then
    g++ -w -O3 -std=c++11 -I "$work/toolbox" -o "$exe" "$model" -L "$work/toolbox" \
      -lflowstar -lmpfr -lgmp -lgsl -lgslcblas -lm -lglpk
  fi
  (cd "$work" && "$exe")
done
