#!/usr/bin/env bash
# voroterra tetra: outputs (VTK XML parsed back with python3's xml.etree, counts and
# volumes checked), one-line error messages, exit codes (0 ok, 1 usage, 2 data/IO) and
# no partial output on failure.
# Usage: tetra_test.sh PATH/TO/voroterra
set -u
bin="$1"
. "$(cd "$(dirname "$0")" && pwd)/harness.sh"

# check_vtk KIND FILE KEY=VALUE... : parse FILE (ascii or inline base64 binary) and
# compare the named properties (see vtk_props below)
check_vtk() {
    local got
    got="$(python3 - "$@" <<'EOF'
import base64, struct, sys, xml.etree.ElementTree as ET
kind, path, want = sys.argv[1], sys.argv[2], dict(a.split('=', 1) for a in sys.argv[3:])
root = ET.parse(path).getroot()
assert root.tag == 'VTKFile' and root.get('type') == kind, (root.tag, root.get('type'))
piece = root.find('./%s/Piece' % kind)
def values(da):
    fmt = {'Int64': 'q', 'Int32': 'i', 'UInt8': 'B', 'Float64': 'd', 'Float32': 'f'}[da.get('type')]
    if da.get('format') == 'binary':
        raw = base64.b64decode(da.text.strip())
        n = struct.unpack('<Q', raw[:8])[0]
        assert n == len(raw) - 8, 'binary block size'
        return list(struct.unpack('<%d%s' % (n // struct.calcsize(fmt), fmt), raw[8:]))
    conv = float if fmt in 'df' else int
    return [conv(x) for x in da.text.split()]
arr = {}
for sect in ('PointData', 'CellData', 'Points', 'Cells', 'Polys'):
    s = piece.find(sect)
    if s is None:
        continue
    for da in s.findall('DataArray'):
        arr[(sect, da.get('Name'))] = values(da)
npts = int(piece.get('NumberOfPoints'))
props = {'points': npts}
assert len(arr[('Points', None)]) == 3 * npts
if kind == 'UnstructuredGrid':
    ncell = int(piece.get('NumberOfCells'))
    conn, off, typ = arr[('Cells', 'connectivity')], arr[('Cells', 'offsets')], arr[('Cells', 'types')]
    assert len(off) == ncell and len(typ) == ncell and off[-1] == len(conn) == 4 * ncell
    assert all(t == 10 for t in typ) and all(0 <= c < npts for c in conn)
    assert sorted(arr[('PointData', 'site')]) == list(range(npts))
    props['cells'] = ncell
    # positive orientation of every tetrahedron (VTK's convention)
    P = arr[('Points', None)]
    def pt(i): return P[3 * i:3 * i + 3]
    neg = 0
    for t in range(ncell):
        a, b, c, d = (pt(conn[4 * t + k]) for k in range(4))
        u = [b[k] - a[k] for k in range(3)]; v = [c[k] - a[k] for k in range(3)]; w = [d[k] - a[k] for k in range(3)]
        det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0])
        neg += det <= 0
    props['negative'] = neg
else:
    npoly = int(piece.get('NumberOfPolys'))
    conn, off = arr[('Polys', 'connectivity')], arr[('Polys', 'offsets')]
    site, nbr, vol = arr[('CellData', 'site')], arr[('CellData', 'neighbor')], arr[('CellData', 'volume')]
    assert len(off) == npoly == len(site) == len(nbr) == len(vol) and off[-1] == len(conn)
    assert all(0 <= c < npts for c in conn)
    props['polys'] = npoly
    props['sites'] = len(set(site))
    per_site = {}
    for s, v in zip(site, vol):
        per_site[s] = v
    props['volume'] = '%.9g' % sum(per_site.values())
    props['hullfaces'] = sum(1 for x in nbr if x < 0)
    sizes = {}
    start = 0
    for i in range(npoly):
        sizes.setdefault(site[i], []).append(off[i] - start)
        start = off[i]
    # the cells with 14 faces, 8 hexagons and 6 squares (the cube's centre)
    props['truncoct'] = sum(1 for s in sizes.values()
                            if len(s) == 14 and s.count(6) == 8 and s.count(4) == 6)
bad = ['%s=%s (expected %s)' % (k, props.get(k), v) for k, v in want.items() if str(props.get(k)) != v]
print('ok' if not bad else ' '.join(bad))
EOF
)"
    if [ "$got" != "ok" ]; then
        fail "$2: $got"
    fi
}

printf '0 0 0\n2 0 0\n0 2 0\n2 2 0\n0 0 2\n2 0 2\n0 2 2\n2 2 2\n1 1 1\n# again\n1,1,1\n' >"$tmp/cube.xyz"

