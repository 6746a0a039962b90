#!/usr/bin/env bash
# The whole test suite, as CI runs it: install what is missing, then
#   1. gcc Release build with -Werror, full ctest;
#   2. clang Release build with -Werror, shared library (compile check + ctest);
#   3. gcc Debug build with ASan + UBSan, full ctest;
#   4. gcc Release build with every optional format off, full ctest;
#   5. a short libFuzzer run of every fuzz target under ASan+UBSan (clang; fixed seeds
#      and run counts);
#   6. formatting check (clang-format, .editorconfig basics).
# Builds 1-3 have every optional format on (VT_REQUIRE_ALL_FEATURES: a missing one
# fails the configure step instead of turning it off).
# Benchmarks are never run here (see docs/PERFORMANCE.md).
set -euo pipefail
cd "$(dirname "$0")/.."
VT_SETUP_NO_BUILD=1 bash .ci/setup.sh
jobs="$(nproc)"

echo "== gcc Release"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=gcc -DVT_WERROR=ON \
    -DVT_REQUIRE_ALL_FEATURES=ON
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

echo "== clang Release, shared library"
cmake -S . -B build-clang -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=clang -DVT_WERROR=ON \
    -DVT_BUILD_BENCH=OFF -DBUILD_SHARED_LIBS=ON -DVT_REQUIRE_ALL_FEATURES=ON
cmake --build build-clang -j"$jobs"
ctest --test-dir build-clang --output-on-failure -j"$jobs"

echo "== gcc Debug + ASan/UBSan"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_COMPILER=gcc -DVT_SANITIZE=ON \
    -DVT_WERROR=ON -DVT_BUILD_BENCH=OFF -DVT_REQUIRE_ALL_FEATURES=ON
cmake --build build-asan -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$jobs"

echo "== gcc Release, no optional formats"
# everything optional stays optional: the build and every test without OpenEXR,
# GeographicLib, VTK and libpng (their tests check the clear "not in this build" errors)
cmake -S . -B build-minimal -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=gcc -DVT_WERROR=ON \
    -DVT_BUILD_BENCH=OFF -DVT_WITH_EXR=OFF -DVT_WITH_GEO=OFF -DVT_WITH_VTK=OFF -DVT_WITH_PNG=OFF
cmake --build build-minimal -j"$jobs"
ctest --test-dir build-minimal --output-on-failure -j"$jobs"

echo "== fuzz (short)"
# VT_SANITIZE adds -fno-sanitize-recover=all, so that UBSan findings stop the fuzzer.
# A fixed seed and run count per target (about 30 s each here; the two readers'
# targets, which run thousands of inputs a second, about 10 s).  That bounds the work,
# but libFuzzer's exploration still varies a little from run to run (two runs of the
# same binary end with slightly different corpora), so a rare find can show up in one
# CI run and not the next.  Open-ended runs - random seeds,
# longer - stay out of CI: VT_FUZZ_SEED=random VT_FUZZ_RUNS=-1 VT_FUZZ_SECONDS=600 bash
# tests/check.sh, or the targets directly (docs/TESTING.md).  Inputs of known, still
# open defects are kept in tests/fuzz/known/ (not replayed).
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
    -DCMAKE_CXX_COMPILER=clang++ -DVT_BUILD_FUZZ=ON -DVT_SANITIZE=ON -DVT_BUILD_BENCH=OFF \
    -DVT_BUILD_TESTS=ON
cmake --build build-fuzz -j"$jobs" --target fuzz_mesh_build fuzz_decoder fuzz_mesh3 fuzz_raster \
    fuzz_text
for spec in fuzz_mesh_build:1:12000 fuzz_decoder:2:40000 fuzz_mesh3:3:1200 fuzz_raster:4:40000 \
    fuzz_text:5:40000; do
    IFS=: read -r t seed runs <<<"$spec"
    [ "${VT_FUZZ_SEED:-}" = random ] && seed=0 # libFuzzer: 0 = a random seed
    runs="${VT_FUZZ_RUNS:-$runs}"
    scratch="$(mktemp -d)"
    ./build-fuzz/bin/$t -seed="$seed" -runs="$runs" -max_total_time="${VT_FUZZ_SECONDS:-90}" \
        -max_len=4096 -timeout=30 -artifact_prefix="$scratch/" "$scratch" \
        "tests/fuzz/corpus/$t" >"$scratch.log" 2>&1 ||
        { tail -40 "$scratch.log"; exit 1; }
    grep -E "^Done|DONE" "$scratch.log" | tail -1
    rm -rf "$scratch" "$scratch.log"
done

echo "== format"
bash tests/format_check.sh
echo "all checks passed"
