#!/usr/bin/env bash
# peers_sibson.sh - Sibson (natural-neighbour) interpolation: voroterra vs CGAL, side by side, one run.
#
# Usage:
#   bash tests/bench/peers_sibson.sh [R=5] [OUT=/tmp/vt-peers-sibson.jsonl]
#
#   R    repetitions per measurement (>= 3: vt-bench refuses fewer); every table value is a median of R.
#   OUT  file that receives every JSON line (it is overwritten).
#
# What it measures (all in one run, one after the other, on this machine):
#   (a) voroterra  build/bin/vt-bench sibson --reps R, all three cases (random, grid, random-order).
#                  Timed: vt_sibson_value per query, 10^6 queries (the triangulation build is untimed).
#   (b) CGAL       cgal_dt2 nn SITES.xyz QUERIES.xy MODE R on the SAME sites and queries:
#                    random        walk
#                    grid          walk
#                    random-order  walk and hier
#                  walk: range-inserted Delaunay_triangulation_2, each query located from the previous
#                  query's face; hier: spatially sorted Triangulation_hierarchy_2, hierarchy locate.
#                  CGAL's interp time (interp_median_s) covers, per query, the locate plus
#                  CGAL::natural_neighbor_coordinates_2 plus the weighted sum sum(w_i z_i)/sum(w_i);
#                  its build time (build_median_s) is reported in the JSON line but not compared.
#
# Inputs: `vt-bench sibson --dump DIR` writes its own case inputs (the same function that builds them
# for the timed runs) as float64 files in the kit's raw little-endian .xyz / .xy records:
#   random        100000 sites x = splitmix % 2^24, y = splitmix % 2^24 (SplitMix64, state 7, x drawn
#                 first), then the 4 corners (0,0) (2^24-1,0) (2^24-1,2^24-1) (0,2^24-1);
#                 10^6 queries ((0.5+c)*(2^24-1)/1000, (0.5+r)*(2^24-1)/1000), c fastest (raster order).
#   grid          317x317 sites (i % 317, i / 317); 10^6 queries (20+0.25c, 20+0.25r), c, r in 0..999.
#   random-order  the random sites; the random queries shuffled by vt-bench's Fisher-Yates
#                 (for i = 10^6 .. 2: j = splitmix % i, swap i-1 and j), continuing the same SplitMix64
#                 stream after the 200000 site draws.
#   z per site    z = 100*x/2^24 + 0.001*(x % 97)*(y % 89): vt-bench's own site values (smooth ramp plus
#                 a small bounded ripple). Both tools therefore interpolate the same function, and
#                 CGAL's z_sum must match vt-bench's checksum (the sum of the 10^6 values); the table
#                 shows their relative difference as a check that inputs and results agree.
# All queries lie inside the sites' convex hull, so CGAL's "outside" count must be 0 in every case.
#
# Timing: both tools time only the interpolation loop in-process (input generation / file reading and
# the triangulation build untimed). vt-bench runs each repetition in a fresh process; cgal_dt2 repeats
# build + interpolation in one process. The table recomputes every median from the runs arrays with one
# rule (sorted[floor(R/2)], which is also what each tool reports). Timings from a shared VM are noisy:
# compare only the ratios, within one run, and keep the machine otherwise idle.
#
# Output: stdout gets one wrapped JSON line per measurement (also written to OUT):
#   {"tool":"voroterra|cgal|script","case":"...","input":"...","loadavg_after":"1m 5m 15m",
#    "result":{the tool's own JSON line, unchanged}}
# or, when a tool failed, {"tool":...,"case":...,"error":"..."}.
# It ends with a Markdown table: per case the voroterra median, the CGAL walk median, the CGAL hier
# median (random-order only) and the ratios CGAL median / voroterra median (> 1: voroterra is faster).
#
# Setup (once): bash /work/shared/bench/build.sh   (work dir /tmp/vt-peers: CGAL)
#               cmake -S . -B build && cmake --build build -j2 --target vt_bench
# Environment knobs:
#   VT_PEERS_ENV   the kit's env file (default /tmp/vt-peers/env.sh)
#   VT_BENCH_BIN   the vt-bench binary (default <repo>/build/bin/vt-bench; copied to scratch before use,
#                  so a rebuild during the run does not change what is measured)
# Runtime with R=3: about 50 s on the 2-core VM, most of it CGAL walk on random-order (~10 s per
# repetition: incoherent queries make every walk long).
# Needs: bash, /usr/bin/python3 (standard library only, for the table). Scratch files go to a
# mktemp folder under /tmp (about 60 MB), removed at exit.
set -uo pipefail

