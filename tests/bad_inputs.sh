#!/usr/bin/env bash
# bad_inputs.sh -- the bad-input corpus: every file tests/bad/*.yaml is a case that the
# vtm command must refuse (or survive) in a stated way. A case opens with comment lines:
#
#   # expect: 2                       exit status (required)
#   # message: duplicate key          words stderr must contain (fixed string; repeatable)
#   # at: 5:3                         stderr has "CASE.yaml:5:3: error:" (optional)
#   # where: other.csv:3              stderr has "other.csv:3:" (optional, any file)
#   # command: check                  vtm subcommand (default: run)
#   # args: --out x.csv               more arguments, word-split (optional)
#   # setup: printf 'a\0b' > n.csv    shell run in the case's folder first (repeatable)
#   # after: test -s case.yaml        shell run after vtm; must succeed (repeatable)
#   # timeout: 60                     seconds before the case counts as a hang (default 60)
#
# Each case runs in a fresh copy of tests/bad/ (files beside the cases are shared
# fixtures), with a file-size limit, so a case cannot fill the disk. Whatever the status,
# a crash (signal, sanitizer report) is a failure. `make asan` runs this under ASan/UBSan.
# One case: bash bad_inputs.sh NAME...
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
case $VTM in /*) ;; *) VTM=$PWD/$VTM ;; esac
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -n "${2:-}" ] && sed 's/^/    | /' "$2" | head -20; }

field() { sed -n "s/^# $1: //p" "$2"; }

run_case() {
    local file=$1 name dir expect cmd args tmo st ok_case=1 line
    name=$(basename "$file" .yaml)
    dir=$work/$name
    mkdir -p "$dir"
    cp -r "$here/bad/." "$dir/"
    expect=$(field expect "$file" | head -1)
    cmd=$(field command "$file" | head -1); cmd=${cmd:-run}
    args=$(field args "$file" | head -1)
    tmo=$(field timeout "$file" | head -1); tmo=${tmo:-60}
    if [ -z "$expect" ]; then bad "$name: no '# expect:' line"; return; fi
    while IFS= read -r line; do
        (cd "$dir" && bash -c "$line") || { bad "$name: setup failed: $line"; return; }
    done < <(field setup "$file")
    # shellcheck disable=SC2086
    (cd "$dir" && ulimit -f 2000000 && exec timeout -s KILL "$tmo" "$VTM" $cmd "$name.yaml" $args \
        > stdout.txt 2> stderr.txt < /dev/null)
    st=$?
    [ "$st" = 137 ] && { bad "$name: killed after $tmo s (a hang?)" "$dir/stderr.txt"; return; }
    if [ "$st" != "$expect" ]; then
        bad "$name: exit $st, want $expect" "$dir/stderr.txt"; return
    fi
    if grep -qE 'AddressSanitizer|runtime error:|LeakSanitizer|Segmentation' "$dir/stderr.txt"; then
        bad "$name: sanitizer report or crash" "$dir/stderr.txt"; return
    fi
    while IFS= read -r line; do
        grep -qF -- "$line" "$dir/stderr.txt" || { bad "$name: stderr lacks '$line'" "$dir/stderr.txt"; ok_case=0; }
    done < <(field message "$file")
    line=$(field at "$file" | head -1)
    if [ -n "$line" ] && ! grep -qF -- "$name.yaml:$line: error:" "$dir/stderr.txt"; then
        bad "$name: no '$name.yaml:$line: error:'" "$dir/stderr.txt"; ok_case=0
    fi
    line=$(field where "$file" | head -1)
    if [ -n "$line" ] && ! grep -qF -- "$line:" "$dir/stderr.txt"; then
        bad "$name: no '$line:'" "$dir/stderr.txt"; ok_case=0
    fi
    while IFS= read -r line; do
        (cd "$dir" && bash -c "$line") || { bad "$name: after-check failed: $line" "$dir/stderr.txt"; ok_case=0; }
    done < <(field after "$file")
    [ $ok_case = 1 ] && ok "$name (exit $st)"
}

if [ $# -gt 0 ]; then
    for n in "$@"; do run_case "$here/bad/${n%.yaml}.yaml"; done
else
    for f in "$here"/bad/*.yaml; do
        [ -e "$f" ] || continue
        head -1 "$f" | grep -q '^# expect:' || continue   # a fixture, not a case
        run_case "$f"
    done
fi
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
