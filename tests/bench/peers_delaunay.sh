#!/bin/bash
# peers_delaunay.sh - voroterra's exact Delaunay core next to peer triangulators, same machine, one run.
#
# Usage:
#   bash tests/bench/peers_delaunay.sh [R=5] [OUT=/tmp/vt-peers-delaunay.jsonl]
#
#   R    repetitions per measurement (>= 3: vt-bench refuses fewer); every table value is a median of R.
#   OUT  file that receives every JSON line (it is overwritten).
#
# What it measures (all in one run, one after the other, on this machine):
#   (a) voroterra  build/bin/vt-bench delaunay --reps R --n 1000000 --grid 1000, all three cases:
#                  random-batch, random-incremental-hint, grid-batch.
#   (b) CGAL       cgal_dt2 tri FILE range R   (dt.insert(begin,end): spatial sort + hinted insertion)
#                  cgal_dt2 tri FILE seq R     (one point at a time in file order, previous vertex as hint)
#                  on FILE = 10^6 uniform random points and on the 1000x1000 grid.
#   (c) delaunator node "$VT_BENCH/delaunator.mjs" FILE R on the same two files.
#   (d) scipy      /usr/bin/python3 "$VT_BENCH/scipy_dt2.py" FILE R (Qhull), if Debian's scipy is there.
#   The peer input files come from the kit's generator:
#       gen_points uniform 1000000 SEED -o uni1m.xy       (SEED = $SEED, default 1; [0,1000)^2)
#       gen_points grid 1000 1000 -o grid1m.xy            (integer lattice 0..999 x 0..999, raster order)
#   They are raw little-endian float64 (x, y) records, no header (the kit's .xy format).
#
# Input difference (deliberate, and fine for a ratio): vt-bench does not read files. It generates its own
# int32 lattice inputs of the same sizes and distributions in memory: the random cases use 10^6 points
# uniform on the 30-bit lattice [0, 2^30-1]^2 (SplitMix64, seed 1, x = next % 2^30), so they are NOT
# the same points as uni1m.xy; grid-batch is the 1000x1000 lattice 0..999 in raster order, i.e. the same
# coordinates as grid1m.xy, but as integers. random-incremental-hint inserts the points one by one, each
# with its nearest already-inserted site as hint (found beforehand, untimed), which is the encoder's
# access pattern. CGAL seq instead uses the previous vertex in file order as hint: for random points that
# is a far-away vertex, so its walks are long. The ratio on that row compares two different access
# patterns, not only two implementations.
#
# Timing: every tool times only the triangulation in-process (input generation / file reading untimed).
# vt-bench runs each repetition in a fresh process; the peers repeat in one process (delaunator's first
# run includes node's JIT warm-up; the median hides it for R >= 3). The table recomputes every median
# from the runs arrays with one rule (sorted[floor(R/2)], which is also what each tool reports). Timings
# from a shared VM are noisy: compare only the ratios, within one run, and keep the machine idle.
#
# Output: stdout gets one wrapped JSON line per measurement (also written to OUT):
#   {"tool":"voroterra|cgal|delaunator|scipy|script","case":"...","input":"...","loadavg_after":"1m 5m 15m",
#    "result":{the tool's own JSON line, unchanged}}
# or, when a tool failed or was skipped, {"tool":...,"case":...,"error":"..."} / {...,"skipped":"..."}.
# It ends with a Markdown table: median seconds per tool and case and the ratio peer median / voroterra
# median for the matching case (> 1: voroterra is faster):
#   random-batch            <-> CGAL range, delaunator, scipy on uni1m.xy
#   grid-batch              <-> CGAL range, delaunator, scipy on grid1m.xy
#   random-incremental-hint <-> CGAL seq on uni1m.xy (different hint pattern, see above)
#   CGAL seq on grid1m.xy has no voroterra counterpart (shown without a ratio).
#
# Setup (once): bash /work/shared/bench/build.sh   (work dir /tmp/vt-peers: CGAL, scipy, node peers)
#               cmake -S . -B build && cmake --build build -j2 --target vt_bench
# Environment knobs:
#   VT_PEERS_ENV   the kit's env file (default /tmp/vt-peers/env.sh)
#   VT_BENCH_BIN   the vt-bench binary (default <repo>/build/bin/vt-bench; copied to scratch before use,
#                  so a rebuild during the run does not change what is measured)
#   SEED           gen_points seed for uni1m.xy (default 1)
#   CGAL_SEQ_REPS  repetitions for the two CGAL seq runs (default R; 0 skips them). CGAL seq on 10^6
#                  random points takes minutes per repetition.
# Runtime with R=3: about 8 minutes on the 2-core VM, most of it CGAL seq on the random file (~110 s per
# repetition), then scipy (~1 min) and CGAL seq on the grid (~17 s per repetition).
# Scratch files go to a mktemp folder under /tmp, removed at exit.
set -uo pipefail

