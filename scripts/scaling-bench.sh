#!/bin/sh
# The depth and scaling studies (README "Scaling studies"): three sweeps over every variant the
# build has, 3 frames a point, then their figures. Prints each sweep's wall time.
#
#   scripts/scaling-bench.sh [BUILD_DIR] [OUT_DIR]     (defaults: build, scaling-bench)
#
#   depth: synthetic:1:depth=N, N = 16, 32, ..., 4096 (the texture's range)
#   units: ps_units 1, 2, 4, 8 (a variant without modules: the MicroBlaze processing systems);
#          the HD and scoring modules of every processing element that has them, tied, 1..10
#   clock: the processors' clock, 50..200 MHz: every clock_mhz key but the interconnect's, the
#          DDR's, the CDMA's, the camera's, the mailboxes' and the interrupt controllers'
#          (those stay at 100 MHz), tied
# A variant appears because `lnt-sim help` lists it; the keys come from `lnt-sim params`.
set -eu
build=${1:-build}
out=${2:-scaling-bench}
sim="$build/src/lnt-sim"
py=/usr/bin/python3
frames=3
jobs=${JOBS:-2}

# The variants `lnt-sim help` lists under "Variants:" ("  v1: ...").
variants=$("$sim" help | sed -n '/^Variants:/,$s/^  \([^ :]*\): .*/\1/p' | paste -sd, -)
params=$(mktemp)
trap 'rm -f "$params"' EXIT
"$sim" params --variant all | cut -d' ' -f1 >"$params"

# KEY1,KEY2,... of the keys matching a pattern (extended regex), in `params` order.
keys() { grep -E "$1" "$params" | paste -sd, -; }

timed() {
    name=$1
    shift
    start=$(date +%s.%N)
    nice -n 10 "$sim" sweep --frames "$frames" -j "$jobs" "$@" --out "$out/$name"
    end=$(date +%s.%N)
    printf '%s: %.1f s wall\n' "$name" "$(echo "$end - $start" | bc)"
    "$py" "$(dirname "$0")/figures.py" "$out/$name"
}

mkdir -p "$out"
depths=16,32,64,128,256,512,1024,2048,4096
inputs=$(echo "$depths" | tr ',' '\n' | sed 's/^/synthetic:1:depth=/' | paste -sd, -)
timed depth --variant "$variants" --grid "input=$inputs"

# A variant whose processing elements have modules scales by them, at the paper's two elements
# (ps_units' default); the others by their processing units.
modules=$(keys '\.(hd|score)_modules$')
with_modules=$(echo "$modules" | tr ',' '\n' | cut -d. -f1 | sort -u | paste -sd'|' -)
units=$(keys '\.ps_units$' | tr ',' '\n' | grep -Ev "^(${with_modules:-none})\." | paste -sd, -)
if [ -n "$modules" ]; then
    timed units --variant "$variants" --grid "$units=1,2,4,8" --grid "$modules=1,2,3,4,5,6,7,8,9,10"
else
    timed units --variant "$variants" --grid "$units=1,2,4,8"
fi

clocks=$(keys '\.clock_mhz$' | tr ',' '\n' |
    grep -Ev '\.(ddr|cdma|camera|xbar)\.|\.mb_|_intc\.' | paste -sd, -)
timed clock --variant "$variants" --grid "$clocks=50,100,150,200"
