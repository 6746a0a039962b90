#!/bin/bash
# peers_delaunay3.sh - voroterra's 3-D Delaunay next to CGAL's Delaunay_triangulation_3, same points,
# same machine, one run.
#
# Usage:
#   bash tests/bench/peers_delaunay3.sh [R=3] [N=1000000] [SEED=1]
#
# What it runs, alternating the two tools R times so that both see the same machine state:
#   voroterra  build/bin/vt-bench delaunay3 --case uniform --n N --seed SEED --reps 3
#              (sort + insertion of N points uniform on the 2^20 lattice, each repetition in its own
#              process; JSON lines with the median, min and peak RSS incl. the input array)
#   CGAL       $VT_PEERS/bin/cgal_dt3 FILE 1 (Delaunay_triangulation_3(begin, end): CGAL's spatial sort +
#              hinted insertion, Epick kernel), on FILE = build/bin/vt-bench delaunay3 --dump FILE: the
#              very same lattice points scaled to [0,1000)^3, so both triangulate the same set (CGAL's
#              "cells" - finite cells - equal our tetrahedron count).
# Both time only the triangulation in-process.  Timings on the shared VM are noisy: compare the ratio
# within one run, keep the machine idle, and look at "loadavg".
set -euo pipefail
R="${1:-3}"
N="${2:-1000000}"
SEED="${3:-1}"
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VT_BENCH_BIN:-$here/../../build/bin/vt-bench}"
peers="${VT_PEERS:-/tmp/vt-peers}"
[ -x "$peers/bin/cgal_dt3" ] || { echo "peers_delaunay3: $peers/bin/cgal_dt3 missing (bash shared/bench/build.sh)" >&2; exit 2; }
file="$(mktemp /tmp/vt-d3-XXXXXX.xyz)"
trap 'rm -f "$file"' EXIT
"$bin" delaunay3 --dump "$file" --n "$N" --seed "$SEED"
for i in $(seq "$R"); do
    echo "{\"round\":$i,\"loadavg\":\"$(cut -d' ' -f1-3 /proc/loadavg)\"}"
    "$bin" delaunay3 --case uniform --n "$N" --seed "$SEED" --reps 3 2>/dev/null | grep -v '"meta"'
    "$peers/bin/cgal_dt3" "$file" 1
done