R=${1:-5}
OUT=${2:-/tmp/vt-peers-delaunay.jsonl}
SEED=${SEED:-1}
case "$R" in '' | *[!0-9]*) echo "peers_delaunay.sh: R must be an integer >= 3 (got '$R')" >&2; exit 2 ;; esac
[ "$R" -ge 3 ] || { echo "peers_delaunay.sh: R must be >= 3 (vt-bench takes medians of >= 3 runs)" >&2; exit 2; }
SEQ_R=${CGAL_SEQ_REPS:-$R}
case "$SEQ_R" in '' | *[!0-9]*) echo "peers_delaunay.sh: CGAL_SEQ_REPS must be an integer" >&2; exit 2 ;; esac

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd -P)
VT_BIN=${VT_BENCH_BIN:-$ROOT/build/bin/vt-bench}
ENV_SH=${VT_PEERS_ENV:-/tmp/vt-peers/env.sh}

if [ ! -f "$ENV_SH" ]; then
  cat >&2 <<EOF
peers_delaunay.sh: the peer-benchmark kit is not set up ($ENV_SH is missing). Set it up with
    bash /work/shared/bench/build.sh          # apt-installs CGAL, scipy, ...; npm-installs delaunator
    . /tmp/vt-peers/env.sh && bash "\$VT_BENCH/smoke.sh"   # should end with "19 passed, 0 failed"
(or point VT_PEERS_ENV at another work dir's env.sh), then run this script again.
EOF
  exit 1
fi
# shellcheck disable=SC1090
. "$ENV_SH"
for t in gen_points cgal_dt2; do
  command -v "$t" >/dev/null 2>&1 || { echo "peers_delaunay.sh: $t not found after sourcing $ENV_SH; run bash /work/shared/bench/build.sh" >&2; exit 1; }
done
command -v node >/dev/null 2>&1 || { echo "peers_delaunay.sh: node not found; run bash /work/shared/bench/build.sh" >&2; exit 1; }
[ -f "${VT_BENCH:-}/delaunator.mjs" ] || { echo "peers_delaunay.sh: \$VT_BENCH/delaunator.mjs missing (VT_BENCH='${VT_BENCH:-}')" >&2; exit 1; }
if [ ! -x "$VT_BIN" ]; then
  echo "peers_delaunay.sh: $VT_BIN missing; build it: cmake -S $ROOT -B $ROOT/build && cmake --build $ROOT/build -j2 --target vt_bench" >&2
  exit 1
fi

S=$(mktemp -d /tmp/vt-peers-delaunay.XXXXXX) || exit 1
trap 'rm -rf "$S"' EXIT
cp "$VT_BIN" "$S/vt-bench" || exit 1
mkdir -p "$(dirname "$OUT")" && : > "$OUT" || { echo "peers_delaunay.sh: cannot write $OUT" >&2; exit 1; }
nfail=0

jstr() { # JSON string literal of $1 (single line)
  local s=${1//\\/\\\\}
  s=${s//\"/\\\"}
  s=$(printf '%s' "$s" | tr '\n\r\t' '   ' | tr -d '\000-\037')
  printf '"%s"' "$s"
}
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
  echo "peers_delaunay.sh: $tool $cas: $*" >&2
  out=$("$@" 2>"$S/err" | tail -n 1); rc=$?   # pipefail: the command's status
  if [ "$rc" = 0 ] && [ "${out:0:1}" = "{" ]; then
    emit "$tool" "$cas" "$input" result "$out"
  else
    fail "$tool" "$cas" "$input" "exit $rc: $(tail -n 3 "$S/err" | tr '\n' ' ')${out:0:200}"
  fi
}
loadavg() { cut -d' ' -f1-3 /proc/loadavg; }

# ---------------------------------------------------------------- inputs
UNI=$S/uni1m.xy GRID=$S/grid1m.xy
UNI_DESC="gen_points uniform 1000000 $SEED (float64, [0,1000)^2)"
GRID_DESC="gen_points grid 1000 1000 (float64, lattice 0..999)"
gen_points uniform 1000000 "$SEED" -o "$UNI" 2>"$S/err" || { cat "$S/err" >&2; exit 1; }
gen_points grid 1000 1000 -o "$GRID" 2>"$S/err" || { cat "$S/err" >&2; exit 1; }
for f in "$UNI" "$GRID"; do
  [ "$(stat -c %s "$f")" = 16000000 ] || { echo "peers_delaunay.sh: $f has the wrong size" >&2; exit 1; }
done
emit script start "" info "{\"reps\":$R,\"cgal_seq_reps\":$SEQ_R,\"seed\":$SEED,\"loadavg\":$(jstr "$(loadavg)"),\"date\":$(jstr "$(date -u +%FT%TZ)"),\"vt_bench\":$(jstr "$VT_BIN"),\"vt_bench_mtime\":$(jstr "$(date -u -r "$VT_BIN" +%FT%TZ)"),\"versions\":$(jstr "$(tr '\n' ';' < "${VT_PEERS:-/tmp/vt-peers}/versions.txt" 2>/dev/null)")}"

# ---------------------------------------------------------------- (a) voroterra
VT_RAND_DESC="vt-bench internal: 10^6 uniform int32 on [0,2^30-1]^2, SplitMix64 seed 1"
VT_GRID_DESC="vt-bench internal: 1000x1000 int32 lattice 0..999, raster order"
echo "peers_delaunay.sh: voroterra: vt-bench delaunay --reps $R --n 1000000 --grid 1000" >&2
"$S/vt-bench" delaunay --reps "$R" --n 1000000 --grid 1000 > "$S/vt.out" 2>"$S/err"
vtrc=$?
seen=" "
while IFS= read -r line; do
  [ "${line:0:1}" = "{" ] || continue
  cas=$(printf '%s' "$line" | sed -n 's/.*"case":"\([^"]*\)".*/\1/p')
  case "$line" in *'"bench":"meta"'*) cas=meta ;; esac
  case "$cas" in
    random-*) desc=$VT_RAND_DESC ;;
    grid-*) desc=$VT_GRID_DESC ;;
    *) desc="" ;;
  esac
  emit voroterra "${cas:-unknown}" "$desc" result "$line"
  seen="$seen$cas "
