#!/usr/bin/env bash
# Install what is missing on a fresh Debian 12 machine, then configure and build
# voroterra (Release) into build/.  Safe to run again: it only installs what is absent.
#   bash .ci/setup.sh            # deps + build
#   VT_SETUP_NO_BUILD=1 bash .ci/setup.sh   # deps only
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian packages the build and the tests need.
pkgs=(cmake make gcc g++ clang libclang-rt-14-dev clang-format git ca-certificates)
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
