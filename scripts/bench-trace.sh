#!/usr/bin/env bash
# Cost of `run --trace` per variant and trace level (issue 11): peak RSS, trace.json's size and
# the wall time of `run --variant V --frames N` with no trace and with each --trace-level, so
# that the streamed trace is seen to hold memory flat while the file grows with the level.
#   scripts/bench-trace.sh [BUILD_DIR] [FRAMES]     (defaults: build, 30)
# Prints a line a run (wall and CPU seconds: on a shared machine CPU time is the steadier);
# needs GNU time (/usr/bin/time). 30 frames take about 4 minutes on an idle machine.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
frames=${2:-30}
sim=$build/src/lnt-sim
[[ -x $sim ]] || { echo "bench-trace: $sim not built" >&2; exit 1; }
[[ -x /usr/bin/time ]] || { echo "bench-trace: needs GNU time (/usr/bin/time)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

printf '%-7s %-9s %7s %12s %14s %8s %8s\n' variant level frames peak_rss_mb trace_bytes wall_s \
    cpu_s
for variant in $("$sim" help | sed -n 's/^  \(v[0-9][0-9]*\): .*/\1/p'); do
    for level in none stages transfers all; do
        args=()
        [[ $level != none ]] && args=(--trace-level "$level")
        rm -rf "$tmp/out"
        /usr/bin/time -f '%M %e %U %S' -o "$tmp/time" \
            "$sim" run --variant "$variant" --frames "$frames" "${args[@]}" --out "$tmp/out" \
            >/dev/null
        read -r rss_kb wall user sys <"$tmp/time"
        bytes=-
        [[ $level != none ]] && bytes=$(stat -c %s "$tmp/out/$variant/trace.json")
        printf '%-7s %-9s %7s %12.1f %14s %8s %8.2f\n' "$variant" "$level" "$frames" \
            "$(awk -v k="$rss_kb" 'BEGIN { print k / 1024 }')" "$bytes" "$wall" \
            "$(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }')"
    done
done
