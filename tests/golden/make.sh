#!/usr/bin/env bash
# Regenerate the conformance streams after a deliberate format change (bump
# VT_STREAM_VERSION_* in include/voroterra/stream.h first), in one command:
#
#     bash tests/golden/make.sh [--inputs] [BIN_DIR]
#
# BIN_DIR holds voroterra and vt-datagen (default: build/bin).  It rewrites
#   tests/golden/NAME.vtz, NAME.decoded.f32        from the inputs and MANIFEST,
#   tests/golden-errors/*, EXPECTED                 (tests/golden-errors/make.py),
#   tests/fuzz/corpus/fuzz_decoder/seed-*           (the same script),
# and with --inputs first remakes the inputs themselves with vt-datagen (only needed
# if the generators change; the inputs are committed).  Review `git diff --stat`
# afterwards: every changed .vtz is a format change.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
inputs=0
bindir="$root/build/bin"
for a in "$@"; do
    case "$a" in
    --inputs) inputs=1 ;;
    -h | --help)
        sed -n '2,14p' "$0"
        exit 0
        ;;
    *) bindir="$(cd "$a" && pwd)" ;;
    esac
done
vt="$bindir/voroterra"
dg="$bindir/vt-datagen"
[ -x "$vt" ] || { echo "make.sh: $vt not found (build first, or give BIN_DIR)" >&2; exit 1; }
cd "$here"

if [ "$inputs" = 1 ]; then
    [ -x "$dg" ] || { echo "make.sh: $dg not found" >&2; exit 1; }
    # Relative output names: the .json sidecars record the command line.
    "$dg" franke --size 24x17 -o grid.f32
    "$dg" franke --size 24x17 --holes 0.15 --hole-radius 2 -o holes.f32
    "$dg" caldera --size 24x17 -o caldera.f32
    "$dg" fbm --points 200 --box 0,0,100,80 -o points.xyz
    # the same points on a 0.01 lattice (the decimal-step path of the scattered header)
    LC_ALL=C awk '{ printf "%.2f %.2f %.3f\n", $1, $2, $3 }' points.xyz >points_dec.xyz
fi

grep -v '^#' MANIFEST | while read -r name input opts; do
    [ -n "$name" ] || continue
    # shellcheck disable=SC2086  # the options are words
    "$vt" compress "$input" $opts -o "$name.vtz" --quiet </dev/null >/dev/null
    case "$input" in
    *.xyz) "$vt" decode "$name.vtz" --grid 16x16 -o "$name.decoded.f32" --quiet </dev/null ;;
    *) "$vt" decode "$name.vtz" -o "$name.decoded.f32" --quiet </dev/null ;;
    esac
    rm -f "$name.decoded.json"
    echo "make.sh: $name.vtz ($(wc -c <"$name.vtz") bytes)"
done

python3 "$root/tests/golden-errors/make.py"
