#!/usr/bin/env bash
# memcheck.sh -- the error paths and the API under valgrind: every model error of
# test_errors, includes and parameters of test_model, the plugin fixtures of test_plugins,
# every allocation failing in turn in test_oom.
# Fails on any memory error or definite leak (UDUNITS-2 keeps "possibly lost" blocks of
# its unit database, not ours). Skipped (passes) when valgrind is not installed.
set -u
case "${VTM_C_FLAGS:-}" in
*sanitize*)
    echo "sanitizer build: valgrind does not run under ASan; skipped"
    echo "0 passed, 0 failed"
    exit 0 ;;
esac
if ! command -v valgrind > /dev/null; then
    echo "valgrind not installed: skipped"
    echo "0 passed, 0 failed"
    exit 0
fi
cd "$(dirname "$0")"
pass=0 fail=0
for t in test_errors test_model test_plugins test_oom; do
    exe=${VTM_BUILD_DIR:?}/tests/$t
    if valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
        "$exe" > "/tmp/memcheck_$$.txt" 2>&1; then
        pass=$((pass + 1)); echo "PASS valgrind $t"
    else
        fail=$((fail + 1)); echo "FAIL valgrind $t"; tail -40 "/tmp/memcheck_$$.txt"
    fi
done
rm -f "/tmp/memcheck_$$.txt"
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
