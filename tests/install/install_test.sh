#!/usr/bin/env bash
# The installed MMCA, tried as a user would (ctest: install:prefix):
#   1. cmake --install into a temporary prefix (stripped, as the .deb is);
#   2. no path of the source or build tree in what was installed;
#   3. a consumer project (consumer/) builds with find_package(mmca CONFIG), registers its own
#      primitive and runs a spec on the simulator: End after 25 cycles at 100 Hz (0.25 s);
#   4. a program built with `pkg-config --cflags --libs mmca` compiles the door sample;
#   5. the prefix is moved (relocated) and, with the source tree hidden (a private mount
#      namespace puts an empty tmpfs over it), the installed mmca checks, verifies and runs the
#      door sample and the installed Python module compiles and verifies it.
# Usage: install_test.sh SOURCE_DIR BUILD_DIR PYTHON
set -euo pipefail
src=$(realpath "$1") build=$(realpath "$2") python=${3:-/usr/bin/python3}
tmp=$(mktemp -d /tmp/mmca-install-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "install test: FAIL: $*" >&2; exit 1; }
step() { echo "install test: $*" >&2; }

# A --coverage build (the coverage preset) installs instrumented code: its programs name their
# .gcda counter files by absolute path, and its static archives need gcov at link time.
coverage=()
if grep -q -- '--coverage' "$build/CMakeCache.txt"; then coverage=(--coverage); fi

prefix=$tmp/prefix
step "installing into $prefix"
cmake --install "$build" --prefix "$prefix" --strip >"$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
for f in bin/mmca share/mmca/lib/Puma560_XR4000.mmca include/mmca/compiler/compiler.hpp \
         include/mmca/runtime/engine.hpp lib/libmmca_runtime.a lib/cmake/mmca/mmcaConfig.cmake \
         lib/cmake/mmca/mmcaTargets.cmake lib/pkgconfig/mmca.pc \
         share/doc/mmca/examples/door_opening/door.mmca share/doc/mmca/language.md; do
  [[ -e $prefix/$f ]] || fail "not installed: $f"
done

step "no source or build path in the installed files"
# The static archives keep their debug information (the compile directory in DWARF) for the
# consumer's debugger; every other file (executables, the Python module, CMake/pkg-config/Python
# text) must be free of the source tree.
# In a coverage build the .gcda paths, and only those, are allowed.
grep -rlF --exclude='*.a' "$src" "$prefix" >"$tmp/named" || true
if [[ ${#coverage[@]} -gt 0 ]]; then
  while read -r f; do
    if strings "$f" | grep -F "$src" | grep -qv '\.gcda$'; then echo "$f"; fi
  done <"$tmp/named" >"$tmp/leaks"
else
  cp "$tmp/named" "$tmp/leaks"
fi
if [[ -s $tmp/leaks ]]; then
  cat "$tmp/leaks" >&2
  fail "the files above name $src"
fi

step "consumer project: find_package(mmca CONFIG)"
cmake -S "$src/tests/install/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_EXE_LINKER_FLAGS="${coverage[*]}" >"$tmp/consumer.log" 2>&1 || { cat "$tmp/consumer.log"; fail "consumer configure"; }
cmake --build "$tmp/consumer" >>"$tmp/consumer.log" 2>&1 || { cat "$tmp/consumer.log"; fail "consumer build"; }
out=$("$tmp/consumer/consumer") || fail "consumer run: $out"
# Countdown fires on its 25th jump() call; the 100 Hz automaton asks jump() first 10 ms in
# (docs/runtime.md: the door sample's End_Position "at the first jump(), 10 ms in"), then every
# 10 ms: End is taken at 25 * 0.01 s.
[[ $out == "stop all_ended node End end 0.250000" ]] || fail "consumer printed '$out'"

step "pkg-config --cflags --libs mmca"
cat >"$tmp/pc.cpp" <<'CPP'
#include <cstdio>
#include "mmca/compiler/compiler.hpp"
int main(int argc, char** argv) {
  mmca::compiler::Options o;
  o.robot_lib_dir = argv[2];
  auto r = mmca::compiler::compile_file(argv[1], o);
  std::printf("%zu nodes, %zu types\n", r.node_count, r.type_count);
  return r.program ? 0 : 1;
}
CPP
flags=$(PKG_CONFIG_PATH=$prefix/lib/pkgconfig pkg-config --cflags --libs mmca) || fail "pkg-config"
# shellcheck disable=SC2086
g++ -O0 "${coverage[@]}" -o "$tmp/pc" "$tmp/pc.cpp" $flags || fail "building with pkg-config flags: $flags"
out=$("$tmp/pc" "$src/examples/door_opening/door.mmca" \
      "$(PKG_CONFIG_PATH=$prefix/lib/pkgconfig pkg-config --variable=robotlibdir mmca)")
[[ $out == "3 nodes, 3 types" ]] || fail "pkg-config program printed '$out'"

step "relocated prefix, source tree hidden"
moved=$tmp/moved
mv "$prefix" "$moved"
cp "$src/examples/door_opening/door.mmca" "$tmp/door.mmca"
pydir=$(ls -d "$moved"/lib/python3*/dist-packages 2>/dev/null | head -1 || true)
cat >"$tmp/hidden.sh" <<SH
set -eu
if [ -n "\${HIDE:-}" ]; then
  mount -t tmpfs none "$src"
  [ ! -e "$src/robots" ] || { echo "source still visible" >&2; exit 1; }
fi
cd "$tmp"
"$moved/bin/mmca" check door.mmca
"$moved/bin/mmca" verify door.mmca --format json >verify.json
"$moved/bin/mmca" run door.mmca --init ex=0.004 --format json >run.json
if [ -n "$pydir" ]; then
  PYTHONPATH="$pydir" "$python" -c "
import mmca
p = mmca.compile('door.mmca')
assert [n.name for n in p.nodes] == ['Approach', 'Grasp', 'Pull'], p.nodes
assert mmca.verify(p)['gate'] == 'passed'
assert mmca.robot_lib_dir.startswith('$moved'), mmca.robot_lib_dir
print('python ok')"
fi
SH
if unshare -rm true 2>/dev/null; then
  HIDE=1 unshare -rm sh "$tmp/hidden.sh" >"$tmp/hidden.log" 2>&1 || { cat "$tmp/hidden.log"; fail "hidden-source run"; }
else
  step "warning: no user namespaces (unshare -rm): relocated prefix only, source tree visible"
  sh "$tmp/hidden.sh" >"$tmp/hidden.log" 2>&1 || { cat "$tmp/hidden.log"; fail "relocated run"; }
fi
"$python" - "$tmp" <<'PY' || fail "run/verify output"
import json, sys, os
d = sys.argv[1]
run = json.load(open(os.path.join(d, "run.json")))
ver = json.load(open(os.path.join(d, "verify.json")))
# The same door run as tests/sim: the servo error starts inside Tolerance (End_Position at the
# first jump, 10 ms in), grasp 1 s, pull (pi/2)/0.5 s.
assert run["final_node"] == "End", run["final_node"]
assert [t["to"] for t in run["transitions"]] == ["Grasp", "Pull", "End"], run["transitions"]
assert abs(run["transitions"][0]["t"] - 0.01) < 1e-9, run["transitions"][0]
assert ver["gate"] == "passed", ver["gate"]
PY
if [[ -n $pydir ]]; then grep -q "python ok" "$tmp/hidden.log" || fail "python: $(cat "$tmp/hidden.log")"; fi
step "ok"
