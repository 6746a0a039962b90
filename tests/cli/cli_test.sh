#!/usr/bin/env bash
# CLI behaviour: outputs, one-line error messages and exit codes (0 ok, 1 usage,
# 2 data error), and no partial output files on failure.
# Usage: cli_test.sh PATH/TO/voroterra PATH/TO/vt-datagen
set -u
bin="$1"
datagen="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0

# expect CODE PATTERN(stdout+stderr, grep -E) -- ARGS...
expect() {
    local code="$1" pat="$2"
    shift 3
    "$bin" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null
    local rc=$?
    if [ "$rc" -ne "$code" ]; then
        echo "FAIL: voroterra $*: exit $rc, expected $code"; cat "$tmp/err"; fails=$((fails + 1)); return
    fi
    if ! cat "$tmp/out" "$tmp/err" | grep -Eq -- "$pat"; then
        echo "FAIL: voroterra $*: output does not match /$pat/"; cat "$tmp/out" "$tmp/err"
        fails=$((fails + 1)); return
    fi
    if [ "$code" -ne 0 ] && [ "$(wc -l <"$tmp/err")" -lt 1 ]; then
        echo "FAIL: voroterra $*: no error message"; fails=$((fails + 1))
    fi
}

expect 0 '^voroterra [0-9]+\.[0-9]+\.[0-9]+$' -- --version
expect 0 'commands:' -- --help
expect 1 'usage: voroterra' --
expect 1 "^voroterra: unknown command 'bogus'" -- bogus
for c in demo triangulate; do
    expect 0 "usage: voroterra $c" -- "$c" --help
done
expect 1 'voroterra triangulate: give exactly one of --random N and --grid WxH' -- triangulate
expect 1 'voroterra triangulate: --random needs a count' -- triangulate --random abc
expect 1 'voroterra triangulate: --random needs a count' -- triangulate --random 2
expect 1 'voroterra triangulate: --grid needs WxH' -- triangulate --grid 10by10
expect 1 "voroterra triangulate: unknown option '--frobnicate'" -- triangulate --grid 5x5 --frobnicate
expect 1 'give exactly one of' -- triangulate --grid 5x5 --random 10
expect 2 'voroterra triangulate: fewer than 3 non-collinear points: all 50 distinct points are collinear' \
    -- triangulate --grid 1x50
expect 2 'all 3 distinct points are collinear' -- triangulate --grid 3x1 --incremental
# 50x40 grid: n = 2000, h = 176, triangles = 2n - 2 - h = 3822; tiles must sum to the hull
expect 0 '"triangles":3822,"hull_sites":176,.*"check":"ok".*"tile_area_rel_error":0[,}]' \
    -- triangulate --grid 50x40 --json --tiles
expect 0 'self-check +ok' -- triangulate --random 3000 --incremental --seed 7
expect 0 'sites +1363 \(duplicate points merged: 1637\)' -- triangulate --random 3000 --extent 40
expect 0 'self-check +ok.*' -- demo
expect 0 '"points":154224,.*"check":"ok"' -- demo --json
expect 1 "voroterra demo: unknown option '--bogus'" -- demo --bogus

# ---- compress ----------------------------------------------------------------------
"$datagen" caldera --size 60x50 -o "$tmp/cal.f32" >/dev/null 2>&1 || { echo "FAIL: vt-datagen"; fails=$((fails + 1)); }
"$datagen" caldera --size 40x30 --holes 0.1 -o "$tmp/holes.f32" >/dev/null 2>&1
"$datagen" franke --points 800 --box 0,0,100,80 -o "$tmp/pts.xyz" >/dev/null 2>&1
cp "$tmp/cal.f32" "$tmp/bare.f32"
expect 0 'usage: voroterra compress' -- compress --help
expect 0 '^\| Voronoi tiles \| Error \(p=∞\) \[%\] \| Error \(p=2\) \[%\] \|' -- compress "$tmp/cal.f32" --tiles 300
expect 0 '^\| 200 \| [0-9.]+ \| [0-9.]+ \|' -- compress "$tmp/cal.f32" --tiles 300 --quiet
expect 0 'E2 [0-9.]+ %, Einf' -- compress "$tmp/bare.f32" --size 60x50 --tiles 100
expect 0 '\(0 no-data skipped\)' -- compress "$tmp/cal.f32" --tiles 50
expect 0 '[1-9][0-9]* no-data skipped' -- compress "$tmp/holes.f32" --tiles 100
expect 0 '\| 20 \|' -- compress "$tmp/cal.f32" --levels 10,20,30 --tiles 30
expect 0 'tiles' -- compress "$tmp/cal.f32" --rms 1% --select linf
expect 0 'tiles' -- compress "$tmp/cal.f32" --max-error 5 --select l2sum
expect 0 'tiles' -- compress "$tmp/cal.f32" --tiles 200 --quant 0.5 --sites "$tmp/q.xyz"
awk '{ v = $3 / 0.5; if (v != int(v)) bad = 1 } END { exit bad }' "$tmp/q.xyz" \
    || { echo "FAIL: --quant 0.5 sites are not multiples of 0.5"; fails=$((fails + 1)); }
