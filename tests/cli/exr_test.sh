#!/usr/bin/env bash
# OpenEXR and ESRI ASCII rasters through the CLI: compress reads them (EXR: FLOAT, HALF,
# UINT, scanline and tiled, channel rules, a data window away from 0,0; ASC: corner and
# centre, NODATA_value), decode writes them (values bit for bit those of -o .f32, the
# error and tile channels, header attributes checked with exrheader), report --against
# an .exr or .asc original, and damaged inputs give a one-line error, exit 2 and no
# output.  The EXR inputs are written, and outputs read back, by vt-exr-tool with the
# OpenEXR API itself, never by voroterra's own code; .asc files are made and checked
# with python3.
# Usage: exr_test.sh PATH/TO/voroterra PATH/TO/vt-datagen PATH/TO/vt-exr-tool|none
set -u
bin="$1"
datagen="$2"
tool="$3"
. "$(cd "$(dirname "$0")" && pwd)/harness.sh"

# no_file PATH...: none of them exists
no_file() {
    local f
    for f in "$@"; do
        [ ! -e "$f" ] || fail "$f exists after a failed command"
    done
}

# same_bytes A B WHAT
same_bytes() {
    cmp -s "$1" "$2" || fail "$3: $1 and $2 differ"
}

py() { python3 - "$@"; }

"$datagen" caldera --size 61x47 -o "$tmp/cal.f32" >/dev/null 2>&1 || fail "vt-datagen caldera"
"$datagen" caldera --size 40x30 --holes 0.1 -o "$tmp/holes.f32" >/dev/null 2>&1 ||
    fail "vt-datagen holes"
W=61
H=47

# ---- ESRI ASCII (always built) ------------------------------------------------------
# cal.asc from cal.f32 by python (corner reference: the lower-left cell's corner lies
# half a cell west and south of sample (46, 0) = (0, -46)); the same grid as the .f32
cat >"$tmp/mkasc.py" <<'EOF'
import struct, sys
src, dst, w, h, x0, y0, d, ref = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6]), float(sys.argv[7]), sys.argv[8]
v = struct.unpack('<%df' % (w * h), open(src, 'rb').read())
with open(dst, 'w') as f:
    f.write('ncols %d\nnrows %d\n' % (w, h))
    if ref == 'corner':
        f.write('xllcorner %r\nyllcorner %r\n' % (x0 - d / 2, y0 - (h - 0.5) * d))
    else:
        f.write('xllcenter %r\nyllcenter %r\n' % (x0, y0 - (h - 1) * d))
    f.write('cellsize %r\nNODATA_value -9999\n' % d)
    for r in range(h):
        f.write(' '.join(repr(x) if x == x else '-9999' for x in v[r * w:(r + 1) * w]) + '\n')
EOF
python3 "$tmp/mkasc.py" "$tmp/cal.f32" "$tmp/cal.asc" "$W" "$H" 100 200 10 corner ||
    fail "make cal.asc"
"$bin" compress "$tmp/cal.f32" --tiles 300 --quiet >"$tmp/t_f32.md" || fail "compress cal.f32"
expect 0 '\| 300 \|' -- compress "$tmp/cal.asc" --tiles 300 --quiet -o "$tmp/asc.vtz"
same_bytes "$tmp/out" "$tmp/t_f32.md" "compress cal.asc table vs cal.f32 table"
expect 0 'origin +x0 100, y0 200' -- info "$tmp/asc.vtz"
expect 0 'spacing +dx 10, dy 10' -- info "$tmp/asc.vtz"
# the centre form of the same grid: the same stream
mkdir -p "$tmp/centre"
python3 "$tmp/mkasc.py" "$tmp/cal.f32" "$tmp/centre/cal.asc" "$W" "$H" 100 200 10 centre ||
    fail "make centre/cal.asc"
grep -q '^xllcenter 100.0$' "$tmp/centre/cal.asc" && grep -q '^yllcenter -260.0$' \
    "$tmp/centre/cal.asc" && grep -q '^yllcorner -265.0$' "$tmp/cal.asc" || fail "asc references"
"$bin" compress "$tmp/centre/cal.asc" --tiles 300 --quiet -o "$tmp/centre.vtz" >/dev/null ||
    fail "compress centre asc"
