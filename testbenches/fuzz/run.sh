#!/usr/bin/env bash
# Fuzzes one harness, then minimises what it found together with the committed corpus back into
# corpus/NAME (libFuzzer's -merge=1: the fewest inputs that keep every feature covered; the
# regression-* inputs are kept as they are).
#   testbenches/fuzz/run.sh NAME [SECONDS [BUILD_DIR]]     (defaults: 600 and build-fuzz)
# Needs the fuzz build (README, "Fuzzing"). Inputs that crash are saved under
# BUILD_DIR/fuzz-work/NAME/artifacts/; the log, with the executions count and the final
# coverage line, is BUILD_DIR/fuzz-work/NAME/fuzz.log.
set -euo pipefail
name=${1:?usage: run.sh NAME [SECONDS [BUILD_DIR]]}
seconds=${2:-600}
build=$(cd "${3:-build-fuzz}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
bin=$build/testbenches/fuzz/fuzz_$name
work=$build/fuzz-work/$name
[[ -x $bin ]] || { echo "run.sh: no $bin (cmake --build $build --target fuzzers)" >&2; exit 1; }
mkdir -p "$work/corpus" "$work/artifacts" "$here/corpus/$name"
# New inputs go to the first directory; the committed corpus is read only.
set +e
"$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/" "$work/corpus" "$here/corpus/$name" 2>&1 |
    grep -v -e '^#[0-9]*.*\(NEW\|REDUCE\|pulse\)' >"$work/fuzz.log"
status=${PIPESTATUS[0]}
set -e
tail -n 20 "$work/fuzz.log"
if ((status != 0)); then
    echo "run.sh: fuzz_$name stopped with status $status: see $work/artifacts/" >&2
    exit "$status"
fi
rm -rf "$work/merged" && mkdir -p "$work/merged"
"$bin" -merge=1 "$work/merged" "$here/corpus/$name" "$work/corpus" >"$work/merge.log" 2>&1
# Inputs named regression-* (a finding's input, kept by name for its test) survive the merge;
# the merge's copy of one (named by its SHA-1) is dropped.
for keep in "$here/corpus/$name"/regression-*; do
    [[ -e $keep ]] || continue
    rm -f "$work/merged/$(sha1sum "$keep" | cut -d' ' -f1)"
    cp "$keep" "$work/merged/"
done
rm -rf "${here:?}/corpus/$name" && mv "$work/merged" "$here/corpus/$name"
echo "run.sh: corpus/$name: $(ls "$here/corpus/$name" | wc -l) inputs"