done < "$S/vt.out"
for cas in random-batch random-incremental-hint grid-batch; do
  case "$seen" in *" $cas "*) ;; *) fail voroterra "$cas" "" "vt-bench exit $vtrc: $(tail -n 3 "$S/err" | tr '\n' ' ')" ;; esac
done

# ---------------------------------------------------------------- (b)-(d) peers (slowest last)
run cgal random-range "$UNI_DESC" cgal_dt2 tri "$UNI" range "$R"
run cgal grid-range "$GRID_DESC" cgal_dt2 tri "$GRID" range "$R"
run delaunator random "$UNI_DESC" node "$VT_BENCH/delaunator.mjs" "$UNI" "$R"
run delaunator grid "$GRID_DESC" node "$VT_BENCH/delaunator.mjs" "$GRID" "$R"
if [ -x /usr/bin/python3 ] && /usr/bin/python3 -c 'import numpy, scipy.spatial' 2>/dev/null; then
  run scipy random "$UNI_DESC" /usr/bin/python3 "$VT_BENCH/scipy_dt2.py" "$UNI" "$R"
  run scipy grid "$GRID_DESC" /usr/bin/python3 "$VT_BENCH/scipy_dt2.py" "$GRID" "$R"
else
  emit scipy random "$UNI_DESC" skipped '"no /usr/bin/python3 with numpy and scipy"'
  emit scipy grid "$GRID_DESC" skipped '"no /usr/bin/python3 with numpy and scipy"'
fi
if [ "$SEQ_R" -gt 0 ]; then
  run cgal grid-seq "$GRID_DESC" cgal_dt2 tri "$GRID" seq "$SEQ_R"
  run cgal random-seq "$UNI_DESC" cgal_dt2 tri "$UNI" seq "$SEQ_R"
else
  emit cgal grid-seq "$GRID_DESC" skipped '"CGAL_SEQ_REPS=0"'
  emit cgal random-seq "$UNI_DESC" skipped '"CGAL_SEQ_REPS=0"'
fi
emit script end "" info "{\"loadavg\":$(jstr "$(loadavg)"),\"date\":$(jstr "$(date -u +%FT%TZ)"),\"failures\":$nfail}"