same_bytes "$tmp/centre.vtz" "$tmp/asc.vtz" "xllcenter/yllcenter vs xllcorner/yllcorner"
# report against the .asc original: the compress table
expect 0 '\| 300 \|' -- report "$tmp/asc.vtz" --against "$tmp/cal.asc" --quiet
same_bytes "$tmp/out" "$tmp/t_f32.md" "report --against cal.asc vs compress table"

# decode -o .asc: the -o .f32 values as text, NODATA_value for NaN, header geometry
"$bin" compress "$tmp/holes.f32" --tiles 150 -o "$tmp/holes.vtz" --quiet >/dev/null ||
    fail "compress holes"
expect 0 'holes.asc' -- decode "$tmp/holes.vtz" -o "$tmp/holes.asc"
"$bin" decode "$tmp/holes.vtz" -o "$tmp/hd.f32" --quiet || fail "decode holes .f32"
py "$tmp/holes.asc" "$tmp/hd.f32" 40 30 <<'EOF' || fail "decode .asc values vs .f32"
import math, struct, sys
txt, f32, w, h = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
ref = struct.unpack('<%df' % (w * h), open(f32, 'rb').read())
lines = open(txt).read().split('\n')
hdr = dict(l.split() for l in lines[:6])
assert hdr['ncols'] == str(w) and hdr['nrows'] == str(h), hdr
assert float(hdr['xllcorner']) == -0.5 and float(hdr['yllcorner']) == -(h - 1) - 0.5, hdr
nod = float(hdr['NODATA_value'])
vals = ' '.join(lines[6:]).split()
assert len(vals) == w * h, len(vals)
nan = 0
for a, b in zip(vals, ref):
    v = float(a)
    if math.isnan(b):
        nan += 1
        assert v == nod, (a, b)
    else:
        assert struct.unpack('<f', struct.pack('<f', v))[0] == b and v != nod, (a, b)
assert nan > 0, 'the holes stream has no-data samples'
EOF
# an .asc round trip through compress: decode -o .asc, compress it, decode again
"$bin" compress "$tmp/holes.asc" --tiles 150 --quiet -o "$tmp/h2.vtz" >/dev/null ||
    fail "compress a decoded .asc"
expect 0 'no-data' -- info "$tmp/h2.vtz"
# malformed .asc: line-numbered one-line errors, exit 2, no output
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5\n' >"$tmp/short.asc"
expect 2 'short.asc:7: too few values' -- compress "$tmp/short.asc" -o "$tmp/short.vtz"
no_file "$tmp/short.vtz"
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 five 6\n' >"$tmp/bad.asc"
expect 2 'bad.asc:7: expected a number \(value 5 of 6\), got .five.' -- compress "$tmp/bad.asc"
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\n1 2 3 4 5 6\n' >"$tmp/nocell.asc"
expect 2 'nocell.asc:5: the header has no cellsize' -- compress "$tmp/nocell.asc"
expect 1 '--size applies to a bare .f32' -- compress "$tmp/cal.asc" --size 61x47
expect 1 '--channel applies to .exr input' -- compress "$tmp/cal.asc" --channel Z
expect 1 '--tile-channel needs -o OUT.exr' -- decode "$tmp/asc.vtz" -o "$tmp/x.asc" --tile-channel
no_file "$tmp/x.asc"
expect 0 'usage: voroterra compress' -- compress --help
grep -q 'NAME.asc (ESRI ASCII grid)' "$tmp/out" || fail "compress --help names .asc"
expect 0 'usage: voroterra decode' -- decode --help
grep -q 'OUT.exr: OpenEXR' "$tmp/out" && grep -q -- '--error-channel' "$tmp/out" &&
    grep -q -- '--tile-channel' "$tmp/out" || fail "decode --help names the .exr options"