expect 0 'usage: voroterra tetra' -- tetra --help
expect 1 'voroterra tetra: give an input file' -- tetra
expect 1 "voroterra tetra: unknown option '--bogus'" -- tetra "$tmp/cube.xyz" --bogus
expect 1 'voroterra tetra: --format needs ascii, binary or vtk' -- tetra "$tmp/cube.xyz" --format xml
expect 1 'voroterra tetra: --tets needs a file name' -- tetra "$tmp/cube.xyz" --tets
expect 1 'more than one input file' -- tetra "$tmp/cube.xyz" "$tmp/cube.xyz"
expect 1 'name the same file' -- tetra "$tmp/cube.xyz" --tets "$tmp/a" --cells "$tmp/a"
expect 2 'voroterra tetra: .*missing.xyz: cannot open' -- tetra "$tmp/missing.xyz"
printf '1 2 3\n4 five 6\n' >"$tmp/bad.xyz"
expect 2 'bad.xyz:2: expected 3 numbers' -- tetra "$tmp/bad.xyz"
printf '0 0 0\n1 0 0\n0 1 0\n1 1 0\n5 3 0\n' >"$tmp/flat.xyz"
expect 2 'all 5 distinct points are coplanar' -- tetra "$tmp/flat.xyz"

# the seed's example: 12 tetrahedra around the centre; its cell clipped to the cube is
# the truncated octahedron; the cells fill the cube (volume 8); the duplicate is merged
expect 0 '10 points, 9 sites, 12 tetrahedra, 12 hull triangles; cell volumes 8 of hull volume 8' \
    -- tetra "$tmp/cube.xyz" --tets "$tmp/c.vtu" --cells "$tmp/c.vtp"
grep -q 'merged 1 point(s) that share a lattice position' "$tmp/err" ||
    { fail "merged duplicate not reported"; }
check_vtk UnstructuredGrid "$tmp/c.vtu" points=9 cells=12 negative=0
check_vtk PolyData "$tmp/c.vtp" sites=9 volume=8 truncoct=1 polys=70 hullfaces=30
"$bin" tetra "$tmp/cube.xyz" --tets "$tmp/b.vtu" --cells "$tmp/b.vtp" --format binary --quiet \
    >"$tmp/out" 2>"$tmp/err" || { fail "--format binary"; }
[ ! -s "$tmp/err" ] && [ ! -s "$tmp/out" ] || { echo "FAIL: --quiet printed"; cat "$tmp/err"; fails=$((fails + 1)); }
check_vtk UnstructuredGrid "$tmp/b.vtu" points=9 cells=12 negative=0
check_vtk PolyData "$tmp/b.vtp" sites=9 volume=8 truncoct=1 polys=70
# stdin, one file to stdout
"$bin" tetra - --tets - --quiet <"$tmp/cube.xyz" >"$tmp/stdout.vtu" 2>"$tmp/err" ||
    { echo "FAIL: stdin -> stdout"; cat "$tmp/err"; fails=$((fails + 1)); }
check_vtk UnstructuredGrid "$tmp/stdout.vtu" points=9 cells=12
# VTK's own writer (appended data: check the header only), when the build has VTK
if "$bin" --version | grep -q 'vtk'; then
    expect 0 '12 tetrahedra' -- tetra "$tmp/cube.xyz" --tets "$tmp/v.vtu" --cells "$tmp/v.vtp" \
        --format vtk
    grep -aq 'NumberOfCells="12"' "$tmp/v.vtu" && grep -aq '<VTKFile type="PolyData"' "$tmp/v.vtp" ||
        { fail "--format vtk files"; }
else
    # (an input without duplicates: the merge note would be a second stderr line)
    printf '0 0 0\n1 0 0\n0 1 0\n0 0 1\n' >"$tmp/simplex.xyz"
    expect 2 'this build has no VTK' -- tetra "$tmp/simplex.xyz" --tets "$tmp/v.vtu" --format vtk
fi

# random decimal points: the lattice keeps them exact (step 0.001), volumes add up
awk 'BEGIN { srand(7); for (i = 0; i < 400; i++) printf "%.3f %.3f %.3f\n", 10 * rand(), 10 * rand(), 5 * rand() }' \
    >"$tmp/rand.xyz"
expect 0 '400 points, 400 sites, [0-9]+ tetrahedra.*rel\. error (0|-?[0-9.]+e-1[0-9])\)' \
    -- tetra "$tmp/rand.xyz" --tets "$tmp/r.vtu" --cells "$tmp/r.vtp" --format binary
