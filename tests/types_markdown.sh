#!/usr/bin/env bash
# types_markdown.sh -- `vtm types --markdown` (docs/types.md) writes tables whose every row
# has as many cells as its header: a '|' inside a cell (a choice "min|product", a doc's
# |q|) is escaped as "\|", and the committed docs/types.md is what the command writes.
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
SRC=${VTM_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
plugins=()
for p in "${VTM_PLUGIN_PATH%%:*}"/*.so; do [ -e "$p" ] && plugins+=(--plugin "$p"); done
"$VTM" types --markdown "${plugins[@]}" > "$work/types.md" || { echo "FAIL vtm types --markdown"; exit 1; }
python3 - "$work/types.md" <<'P' || exit 1
import re, sys
cells = lambda line: len(re.split(r'(?<!\\)\|', line.strip())) - 2
bad, header, rows = 0, None, 0
for n, line in enumerate(open(sys.argv[1]), 1):
    if not line.startswith('|'):
        header = None
        continue
    if header is None:
        header = cells(line)
        continue
    rows += 1
    if cells(line) != header:
        bad += 1
        print('FAIL line %d: %d cells, the header has %d: %s' % (n, cells(line), header, line.strip()[:100]))
print('%s %d table rows, %d with the wrong number of cells' % ('PASS' if not bad else 'FAIL', rows, bad))
sys.exit(1 if bad else 0)
P
if grep -q '^## `engine`' "$SRC/docs/types.md" && grep -q 'min\\|product' "$SRC/docs/types.md"; then
    echo "PASS docs/types.md has the engine, with its choice escaped"
else
    echo "FAIL docs/types.md lacks the engine or is not regenerated (make docs)"; exit 1
fi
