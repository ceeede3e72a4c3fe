#!/usr/bin/env bash
# Regenerates the committed baselines under traces/ from the current build. Run it only when a
# change of results is intended, then review `git diff traces/` and say why in the commit.
#   scripts/update-baselines.sh [BUILD_DIR]     (default: build)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
sim=$build/src/lnt-sim
[[ -x $sim ]] || { echo "update-baselines: $sim not built" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$sim" run --input synthetic:1 --frames 30 --out "$tmp" > /dev/null
cp "$tmp/golden/frames.jsonl" "$root/traces/golden/synthetic-1.frames.jsonl"
echo "updated traces/golden/synthetic-1.frames.jsonl ($(wc -l < "$root/traces/golden/synthetic-1.frames.jsonl") frames)"