check_vtk UnstructuredGrid "$tmp/r.vtu" points=400 negative=0
check_vtk PolyData "$tmp/r.vtp" sites=400

# failures leave nothing behind: the second file cannot be written, so neither is
rm -f "$tmp/x.vtu"
expect 2 'voroterra tetra: .*nodir/x.vtp' -- tetra "$tmp/cube.xyz" --tets "$tmp/x.vtu" \
    --cells "$tmp/nodir/x.vtp" --quiet
[ ! -e "$tmp/x.vtu" ] || { fail "partial output left behind"; }
if ls "$tmp" | grep -q 'tmp\.\|part\.'; then
    echo "FAIL: temporary files left behind"; ls "$tmp"; fails=$((fails + 1))
fi

# --at: the 3-D Sibson interpolant of a linear function is that function (linear
# precision), inside, on hull faces and edges; outside the hull nan with a note
python3 - "$tmp" <<'EOF'
import random, sys
t = sys.argv[1]
r = random.Random(7)
f = lambda x, y, z: 3 * x - 2 * y + 0.5 * z + 7
pts = {(0, 0, 0), (4, 0, 0), (0, 4, 0), (4, 4, 0), (0, 0, 4), (4, 0, 4), (0, 4, 4), (4, 4, 4)}
while len(pts) < 300:
    pts.add((r.randrange(41) / 10, r.randrange(41) / 10, r.randrange(41) / 10))
with open(t + '/lin.xyzv', 'w') as o:
    o.write('# x y z value\n')
    for p in sorted(pts):
        o.write('%r %r %r %r\n' % (p[0], p[1], p[2], f(*p)))
    o.write('%r %r %r %r\n' % (0.0, 0.0, 0.0, 99.0))  # a duplicate: the first value stays
with open(t + '/q.xyz', 'w') as o:
    for i in range(200):
        q = [r.uniform(0.01, 3.99) for _ in range(3)]
        if i % 4 == 1:
            q[i % 3] = 0.0        # on a face of the cube
        if i % 8 == 3:
            q[0], q[1] = 4.0, 0.0  # on an edge
        o.write('%r %r %r\n' % tuple(q))
    o.write('0 0 0\n')  # the merged duplicate's site: its first value (7), not 99
    o.write('5 5 5\n-1 2 2\n')
EOF
if "$bin" tetra "$tmp/lin.xyzv" --at "$tmp/q.xyz" -o "$tmp/lin.out" --quiet 2>"$tmp/err"; then
    python3 - "$tmp" <<'EOF' || { fail "tetra --at: values"; }
import math, sys
t = sys.argv[1]
q = [tuple(map(float, l.split())) for l in open(t + '/q.xyz')]
out = [tuple(map(float, l.split())) for l in open(t + '/lin.out')]
assert len(out) == len(q), (len(out), len(q))
worst = 0
for a, b in zip(q, out):
    assert a == b[:3], (a, b)
    if a in ((5, 5, 5), (-1, 2, 2)):
        assert math.isnan(b[3]), b
        continue
    worst = max(worst, abs(b[3] - (3 * a[0] - 2 * a[1] + 0.5 * a[2] + 7)))
assert worst < 1e-9, worst
EOF
    grep -q "2 of 203 points lie outside the sites' hull (value nan)" "$tmp/err" ||
        { echo "FAIL: tetra --at: no outside note"; cat "$tmp/err"; fails=$((fails + 1)); }
else
    echo "FAIL: tetra --at"; cat "$tmp/err"; fails=$((fails + 1))
fi
echo "1 1 1" >"$tmp/one.xyz"
expect 0 '^1 1 1 [0-9]' -- tetra "$tmp/lin.xyzv" --at "$tmp/one.xyz" --quiet
expect 2 "q.xyz:1: expected 4 numbers 'x y z value'" -- tetra "$tmp/q.xyz" --at "$tmp/q.xyz" -o "$tmp/never"
[ -e "$tmp/never" ] && { fail "tetra --at wrote output on failure"; }
printf '1 2\n' >"$tmp/badq.xyz"
expect 2 "badq.xyz:1: expected 3 numbers 'x y z'" -- tetra "$tmp/lin.xyzv" --at "$tmp/badq.xyz" -o "$tmp/never"
[ -e "$tmp/never" ] && { fail "tetra --at wrote output on failure"; }
expect 1 '-o goes with --at' -- tetra "$tmp/lin.xyzv" -o "$tmp/never"
expect 1 'only one of INPUT and --at' -- tetra - --at -
expect 1 '-o and --tets name the same file' -- tetra "$tmp/lin.xyzv" --at "$tmp/q.xyz" -o "$tmp/a" --tets "$tmp/a"

finish tetra_test
