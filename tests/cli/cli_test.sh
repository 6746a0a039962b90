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

expect 0 '^voroterra [0-9]+\.[0-9]+\.[0-9]+ \(stream format [0-9]+\.[0-9]+; optional formats: [a-z ]+\)$' -- --version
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
expect 0 '^\| tiles \| E∞ % \| E₂ % \| bytes \| bits/sample \| ratio \|' -- compress "$tmp/cal.f32" --tiles 300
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
head -1 "$tmp/t.csv" | grep -q '^tiles,linf_pct,l2_pct,bytes,bits_per_sample,ratio$' || { echo "FAIL: csv header"; fails=$((fails + 1)); }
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
# a number beyond the double range is an error, 'inf' or 'nan' text a no-data height
printf '0 0 1\n1 0 2\n0 1 3\n1 1 -1e400\n' >"$tmp/huge.xyz"
expect 2 "$tmp/huge.xyz:4: '-1e400' is beyond the double range" -- compress "$tmp/huge.xyz"
printf '0 0 1\n1 0 2\n0 1 3\n1 1 inf\n2 2 nan\n' >"$tmp/inf.xyz"
expect 0 '3 samples \(2 no-data skipped\)' -- compress "$tmp/inf.xyz" -o "$tmp/inf.vtz"
printf 'ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 1e400\n' >"$tmp/huge.asc"
expect 2 "$tmp/huge.asc:7: value 4 of 4, '1e400', is beyond the float range" -- compress "$tmp/huge.asc"
printf '0 0 1\n1 1 2\n2 2 3\n' >"$tmp/line.xyz"
expect 2 'fewer than 3 non-collinear points \(3 distinct points\)' -- compress "$tmp/line.xyz"
for i in $(seq 16); do printf '\000\000\300\177'; done >"$tmp/nan.f32" # 16 float32 NaN
expect 2 'fewer than 3 non-collinear points \(0 of 16 samples are valid, 16 no-data\)' -- compress "$tmp/nan.f32" --size 4x4
# no partial output when a write fails
expect 2 'cannot create' -- compress "$tmp/cal.f32" --tiles 50 --report "$tmp/nodir/r.md"
[ ! -e "$tmp/nodir/r.md" ] || { echo "FAIL: partial report"; fails=$((fails + 1)); }
# a stream that cannot be written leaves neither it nor the report that came with it
expect 2 'cannot create' -- compress "$tmp/cal.f32" --tiles 50 -o "$tmp/nodir/c.vtz" --report "$tmp/o_r.md"
[ ! -e "$tmp/o_r.md" ] || { echo "FAIL: report written although the stream failed"; fails=$((fails + 1)); }
expect 1 '-o needs a file name' -- compress "$tmp/cal.f32" -o
expect 1 '--quant needs a positive step' -- compress "$tmp/cal.f32" --quant 0 -o "$tmp/q0.vtz"
[ ! -e "$tmp/q0.vtz" ] || { echo "FAIL: stream written after a usage error"; fails=$((fails + 1)); }
# the stream to stdout, the table to stderr
"$bin" compress "$tmp/cal.f32" --tiles 60 -o - --quiet >"$tmp/so.vtz" 2>"$tmp/so.err" || { echo "FAIL: -o -"; fails=$((fails + 1)); }
head -c 4 "$tmp/so.vtz" | od -An -c | grep -q 'V   T   Z' || { echo "FAIL: -o - is not a stream"; fails=$((fails + 1)); }
grep -q '^| tiles |' "$tmp/so.err" || { echo "FAIL: -o - table not on stderr"; fails=$((fails + 1)); }
expect 2 'cannot create' -- compress "$tmp/cal.f32" --tiles 50 --report "$tmp/r.md" --sites "$tmp/nodir/s.xyz"
ls "$tmp"/r.md.tmp.* >/dev/null 2>&1 && { echo "FAIL: temporary file left"; fails=$((fails + 1)); }
[ ! -e "$tmp/r.md" ] || { echo "FAIL: report written although the sites could not be"; fails=$((fails + 1)); }
# no-data heights in scattered input are skipped and counted, never a crash
{ cat "$tmp/pts.xyz"; echo "50 40 nan"; echo "20.5 30.5 nan"; } >"$tmp/ndpts.xyz"
expect 0 '\(2 no-data skipped\)' -- compress "$tmp/ndpts.xyz" --tiles 300

