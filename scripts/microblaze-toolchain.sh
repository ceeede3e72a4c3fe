#!/usr/bin/env bash
# Builds a MicroBlaze (little-endian, bare metal) cross toolchain from Debian's own source
# packages: binutils 2.40, GCC 12.2 (C and C++), newlib 3.3 and libstdc++, for
# --target=microblazeel-elf. The calibration (scripts/microblaze-calibrate.py) compiles the
# project's kernels with it and runs them under qemu-microblazeel (also installed here).
#
# Installed under $LNT_MB_TOOLCHAIN (default ~/.cache/lnt-sim/microblaze-toolchain) and reused
# when its stamp file matches the source package versions, configure flags and library flags
# below; anything else (or no stamp: an interrupted build) rebuilds from scratch.
#
# The target libraries (libgcc, newlib) are built once, --disable-multilib, with
# LNT_MB_LIB_FLAGS: the firmware PU's options (barrel shifter, hardware multiplier without
# multiply-high, no divider). A plain --disable-multilib libgcc would be soft-multiply, and its
# 64-bit divide (K-means, S8) would then call __mulsi3. Of libstdc++ only the headers are
# installed: the kernels use its templates (<vector>, <algorithm>), whose only library calls
# are operator new/delete and the __throw_* hooks, which the calibration harness defines
# (models/microblaze/calibration/runtime.cpp); building the library would double the time.
#
# A build interrupted after some steps resumes at the first step it has not finished when run
# again with the same stamp (the scratch directory keeps its progress).
#
# Usage: scripts/microblaze-toolchain.sh [--print-prefix]
#   --print-prefix  print the install prefix and exit 0 if the toolchain is there, 1 if not
# Environment: LNT_MB_TOOLCHAIN (install prefix), LNT_MB_TOOLCHAIN_BUILD (scratch; removed
# after a successful build), LNT_MB_LIB_FLAGS, LNT_MB_JOBS (make -j, default 2).
set -euo pipefail

target=microblazeel-elf
prefix=${LNT_MB_TOOLCHAIN:-$HOME/.cache/lnt-sim/microblaze-toolchain}
build_root=${LNT_MB_TOOLCHAIN_BUILD:-$prefix.build}
jobs=${LNT_MB_JOBS:-2}
lib_flags=${LNT_MB_LIB_FLAGS:-"-mcpu=v9.6 -mxl-barrel-shift -mno-xl-soft-mul"}
stamp=$prefix/lnt-sim-toolchain.stamp

die() {
    echo "microblaze-toolchain: $*" >&2
    exit 1
}

[[ $jobs =~ ^[1-9][0-9]*$ ]] || die "LNT_MB_JOBS must be a positive integer (got '$jobs')"

# Bumped when the steps change (a stamp of another version rebuilds).
recipe=2
binutils_flags=(--target=$target --prefix="$prefix" --disable-nls --disable-werror --disable-gdb
    --disable-gdbserver --disable-sim --disable-gprofng --disable-plugins)
# LTO, plugins, PCH and the runtime libraries the kernels do not use are left out: each would
# add minutes to a build on two cores. GCC itself is compiled -O1 without debug information
# (what it emits does not depend on that; its build takes much longer at the default -O2 -g).
gcc_flags=(--target=$target --prefix="$prefix" CFLAGS="-O1 -g0" CXXFLAGS="-O1 -g0"
    --enable-languages=c,c++ --disable-multilib
    --with-newlib --disable-nls --disable-shared --disable-threads --disable-lto --disable-plugin
    --disable-libssp --disable-libquadmath --disable-libgomp --disable-libatomic
    --disable-libstdcxx-pch --disable-libstdcxx-verbose --disable-werror)
newlib_flags=(--target=$target --prefix="$prefix" --disable-newlib-supplied-syscalls
    --disable-newlib-io-float --enable-newlib-reent-small --disable-nls)
apt_packages=(build-essential xz-utils patch texinfo bison flex libgmp-dev libmpfr-dev libmpc-dev
    libisl-dev binutils-source gcc-12-source newlib-source qemu-user)

package_version() { dpkg-query -W -f='${Version}' "$1" 2>/dev/null || true; }

stamp_text() {
    echo "recipe $recipe"
    echo "binutils-source $(package_version binutils-source)"
    echo "gcc-12-source $(package_version gcc-12-source)"
    echo "newlib-source $(package_version newlib-source)"
    echo "binutils: ${binutils_flags[*]}"
    echo "gcc: ${gcc_flags[*]}"
    echo "newlib: ${newlib_flags[*]}"
    echo "libraries: $lib_flags"
}

toolchain_current() { [[ -f $stamp ]] && [[ $(cat "$stamp") == "$(stamp_text)" ]]; }

if [[ ${1:-} == --print-prefix ]]; then
    echo "$prefix"
    toolchain_current
    exit