# ---- OpenEXR ------------------------------------------------------------------------
if ! "$bin" --version | grep -q 'optional formats:.*exr'; then
    # a build without OpenEXR: a clear error, never a fallback
    printf 'v/1\001' >"$tmp/x.exr"
    expect 2 'x.exr: this build has no OpenEXR support \(libopenexr-dev\)' -- \
        compress "$tmp/x.exr" -o "$tmp/x.vtz"
    no_file "$tmp/x.vtz"
    expect 2 'this build has no OpenEXR support \(libopenexr-dev\)' -- \
        decode "$tmp/asc.vtz" -o "$tmp/y.exr"
    no_file "$tmp/y.exr"
    expect 2 'this build has no OpenEXR support' -- report "$tmp/asc.vtz" --against "$tmp/x.exr"
    echo "exr_test: no OpenEXR in this build: checked its error messages only"
    [ "$fails" -eq 0 ] && echo "exr_test: all passed" || echo "exr_test: $fails failure(s)"
    [ "$fails" -eq 0 ]
    exit
fi
[ -x "$tool" ] || {
    echo "FAIL: vt-exr-tool '$tool' is missing"
    exit 1
}
mkdir -p "$tmp/s" "$tmp/t" "$tmp/h" "$tmp/hf"
"$tool" make "$tmp/cal.f32" $W $H "$tmp/s/cal.exr" || fail "make scanline FLOAT"
"$tool" make "$tmp/cal.f32" $W $H "$tmp/t/cal.exr" --tiled 16 8 --comp piz || fail "make tiled"
"$tool" make "$tmp/cal.f32" $W $H "$tmp/h/dem.exr" --type half --channels Y || fail "make HALF"
"$tool" make "$tmp/cal.f32" $W $H "$tmp/u.exr" --type uint --channels height || fail "make UINT"
"$tool" make "$tmp/cal.f32" $W $H "$tmp/m.exr" --channels A,Y,Z,other || fail "make multi"
"$tool" make "$tmp/cal.f32" $W $H "$tmp/ab.exr" --channels A,B || fail "make A,B"
"$tool" make "$tmp/cal.f32" $W $H "$tmp/win.exr" --window 100 -50 --comp none || fail "make window"

# FLOAT scanline: the same table as the .f32; every level of decode -o .exr equals -o .f32
expect 0 '\| 300 \|' -- compress "$tmp/s/cal.exr" --tiles 300 --quiet -o "$tmp/s.vtz"
same_bytes "$tmp/out" "$tmp/t_f32.md" "compress cal.exr table vs cal.f32 table"
for lv in 0 1 2; do
    "$bin" decode "$tmp/s.vtz" --level $lv -o "$tmp/d$lv.exr" --quiet || fail "decode -o .exr"
    "$bin" decode "$tmp/s.vtz" --level $lv -o "$tmp/d$lv.f32" --quiet || fail "decode -o .f32"
    "$tool" dump "$tmp/d$lv.exr" Z "$tmp/dz$lv.f32" >"$tmp/dims" || fail "dump Z"
    same_bytes "$tmp/dz$lv.f32" "$tmp/d$lv.f32" "level $lv: .exr Z vs .f32"
    [ "$(cat "$tmp/dims")" = "$W $H 0 0" ] || fail "level $lv: data window $(cat "$tmp/dims")"
done
# report --against the .exr original: the compress table
expect 0 '\| 300 \|' -- report "$tmp/s.vtz" --against "$tmp/s/cal.exr" --quiet
same_bytes "$tmp/out" "$tmp/t_f32.md" "report --against cal.exr vs compress table"
# the decoded .exr read back by compress: an input like any other (last level: no error)
expect 0 '\| 300 \| 0.0000 \| 0.0000 \|' -- report "$tmp/s.vtz" --against "$tmp/d2.exr" --quiet

# tiled: the same stream as scanline (same base name, same values)
expect 0 'tiles' -- compress "$tmp/t/cal.exr" --tiles 300 --quiet -o "$tmp/t.vtz"
same_bytes "$tmp/t.vtz" "$tmp/s.vtz" "tiled vs scanline input"
# HALF: the stream of the half-rounded values (as OpenEXR converts them) given as .f32
"$tool" dump "$tmp/h/dem.exr" Y "$tmp/hf/dem.f32" >/dev/null || fail "dump HALF"
expect 0 'tiles' -- compress "$tmp/h/dem.exr" --tiles 200 --quiet -o "$tmp/h.vtz"
"$bin" compress "$tmp/hf/dem.f32" --size ${W}x$H --tiles 200 --quiet -o "$tmp/hf.vtz" >/dev/null
same_bytes "$tmp/h.vtz" "$tmp/hf.vtz" "HALF .exr vs its values as .f32"
cmp -s "$tmp/hf/dem.f32" "$tmp/cal.f32" && fail "HALF rounding should change the values"
# UINT, the only channel
expect 0 'E2 [0-9.]+ %, Einf' -- compress "$tmp/u.exr" --tiles 100