R=${1:-5}
OUT=${2:-/tmp/vt-peers-sibson.jsonl}
case "$R" in '' | *[!0-9]*) echo "peers_sibson.sh: R must be an integer >= 3 (got '$R')" >&2; exit 2 ;; esac
[ "$R" -ge 3 ] || { echo "peers_sibson.sh: R must be >= 3 (vt-bench takes medians of >= 3 runs)" >&2; exit 2; }

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd -P)
VT_BIN=${VT_BENCH_BIN:-$ROOT/build/bin/vt-bench}
ENV_SH=${VT_PEERS_ENV:-/tmp/vt-peers/env.sh}
PY=/usr/bin/python3

if [ ! -f "$ENV_SH" ]; then
  cat >&2 <<EOF
peers_sibson.sh: the peer-benchmark kit is not set up ($ENV_SH is missing). Set it up with
    bash /work/shared/bench/build.sh          # apt-installs CGAL, ...; builds cgal_dt2
    . /tmp/vt-peers/env.sh && bash "\$VT_BENCH/smoke.sh"   # should end with "19 passed, 0 failed"
(or point VT_PEERS_ENV at another work dir's env.sh), then run this script again.
EOF
  exit 1
fi
# shellcheck disable=SC1090
. "$ENV_SH"
command -v cgal_dt2 >/dev/null 2>&1 || { echo "peers_sibson.sh: cgal_dt2 not found after sourcing $ENV_SH; run bash /work/shared/bench/build.sh" >&2; exit 1; }
[ -x "$PY" ] || { echo "peers_sibson.sh: $PY not found (needed for the summary table)" >&2; exit 1; }
if [ ! -x "$VT_BIN" ]; then
  echo "peers_sibson.sh: $VT_BIN missing; build it: cmake -S $ROOT -B $ROOT/build && cmake --build $ROOT/build -j2 --target vt_bench" >&2
  exit 1
fi

S=$(mktemp -d /tmp/vt-peers-sibson.XXXXXX) || exit 1
trap 'rm -rf "$S"' EXIT
cp "$VT_BIN" "$S/vt-bench" || exit 1
mkdir -p "$(dirname "$OUT")" && : > "$OUT" || { echo "peers_sibson.sh: cannot write $OUT" >&2; exit 1; }
nfail=0

jstr() { # JSON string literal of $1 (single line)
  local s=${1//\\/\\\\}
  s=${s//\"/\\\"}
  s=$(printf '%s' "$s" | tr '\n\r\t' '   ' | tr -d '\000-\037')
  printf '"%s"' "$s"
}
loadavg() { cut -d' ' -f1-3 /proc/loadavg; }
emit() { # TOOL CASE INPUT KEY RAWJSON : one wrapped line to stdout and OUT
  local line
  line=$(printf '{"tool":%s,"case":%s,"input":%s,"loadavg_after":%s,"%s":%s}' "$(jstr "$1")" "$(jstr "$2")" \
    "$(jstr "$3")" "$(jstr "$(loadavg)")" "$4" "$5")
  printf '%s\n' "$line" | tee -a "$OUT"
}
fail() { # TOOL CASE INPUT MESSAGE
  nfail=$((nfail + 1))
  emit "$1" "$2" "$3" error "$(jstr "$4")"
}
# run TOOL CASE INPUT COMMAND... : the command's last stdout line must be a JSON object
run() {
  local tool=$1 cas=$2 input=$3 out rc; shift 3
  echo "peers_sibson.sh: $tool $cas: $*" >&2
  out=$("$@" 2>"$S/err" | tail -n 1); rc=$?   # pipefail: the command's status
  if [ "$rc" = 0 ] && [ "${out:0:1}" = "{" ]; then
    emit "$tool" "$cas" "$input" result "$out"
  else
    fail "$tool" "$cas" "$input" "exit $rc: $(tail -n 3 "$S/err" | tr '\n' ' ')${out:0:200}"
  fi
}

# ---------------------------------------------------------------- inputs (vt-bench's own, as float64)
"$S/vt-bench" sibson --dump "$S" >"$S/gen.out" 2>"$S/err" ||
  { echo "peers_sibson.sh: vt-bench sibson --dump failed:" >&2; cat "$S/err" >&2; exit 1; }
for f in random_q.xy grid_q.xy random-order_q.xy; do
  [ "$(stat -c %s "$S/$f")" = 16000000 ] || { echo "peers_sibson.sh: $S/$f has the wrong size" >&2; exit 1; }
done
[ "$(stat -c %s "$S/random.xyz")" = $((100004 * 24)) ] && [ "$(stat -c %s "$S/grid.xyz")" = $((317 * 317 * 24)) ] ||
  { echo "peers_sibson.sh: a site file has the wrong size" >&2; exit 1; }

RAND_S="100000 SplitMix64(7) sites on [0,2^24)^2 + 4 corners, vt-bench z"
GRID_S="317x317 integer lattice 0..316, vt-bench z"
declare -A QDESC=(
  [random]="$RAND_S; 10^6 raster-order queries ((0.5+c)(2^24-1)/1000, (0.5+r)(2^24-1)/1000)"
  [grid]="$GRID_S; 10^6 queries (20+0.25c, 20+0.25r), raster order"
  [random-order]="$RAND_S; the random queries, Fisher-Yates shuffled (SplitMix64 stream continued)"
)
emit script start "" info "{\"reps\":$R,\"loadavg\":$(jstr "$(loadavg)"),\"date\":$(jstr "$(date -u +%FT%TZ)"),\"vt_bench\":$(jstr "$VT_BIN"),\"vt_bench_mtime\":$(jstr "$(date -u -r "$VT_BIN" +%FT%TZ)"),\"versions\":$(jstr "$(tr '\n' ';' < "${VT_PEERS:-/tmp/vt-peers}/versions.txt" 2>/dev/null)")}"

# ---------------------------------------------------------------- (a) voroterra
echo "peers_sibson.sh: voroterra: vt-bench sibson --reps $R" >&2
"$S/vt-bench" sibson --reps "$R" > "$S/vt.out" 2>"$S/err"
vtrc=$?
seen=" "
while IFS= read -r line; do
  [ "${line:0:1}" = "{" ] || continue
  cas=$(printf '%s' "$line" | sed -n 's/.*"case":"\([^"]*\)".*/\1/p')
  case "$line" in *'"bench":"meta"'*) cas=meta ;; esac
  desc=""; [ -n "${QDESC[$cas]:-}" ] && desc="vt-bench internal, int32 sites: ${QDESC[$cas]}"
  emit voroterra "${cas:-unknown}" "$desc" result "$line"
  seen="$seen$cas "
done < "$S/vt.out"
for cas in random grid random-order; do
  case "$seen" in *" $cas "*) ;; *) fail voroterra "$cas" "" "vt-bench exit $vtrc: $(tail -n 3 "$S/err" | tr '\n' ' ')" ;; esac
