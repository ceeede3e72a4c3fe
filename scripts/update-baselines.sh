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
"$sim" run --variant all --input synthetic:1 --frames 30 --out "$tmp" > /dev/null
cp "$tmp/golden/frames.jsonl" "$root/traces/golden/synthetic-1.frames.jsonl"
mkdir -p "$root/traces/v1"
for f in stages.csv frames.csv; do cp "$tmp/v1/$f" "$root/traces/v1/synthetic-1.$f"; done
cp "$tmp/summary.json" "$root/traces/v1/synthetic-1.summary.json"
echo "updated traces/golden/synthetic-1.frames.jsonl and traces/v1/synthetic-1.{stages.csv,frames.csv,summary.json}"
echo "review: git diff traces/; lnt-sim compare OLD_RUN_DIR traces/v1/synthetic-1.summary.json prints the per-stage change"
