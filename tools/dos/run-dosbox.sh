#!/usr/bin/env bash
# Runs vesaray BIOS scripts on DOSBox 0.74 with VBESCRPT.COM and copies the
# results out.
#
# Usage: tools/dos/run-dosbox.sh SCRIPT RESULT [SCRIPT RESULT ...]
#
# All pairs run in one DOSBox start, headless (SDL dummy drivers), with a
# generated configuration: machine=vesa_oldvbe (the S3 Trio64 with a VBE
# 1.2 BIOS), memsize=16, cycles=max, a scratch folder holding the program
# and the scripts mounted as C:, and `exit` at the end. The program is
# assembled with nasm into the scratch folder when needed (or taken from
# $VBESCRPT_COM). Each RESULT is written whole (a temporary file renamed
# over it) or not at all. Exit status: 0 when every script ran, 1 when
# DOSBox or nasm is missing or a script failed, 2 on bad arguments.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
prog="run-dosbox.sh"

if [ $# -eq 0 ] || [ $(($# % 2)) -ne 0 ]; then
    echo "usage: $prog SCRIPT RESULT [SCRIPT RESULT ...]" >&2
    exit 2
fi
DOSBOX="${DOSBOX:-dosbox}"
if ! command -v "$DOSBOX" >/dev/null 2>&1; then
    echo "$prog: DOSBox ($DOSBOX) is not installed; on Debian: apt-get install dosbox" >&2
    exit 1
fi

work="$(mktemp -d "${TMPDIR:-/tmp}/vesaray-dosbox.XXXXXX")"
trap 'rm -rf "$work"' EXIT
mkdir "$work/c" "$work/home"

if [ -n "${VBESCRPT_COM:-}" ]; then
    cp "$VBESCRPT_COM" "$work/c/VBESCRPT.COM"
else
    if ! command -v nasm >/dev/null 2>&1; then
        echo "$prog: nasm is not installed (needed to assemble $here/vbescrpt.asm); on Debian: apt-get install nasm" >&2
        exit 1
    fi
    nasm -f bin -o "$work/c/VBESCRPT.COM" "$here/vbescrpt.asm"
fi

# The scripts under 8.3 names, and the batch file that runs them.
n=0
results=()
batch="$work/c/RUN.BAT"
printf '@echo off\r\n' >"$batch"
while [ $# -gt 0 ]; do
    script="$1" result="$2"
    shift 2
    if [ ! -f "$script" ]; then
        echo "$prog: $script: no such file" >&2
        exit 2
    fi
    n=$((n + 1))
    cp "$script" "$work/c/S$n.BIN"
    results+=("$result")
    printf 'VBESCRPT S%d.BIN R%d.BIN >> LOG.TXT\r\n' "$n" "$n" >>"$batch"
done

cat >"$work/dosbox.conf" <<EOF
[sdl]
fullscreen=false
output=surface
[dosbox]
machine=vesa_oldvbe
memsize=16
[render]
frameskip=0
[cpu]
core=auto
cycles=max
[mixer]
nosound=true
[midi]
mpu401=none
[sblaster]
sbtype=none
[gus]
gus=false
[speaker]
pcspeaker=false
tandy=off
disney=false
[joystick]
joysticktype=none
[dos]
xms=true
ems=false
umb=false
[autoexec]
mount c "$work/c"
c:
call RUN.BAT
exit
EOF

# HOME: DOSBox writes its own configuration there on first start.
if ! HOME="$work/home" SDL_VIDEODRIVER=dummy SDL_AUDIODRIVER=dummy \
    timeout 120 "$DOSBOX" -conf "$work/dosbox.conf" -noconsole >"$work/dosbox.log" 2>&1; then
    echo "$prog: DOSBox failed:" >&2
    cat "$work/dosbox.log" >&2
    exit 1
fi

status=0
for i in $(seq 1 "$n"); do
    result="${results[$((i - 1))]}"
    if [ -f "$work/c/R$i.BIN" ]; then
        tmp="$(mktemp "$(dirname "$result")/.$(basename "$result").XXXXXX")"
        cp "$work/c/R$i.BIN" "$tmp"
        mv "$tmp" "$result"
    else
        echo "$prog: no result for script $i ($result)" >&2
        status=1
    fi
done
if [ "$status" -ne 0 ] && [ -f "$work/c/LOG.TXT" ]; then
    tr -d '\r' <"$work/c/LOG.TXT" >&2
fi
exit "$status"
