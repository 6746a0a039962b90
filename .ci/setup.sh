#!/usr/bin/env bash
# Install what is missing on a fresh Debian 12 machine, then configure and build
# voroterra (Release) into build/.  Safe to run again: it only installs what is absent.
#   bash .ci/setup.sh            # deps + build
#   VT_SETUP_NO_BUILD=1 bash .ci/setup.sh   # deps only
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian packages the build and the tests need: the toolchain, then the file-format
# libraries the user named (OpenEXR, GeographicLib, VTK; see ../shared/DEPENDENCIES.md)
# with the tools the tests cross-check against (exrheader, GeoConvert, python3-vtk9),
# zstd for the lossless reference in the benchmarks, and libpng for the PNG previews
# and plots (voroterra render, plot, report --plot).
pkgs=(cmake make gcc g++ clang libclang-rt-14-dev clang-format git ca-certificates
    pkg-config python3 libopenexr-dev openexr libgeographiclib-dev geographiclib-tools
    libvtk9-dev python3-vtk9 zstd libpng-dev)
missing=()
for p in "${pkgs[@]}"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
    echo "setup: installing ${missing[*]}"
    $sudo apt-get update
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends \
        -o DPkg::Lock::Timeout=600 "${missing[@]}"
fi

if [ -z "${VT_SETUP_NO_BUILD:-}" ]; then
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
    cmake --build build -j"$(nproc)"
fi
