#!/usr/bin/env bash
# Installs the Debian packages lnt-sim builds with; installs only what is missing, so it is safe
# to run any number of times. Needs root (or sudo) only when something is missing.
set -euo pipefail
packages=(
    build-essential cmake pkg-config
    libsystemc-dev
    libeigen3-dev
    libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
    libgtest-dev libbenchmark-dev
    nlohmann-json3-dev
    zlib1g-dev # the PNG files a run writes
    libcli11-dev libtomlplusplus-dev # the command line (CLI11) and config files (TOML)
    yosys verilator
    clang libclang-rt-dev # the sanitizer build (scripts/sanitize.sh) and the fuzz build (-DLNT_FUZZ=ON)
    lld # the linker where installed (cmake/compile_time.cmake)
    python3-matplotlib python3-numpy # scripts/soak-report.py (figures)
    slurm-wlm munge # sweep --backend slurm and its tests' single-node Slurm (scripts/slurm-local.sh)
)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
    echo "setup: all ${#packages[@]} packages present"
    exit 0
fi
echo "setup: installing ${missing[*]}"
sudo_cmd=()
[[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
