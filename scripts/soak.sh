#!/usr/bin/env bash
# Soak: long runs of golden and of every simulated variant under both camera policies
# (issue 11), each `lnt-sim run` watched from outside: its resident memory sampled every
# second beside the frames it has written so far (frames.jsonl grows a line a finished frame),
# then `scripts/soak-report.py` judges and plots the runs (RSS flat, counters and weights in
# range, cycles per frame without drift beyond the data's) and writes DIR/soak.md and PNGs.
#   scripts/soak.sh [--frames N] [--variants "golden v1 ..."] [--policies "stall drop"]
#                   [--build DIR] [--out DIR]          (defaults: 10000, every variant, both)
# Exits 1 when a run fails or the report finds a failed check.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build
frames=10000
out=$root/soak-out
variants=""
policies="stall drop"
while (($#)); do
    case $1 in
    --frames) frames=$2; shift 2 ;;
    --variants) variants=$2; shift 2 ;;
    --policies) policies=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "soak: unknown argument '$1'" >&2; exit 2 ;;
    esac
done
sim=$build/src/lnt-sim
[[ -x $sim ]] || { echo "soak: $sim not built" >&2; exit 1; }
if [[ -z $variants ]]; then
    variants="golden $("$sim" help | sed -n '/^Variants:/,/^$/s/^  \([a-z0-9_]*\):.*/\1/p' | xargs)"
fi
mkdir -p "$out"

# One run of `variant` (policy `policy`, "-" for golden) into $out/NAME, its RSS in rss.csv.
soak_one() {
    local variant=$1 policy=$2 name=$1${2:+-$2}
    [[ $policy == - ]] && name=$variant
    local dir=$out/$name
    rm -rf "$dir"
    local sets=()
    [[ $policy != - ]] && sets=(--set "$variant.camera.policy=$policy")
    local start=$SECONDS
    "$sim" run --variant "$variant" --frames "$frames" "${sets[@]}" --out "$dir.run" \
        > "$dir.log" 2>&1 &
    local pid=$!
    mkdir -p "$dir"
    echo "seconds,frames_written,rss_kb" > "$dir/rss.csv"
    while kill -0 "$pid" 2> /dev/null; do
        local rss written=0
        rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status" 2> /dev/null || true)
        # The run writes into a staging directory until it succeeds.
        local jsonl
        jsonl=$(find "$out" -maxdepth 4 -path "*$name.run*" -name frames.jsonl 2> /dev/null | head -1)
        [[ -n $jsonl ]] && written=$(wc -l < "$jsonl")
        [[ -n $rss ]] && echo "$((SECONDS - start)),$written,$rss" >> "$dir/rss.csv"
        sleep 1
    done
    local code=0
    wait "$pid" || code=$?
    if ((code != 0)); then
        echo "soak: $name failed (exit $code), see $dir.log" >&2
        return 1
    fi
    local sub=$variant
    cp "$dir.run/$sub/frames.jsonl" "$dir/"
    [[ -f $dir.run/$sub/frames.csv ]] && cp "$dir.run/$sub/frames.csv" "$dir/"
    rm -rf "$dir.run"
    echo "soak: $name: $frames frames in $((SECONDS - start)) s"
}

status=0
for v in $variants; do
    if [[ $v == golden ]]; then
        soak_one golden - || status=1
    else
        for p in $policies; do soak_one "$v" "$p" || status=1; done
    fi
done
/usr/bin/python3 "$root/scripts/soak-report.py" "$out" || status=1
exit $status