# ---- decode / info / report ----------------------------------------------------------
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
# absent FILE...: none of the files exists, and no temporary is left in $tmp
absent() {
    local f
    for f in "$@"; do [ ! -e "$f" ] || fail "$f was written although the command failed"; done
    ! ls "$tmp"/*.tmp.* >/dev/null 2>&1 || fail "temporary file left: $(ls "$tmp"/*.tmp.*)"
}
# a sidecar's geometry, when given, must be valid (a spacing of 0 or a NaN origin
# would only fail deep inside the encoder, or give a stream no reader accepts)
head -c 48 /dev/zero >"$tmp/side.f32"
for bad in '"dx": 0' '"dy": -2' '"dx": 1e400' '"x0": nan' '"y0": true' '"dy": "abc"'; do
    key=$(echo "$bad" | cut -d'"' -f2)
    printf '{"width": 4, "height": 3, %s}\n' "$bad" >"$tmp/side.json"
    expect 2 "side.json: \"$key\" is not a (positive )?finite number" -- compress "$tmp/side.f32" -o "$tmp/side.vtz"
done
printf '{"width": 4, "height": 3, "x0": 1e308, "dx": 1e308}\n' >"$tmp/side.json"
expect 2 "side.json: the last sample's position .* is beyond the double range" -- compress "$tmp/side.f32" -o "$tmp/side.vtz"
absent "$tmp/side.vtz"
printf '{"width": 4, "height": 3, "dx": 0.5, "dy": 2, "x0": -7, "y0": 3, "name": null}\n' >"$tmp/side.json"
expect 0 'tiles' -- compress "$tmp/side.f32" -o "$tmp/side.vtz" --quiet
expect 0 'spacing +dx 0.5, dy 2 ' -- info "$tmp/side.vtz"
printf '{"width": 4, "height": 3, "x0": null, "dx": null}\n' >"$tmp/side.json" # null = absent
expect 0 'tiles' -- compress "$tmp/side.f32" -o "$tmp/side.vtz" --quiet
expect 0 'origin +x0 0, y0 0 ' -- info "$tmp/side.vtz"
expect 0 'spacing +dx 1, dy 1 ' -- info "$tmp/side.vtz"
for c in decode info report; do
    expect 0 "usage: voroterra $c" -- "$c" --help
    expect 1 "voroterra $c: unknown option '--bogus'" -- "$c" "$tmp/cal.vtz" --bogus
    expect 1 "voroterra $c: no input stream" -- "$c"
done
expect 0 '^  decode ' -- --help
expect 0 '^  info ' -- --help
expect 0 '^  report ' -- --help
# errors that need no stream
expect 2 "voroterra decode: $tmp/missing.vtz: cannot open" -- decode "$tmp/missing.vtz" -o "$tmp/m.f32"
absent "$tmp/m.f32" "$tmp/m.json"
expect 2 "voroterra info: $tmp/missing.vtz: cannot open" -- info "$tmp/missing.vtz"
expect 2 "voroterra report: $tmp/missing.vtz: cannot open" -- report "$tmp/missing.vtz" --against "$tmp/cal.f32"
printf 'this is not a voroterra stream\n' >"$tmp/bad.vtz"
expect 2 "voroterra decode: $tmp/bad.vtz: " -- decode "$tmp/bad.vtz" -o "$tmp/bad_out.f32"
absent "$tmp/bad_out.f32" "$tmp/bad_out.json"
expect 2 "voroterra info: $tmp/bad.vtz: no readable header" -- info "$tmp/bad.vtz"
expect 2 "voroterra report: $tmp/bad.vtz: " -- report "$tmp/bad.vtz" --against "$tmp/cal.f32" --report "$tmp/bad.md"
absent "$tmp/bad.md"
: >"$tmp/empty.vtz"
expect 2 "voroterra decode: $tmp/empty.vtz: " -- decode "$tmp/empty.vtz" -o "$tmp/empty.xyz"
absent "$tmp/empty.xyz"
expect 2 "voroterra info: $tmp/empty.vtz: no readable header" -- info "$tmp/empty.vtz"
expect 1 'voroterra decode: no output: give -o' -- decode "$tmp/bad.vtz"
expect 1 'unknown output format \(want .f32, .xyz or -\)' -- decode "$tmp/bad.vtz" -o "$tmp/x.png"
expect 1 '--level needs a level index' -- decode "$tmp/bad.vtz" --level -1 -o "$tmp/x.f32"
expect 1 '--tiles needs a tile count' -- decode "$tmp/bad.vtz" --tiles x -o "$tmp/x.f32"
expect 1 'at most one of --level and --tiles' -- decode "$tmp/bad.vtz" --level 1 --tiles 100 -o "$tmp/x.f32"
expect 1 '--grid needs WxH with W, H >= 2' -- decode "$tmp/bad.vtz" --grid 1x10 -o "$tmp/x.f32"
expect 1 'at most one of --grid and --at' -- decode "$tmp/bad.vtz" --grid 8x8 --at "$tmp/pts.xyz" -o "$tmp/x.xyz"
expect 1 "--at writes 'x y z' text" -- decode "$tmp/bad.vtz" --at "$tmp/pts.xyz" -o "$tmp/x.f32"
expect 1 'only one of -o and --sites can be' -- decode "$tmp/bad.vtz" -o - --sites -
expect 1 'voroterra report: no original: give --against' -- report "$tmp/bad.vtz"
expect 1 'unknown original format' -- report "$tmp/bad.vtz" --against "$tmp/cal.png"
expect 1 '--report needs -, FILE.md' -- report "$tmp/bad.vtz" --against "$tmp/cal.f32" --report out.txt
absent "$tmp/x.f32" "$tmp/x.json" "$tmp/x.xyz"

# streams (compress -o) and the tables: report must reproduce compress's table exactly
expect 0 'tiles' -- compress "$tmp/cal.f32" --tiles 300 -o "$tmp/cal.vtz" --report "$tmp/cal_c.md" --sites "$tmp/cal_cs.xyz"
[ -s "$tmp/cal.vtz" ] || fail "compress -o wrote no stream"
head -1 "$tmp/cal_c.md" | grep -q '^| tiles | E∞ % | E₂ % | bytes | bits/sample | ratio |$' || fail "compress md header"
expect 0 'largest difference from the encoder' -- report "$tmp/cal.vtz" --against "$tmp/cal.f32" --report "$tmp/cal_r.md"
cmp -s "$tmp/cal_c.md" "$tmp/cal_r.md" || { fail "report md differs from compress md"; diff "$tmp/cal_c.md" "$tmp/cal_r.md"; }
expect 0 '^\| tiles \| E∞ % \| E₂ % \| bytes \| bits/sample \| ratio \|$' -- report "$tmp/cal.vtz" --against "$tmp/cal.f32"
expect 0 '^\| 300 \| [0-9]+\.[0-9]{4} \| [0-9]+\.[0-9]{4} \| [0-9]+ \| [0-9]+\.[0-9]{3} \| [0-9]+\.[0-9] \|$' \
    -- report "$tmp/cal.vtz" --against "$tmp/cal.f32" --quiet
for ext in csv json; do
    expect 0 'tiles' -- compress "$tmp/cal.f32" --tiles 300 -o "$tmp/cal_$ext.vtz" --report "$tmp/cal_c.$ext"
    cmp -s "$tmp/cal.vtz" "$tmp/cal_$ext.vtz" || fail "compress -o is not deterministic ($ext run)"
    expect 0 'largest difference' -- report "$tmp/cal.vtz" --against "$tmp/cal.f32" --report "$tmp/cal_r.$ext"
    cmp -s "$tmp/cal_c.$ext" "$tmp/cal_r.$ext" || { fail "report $ext differs from compress $ext"; diff "$tmp/cal_c.$ext" "$tmp/cal_r.$ext"; }
done
head -1 "$tmp/cal_r.csv" | grep -q '^tiles,linf_pct,l2_pct,bytes,bits_per_sample,ratio$' || fail "report csv header"
grep -q '^{"levels":\[{"tiles":100,"linf_pct":[0-9.]*,"l2_pct":[0-9.]*,"bytes":[0-9]*,"bits_per_sample":[0-9.]*,"ratio":[0-9.]*},' \
    "$tmp/cal_r.json" || fail "report json layout"
# derived columns: bits/sample = 8 bytes / 3000 samples, ratio = 6000 / bytes; the last
# level needs no more than the whole stream
awk -F, -v size="$(wc -c <"$tmp/cal.vtz")" 'NR > 1 {
        if (sprintf("%.3f", 8 * $4 / 3000) != $5 || sprintf("%.1f", 6000 / $4) != $6) bad = 1
        if ($4 > size || $4 <= prev) bad = 1; prev = $4; n++ }
    END { exit bad || n != 3 }' "$tmp/cal_r.csv" || fail "report csv: bits/sample, ratio or bytes inconsistent"
# info: header and level table (the encoder's figures, the same bytes as report's)
expect 0 '^size +60 x 50 \(3000 samples\)$' -- info "$tmp/cal.vtz"
expect 0 '^kind +grid$' -- info "$tmp/cal.vtz"
expect 0 '^\| level \| tiles \| E∞ % \| E₂ % \| bytes \| cumulative bytes \|$' -- info "$tmp/cal.vtz"
expect 0 '^complete levels: 3 of 3$' -- info "$tmp/cal.vtz"
expect 0 '"kind":"grid","width":60,"height":50,.*"complete_levels":3,"status":"ok"' -- info "$tmp/cal.vtz" --json
"$bin" info "$tmp/cal.vtz" | awk -F' *\\| *' '/^\| [0-9]/ { print $3 "," $7 }' >"$tmp/info_cols"
awk -F, 'NR > 1 { print $1 "," $4 }' "$tmp/cal_r.csv" | cmp -s - "$tmp/info_cols" || fail "info level table: tiles/bytes differ from report's"
"$bin" info - <"$tmp/cal.vtz" | grep -q '^complete levels: 3 of 3$' || fail "info from stdin"
# decode: .f32 + .json sidecar of the last level
expect 0 'level 2 of 0\.\.2, 300 tiles' -- decode "$tmp/cal.vtz" -o "$tmp/d.f32" --sites "$tmp/d_s.xyz"
[ "$(wc -c <"$tmp/d.f32")" -eq 12000 ] || fail "decode .f32 size"
grep -q '"width": 60,' "$tmp/d.json" && grep -q '"height": 50,' "$tmp/d.json" && grep -q '"level": 2,' "$tmp/d.json" &&
    grep -q '"tiles": 300' "$tmp/d.json" && grep -q '"nodata": "NaN"' "$tmp/d.json" || fail "decode sidecar fields"
# the decoded raster's E∞ is the table's (to float32 rounding)
linf=$(paste <(od -An -v -tf4 -w4 "$tmp/cal.f32") <(od -An -v -tf4 -w4 "$tmp/d.f32") | awk '
    NR == 1 { lo = $1; hi = $1 } { if ($1 < lo) lo = $1; if ($1 > hi) hi = $1; e = $1 - $2; if (e < 0) e = -e; if (e > m) m = e }
    END { printf "%.6f", 100 * m / (hi - lo) }')
awk -F' *\\| *' -v l="$linf" '$2 == 300 { d = $3 - l; ok = d < 0.001 && d > -0.001 } END { exit !ok }' "$tmp/cal_r.md" ||
    fail "decoded .f32 E∞ $linf % is not the table's"
# the sites are compress's (stream order may differ from insertion order)
cmp -s <(sort "$tmp/cal_cs.xyz") <(sort "$tmp/d_s.xyz") || fail "decode --sites differs from compress --sites"
expect 0 'level 0 of 0\.\.2, 100 tiles' -- decode "$tmp/cal.vtz" --level 0 -o "$tmp/d0.xyz"
[ "$(wc -l <"$tmp/d0.xyz")" -eq 3000 ] || fail "decode grid .xyz line count"
awk '$1 != int($1) || $2 > 0 || $1 < 0 || $1 > 59 || $2 < -49 { bad = 1 } END { exit bad }' "$tmp/d0.xyz" || fail "decode .xyz coordinates"
expect 0 'level 1 of 0\.\.2, 200 tiles' -- decode "$tmp/cal.vtz" --tiles 299 -o "$tmp/d1.xyz"
"$bin" decode "$tmp/cal.vtz" --tiles 300 -o "$tmp/d2.xyz" --quiet 2>"$tmp/qerr" || fail "decode --tiles 300"
[ ! -s "$tmp/qerr" ] || fail "decode --quiet printed: $(cat "$tmp/qerr")"
"$bin" decode - -o - --quiet <"$tmp/cal.vtz" >"$tmp/stdin.xyz" || fail "decode stdin to stdout"
cmp -s "$tmp/stdin.xyz" "$tmp/d2.xyz" || fail "decode stdin -> stdout differs from the file output"
expect 0 'tiles' -- decode "$tmp/cal.vtz" --grid 30x25 -o "$tmp/g.f32"
[ "$(wc -c <"$tmp/g.f32")" -eq 3000 ] && grep -q '"width": 30,' "$tmp/g.json" &&
    grep -q '"dy": 2.0416666666666665,' "$tmp/g.json" || fail "decode --grid raster or sidecar"
expect 1 '--level 3 is out of range: .* has 3 levels, 0\.\.2' -- decode "$tmp/cal.vtz" --level 3 -o "$tmp/lv.f32"
expect 1 '--tiles 50: no level .* \(level 0 has 100\)' -- decode "$tmp/cal.vtz" --tiles 50 -o "$tmp/lv.f32"
absent "$tmp/lv.f32" "$tmp/lv.json"
expect 2 'cannot create' -- decode "$tmp/cal.vtz" -o "$tmp/nodir/x.f32"
expect 2 'cannot create' -- decode "$tmp/cal.vtz" -o "$tmp/ok.f32" --sites "$tmp/nodir/s.xyz"
absent "$tmp/ok.f32" "$tmp/ok.json"
# report: the original must be this stream's
"$datagen" caldera --size 40x30 -o "$tmp/cal40.f32" >/dev/null 2>&1
expect 0 'tiles' -- compress "$tmp/holes.f32" --tiles 200 -o "$tmp/holes.vtz" --report "$tmp/holes_c.csv"
expect 0 'largest difference' -- report "$tmp/holes.vtz" --against "$tmp/holes.f32" --report "$tmp/holes_r.csv"
cmp -s "$tmp/holes_c.csv" "$tmp/holes_r.csv" || fail "report with no-data differs from compress"
expect 0 'tiles' -- decode "$tmp/holes.vtz" -o "$tmp/hd.f32"
grep -q "\"nodata_count\": $(grep -o '"nodata_count": *[0-9]*' "$tmp/holes.json" | grep -o '[0-9]*$')," "$tmp/hd.json" ||
    fail "decoded no-data count differs from the input's"
expect 2 "$tmp/cal.f32: 60x50 samples, but $tmp/holes.vtz is a 40x30 grid" -- report "$tmp/holes.vtz" --against "$tmp/cal.f32" --report "$tmp/ws.md"
expect 2 'no-data differs from .* mask at [0-9]+ samples' -- report "$tmp/holes.vtz" --against "$tmp/cal40.f32" --report "$tmp/ws.md"
absent "$tmp/ws.md"
expect 1 'is a grid stream: --against needs the grid' -- report "$tmp/cal.vtz" --against "$tmp/pts.xyz"
expect 1 'no size given \(--size WxH\) and no sidecar' -- report "$tmp/cal.vtz" --against "$tmp/bare.f32"
expect 0 '^\| 300 \|' -- report "$tmp/cal.vtz" --against "$tmp/bare.f32" --size 60x50
expect 2 'bytes, but 61x50 float32 samples need' -- report "$tmp/cal.vtz" --against "$tmp/bare.f32" --size 61x50
expect 2 'cannot create' -- report "$tmp/cal.vtz" --against "$tmp/cal.f32" --report "$tmp/nodir/r.md"

# truncated and damaged streams
size=$(wc -c <"$tmp/cal.vtz")
b1=$(awk -F, 'NR == 3 { print $4 }' "$tmp/cal_r.csv") # end of level 1
head -c $((b1 + 10)) "$tmp/cal.vtz" >"$tmp/trunc.vtz"
expect 0 'warning: .*trunc.vtz: using level 1 \(200 tiles\)' -- decode "$tmp/trunc.vtz" -o "$tmp/t.f32"
grep -q '"level": 1,' "$tmp/t.json" || fail "truncated decode: sidecar level"
expect 0 'level 1 of 0\.\.2, 200 tiles' -- decode "$tmp/trunc.vtz" --level 1 -o "$tmp/t1.xyz"
! grep -q warning "$tmp/err" || fail "decode --level 1 of a stream truncated in level 2 warned"
expect 2 'level 2 is not available .*: levels 0\.\.1 of 0\.\.2 are complete' -- decode "$tmp/trunc.vtz" --level 2 -o "$tmp/t2.f32"
absent "$tmp/t2.f32" "$tmp/t2.json"
expect 1 '--level 5 is out of range' -- decode "$tmp/trunc.vtz" --level 5 -o "$tmp/t2.f32"
expect 0 '^complete levels: 2 of 3 \(truncated: ' -- info "$tmp/trunc.vtz"
expect 0 '"complete_levels":2,"status":"truncated"' -- info "$tmp/trunc.vtz" --json
expect 2 'does not decode completely .*levels 0\.\.1 of 0\.\.2 are complete; no report written' \
    -- report "$tmp/trunc.vtz" --against "$tmp/cal.f32" --report "$tmp/tr.md"
absent "$tmp/tr.md"
head -c 20 "$tmp/cal.vtz" >"$tmp/trunc_head.vtz"
expect 2 "voroterra decode: $tmp/trunc_head.vtz: " -- decode "$tmp/trunc_head.vtz" -o "$tmp/th.f32"
absent "$tmp/th.f32" "$tmp/th.json"
expect 2 'no readable header' -- info "$tmp/trunc_head.vtz"
expect 2 "voroterra report: $tmp/trunc_head.vtz: " -- report "$tmp/trunc_head.vtz" --against "$tmp/cal.f32"
head -c $((b1 - 1)) "$tmp/cal.vtz" >"$tmp/trunc1.vtz" # inside level 1: only level 0 decodes
expect 0 'using level 0 \(100 tiles\)' -- decode "$tmp/trunc1.vtz" -o "$tmp/t0.xyz"
head -c $((size - 1)) "$tmp/cal.vtz" >"$tmp/noend.vtz" # every level complete, the end chunk cut
expect 0 'warning: .*using level 2 \(300 tiles\)' -- decode "$tmp/noend.vtz" -o "$tmp/ne.xyz"
expect 0 '^complete levels: 3 of 3 \(truncated: ' -- info "$tmp/noend.vtz"
# one flipped byte inside level 1's chunk: level 0 stays usable
b0=$(awk -F, 'NR == 2 { print $4 }' "$tmp/cal_r.csv")
off=$(((b0 + b1) / 2))
byte=$(od -An -tu1 -j "$off" -N1 "$tmp/cal.vtz" | tr -d ' ')
cp "$tmp/cal.vtz" "$tmp/flip.vtz"
printf "\\$(printf %03o $((255 - byte)))" | dd of="$tmp/flip.vtz" bs=1 seek="$off" conv=notrunc 2>/dev/null
cmp -s "$tmp/cal.vtz" "$tmp/flip.vtz" && fail "the byte flip changed nothing"
expect 0 'warning: .*using level 0 \(100 tiles\)' -- decode "$tmp/flip.vtz" -o "$tmp/flip.xyz"
expect 2 'level 2 is not available' -- decode "$tmp/flip.vtz" --level 2 -o "$tmp/flip2.xyz"
absent "$tmp/flip2.xyz"
expect 0 '^complete levels: 1 of 3 \(damaged: ' -- info "$tmp/flip.vtz"

# scattered streams
expect 0 'tiles' -- compress "$tmp/pts.xyz" --tiles 200 -o "$tmp/pts.vtz" --report "$tmp/pts_c.md" --sites "$tmp/pts_cs.xyz"
expect 0 'largest difference' -- report "$tmp/pts.vtz" --against "$tmp/pts.xyz" --report "$tmp/pts_r.md"
cmp -s "$tmp/pts_c.md" "$tmp/pts_r.md" || { fail "scattered: report differs from compress"; diff "$tmp/pts_c.md" "$tmp/pts_r.md"; }
expect 0 '^kind +points \(scattered\)$' -- info "$tmp/pts.vtz"
expect 1 'scattered stream, which holds no sample positions: give --at POINTS.xyz or --grid WxH' \
    -- decode "$tmp/pts.vtz" -o "$tmp/px.xyz"
absent "$tmp/px.xyz"
expect 1 'is a scattered stream: --against needs its points' -- report "$tmp/pts.vtz" --against "$tmp/cal.f32"
expect 0 'level 1 of 0\.\.1, 200 tiles' -- decode "$tmp/pts.vtz" --at "$tmp/pts.xyz" -o "$tmp/pa.xyz" --sites "$tmp/pa_s.xyz"
[ "$(wc -l <"$tmp/pa.xyz")" -eq 800 ] || fail "decode --at: line count"
cmp -s <(cut -d' ' -f1,2 "$tmp/pts.xyz") <(cut -d' ' -f1,2 "$tmp/pa.xyz") || fail "decode --at: positions not the input's"
cmp -s <(sort "$tmp/pts_cs.xyz") <(sort "$tmp/pa_s.xyz") || fail "scattered decode --sites differs from compress --sites"
printf '50 40 1\n1000 1000 1\n' >"$tmp/far.xyz"
expect 0 'note: .*far.xyz: 1 of 2 points lie outside' -- decode "$tmp/pts.vtz" --at "$tmp/far.xyz" -o "$tmp/far_out.xyz"
grep -q '^1000 1000 nan$' "$tmp/far_out.xyz" || fail "decode --at: outside point not nan"
# points beyond the lattice's range are outside too, not a failure of the whole run
printf '50 40 1\n1e300 0 1\n-1e308 1e308 1\n' >"$tmp/farther.xyz"
expect 0 'note: .*farther.xyz: 2 of 3 points lie outside' -- decode "$tmp/pts.vtz" --at "$tmp/farther.xyz" -o "$tmp/farther_out.xyz"
[ "$(grep -c ' nan$' "$tmp/farther_out.xyz")" -eq 2 ] || fail "decode --at: far points not nan"
expect 0 'tiles' -- decode "$tmp/pts.vtz" --grid 40x30 -o "$tmp/pg.f32"
[ "$(wc -c <"$tmp/pg.f32")" -eq 4800 ] && grep -q '"kind": "points"' "$tmp/pg.json" || fail "scattered --grid .f32"
expect 0 'skipped 2 point\(s\) with a non-finite z' -- report "$tmp/pts.vtz" --against "$tmp/ndpts.xyz" --report "$tmp/nd_r.md"
cmp -s "$tmp/pts_c.md" "$tmp/nd_r.md" || fail "report with no-data points differs from compress"
# on a decimal lattice: sites keep the input's digits
awk '{ printf "%.2f %.2f %s\n", $1, $2, $3 }' "$tmp/pts.xyz" >"$tmp/dec.xyz"
expect 0 'tiles' -- compress "$tmp/dec.xyz" --tiles 150 -o "$tmp/dec.vtz" --report "$tmp/dec_c.csv" --sites "$tmp/dec_cs.xyz"
expect 0 'largest difference' -- report "$tmp/dec.vtz" --against "$tmp/dec.xyz" --report "$tmp/dec_r.csv"
cmp -s "$tmp/dec_c.csv" "$tmp/dec_r.csv" || fail "decimal lattice: report differs from compress"
expect 0 'tiles' -- decode "$tmp/dec.vtz" --at "$tmp/dec.xyz" -o "$tmp/dec_a.xyz" --sites "$tmp/dec_s.xyz"
awk '$1 !~ /^-?[0-9]+\.[0-9][0-9]$/ || $2 !~ /^-?[0-9]+\.[0-9][0-9]$/ { bad = 1 } END { exit bad || NR != 150 }' \
    "$tmp/dec_s.xyz" || fail "decimal lattice: --sites coordinates do not have 2 decimals"
cmp -s <(sort "$tmp/dec_cs.xyz") <(sort "$tmp/dec_s.xyz") || fail "decimal lattice: decode --sites differs from compress --sites"

if [ "$fails" -ne 0 ]; then
    echo "cli_test: $fails failures"
    exit 1
fi
echo "cli_test: all passed"