fi
[[ $# -eq 0 ]] || die "unknown argument '$1' (usage: $0 [--print-prefix])"

install_missing_packages() {
    local missing=() p
    for p in "${apt_packages[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
            missing+=("$p")
    done
    ((${#missing[@]} == 0)) && return
    echo "microblaze-toolchain: installing ${missing[*]}"
    local sudo_cmd=()
    if [[ $(id -u) -ne 0 ]]; then
        command -v sudo >/dev/null || die "missing ${missing[*]}: install them (needs root or sudo)"
        sudo_cmd=(sudo)
    fi
    export DEBIAN_FRONTEND=noninteractive
    "${sudo_cmd[@]}" apt-get update -qq || die "apt-get update failed"
    "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" ||
        die "could not install ${missing[*]} (apt-get install failed)"
}

# The one upstream tarball a source package ships (it also ships Debian's patches, unused here).
source_tarball() {
    local package=$1 pattern=$2 found
    found=$(compgen -G "$pattern" | head -n 1 || true)
    [[ -n $found ]] || die "$package is installed but has no $pattern"
    echo "$found"
}

if toolchain_current; then
    echo "microblaze-toolchain: up to date in $prefix (reused)"
    exit 0
fi

install_missing_packages
binutils_tar=$(source_tarball binutils-source '/usr/src/binutils/binutils-*.tar.xz')
gcc_tar=$(source_tarball gcc-12-source '/usr/src/gcc-12/gcc-*.tar.xz')
gfdl_patch=/usr/src/gcc-12/debian/patches/gcc-gfdl-build.diff
[[ -f $gfdl_patch ]] || die "gcc-12-source has no $gfdl_patch"
newlib_tar=$(source_tarball newlib-source '/usr/src/newlib/newlib-*.tar.xz')

start=$SECONDS
log_dir=$build_root/logs
progress=$build_root/progress
if [[ -f $progress ]] && [[ $(sed -n '/^done /!p' "$progress") == "$(stamp_text)" ]]; then
    echo "microblaze-toolchain: resuming the build in $build_root"
else
    rm -rf "$prefix" "$build_root"
    mkdir -p "$build_root/src" "$log_dir" "$prefix"
    stamp_text >"$progress"
fi
export PATH=$prefix/bin:$PATH

# Runs a build step quietly (niced: the lowest priority on a shared machine), its output in
# logs/<name>.log; on failure the log's tail and its path. A step already done is skipped.
step() {
    local name=$1
    shift
    grep -qxF "done $name" "$progress" && return
    echo "microblaze-toolchain: $name ($((SECONDS - start)) s)"
    if ! nice -n 19 "$@" >"$log_dir/$name.log" 2>&1; then
        tail -n 30 "$log_dir/$name.log" >&2
        die "$name failed (log: $log_dir/$name.log)"
    fi
    echo "done $name" >>"$progress"
}

step unpack-binutils tar -xJf "$binutils_tar" -C "$build_root/src"
step unpack-gcc tar -xJf "$gcc_tar" -C "$build_root/src"
step unpack-newlib tar -xJf "$newlib_tar" -C "$build_root/src"
binutils_src=$(compgen -G "$build_root/src/binutils-*" | head -n 1)
gcc_src=$(compgen -G "$build_root/src/gcc-*" | head -n 1)
newlib_src=$(compgen -G "$build_root/src/newlib-*" | head -n 1)
# Debian's GCC tarball has the GFDL manuals stubbed out; without this patch genhooks fails.
step patch-gcc-gfdl patch -d "$gcc_src" -p2 -i "$gfdl_patch"

b=$build_root/binutils g=$build_root/gcc n=$build_root/newlib
mkdir -p "$b" "$g" "$n"
cxx_headers=$g/$target/libstdc++-v3
step configure-binutils env -C "$b" "$binutils_src/configure" "${binutils_flags[@]}"
step build-binutils make -C "$b" -j"$jobs"
step install-binutils make -C "$b" install

step configure-gcc env -C "$g" "$gcc_src/configure" "${gcc_flags[@]}" \
    CFLAGS_FOR_TARGET="-O2 $lib_flags" CXXFLAGS_FOR_TARGET="-O2 $lib_flags"
step build-gcc make -C "$g" -j"$jobs" all-gcc
step install-gcc make -C "$g" install-gcc
step build-libgcc make -C "$g" -j"$jobs" all-target-libgcc
step install-libgcc make -C "$g" install-target-libgcc

step configure-newlib env -C "$n" "$newlib_src/configure" "${newlib_flags[@]}" \
    CFLAGS_FOR_TARGET="-O2 $lib_flags"
step build-newlib make -C "$n" -j"$jobs"
step install-newlib make -C "$n" install

step configure-libstdc++ make -C "$g" configure-target-libstdc++-v3
step build-libstdc++-headers make -C "$cxx_headers/include" -j"$jobs"
step install-libstdc++-headers make -C "$cxx_headers/include" install
step install-libsupc++-headers make -C "$cxx_headers/libsupc++" install-stdHEADERS \
    install-bitsHEADERS

stamp_text >"$stamp"
rm -rf "$build_root"
echo "microblaze-toolchain: built in $((SECONDS - start)) s, $(du -sh "$prefix" | cut -f1) in $prefix"
