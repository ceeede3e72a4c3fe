#!/usr/bin/env bash
# The whole test suite on an ASan + UBSan build (CMAKE_BUILD_TYPE=Asan) in DIR (default
# build-asan). A sanitizer report fails it even when the process that hit it was a child whose
# exit code a test expected to be non-zero: every report goes to a file under DIR/sanitizer-logs
# (ASAN_OPTIONS/UBSAN_OPTIONS log_path, inherited by the lnt-sim processes the tests start),
# and any file there is a failure, printed. The output ends with ctest's summary either way (CI
# reads it there), and the exit status is non-zero on a report or a failed test.
# A new DIR is configured with clang++ (LNT_ASAN_CXX overrides it): clang compiles the
# instrumented code in about 0.7x GCC's time. --build-only stops after the build (CI starts
# the build early, see .ci/run).
#   scripts/sanitize.sh [--build-only] [DIR] [ctest arguments...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_only=0
if [[ ${1:-} == --build-only ]]; then
    build_only=1
    shift
fi
dir=${1:-build-asan}
shift || true
cd "$root"
configure=(-DCMAKE_BUILD_TYPE=Asan)
[[ -f $dir/CMakeCache.txt ]] || configure+=(-DCMAKE_CXX_COMPILER="${LNT_ASAN_CXX:-clang++}")
cmake -S . -B "$dir" "${configure[@]}"
cmake --build "$dir" -j"$(nproc)"
((build_only)) && exit 0
logs=$(cd "$dir" && pwd)/sanitizer-logs
rm -rf "$logs"
mkdir -p "$logs"
# detect_leaks=0: a hung run's firmware threads never unwind, by design, so their stacks leak.
# log_exe_name: a report file says which program wrote it (asan.EXE.PID).
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=0:log_exe_name=1:log_path=$logs/asan"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_exe_name=1:log_path=$logs/ubsan"
ctest_log=$dir/sanitize-ctest.log
status=0
# One case more than there are cores: the Slurm, signal and child-process cases spend much of
# their time waiting, which left the cores idle for a minute of the suite at -j(cores).
ctest --test-dir "$dir" -j"$(($(nproc) + 1))" --output-on-failure "$@" | tee "$ctest_log" || status=$?
if compgen -G "$logs/*" >/dev/null; then
    echo "sanitize: sanitizer reports in $logs:"
    for report in "$logs"/*; do
        echo "== $report"
        head -n 60 "$report"
    done
    echo "sanitize: $(find "$logs" -type f | wc -l) sanitizer report(s), listed above; ctest said:"
    sed -n '/tests passed, /,$p' "$ctest_log"
    exit 1
fi
exit $status
