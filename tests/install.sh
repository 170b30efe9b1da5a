#!/usr/bin/env bash
# tests/install.sh: install the build tree into a scratch prefix, then build and run a small
# program against the installed copy, once through pkg-config and once through
# find_package(vtm) (both vtm::vtm and vtm::vtm_static). Also checks that libvtm.so
# exports no SUNDIALS or KLU symbols (they are linked in statically and must stay hidden).
#
# Run by ctest, which sets VTM_BUILD_DIR (and VTM_C_FLAGS, e.g. the sanitizer flags of
# build-asan, so the test program is built the same way as the library).
set -euo pipefail

BUILD=${VTM_BUILD_DIR:?VTM_BUILD_DIR is not set (run this through ctest)}
CFLAGS_EXTRA=${VTM_C_FLAGS:-}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/vtm-install-test.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
PREFIX=$TMP/prefix

echo "== cmake --install $BUILD --prefix $PREFIX"
cmake --install "$BUILD" --prefix "$PREFIX" >"$TMP/install.log"

pc=$(find "$PREFIX" -name vtm.pc | head -n 1)
[ -n "$pc" ] || { echo "FAIL: no vtm.pc installed"; exit 1; }
libdir=$(dirname "$(dirname "$pc")")
[ -f "$libdir/libvtm.so.0" ] || { echo "FAIL: $libdir/libvtm.so.0 missing"; exit 1; }

echo "== exported symbols of libvtm.so"
leaked=$(nm -D --defined-only "$libdir/libvtm.so.0" | awk '{print $3}' \
         | grep -E '^(IDA|N_V|SUN|SM_|klu_|amd_|colamd_|btf_|sun)' || true)
if [ -n "$leaked" ]; then
    echo "FAIL: libvtm.so exports solver symbols:"; echo "$leaked" | head; exit 1
fi

cat >"$TMP/hello.c" <<'C'
#include <stdio.h>
#include <vtm/vtm.h>
int main(void)
{
    const char *v = vtm_version();
    printf("%s\n", v ? v : "(null)");
    return v && *v ? 0 : 1;
}
C

echo "== pkg-config"
export PKG_CONFIG_PATH="$(dirname "$pc")"
version=$(pkg-config --modversion vtm)
# shellcheck disable=SC2046  # word splitting of the pkg-config flags is intended
cc $CFLAGS_EXTRA -o "$TMP/hello_pc" "$TMP/hello.c" $(pkg-config --cflags --libs vtm) \
    -Wl,-rpath,"$libdir"
out=$("$TMP/hello_pc")
echo "hello_pc: vtm_version() = $out (pkg-config says $version)"
case "$out" in *"$version"*) ;; *) echo "FAIL: version mismatch"; exit 1 ;; esac

echo "== find_package(vtm)"
mkdir -p "$TMP/consumer"
cp "$TMP/hello.c" "$TMP/consumer/hello.c"
cat >"$TMP/consumer/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.25)
project(vtm_consumer C)
find_package(vtm 0.1 REQUIRED)
add_executable(hello_shared hello.c)
target_link_libraries(hello_shared PRIVATE vtm::vtm)
add_executable(hello_static hello.c)
target_link_libraries(hello_static PRIVATE vtm::vtm_static)
CM
cmake -S "$TMP/consumer" -B "$TMP/consumer/build" -DCMAKE_PREFIX_PATH="$PREFIX" \
      -DCMAKE_C_FLAGS="$CFLAGS_EXTRA" >"$TMP/consumer.log" 2>&1 \
    || { cat "$TMP/consumer.log"; echo "FAIL: consumer configure"; exit 1; }
cmake --build "$TMP/consumer/build" >>"$TMP/consumer.log" 2>&1 \
    || { cat "$TMP/consumer.log"; echo "FAIL: consumer build"; exit 1; }
for exe in hello_shared hello_static; do
    out=$("$TMP/consumer/build/$exe")
    echo "$exe: vtm_version() = $out"
done
if ldd "$TMP/consumer/build/hello_static" | grep -q libvtm; then
    echo "FAIL: hello_static is linked to libvtm.so"; exit 1
fi
echo "PASS"
