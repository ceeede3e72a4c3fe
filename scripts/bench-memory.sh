#!/usr/bin/env bash
# Peak memory and speed of `lnt-sim bench` as the stream grows: frames are read or generated
# when needed, so memory must stay flat (issue 7: under 250 MB for 10,000 frames, golden and
# V1). Runs golden on 1,000 and 10,000 frames and V1 on 100 and 10,000 (the camera's default
# policy, stall: the camera waits for a free ring buffer, so every frame is processed; V1
# simulates at about 25 frames a second of wall time, so its 10,000 frames take about 7
# minutes), and prints a line each: frames processed and dropped, peak RSS, and the fps of the
# whole run (input included) and of the model alone.
#   scripts/bench-memory.sh [BUILD_DIR]     (default: build)
# Exits 1 when a 10,000-frame run's peak RSS reaches 250 MB or it processed fewer frames.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
sim=$build/src/lnt-sim
[[ -x $sim ]] || { echo "bench-memory: $sim not built" >&2; exit 1; }
limit_mb=250

# A number from bench's one flat JSON line.
field() { sed -E "s/.*\"$1\":([0-9.]+).*/\1/" <<<"$2"; }

status=0
printf '%-7s %7s %9s %7s %12s %10s %10s %9s\n' variant frames processed dropped peak_rss_mb \
    total_fps model_fps wall_s
for run in "golden 1000" "golden 10000" "v1 100" "v1 10000"; do
    read -r variant frames <<<"$run"
    line=$("$sim" bench --variant "$variant" --frames "$frames")
    rss=$(field peak_rss_mb "$line")
    processed=$(field frames "$line")
    printf '%-7s %7s %9s %7s %12s %10s %10s %9s\n' "$variant" "$frames" "$processed" \
        "$(field dropped "$line")" "$rss" "$(field total_fps "$line")" \
        "$(field model_fps "$line")" "$(field total_s "$line")"
    if ((frames == 10000)); then
        if awk -v r="$rss" -v l="$limit_mb" 'BEGIN { exit !(r >= l) }'; then
            echo "bench-memory: $variant on $frames frames peaked at $rss MB (limit $limit_mb)" >&2
            status=1
        fi
        if ((processed != frames)); then
            echo "bench-memory: $variant processed $processed of $frames frames" >&2
            status=1
        fi
    fi
done
exit $status