# channels: default Z (offset 2000 in m.exr), --channel picks, errors list the channels
expect 0 'tiles' -- compress "$tmp/m.exr" --tiles 100 --quiet -o "$tmp/mz.vtz"
expect 0 'zmin 3622\.' -- info "$tmp/mz.vtz"
expect 0 'tiles' -- compress "$tmp/m.exr" --channel Y --tiles 100 --quiet -o "$tmp/my.vtz"
expect 0 'zmin 2622\.' -- info "$tmp/my.vtz"
expect 0 'tiles' -- compress "$tmp/m.exr" --channel A --tiles 100 --quiet -o "$tmp/ma.vtz"
expect 0 'zmin 1622\.' -- info "$tmp/ma.vtz"
expect 1 "m.exr: no channel 'z' \(channels: A, Y, Z, other\)" -- compress "$tmp/m.exr" --channel z \
    -o "$tmp/mx.vtz"
no_file "$tmp/mx.vtz"
expect 1 'ab.exr: no Z or Y channel among 2 channels \(A, B\): choose one with --channel NAME' \
    -- compress "$tmp/ab.exr" -o "$tmp/abx.vtz"
no_file "$tmp/abx.vtz"
expect 0 'tiles' -- compress "$tmp/ab.exr" --channel B --tiles 100
expect 1 '--channel applies to .exr input' -- compress "$tmp/cal.f32" --channel Z
expect 1 '--size applies to a bare .f32' -- compress "$tmp/s/cal.exr" --size 61x47
expect 0 '\| 100 \|' -- report "$tmp/my.vtz" --against "$tmp/m.exr" --channel Y --quiet
expect 2 'holes.f32: 40x30 samples, but .*my.vtz is a 61x47 grid' -- report "$tmp/my.vtz" \
    --against "$tmp/holes.f32" --quiet

# a data window away from (0, 0): the origin is in the geometry and comes back
expect 0 'tiles' -- compress "$tmp/win.exr" --tiles 100 --quiet -o "$tmp/win.vtz"
expect 0 'origin +x0 100, y0 50 ' -- info "$tmp/win.vtz"
"$bin" decode "$tmp/win.vtz" -o "$tmp/win_d.exr" --quiet || fail "decode window"
"$tool" dump "$tmp/win_d.exr" Z "$tmp/win_d.f32" >"$tmp/dims" || fail "dump window"
[ "$(cat "$tmp/dims")" = "$W $H 100 -50" ] || fail "decoded data window: $(cat "$tmp/dims")"
"$bin" decode "$tmp/win.vtz" -o "$tmp/win_d2.f32" --quiet
grep -q '"x0": 100,' "$tmp/win_d2.json" && grep -q '"y0": 50,' "$tmp/win_d2.json" ||
    fail "decoded .json origin"