expect 0 'tiles' -- compress "$tmp/pts.xyz" --tiles 200 --quant 0.05%
expect 1 '--quant needs a positive step' -- compress "$tmp/cal.f32" --quant -1
expect 0 'tiles' -- compress "$tmp/pts.xyz" --tiles 200 --report "$tmp/p.json" --sites "$tmp/p_sites.xyz"
grep -q '"levels":\[{"tiles":100,' "$tmp/p.json" || { echo "FAIL: json report"; fails=$((fails + 1)); }
[ "$(wc -l <"$tmp/p_sites.xyz")" -eq 200 ] || { echo "FAIL: --sites line count"; fails=$((fails + 1)); }
expect 0 'tiles' -- compress "$tmp/cal.f32" --tiles 120 --report "$tmp/t.csv" --sites "$tmp/t.xyz"
head -1 "$tmp/t.csv" | grep -q '^Voronoi tiles,Error (p=inf) \[%\],Error (p=2) \[%\]$' || { echo "FAIL: csv header"; fails=$((fails + 1)); }
[ "$(wc -l <"$tmp/t.xyz")" -eq 120 ] || { echo "FAIL: grid --sites line count"; fails=$((fails + 1)); }
# sites are samples of the grid in input coordinates: x = col, y = -row
awk '$1 != int($1) || $2 > 0 || $1 < 0 || $1 > 59 || $2 < -49 { bad = 1 } END { exit bad }' "$tmp/t.xyz" \
    || { echo "FAIL: --sites coordinates"; fails=$((fails + 1)); }
# deterministic output
"$bin" compress "$tmp/cal.f32" --tiles 150 --quiet --sites "$tmp/a.xyz" >/dev/null
"$bin" compress "$tmp/cal.f32" --tiles 150 --quiet --sites "$tmp/b.xyz" >/dev/null
cmp -s "$tmp/a.xyz" "$tmp/b.xyz" || { echo "FAIL: identical runs differ"; fails=$((fails + 1)); }
"$bin" compress "$tmp/cal.f32" --tiles 150 --quiet --threads 1 --sites "$tmp/c.xyz" >/dev/null
cmp -s "$tmp/a.xyz" "$tmp/c.xyz" || { echo "FAIL: --threads 1 differs"; fails=$((fails + 1)); }
expect 1 '--threads needs a count in \[1, 16\]' -- compress "$tmp/cal.f32" --threads 0
# duplicates in scattered input are merged, and said so
{ cat "$tmp/pts.xyz"; head -5 "$tmp/pts.xyz"; } >"$tmp/dup.xyz"
expect 0 'merged 5 point\(s\) that share a lattice position' -- compress "$tmp/dup.xyz" --tiles 50
# errors
expect 1 'voroterra compress: no input file' -- compress
expect 1 "voroterra compress: unknown option '--bogus'" -- compress "$tmp/cal.f32" --bogus
expect 1 'unknown input format' -- compress "$tmp/cal.png"
expect 1 '--tiles needs a count' -- compress "$tmp/cal.f32" --tiles 2
expect 1 '--rms needs a percentage' -- compress "$tmp/cal.f32" --rms abc
expect 1 '--select needs l2, linf or l2sum' -- compress "$tmp/cal.f32" --select best
expect 1 '--levels needs ascending' -- compress "$tmp/cal.f32" --levels 200,100
expect 1 '--report needs -, FILE.md' -- compress "$tmp/cal.f32" --report out.txt
expect 2 "voroterra compress: $tmp/missing.f32: cannot open" -- compress "$tmp/missing.f32" --size 4x4
expect 1 'no size given \(--size WxH\) and no sidecar' -- compress "$tmp/nosidecar.f32"
expect 2 'bytes, but 61x50 float32 samples need' -- compress "$tmp/bare.f32" --size 61x50
printf '1 2 3\n4 5\n' >"$tmp/bad.xyz"
expect 2 "$tmp/bad.xyz:2: expected 3 numbers" -- compress "$tmp/bad.xyz"
printf '0 0 1\n1 1 2\n2 2 3\n' >"$tmp/line.xyz"
expect 2 'fewer than 3 non-collinear points \(3 distinct points\)' -- compress "$tmp/line.xyz"
for i in $(seq 16); do printf '\000\000\300\177'; done >"$tmp/nan.f32" # 16 float32 NaN
expect 2 'fewer than 3 non-collinear points \(0 of 16 samples are valid, 16 no-data\)' -- compress "$tmp/nan.f32" --size 4x4
# no partial output when a write fails
expect 2 'cannot create' -- compress "$tmp/cal.f32" --tiles 50 --report "$tmp/nodir/r.md"
[ ! -e "$tmp/nodir/r.md" ] || { echo "FAIL: partial report"; fails=$((fails + 1)); }
expect 2 'cannot create' -- compress "$tmp/cal.f32" --tiles 50 --report "$tmp/r.md" --sites "$tmp/nodir/s.xyz"
ls "$tmp"/r.md.tmp.* >/dev/null 2>&1 && { echo "FAIL: temporary file left"; fails=$((fails + 1)); }
[ ! -e "$tmp/r.md" ] || { echo "FAIL: report written although the sites could not be"; fails=$((fails + 1)); }
# no-data heights in scattered input are skipped and counted, never a crash
{ cat "$tmp/pts.xyz"; echo "50 40 nan"; echo "20.5 30.5 nan"; } >"$tmp/ndpts.xyz"
expect 0 '\(2 no-data skipped\)' -- compress "$tmp/ndpts.xyz" --tiles 300

if [ "$fails" -ne 0 ]; then
    echo "cli_test: $fails failures"
    exit 1
fi
echo "cli_test: all passed"
