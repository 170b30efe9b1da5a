#!/usr/bin/env bash
# media_data.sh -- the library media files are what scripts/make_media makes from their stated
# sources: it re-makes them into a scratch folder and compares byte for byte. Without CoolProp
# (the usual case: it is not a dependency) the script makes the two oils, whose numbers come
# from published correlations alone; with CoolProp it makes and this compares all five.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 "$root/scripts/make_media" --out "$work" > "$work/log.txt" 2>&1 || { cat "$work/log.txt"; exit 1; }
n=0
for f in "$work"/*.csv; do
    name=$(basename "$f")
    made=$(grep -o 'CoolProp [0-9][0-9.]*' "$f" | head -1 || true)
    kept=$(grep -o 'CoolProp [0-9][0-9.]*' "$root/data/media/$name" | head -1 || true)
    if [ "$made" != "$kept" ]; then # another CoolProp may fit otherwise: not this file's question
        echo "SKIP $name: made with ${made:-no CoolProp}, the file with ${kept:-none}"
        continue
    fi
    if ! cmp -s "$f" "$root/data/media/$name"; then
        echo "FAIL $name differs from what scripts/make_media makes:"
        diff "$root/data/media/$name" "$f" | head -20
        exit 1
    fi
    echo "PASS $name is what scripts/make_media makes"
    n=$((n + 1))
done
for need in engine_oil transmission_oil; do
    [ -f "$work/$need.csv" ] || { echo "FAIL scripts/make_media made no $need.csv"; exit 1; }
done
echo "$n passed, 0 failed"