# NaN and inf samples are no-data (counted): HALF of the holes grid (NaN stays NaN)
"$tool" make "$tmp/holes.f32" 40 30 "$tmp/holes.exr" --type half || fail "make holes"
n_nan=$(py "$tmp/holes.f32" <<'EOF'
import struct, sys
d = open(sys.argv[1], 'rb').read()
print(sum(1 for x in struct.unpack('<%df' % (len(d) // 4), d) if x != x))
EOF
)
expect 0 "\\($n_nan no-data skipped\\)" -- compress "$tmp/holes.exr" --tiles 100

# extra channels: error = reconstruction - original, tile = nearest site's stream index
expect 0 'd1e.exr' -- decode "$tmp/s.vtz" --level 1 -o "$tmp/d1e.exr" --error-channel \
    --against "$tmp/s/cal.exr" --tile-channel --sites "$tmp/sites1.xyz"
exrheader "$tmp/d1e.exr" >"$tmp/hdr" 2>&1 || fail "exrheader"
for pat in 'compression \(type compression\): zip' 'Z, 32-bit floating-point' \
    'error, 32-bit floating-point' 'tile, 32-bit floating-point' \
    'voroterra.level \(type int\): 1$' 'voroterra.tiles \(type int\): 200$' \
    'voroterra.levels \(type int\): 3$' 'voroterra.linf \(type double\)' \
    'voroterra.rms \(type double\)' 'voroterra.linfPct \(type double\)' \
    'voroterra.l2Pct \(type double\)' 'voroterra.quant \(type double\): 0.5$' \
    'voroterra.x0 \(type double\): 0$' 'voroterra.dx \(type double\): 1$' \
    'voroterra.name \(type string\): "cal"' 'voroterra.source \(type string\)'; do
    grep -Eq "$pat" "$tmp/hdr" || fail "exrheader: no /$pat/"
done
"$tool" dump "$tmp/d1e.exr" error "$tmp/err.f32" >/dev/null || fail "dump error"
"$tool" dump "$tmp/d1e.exr" tile "$tmp/tile.f32" >/dev/null || fail "dump tile"
"$tool" dump "$tmp/d1e.exr" Z "$tmp/z1.f32" >/dev/null || fail "dump Z"
same_bytes "$tmp/z1.f32" "$tmp/d1.f32" "Z next to the extra channels"
py "$tmp/z1.f32" "$tmp/cal.f32" "$tmp/err.f32" "$tmp/tile.f32" "$tmp/sites1.xyz" $W $H <<'EOF' ||
import struct, sys
z, orig, err, tile, sites = sys.argv[1:6]
w, h = int(sys.argv[6]), int(sys.argv[7])
rd = lambda p: struct.unpack('<%df' % (w * h), open(p, 'rb').read())
z, orig, err, tile = rd(z), rd(orig), rd(err), rd(tile)
for a, b, e in zip(z, orig, err):   # float(recon - orig) with recon in double
    assert abs(e - (a - b)) <= 1e-4 * max(1.0, abs(a)), (a, b, e)
s = [l.split() for l in open(sites) if l.strip()]
assert len(s) == 200, len(s)
ids = set()
for k, (x, y, _) in enumerate(s):    # a site's own sample lies in its tile
    c, r = int(float(x)), int(-float(y))
    assert tile[r * w + c] == k, (k, r, c, tile[r * w + c])
for t in tile:
    assert t == int(t) and 0 <= t < 200, t
    ids.add(t)
assert len(ids) == 200, len(ids)
EOF
    fail "error and tile channels"
# the tile of a sample is its nearest site (brute force, ties to the smallest (x, y))
py "$tmp/tile.f32" "$tmp/sites1.xyz" $W $H <<'EOF' || fail "tile channel vs brute-force nearest site"
import struct, sys
w, h = int(sys.argv[3]), int(sys.argv[4])
tile = struct.unpack('<%df' % (w * h), open(sys.argv[1], 'rb').read())
s = [(int(float(l.split()[0])), int(-float(l.split()[1]))) for l in open(sys.argv[2]) if l.strip()]
for r in range(h):
    for c in range(w):
        best = min(range(len(s)), key=lambda k: ((s[k][0] - c) ** 2 + (s[k][1] - r) ** 2, s[k][0], s[k][1]))
        assert tile[r * w + c] == best, (r, c, tile[r * w + c], best)
EOF
# brute-force nearest site: tile.f32 sites.xyz W H SX SY MODE ... (grid: sites at
# column, row = (x - x0)/dx, (y0 - y)/dy, lattice (c*sx, r*sy), ties to the smallest
# lattice (x, y); points: --grid nodes over the input's bounding box, north row first)
cat >"$tmp/nearest.py" <<'EOF'
import math, struct, sys
tile, sites, w, h, sx, sy, mode = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6]), sys.argv[7]
t = struct.unpack('<%df' % (w * h), open(tile, 'rb').read())
s = [tuple(map(float, l.split()[:2])) for l in open(sites) if l.strip()]
if mode == 'grid':
    x0, y0, dx, dy = map(float, sys.argv[8:12])
    lat = [(round((x - x0) / dx) * sx, round((y0 - y) / dy) * sy) for x, y in s]
    node = lambda r, c: (c * sx, r * sy)
else:
    x0, x1, y0, y1 = map(float, sys.argv[8:12])
    lat = s   # input coordinates: one scale on both axes, y up
    node = lambda r, c: (x0 + c * (x1 - x0) / (w - 1), y1 - r * (y1 - y0) / (h - 1))
bad = inside = 0
for r in range(h):
    for c in range(w):
        k = r * w + c
        if math.isnan(t[k]):
            continue
        inside += 1
        X, Y = node(r, c)
        d = [(a - X) ** 2 + (b - Y) ** 2 for a, b in lat]
        m = min(d)
        tied = [i for i in range(len(d)) if d[i] <= m * (1 + 1e-12)]
        if mode == 'grid':
            tied = [min(tied, key=lambda i: lat[i])]
        if int(t[k]) not in tied:
            bad += 1
assert inside > 0 and bad == 0, (inside, bad)
EOF
# scattered stream, --grid: nodes on the north-up lattice
"$datagen" franke --points 600 --box 0,0,100,80 -o "$tmp/pts.xyz" >/dev/null 2>&1
"$bin" compress "$tmp/pts.xyz" --tiles 120 -o "$tmp/pts.vtz" --quiet >/dev/null || fail "compress pts"
expect 0 'outside the sites. hull' -- decode "$tmp/pts.vtz" -o "$tmp/p.exr" --grid 50x40 \
    --tile-channel --sites "$tmp/psites.xyz"
"$tool" dump "$tmp/p.exr" tile "$tmp/ptile.f32" >/dev/null || fail "dump points tile"
bbox=$(awk 'NR == 1 { x0 = x1 = $1; y0 = y1 = $2 } { if ($1 < x0) x0 = $1; if ($1 > x1) x1 = $1;
    if ($2 < y0) y0 = $2; if ($2 > y1) y1 = $2 } END { printf "%.17g %.17g %.17g %.17g", x0, x1, y0, y1 }' "$tmp/pts.xyz")
# shellcheck disable=SC2086
python3 "$tmp/nearest.py" "$tmp/ptile.f32" "$tmp/psites.xyz" 50 40 1 1 points $bbox ||
    fail "scattered tile channel vs brute-force nearest site"
# an anisotropic grid (a lon/lat grid gets sx:sy = 651:649 from GeographicLib)
topo="$(dirname "$0")/../../../shared/data/topobathy/topobathy.f32"
if "$bin" --version | grep -q geographiclib && [ -r "$topo" ]; then
    "$bin" compress "$topo" --crs lonlat --tiles 200 -o "$tmp/tb.vtz" --quiet >/dev/null ||
        fail "compress topobathy"
    expect 0 'lattice scale +sx 651, sy 649' -- info "$tmp/tb.vtz"
    expect 0 'tb.exr' -- decode "$tmp/tb.vtz" -o "$tmp/tb.exr" --tile-channel --sites "$tmp/tbs.xyz"
    "$tool" dump "$tmp/tb.exr" tile "$tmp/tbt.f32" >/dev/null || fail "dump topobathy tile"
    exrheader "$tmp/tb.exr" 2>&1 | grep -q 'voroterra.georef (type string): "crs=lonlat' ||
        fail "topobathy: no georeference attribute"
    python3 "$tmp/nearest.py" "$tmp/tbt.f32" "$tmp/tbs.xyz" 120 91 651 649 grid \
        234.01669311523438 49.98418045043945 0.03333333333333333 0.021864573160807293 ||
        fail "anisotropic tile channel vs brute-force nearest site"
fi
# --grid resampling: Z equals -o .f32 --grid; the tile channel has no gaps inside the hull
"$bin" decode "$tmp/s.vtz" -o "$tmp/g.exr" --grid 100x80 --tile-channel --quiet || fail "--grid exr"
"$bin" decode "$tmp/s.vtz" -o "$tmp/g.f32" --grid 100x80 --quiet || fail "--grid f32"
"$tool" dump "$tmp/g.exr" Z "$tmp/gz.f32" >"$tmp/dims" || fail "dump --grid"
same_bytes "$tmp/gz.f32" "$tmp/g.f32" "--grid 100x80: .exr Z vs .f32"
[ "$(cat "$tmp/dims")" = "100 80 0 0" ] || fail "--grid data window $(cat "$tmp/dims")"
expect 2 'cal.exr: 61x47 samples, but the decoded raster is 100x80' -- decode "$tmp/s.vtz" \
    -o "$tmp/ge.exr" --grid 100x80 --error-channel --against "$tmp/s/cal.exr"
no_file "$tmp/ge.exr"
expect 1 '--error-channel needs the original' -- decode "$tmp/s.vtz" -o "$tmp/ge.exr" --error-channel
expect 1 '--against is only used with --error-channel' -- decode "$tmp/s.vtz" -o "$tmp/ge.exr" \
    --against "$tmp/s/cal.exr"
expect 1 '--channel applies to an .exr --against original' -- decode "$tmp/s.vtz" -o "$tmp/ge.exr" \
    --error-channel --against "$tmp/cal.f32" --channel Z
expect 1 '--at writes' -- decode "$tmp/s.vtz" -o "$tmp/ge.exr" --at "$tmp/sites1.xyz"
no_file "$tmp/ge.exr"
# the error channel against a bare .f32 original (read with the stream's size)
cp "$tmp/cal.f32" "$tmp/bare.f32"
expect 0 'd1b.exr' -- decode "$tmp/s.vtz" --level 1 -o "$tmp/d1b.exr" --error-channel \
    --against "$tmp/bare.f32"
"$tool" dump "$tmp/d1b.exr" error "$tmp/errb.f32" >/dev/null || fail "dump bare error"
same_bytes "$tmp/errb.f32" "$tmp/err.f32" "error channel: bare .f32 vs .exr original"

# damaged and truncated inputs: one line naming the file, exit 2, no output
len=$(stat -c %s "$tmp/s/cal.exr")
for cut in 3 100 $((len / 2)) $((len - 1)); do
    head -c $cut "$tmp/s/cal.exr" >"$tmp/cut.exr"
    expect 2 "cut.exr: (not an OpenEXR file|damaged|truncated)" -- compress "$tmp/cut.exr" \
        -o "$tmp/cut.vtz" --report "$tmp/cut.md"
    no_file "$tmp/cut.vtz" "$tmp/cut.md"
    expect 2 "cut.exr: " -- report "$tmp/s.vtz" --against "$tmp/cut.exr"
    expect 2 "cut.exr: " -- decode "$tmp/s.vtz" -o "$tmp/cut_d.exr" --error-channel \
        --against "$tmp/cut.exr"
    no_file "$tmp/cut_d.exr"
done
head -c $((len / 2)) "$tmp/t/cal.exr" >"$tmp/tcut.exr"
expect 2 'tcut.exr: damaged or truncated OpenEXR file at tile' -- compress "$tmp/tcut.exr"
# flipped bytes in the header and in the data
py "$tmp/s/cal.exr" "$tmp/flip_h.exr" "$tmp/flip_d.exr" <<'EOF'
import sys
b = bytearray(open(sys.argv[1], 'rb').read())
h = bytearray(b)                   # the dataWindow attribute's size field: 2^31 - 1
i = h.find(b'dataWindow\0box2i\0') + len(b'dataWindow\0box2i\0')
assert i > 20
h[i:i + 4] = b'\xff\xff\xff\x7f'
open(sys.argv[2], 'wb').write(h)
d = bytearray(b); n = len(d); d[n - 600:n - 300] = bytes(x ^ 0x5A for x in d[n - 600:n - 300])
open(sys.argv[3], 'wb').write(d)
EOF
expect 2 'flip_h.exr: damaged OpenEXR header' -- compress "$tmp/flip_h.exr" -o "$tmp/f.vtz"
expect 2 'flip_d.exr: damaged OpenEXR data' -- compress "$tmp/flip_d.exr" -o "$tmp/f.vtz"
no_file "$tmp/f.vtz"
printf 'this is not an image\n' >"$tmp/text.exr"
expect 2 'text.exr: not an OpenEXR file' -- compress "$tmp/text.exr"
expect 2 'missing.exr: cannot open' -- compress "$tmp/missing.exr"

finish exr_test
