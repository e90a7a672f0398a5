#!/usr/bin/env bash
# Regenerates the pictures of docs/img/ that vesaray makes deterministically
# (the same bytes on every machine), or with --check makes them in a
# scratch directory and fails if any differs from the one in docs/img/
# (.ci/run does this, so the pictures stay what the tool now draws).
#
#   tools/docs-img.sh [--check] [--bench]
#
# docs/img/bench.png is drawn from the bench table in README.md
# (`vesaray bench --from-table`), so it shows the numbers the README gives.
# --bench runs `vesaray bench` first (about a minute and a half) and puts
# its table into README.md, for a new measurement. The quirk crops are not
# made here: tests/quirks.rs checks the pixels each crop shows.
set -euo pipefail
cd "$(dirname "$0")/.."
check=0
bench=0
for a in "$@"; do
    case "$a" in
        --check) check=1 ;;
        --bench) bench=1 ;;
        *) echo "usage: tools/docs-img.sh [--check] [--bench]" >&2; exit 2 ;;
    esac
done
cargo build --release --quiet
vesaray="$PWD/target/release/vesaray"
out=docs/img
if [ "$check" = 1 ]; then
    out="$(mktemp -d)"
    trap 'rm -rf "$out"' EXIT
fi
"$vesaray" render --png "$out/figure1.png" --screen-png "$out/figure1-screen.png" >/dev/null
"$vesaray" testcard --mode 0x102 --screen-png "$out/testcard-0x102.png" >/dev/null
"$vesaray" palette --sheet "$out/palette-sheet.png" >/dev/null 2>&1
# play-mid-trace.png: the window half-way through Figure 1, which is what
# `replay --at row:276` shows of a recording of `play`; the recording is
# made on a private Xvfb display (so this needs Xvfb, as the window test).
rec="$(mktemp -d)"
Xvfb -displayfd 3 -screen 0 1024x768x24 3>"$rec/display" >/dev/null 2>&1 &
xvfb=$!
for _ in $(seq 100); do [ -s "$rec/display" ] && break; sleep 0.1; done
DISPLAY=":$(cat "$rec/display")" "$vesaray" play --speed instant --hold 0 \
    --record "$rec/fig1.rec" >/dev/null 2>&1 || { kill "$xvfb"; rm -rf "$rec"; exit 1; }
kill "$xvfb"
"$vesaray" replay "$rec/fig1.rec" --screen-png "$out/play-mid-trace.png" --at row:276 >/dev/null
rm -rf "$rec"
if [ "$bench" = 1 ] && [ "$check" = 0 ]; then
    table="$(mktemp)"
    "$vesaray" bench > "$table"
    python3 - "$table" <<'PY'
import re, sys
table = open(sys.argv[1]).read().rstrip("\n")
readme = open("README.md").read()
pattern = re.compile(r"^scene +path +median_ms.*?(?=^```)", re.S | re.M)
open("README.md", "w").write(pattern.sub(lambda m: table + "\n", readme, count=1))
PY
    rm -f "$table"
fi
table="$(mktemp)"
sed -n '/^scene  *path  *median_ms/,/^```/p' README.md | grep -v '^```' > "$table"
"$vesaray" bench --from-table "$table" --plot "$out/bench.png"
rm -f "$table"
if [ "$check" = 1 ]; then
    status=0
    for f in figure1.png figure1-screen.png testcard-0x102.png palette-sheet.png bench.png play-mid-trace.png; do
        if ! cmp -s "$out/$f" "docs/img/$f"; then
            echo "docs/img/$f is not what vesaray makes now: run tools/docs-img.sh" >&2
            status=1
        fi
    done
    exit "$status"
fi
