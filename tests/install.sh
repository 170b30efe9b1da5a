#!/usr/bin/env bash
# tests/install.sh: install the build tree into a scratch prefix, then build and run a small
# program against the installed copy, once through pkg-config and once through
# find_package(vtm) (both vtm::vtm and vtm::vtm_static). Also checks that libvtm.so
# exports no SUNDIALS or KLU symbols (they are linked in statically and must stay hidden).
# Then relocation: the tree installed with `cmake --install --prefix` (not the configured
# prefix) is moved elsewhere, examples/embed.c is built with nothing but
# `pkg-config --cflags --libs vtm` (and `vtm-static` for libvtm.a), and each program and
# the installed vtm run a model that names a plugin, found beside the installed library
# (VTM_PLUGIN_PATH unset; the static program is told the folder by pkg-config).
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

echo "== relocated: moved after cmake --install --prefix"
configured=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$BUILD/CMakeCache.txt")
[ "$configured" != "$PREFIX" ] || { echo "FAIL: the test needs a prefix other than $configured"; exit 1; }
MOVED=$TMP/elsewhere/moved
mkdir -p "$TMP/elsewhere"
mv "$PREFIX" "$MOVED"
export PKG_CONFIG_PATH="$MOVED/${libdir#"$PREFIX/"}/pkgconfig"
libdir=$MOVED/${libdir#"$PREFIX/"}
unset VTM_PLUGIN_PATH
EMBED_SRC=${VTM_SOURCE_DIR:?}/examples/embed.c
# the embedding example's coolant loop, and an air path through the ram_air plugin
cat >"$TMP/plugged.yaml" <<'Y'
vtm: 1
name: plugged
plugins: [ram_air]
media:
  coolant: {kind: liquid, rho: "1040 kg/m^3", cp: "3600 J/(kg*K)"}
  air: {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}
components:
  tank:   {type: volume, medium: coolant, V: "2 L", T0: "25 degC", reference: true, p0: "1.5 bar"}
  jacket: {type: volume, medium: coolant, V: "8 L", T0: "25 degC", heat: "20 kW"}
  pump:   {type: pump, from: tank, to: jacket, speed: "300 rad/s", R1: 2.0, R2: 0, R3: 2.0e9}
  back:   {type: resistance, from: jacket, to: tank, c2: 8.0e9}
  amb:    {type: fixed_temperature, T: "25 degC"}
  rad:    {type: conductor, a: tank, b: amb, G: "800 W/K"}
  outside: {type: boundary, medium: air, p: "101325 Pa", T: "25 degC"}
  grille: {type: volume, medium: air, V: "0.1 m^3", p0: "101325 Pa", T0: "25 degC"}
  exit:   {type: boundary, medium: air, p: "101325 Pa", T: "25 degC"}
  intake: {type: ram_air, from: outside, to: grille, speed: "90 km/h", CD: 0.6, c: 100, e: 2}
  duct:   {type: resistance, from: grille, to: exit, c: 200, e: 2}
simulation: {start: 0, stop: 600, rtol: 1e-7, atol: 1e-7}
Y
# shellcheck disable=SC2046  # word splitting of the pkg-config flags is intended
cc $CFLAGS_EXTRA -o "$TMP/embed_pc" "$EMBED_SRC" $(pkg-config --cflags --libs vtm) \
    || { echo "FAIL: embed.c does not link with pkg-config --cflags --libs vtm alone"; exit 1; }
# the program is not installed: the loader needs to be told where libvtm.so is
out=$(LD_LIBRARY_PATH="$libdir" "$TMP/embed_pc" "$TMP/plugged.yaml") \
    || { echo "FAIL: embed_pc could not run a model with a plugin"; exit 1; }
echo "$out" | head -2
grep -q '^300,' <<<"$out" || { printf 'FAIL: embed_pc printed no row for 300 rad/s:\n%s\n' "$out"; exit 1; }
"$MOVED/bin/vtm" check "$TMP/plugged.yaml" || { echo "FAIL: the moved vtm finds no plugin"; exit 1; }
"$MOVED/bin/vtm" types ram_air | head -1 | grep -q '^ram_air:' \
    || { echo "FAIL: vtm types ram_air without --plugin"; exit 1; }
if pkg-config --exists vtm-static; then
    # shellcheck disable=SC2046
    cc $CFLAGS_EXTRA -o "$TMP/embed_static" "$EMBED_SRC" $(pkg-config --cflags --libs vtm-static) \
        || { echo "FAIL: embed.c does not link with pkg-config --cflags --libs vtm-static"; exit 1; }
    if ldd "$TMP/embed_static" | grep -q libvtm; then
        echo "FAIL: embed_static is linked to libvtm.so"; exit 1
    fi
    # a static program has no library to look beside: the folder comes from pkg-config
    out=$(VTM_PLUGIN_PATH=$(pkg-config --variable=plugindir vtm-static) \
          "$TMP/embed_static" "$TMP/plugged.yaml") \
        || { echo "FAIL: embed_static could not run a model with a plugin"; exit 1; }
    grep -q '^300,' <<<"$out" || { printf 'FAIL: embed_static printed no row for 300 rad/s:\n%s\n' "$out"; exit 1; }
fi
echo "PASS"
