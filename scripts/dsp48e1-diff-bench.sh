#!/usr/bin/env bash
# The DSP48E1 model against yosys's DSP48E1 (test_dsp48e1_diff) at benchmark size: both kinds of
# stimulus, CYCLES cycles each, times the 25 configurations of oracle_configs.txt.
#   scripts/dsp48e1-diff-bench.sh [BUILD_DIR] [CYCLES] [SEED]
#   (defaults: build, 200000 cycles = 5 M vectors a test, seed 1; other seeds, other vectors)
# Exits non-zero on any mismatch; prints the vector count and time of each test.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
cycles=${2:-200000}
seed=${3:-1}
cmake --build "$build" --target test_dsp48e1_diff -j2 > /dev/null
bin=$build/testbenches/tests/models/dsp48e1/test_dsp48e1_diff
LNT_DSP48E1_DIFF_CYCLES=$cycles LNT_DSP48E1_DIFF_SEED=$seed "$bin" \
    --gtest_filter='differential.operations:differential.every_input_every_cycle' |
    grep -E '^\[ RUN|vectors,|Failure|^\[  (PASSED|FAILED)'
