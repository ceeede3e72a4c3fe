#!/usr/bin/env bash
# Regenerates the committed baselines under traces/ from the current build: golden's frames and,
# for every simulated variant the build has (lnt-sim help lists them), its stages, frames and
# summary on the default stream. Run it only when a change of results is intended, then review
# `git diff traces/` and say why in the commit.
#   scripts/update-baselines.sh [BUILD_DIR]     (default: build)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
sim=$build/src/lnt-sim
[[ -x $sim ]] || { echo "update-baselines: $sim not built" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$sim" run --variant golden --input synthetic:1 --frames 30 --out "$tmp/golden" > /dev/null
cp "$tmp/golden/golden/frames.jsonl" "$root/traces/golden/synthetic-1.frames.jsonl"
# The "Variants:" section of the help: "  NAME: description".
variants=$("$sim" help | sed -n '/^Variants:/,/^$/s/^  \([a-z0-9_]*\):.*/\1/p')
[[ -n $variants ]] || { echo "update-baselines: no variants in lnt-sim help" >&2; exit 1; }
for v in $variants; do
    "$sim" run --variant "$v" --input synthetic:1 --frames 30 --out "$tmp/$v" > /dev/null
    mkdir -p "$root/traces/$v"
    for f in stages.csv frames.csv; do cp "$tmp/$v/$v/$f" "$root/traces/$v/synthetic-1.$f"; done
    # Without what changes from run to run (the command's temporary path, the wall time).
    python3 - "$tmp/$v/summary.json" "$root/traces/$v/synthetic-1.summary.json" <<'PY'
import json, sys
summary = json.load(open(sys.argv[1]))
summary["run"].pop("command", None)
for v in summary["variants"]:
    v.pop("simulation_wall_s", None)
json.dump(summary, open(sys.argv[2], "w"), indent=1, sort_keys=True)
open(sys.argv[2], "a").write("\n")
PY
    echo "updated traces/$v/synthetic-1.{stages.csv,frames.csv,summary.json}"
done
echo "updated traces/golden/synthetic-1.frames.jsonl"
echo "review: git diff traces/; lnt-sim compare OLD_RUN_DIR traces/V/synthetic-1.summary.json prints the per-stage change"