done

# ---------------------------------------------------------------- (b) CGAL
run cgal random-walk "float64 files: ${QDESC[random]}" cgal_dt2 nn "$S/random.xyz" "$S/random_q.xy" walk "$R"
run cgal grid-walk "float64 files: ${QDESC[grid]}" cgal_dt2 nn "$S/grid.xyz" "$S/grid_q.xy" walk "$R"
run cgal random-order-hier "float64 files: ${QDESC[random-order]}" cgal_dt2 nn "$S/random.xyz" "$S/random-order_q.xy" hier "$R"
run cgal random-order-walk "float64 files: ${QDESC[random-order]}" cgal_dt2 nn "$S/random.xyz" "$S/random-order_q.xy" walk "$R"
emit script end "" info "{\"loadavg\":$(jstr "$(loadavg)"),\"date\":$(jstr "$(date -u +%FT%TZ)"),\"failures\":$nfail}"

# ---------------------------------------------------------------- summary table
cat > "$S/table.py" <<'EOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
def get(tool, cas):
    return next((r for r in rows if r.get('tool') == tool and r.get('case') == cas), None)
def med(a):
    return sorted(a)[len(a) // 2] if a else None
def runs(r):
    if not r or 'result' not in r: return None
    return r['result'].get('runs') or r['result'].get('interp_runs_s')
def f(x, d=3):
    return '—' if x is None else f'{x:.{d}f}'
def ratio(a, b):
    return '—' if a is None or not b else f'{a / b:.2f}×'
start, end = get('script', 'start'), get('script', 'end')
print()
print(f"### Sibson, 10^6 queries: median wall seconds of R={start['info']['reps'] if start else '?'} "
      f"(loadavg {start['info']['loadavg'] if start else '?'} → {end['info']['loadavg'] if end else '?'})")
print()
print('| case | voroterra median s | CGAL walk median s | CGAL hier median s | CGAL walk / voroterra | '
      'CGAL hier / voroterra | CGAL outside | z_sum vs checksum (rel.) |')
print('|---|---:|---:|---:|---:|---:|---:|---:|')
warn = []
for cas in ('random', 'grid', 'random-order'):
    v, w, h = get('voroterra', cas), get('cgal', cas + '-walk'), get('cgal', cas + '-hier')
    vm, wm, hm = med(runs(v)), med(runs(w)), med(runs(h))
    for name, r, m, key in (('voroterra ' + cas, v, vm, 'seconds'), ('cgal %s-walk' % cas, w, wm, 'interp_median_s'),
                            ('cgal %s-hier' % cas, h, hm, 'interp_median_s')):
        own = r and r.get('result', {}).get(key)
        if own is not None and m is not None and abs(own - m) > 1e-4 + 1e-3 * m:
            warn.append(f'median mismatch {name}: reported {own}, recomputed {m}')
    outs, rels = [], []
    chk = v and v.get('result', {}).get('checksum')
    for r in (w, h):
        if r and 'result' in r:
            res = r['result']
            outs.append(str(res.get('outside')))
            if res.get('outside'):
                warn.append(f"{r['case']}: {res['outside']} queries outside the hull (expected 0)")
            if res.get('nq') != 1000000:
                warn.append(f"{r['case']}: nq = {res.get('nq')} (expected 1000000)")
            zs = res.get('z_sum')
            if chk is not None and zs is not None:
                rel = abs(zs - chk) / max(abs(chk), 1e-300)
                rels.append(f'{rel:.1e}')
                if rel > 1e-9:
                    warn.append(f"{r['case']}: CGAL z_sum {zs} differs from voroterra checksum {chk} (rel. {rel:.2e})")
    hcell = f(hm) if h else '—'
    print(f"| {cas} | {f(vm)} | {f(wm)} | {hcell} | {ratio(wm, vm)} | {ratio(hm, vm) if h else '—'} | "
          f"{' / '.join(outs) or '—'} | {' / '.join(rels) or '—'} |")
print()
print('CGAL / voroterra > 1 means voroterra is faster. Same sites (as float64) and same queries for both tools; '
      'CGAL interp = locate + natural_neighbor_coordinates_2 + weighted sum; voroterra = vt_sibson_value. '
      'CGAL hier is measured on random-order only. "outside" and the z_sum column list walk / hier; '
      'cgal_dt2 prints z_sum with 12 significant digits, so ~1e-12 is agreement.')
for s in warn: print('WARNING: ' + s)
for r in rows:
    if r.get('error'): print(f"FAILED: {r['tool']} {r['case']}: {r['error']}")
EOF
"$PY" "$S/table.py" "$OUT" || nfail=$((nfail + 1))
echo ""
echo "JSON lines: $OUT"
[ "$nfail" = 0 ]