# ---------------------------------------------------------------- summary table
cat > "$S/table.mjs" <<'EOF'
import fs from 'fs';
const rows = fs.readFileSync(process.argv[2], 'utf8').split('\n').filter(Boolean).map(l => JSON.parse(l));
const med = a => { const s = [...a].sort((x, y) => x - y); return s[Math.floor(s.length / 2)]; };
const get = (tool, cas) => rows.find(r => r.tool === tool && r.case === cas);
const runsOf = r => r && r.result && (r.result.runs || r.result.runs_s);
const medOf = r => { const a = runsOf(r); return a && a.length ? med(a) : null; };
const f = (x, d = 3) => (x == null ? '—' : x.toFixed(d));
const vt = c => medOf(get('voroterra', c));
const spec = [ // tool, case, matching voroterra case
  ['voroterra', 'random-batch', null], ['voroterra', 'grid-batch', null], ['voroterra', 'random-incremental-hint', null],
  ['cgal', 'random-range', 'random-batch'], ['delaunator', 'random', 'random-batch'], ['scipy', 'random', 'random-batch'],
  ['cgal', 'grid-range', 'grid-batch'], ['delaunator', 'grid', 'grid-batch'], ['scipy', 'grid', 'grid-batch'],
  ['cgal', 'random-seq', 'random-incremental-hint'], ['cgal', 'grid-seq', null],
];
const start = get('script', 'start'), end = get('script', 'end');
console.log('');
console.log(`### Delaunay, 10^6 points: median wall seconds of R=${start ? start.info.reps : '?'}` +
  (start && start.info.cgal_seq_reps !== start.info.reps ? ` (CGAL seq: ${start.info.cgal_seq_reps})` : '') +
  ` (loadavg ${start ? start.info.loadavg : '?'} → ${end ? end.info.loadavg : '?'})`);
console.log('');
console.log('| tool | case | input | triangles | median s | runs | voroterra case | voroterra median s | peer / voroterra |');
console.log('|---|---|---|---:|---:|---:|---|---:|---:|');
const mism = [];
for (const [tool, cas, vcase] of spec) {
  const r = get(tool, cas);
  const file = tool === 'voroterra' ? (cas.startsWith('grid') ? 'int lattice 1000²' : 'int uniform 2^30²')
                                    : (cas.startsWith('grid') ? 'grid1m.xy' : 'uni1m.xy');
  if (!r || !r.result) {
    const why = !r ? 'not run' : r.error ? 'FAILED' : 'skipped';
    console.log(`| ${tool} | ${cas} | ${file} | — | ${why} | — | ${vcase || '—'} | ${f(vcase && vt(vcase))} | — |`);
    continue;
  }
  const m = medOf(r), runs = runsOf(r).length;
  const own = r.result.seconds ?? r.result.median_s;
  if (own != null && Math.abs(own - m) > 1e-4 + 1e-3 * m) mism.push(`${tool} ${cas}: reported ${own}, recomputed ${m}`);
  const v = vcase ? vt(vcase) : null;
  const ratio = v ? `${(m / v).toFixed(2)}×` : '—';
  const tri = r.result.triangles ?? '—';
  console.log(`| ${tool} | ${cas} | ${file} | ${tri} | ${f(m)} | ${runs} | ${vcase || '—'} | ${f(v)} | ${ratio} |`);
}
console.log('');
console.log('peer / voroterra > 1 means voroterra is faster. Inputs: vt-bench generates its own int32 inputs ' +
  '(random: 10^6 uniform on [0,2^30-1]², not the same points as uni1m.xy; grid: the same 0..999 lattice as grid1m.xy). ' +
  'CGAL seq hints with the previous vertex in file order, voroterra random-incremental-hint with the nearest ' +
  'inserted site (untimed): different access patterns. CGAL grid-seq has no voroterra counterpart.');
for (const s of mism) console.log(`WARNING: median mismatch ${s}`);
for (const file of ['random', 'grid']) { // the peers triangulate the same file: their triangle counts must agree
  const t = rows.filter(r => r.result && r.result.triangles != null && ['cgal', 'delaunator', 'scipy'].includes(r.tool) &&
                             r.case.startsWith(file)).map(r => `${r.tool} ${r.case}: ${r.result.triangles}`);
  if (new Set(t.map(x => x.split(': ')[1])).size > 1) console.log(`WARNING: triangle counts differ on the ${file} file: ${t.join(', ')}`);
}
const bad = rows.filter(r => r.error);
for (const r of bad) console.log(`FAILED: ${r.tool} ${r.case}: ${r.error}`);
EOF
node "$S/table.mjs" "$OUT" || nfail=$((nfail + 1))
echo ""
echo "JSON lines: $OUT"
[ "$nfail" = 0 ]
