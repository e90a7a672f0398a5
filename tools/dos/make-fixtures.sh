#!/usr/bin/env bash
# Regenerates fixtures/bios/: the conformance scripts (*.bin, written by
# examples/bios_scripts.rs) and DOSBox 0.74's results for them
# (*.dosbox.bin, by tools/dos/run-dosbox.sh, all in one DOSBox start).
#
# Usage: tools/dos/make-fixtures.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
dir=fixtures/bios
mkdir -p "$dir"
cargo run --quiet --release --example bios_scripts -- "$dir"
pairs=()
for script in "$dir"/*.bin; do
    case "$script" in *.dosbox.bin) continue ;; esac
    pairs+=("$script" "${script%.bin}.dosbox.bin")
done
tools/dos/run-dosbox.sh "${pairs[@]}"
echo "make-fixtures.sh: ${#pairs[@]} files of $dir (scripts and DOSBox results)"
