#!/usr/bin/env bash
# CPack's Debian packages (ctest: install:deb): cpack -G DEB builds mmca and libmmca-dev; their
# contents are the install layout under /usr, and every shared library the installed binaries
# need (readelf NEEDED, resolved to its Debian package with dpkg -S: an oracle independent of
# CPack's dpkg-shlibdeps run) is a dependency of the mmca package.
# Usage: deb_test.sh BUILD_DIR
set -euo pipefail
build=$(realpath "$1")
tmp=$(mktemp -d /tmp/mmca-deb-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "deb test: FAIL: $*" >&2; exit 1; }

(cd "$tmp" && cpack --config "$build/CPackConfig.cmake" -G DEB -B "$tmp/out" >"$tmp/cpack.log" 2>&1) \
  || { cat "$tmp/cpack.log"; fail "cpack"; }
run=$(ls "$tmp"/out/mmca_*.deb) || fail "no mmca_*.deb"
dev=$(ls "$tmp"/out/libmmca-dev_*.deb) || fail "no libmmca-dev_*.deb"
dpkg-deb -c "$run" >"$tmp/run.list"
dpkg-deb -c "$dev" >"$tmp/dev.list"
for f in ./usr/bin/mmca ./usr/share/mmca/lib/Puma560_XR4000.mmca ./usr/share/doc/mmca/README.md; do
  grep -q " $f\$" "$tmp/run.list" || fail "$f not in $(basename "$run")"
done
for f in ./usr/include/mmca/runtime/engine.hpp ./usr/lib/cmake/mmca/mmcaConfig.cmake \
         ./usr/lib/pkgconfig/mmca.pc ./usr/lib/libmmca_compiler.a; do
  grep -q " $f\$" "$tmp/dev.list" || fail "$f not in $(basename "$dev")"
done
grep -q " ./usr/include/" "$tmp/run.list" && fail "headers in the runtime package"

depends=$(dpkg-deb -f "$run" Depends)
echo "mmca Depends: $depends"
mkdir "$tmp/x"
dpkg-deb -x "$run" "$tmp/x"
for bin in "$tmp/x/usr/bin/mmca" $(find "$tmp/x" -name "_mmca*.so"); do
  for soname in $(readelf -d "$bin" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
    # awk reads all of ldconfig's output (an early exit would SIGPIPE it under pipefail)
    path=$(ldconfig -p | awk -v s="$soname" '$1 == s && !p { p = $NF } END { print p }')
    [[ -n $path ]] || fail "$soname (needed by $(basename "$bin")) not found by ldconfig"
    # merged /usr: dpkg knows a library under /lib or under /usr/lib, whichever it shipped
    pkg=$( (dpkg -S "$(realpath "$path")" 2>/dev/null || dpkg -S "$path" 2>/dev/null || true) \
          | awk -F: 'NR == 1 { print $1 } END {}')
    [[ -n $pkg ]] || fail "$path (needed by $(basename "$bin")) belongs to no package"
    [[ $depends == *"$pkg"* ]] || fail "$soname is in $pkg, which mmca does not depend on"
  done
done
# The Python module is built for one Python ABI (no shared library says so).
if grep -q "dist-packages/mmca/_mmca" "$tmp/run.list"; then
  [[ $depends == *"python3 (>= 3."*"python3 (<< 3."* ]] || fail "mmca does not pin python3 for the module"
fi
devdeps=$(dpkg-deb -f "$dev" Depends)
echo "libmmca-dev Depends: $devdeps"
for p in "mmca (= " libeigen3-dev nlohmann-json3-dev libsundials-dev libcgal-dev coinor-libipopt-dev; do
  [[ $devdeps == *"$p"* ]] || fail "libmmca-dev does not depend on $p"
done
echo "deb test: ok"
