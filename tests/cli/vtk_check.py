#!/usr/bin/python3
"""Read voroterra's VTK files back with VTK's own XML readers (Debian's python3-vtk9)
and check them against independent data: the library's own outputs (decode --sites,
decode -o .f32 / .xyz), the original samples, and references recomputed here (convex
hull, Euler's relation, tile ownership by brute force with the library's tie rule).

    vtk_check.py shim DIR
    vtk_check.py tin FILE.vtp SITES.xyz LEVEL_TILES(a,b,...) LEVEL
    vtk_check.py tiles FILE.vtp SITES.xyz grid|points ORIGINAL RECON.xyz|- LEVEL
    vtk_check.py grid FILE.vti DECODED.f32 [ORIGINAL.f32 RECON.xyz]
    vtk_check.py points FILE.vtp RECON.xyz at|against POINTS.xyz
    vtk_check.py snap ORIGINAL.xyz FILE.vtp OUT.xyz

Grids read their geometry from the sidecar json of DECODED.f32 / ORIGINAL.f32.  tiles:
RECON.xyz (decode -o .xyz of a grid, decode --at ORIGINAL of points) means the file was
exported with --against ORIGINAL and must hold the residuals; '-' that it was not (the
original then only gives the grid's geometry and no-data for the sample counts).
Scattered originals are first put where the encoder measured them: `snap` writes the
finite points of ORIGINAL moved onto the lattice recorded in FILE.vtp's field data
(X = round((x - x0) / step), at x0 + X*step), dropping any that shares a lattice point
with an earlier one; decode --at evaluates the stream there.
Prints one line per failed check and exits 1 if any failed.  Pure Python (no numpy).
"""
import json
import math
import os
import struct
import sys

import vtk

failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL: " + msg)


def check(cond, msg):
    if not cond:
        fail(msg)
    return cond


def read(path):
    ext = os.path.splitext(path)[1]
    reader = {".vtp": vtk.vtkXMLPolyDataReader, ".vtu": vtk.vtkXMLUnstructuredGridReader,
              ".vti": vtk.vtkXMLImageDataReader}[ext]()
    reader.SetFileName(path)
    reader.Update()
    check(reader.GetErrorCode() == 0, "%s: the VTK reader failed" % path)
    return reader.GetOutput()


def header_ok(path, kind):
    with open(path, "rb") as f:
        head = f.read(400).decode("latin-1")
        f.seek(0)
        body = f.read()
    check(head.startswith('<VTKFile type="%s"' % kind), "%s: not a %s file" % (path, kind))
    check('header_type="UInt64"' in head, "%s: header type is not UInt64" % path)
    check('compressor="vtkZLibDataCompressor"' in head, "%s: not zlib-compressed" % path)
    check(b'<AppendedData encoding="raw">' in body, "%s: data not appended raw" % path)
    check(b'format="ascii"' not in body and b'format="binary"' not in body,
          "%s: an array is not in the appended block" % path)


def values(arr):
    n, c = arr.GetNumberOfTuples(), arr.GetNumberOfComponents()
    if c == 1:
        return [arr.GetValue(i) for i in range(n)]
    return [arr.GetTuple(i) for i in range(n)]


def names(attrs):
    return sorted(attrs.GetArrayName(i) for i in range(attrs.GetNumberOfArrays()))


def field(ds, name):
    a = ds.GetFieldData().GetArray(name)
    return None if a is None else values(a)


def points_of(ds):
    return [ds.GetPoint(i) for i in range(ds.GetNumberOfPoints())]


def cell_ids(ds, i):
    ids = vtk.vtkIdList()
    ds.GetCellPoints(i, ids)
    return [ids.GetId(k) for k in range(ids.GetNumberOfIds())]


def f32(v):
    return struct.unpack("<f", struct.pack("<f", v))[0]


def same(a, b):
    return (math.isnan(a) and math.isnan(b)) or a == b


def read_xyz(path):
    """Lines 'x y z' as text triples (kept as text: exact decimals)."""
    out = []
    with open(path) as f:
        for line in f:
            t = line.split()
            if t and not t[0].startswith("#"):
                out.append(t[:3])
    return out


def read_f32(path):
    with open(path, "rb") as f:
        data = f.read()
    return list(struct.unpack("<%df" % (len(data) // 4), data))


def sidecar(path):
    with open(os.path.splitext(path)[0] + ".json") as f:
        return json.load(f)


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def hull(pts):
    """Convex hull (Andrew's monotone chain), strictly convex vertices, CCW."""
    p = sorted(set(pts))
    if len(p) < 3:
        return p
    lo, up = [], []
    for q in p:
        while len(lo) >= 2 and cross(lo[-2], lo[-1], q) <= 0:
            lo.pop()
        lo.append(q)
    for q in reversed(p):
        while len(up) >= 2 and cross(up[-2], up[-1], q) <= 0:
            up.pop()
        up.append(q)
    return lo[:-1] + up[:-1]


def area(poly):
    return 0.5 * sum(poly[i][0] * poly[(i + 1) % len(poly)][1] -
                     poly[(i + 1) % len(poly)][0] * poly[i][1] for i in range(len(poly)))


# ---- the shim's own files (tests/unit/test_io_vtk.c) ----------------------------------

def check_shim(d):
    p = os.path.join(d, "cube.vtu")
    header_ok(p, "UnstructuredGrid")
    ug = read(p)
    check(ug.GetNumberOfPoints() == 8 and ug.GetNumberOfCells() == 7,
          "cube.vtu: %d points, %d cells" % (ug.GetNumberOfPoints(), ug.GetNumberOfCells()))
    types = [ug.GetCellType(i) for i in range(ug.GetNumberOfCells())]
    check(types == [10] * 6 + [12], "cube.vtu: cell types %s" % types)
    pts = points_of(ug)
    check(pts == [(i & 1, i >> 1 & 1, i >> 2 & 1) for i in range(8)], "cube.vtu: points")
    vol = 0
    for i in range(6):
        a, b, c, e = [pts[k] for k in cell_ids(ug, i)]
        u = [b[k] - a[k] for k in range(3)]
        v = [c[k] - a[k] for k in range(3)]
        w = [e[k] - a[k] for k in range(3)]
        det = (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
               u[2] * (v[0] * w[1] - v[1] * w[0]))
        check(det > 0, "cube.vtu: tetrahedron %d is not positively oriented" % i)
        vol += det / 6
    check(abs(vol - 1) < 1e-12, "cube.vtu: tetrahedra volume %r, want 1" % vol)
    check(cell_ids(ug, 6) == [0, 1, 3, 2, 4, 5, 7, 6], "cube.vtu: hexahedron points")
    check(values(ug.GetCellData().GetArray("id")) == list(range(7)), "cube.vtu: cell ids")
    vel = ug.GetPointData().GetArray("velocity")
    check(vel is not None and vel.GetDataTypeAsString() == "double" and
          values(vel) == [(i, -i, 0.5) for i in range(8)], "cube.vtu: velocity")
    check(field(ug, "mass") == [1.5, -2.25], "cube.vtu: field data %s" % field(ug, "mass"))

    tets = read(os.path.join(d, "tets.vtu"))
    check(tets.GetNumberOfCells() == 6 and
          all(tets.GetCellType(i) == 10 for i in range(6)), "tets.vtu: 6 tetrahedra")

    p = os.path.join(d, "mixed.vtp")
    header_ok(p, "PolyData")
    pd = read(p)
    counts = (pd.GetNumberOfVerts(), pd.GetNumberOfLines(), pd.GetNumberOfPolys(),
              pd.GetNumberOfStrips())
    check(counts == (2, 1, 3, 1), "mixed.vtp: verts/lines/polys/strips %s" % (counts,))
    # given order: tri, vert, line, quad, pentagon, strip, vert -> grouped stably
    order = values(pd.GetCellData().GetArray("order"))
    check(order == [1, 6, 2, 0, 3, 4, 5], "mixed.vtp: cell order %s" % order)
    big = values(pd.GetCellData().GetArray("big"))
    check(big == [-1, 6, 2, 1 << 40, 3, 4, 5], "mixed.vtp: int64 cell data %s" % big)
    want = {0: [0, 1, 2], 1: [3], 2: [0, 3], 3: [0, 1, 2, 3], 4: [0, 1, 5, 2, 4],
            5: [0, 1, 3, 2], 6: [5]}
    for j, i in enumerate(order):
        check(cell_ids(pd, j) == want[i], "mixed.vtp: cell %d (given %d) points" % (j, i))
    temp = pd.GetPointData().GetArray("temp")
    check(temp.GetDataTypeAsString() == "float" and values(temp) == [10, 11, 12, 13, 14, 15],
          "mixed.vtp: float point data")

    p = os.path.join(d, "image.vti")
    header_ok(p, "ImageData")
    im = read(p)
    check(im.GetDimensions() == (4, 3, 1), "image.vti: dims %s" % (im.GetDimensions(),))
    check(im.GetOrigin() == (10, 20, 0) and im.GetSpacing() == (0.5, 2, 1),
          "image.vti: origin %s spacing %s" % (im.GetOrigin(), im.GetSpacing()))
    h = values(im.GetPointData().GetArray("h"))
    check(h == [i + 10 * j + 0.25 for j in range(3) for i in range(4)], "image.vti: h")
    c = im.GetCellData().GetArray("c")
    check(c.GetDataTypeAsString() == "unsigned char" and values(c) == list(range(200, 206)),
          "image.vti: uint8 cell data")
    check(field(im, "note") == [(1, 2, 3), (4, 5, 6)], "image.vti: field data")


# ---- export --tin ---------------------------------------------------------------------

def check_tin(path, sites_path, level_tiles, level):
    header_ok(path, "PolyData")
    pd = read(path)
    sites = read_xyz(sites_path)
    n = len(sites)
    tiles = [int(t) for t in level_tiles.split(",")]
    check(n == tiles[level], "tin: %d sites, level %d has %d" % (n, level, tiles[level]))
    check(pd.GetNumberOfPoints() == n, "tin: %d points, %d sites" % (pd.GetNumberOfPoints(), n))
    check(names(pd.GetPointData()) == ["height", "level", "rank"],
          "tin: point arrays %s" % names(pd.GetPointData()))
    check(field(pd, "level") == [level] and field(pd, "tiles") == [n], "tin: field data")
    pts = points_of(pd)
    height = values(pd.GetPointData().GetArray("height"))
    ext = max(max(abs(p[0]), abs(p[1])) for p in pts) or 1
    for j, s in enumerate(sites):
        x, y, z = float(s[0]), float(s[1]), float(s[2])
        if not (abs(pts[j][0] - x) <= 1e-12 * ext and abs(pts[j][1] - y) <= 1e-12 * ext):
            fail("tin: point %d at %s, decode --sites says %s" % (j, pts[j][:2], s[:2]))
            break
        if not (height[j] == z and pts[j][2] == z):
            fail("tin: point %d height %r / z %r, decode --sites says %r" %
                 (j, height[j], pts[j][2], z))
            break
    check(values(pd.GetPointData().GetArray("rank")) == list(range(n)), "tin: rank")
    lv = values(pd.GetPointData().GetArray("level"))
    want = [next(k for k, t in enumerate(tiles) if j < t) for j in range(n)]
    check(lv == want, "tin: level of first appearance")
    # a triangulated disk: Euler's relation with h = the boundary edges
    nt = pd.GetNumberOfCells()
    check(pd.GetNumberOfPolys() == nt, "tin: cells that are not triangles")
    edges = {}
    for t in range(nt):
        ids = cell_ids(pd, t)
        if not check(len(ids) == 3 and pd.GetCellType(t) == vtk.VTK_TRIANGLE,
                     "tin: cell %d is not a triangle" % t):
            return
        a, b, c = (pts[i] for i in ids)
        if not check(cross(a, b, c) > 0, "tin: triangle %d is not counter-clockwise" % t):
            return
        for k in range(3):
            e = tuple(sorted((ids[k], ids[(k + 1) % 3])))
            edges[e] = edges.get(e, 0) + 1
    boundary = [e for e, c in edges.items() if c == 1]
    check(all(c <= 2 for c in edges.values()), "tin: an edge in more than 2 triangles")
    h = len(boundary)
    check(nt == 2 * n - 2 - h, "tin: %d triangles, 2n-2-h = %d (n %d, h %d)" %
          (nt, 2 * n - 2 - h, n, h))
    # the boundary sites are the hull's: its corners plus the sites on its edges
    xy = [(p[0], p[1]) for p in pts]
    hp = hull(xy)
    on_hull = 0
    for q in xy:
        for i in range(len(hp)):
            a, b = hp[i], hp[(i + 1) % len(hp)]
            seg = math.hypot(b[0] - a[0], b[1] - a[1])
            if (abs(cross(a, b, q)) <= 1e-9 * seg * ext and
                    min(a[0], b[0]) - 1e-9 * ext <= q[0] <= max(a[0], b[0]) + 1e-9 * ext and
                    min(a[1], b[1]) - 1e-9 * ext <= q[1] <= max(a[1], b[1]) + 1e-9 * ext):
                on_hull += 1
                break
    check(h == on_hull, "tin: %d boundary edges, %d sites on the convex hull" % (h, on_hull))
    check(abs(sum(area([xy[i] for i in cell_ids(pd, t)]) for t in range(nt)) - area(hp)) <=
          1e-9 * abs(area(hp)), "tin: triangles do not cover the hull")


# ---- export --tiles -------------------------------------------------------------------

def lattice_of_grid(meta, sx, sy, x, y):
    c = (x - meta["x0"]) / meta["dx"]
    r = (meta["y0"] - y) / meta["dy"]
    return round(c) * sx, round(r) * sy


def lattice_of_points(lat, x, y):
    x0, y0, step = lat
    return round((x - x0) / step), round((y - y0) / step)


def snap(orig_path, vtp, out_path):
    lat = field(read(vtp), "lattice")[0]
    seen = set()
    with open(out_path, "w") as f:
        for t in read_xyz(orig_path):
            x, y, z = float(t[0]), float(t[1]), float(t[2])
            if not math.isfinite(z):
                continue
            key = lattice_of_points(lat, x, y)
            if key in seen:
                continue  # the encoder kept the first of points sharing a lattice point
            seen.add(key)
            f.write("%r %r %r\n" % (lat[0] + key[0] * lat[2], lat[1] + key[1] * lat[2], z))


def owners(site_lat, samples):
    """Nearest site of each sample, ties to the smallest lattice (x, y): brute force."""
    order = sorted(range(len(site_lat)), key=lambda j: site_lat[j])
    out = []
    for (X, Y) in samples:
        best, bj = None, None
        for j in order:  # lexicographic order: the first minimum wins the tie
            sx, sy = site_lat[j]
            d = (sx - X) ** 2 + (sy - Y) ** 2
            if best is None or d < best:
                best, bj = d, j
        out.append(bj)
    return out


def check_tiles(path, sites_path, kind, orig_path, recon_path, level):
    header_ok(path, "PolyData")
    pd = read(path)
    sites = read_xyz(sites_path)
    n = len(sites)
    check(pd.GetNumberOfCells() == n and pd.GetNumberOfPolys() == n,
          "tiles: %d polygons, %d sites" % (pd.GetNumberOfPolys(), n))
    cd = pd.GetCellData()
    have = names(cd)
    want = ["area", "height", "level", "site"]
    against = recon_path != "-"
    if kind == "grid" or against:
        want.append("samples")
    if against:
        want += ["e2", "einf"]
    check(have == sorted(want), "tiles: cell arrays %s, want %s" % (have, sorted(want)))
    check(field(pd, "level") == [level] and field(pd, "tiles") == [n], "tiles: field data")
    check(values(cd.GetArray("site")) == list(range(n)), "tiles: site ids")
    check(values(cd.GetArray("height")) == [float(s[2]) for s in sites], "tiles: heights")
    pts = points_of(pd)
    xy = [(float(s[0]), float(s[1])) for s in sites]
    ext = max(max(abs(p[0]), abs(p[1])) for p in xy) or 1
    areas = values(cd.GetArray("area"))
    hull_area = area(hull(xy))
    for j in range(n):
        poly = [pts[i][:2] for i in cell_ids(pd, j)]
        a = area(poly)
        if not check(a > 0 and abs(a - areas[j]) <= 1e-9 * hull_area,
                     "tiles: tile %d area %r, polygon %r (counter-clockwise?)" % (j, areas[j], a)):
            return
        # a tile is convex and holds its site (on its boundary for hull sites)
        s = xy[j]
        inside = all(cross(poly[i], poly[(i + 1) % len(poly)], s) >= -1e-9 * ext * ext
                     for i in range(len(poly)))
        if not check(inside, "tiles: site %d lies outside its tile" % j):
            return
    check(abs(sum(areas) - hull_area) <= 1e-9 * hull_area,
          "tiles: areas sum to %r, hull area %r" % (sum(areas), hull_area))
    if kind == "points" and not against:
        return

    # ownership and residuals recomputed by brute force
    if kind == "grid":
        meta = sidecar(orig_path)
        sx, sy = field(pd, "lattice_scale")[0]
        site_lat = [lattice_of_grid(meta, sx, sy, x, y) for (x, y) in xy]
        w, h = meta["width"], meta["height"]
        orig = read_f32(orig_path)
        valid = [k for k in range(w * h) if not math.isnan(orig[k])]
        samples = [((k % w) * sx, (k // w) * sy) for k in valid]
        zo = [orig[k] for k in valid]
        rec = None
        if against:
            lines = read_xyz(recon_path)  # decode -o .xyz: the valid samples, row-major
            check(len(lines) == len(valid), "tiles: %d reconstructed samples, %d valid" %
                  (len(lines), len(valid)))
            rec = [float(t[2]) for t in lines]
    else:
        lat = field(pd, "lattice")[0]
        site_lat = [lattice_of_points(lat, x, y) for (x, y) in xy]
        lines = read_xyz(orig_path)  # snapped: on the lattice, no repeats
        recs = read_xyz(recon_path)  # decode --at of those points
        check(len(recs) == len(lines), "tiles: decode --at wrote %d lines for %d points" %
              (len(recs), len(lines)))
        samples = [lattice_of_points(lat, float(t[0]), float(t[1])) for t in lines]
        check(len(set(samples)) == len(samples), "tiles: repeated points in %s" % orig_path)
        zo = [float(t[2]) for t in lines]
        rec = [float(r[2]) for r in recs]
    own = owners(site_lat, samples)
    count = [0] * n
    for j in own:
        count[j] += 1
    got = values(cd.GetArray("samples"))
    check(got == count, "tiles: sample counts differ from brute-force ownership at %d tiles" %
          sum(1 for a, b in zip(got, count) if a != b))
    if rec is None:
        return
    s2, mx = [0.0] * n, [0.0] * n
    for k, j in enumerate(own):
        e = rec[k] - zo[k]
        s2[j] += e * e
        mx[j] = max(mx[j], abs(e))
    amp = max(zo) - min(zo)
    e2, einf = values(cd.GetArray("e2")), values(cd.GetArray("einf"))
    for j in range(n):
        r2 = math.sqrt(s2[j] / count[j]) if count[j] else float("nan")
        ri = mx[j] if count[j] else float("nan")
        if count[j] == 0:
            ok = math.isnan(e2[j]) and math.isnan(einf[j])
        else:
            ok = abs(e2[j] - r2) <= 1e-9 * amp and abs(einf[j] - ri) <= 1e-9 * amp
        if not check(ok, "tiles: tile %d e2 %r einf %r, recomputed %r %r" %
                     (j, e2[j], einf[j], r2, ri)):
            return


# ---- export --grid ---------------------------------------------------------------------

def check_grid(path, decoded, orig_path=None, recon_path=None):
    header_ok(path, "ImageData")
    im = read(path)
    meta = sidecar(decoded)
    w, h = meta["width"], meta["height"]
    check(im.GetDimensions() == (w, h, 1), "grid: dims %s, want %s" %
          (im.GetDimensions(), (w, h, 1)))
    ox, oy, oz = im.GetOrigin()
    dx, dy, _ = im.GetSpacing()
    check(dx == meta["dx"] and dy == meta["dy"] and dx > 0 and dy > 0,
          "grid: spacing %s, the decoded raster's %s" % ((dx, dy), (meta["dx"], meta["dy"])))
    check(ox == meta["x0"] and abs(oy - (meta["y0"] - (h - 1) * meta["dy"])) <= 1e-12 *
          max(1, abs(meta["y0"])) and oz == 0, "grid: origin %s" % (im.GetOrigin(),))
    pdata = im.GetPointData()
    want = ["height"] + (["error"] if orig_path else [])
    check(names(pdata) == sorted(want), "grid: point arrays %s" % names(pdata))
    hgt = pdata.GetArray("height")
    check(hgt.GetDataTypeAsString() == "float", "grid: height is not float32")
    ref = read_f32(decoded)
    hv = values(hgt)
    bad = [k for k in range(w * h) if not same(hv[k], ref[(h - 1 - k // w) * w + k % w])]
    check(not bad, "grid: %d heights differ from decode -o .f32 (first: image point %s)" %
          (len(bad), bad[:1]))
    if orig_path:
        orig = read_f32(orig_path)
        rec = iter(float(t[2]) for t in read_xyz(recon_path))
        ev = values(pdata.GetArray("error"))
        nbad = 0
        for r in range(h):
            for c in range(w):
                o = orig[r * w + c]
                want_e = float("nan") if math.isnan(o) else f32(next(rec) - o)
                nbad += not same(ev[(h - 1 - r) * w + c], want_e)
        check(nbad == 0, "grid: %d error values differ from reconstruction - original" % nbad)


# ---- export --points ------------------------------------------------------------------

def check_points(path, recon_path, mode, pts_path):
    header_ok(path, "PolyData")
    pd = read(path)
    recs = read_xyz(recon_path)
    given = read_xyz(pts_path)
    check(len(recs) == len(given), "points: decode --at wrote %d lines for %d points" %
          (len(recs), len(given)))
    keep = []
    seen = set()
    for k, (r, g) in enumerate(zip(recs, given)):
        if math.isnan(float(r[2])):
            continue  # outside the hull: left out
        if mode == "against":
            if not math.isfinite(float(g[2])):
                continue
            if (g[0], g[1]) in seen:
                continue
            seen.add((g[0], g[1]))
        keep.append(k)
    n = pd.GetNumberOfPoints()
    check(n == len(keep) and pd.GetNumberOfVerts() == n and pd.GetNumberOfCells() == n,
          "points: %d points / %d vertices, want %d" % (n, pd.GetNumberOfVerts(), len(keep)))
    want = ["height"] + (["index"] if mode == "at" else ["error"])
    check(names(pd.GetPointData()) == sorted(want), "points: arrays %s" % names(pd.GetPointData()))
    if n != len(keep):
        return
    pts = points_of(pd)
    hv = values(pd.GetPointData().GetArray("height"))
    idx = values(pd.GetPointData().GetArray("index")) if mode == "at" else None
    ev = values(pd.GetPointData().GetArray("error")) if mode == "against" else None
    for j, k in enumerate(keep):
        z = float(recs[k][2])
        ok = (hv[j] == z and pts[j][2] == z and pts[j][0] == float(given[k][0]) and
              pts[j][1] == float(given[k][1]))
        if idx is not None:
            ok = ok and idx[j] == k and cell_ids(pd, j) == [j]
        if ev is not None:
            ok = ok and ev[j] == z - float(given[k][2])
        if not check(ok, "points: point %d (input %d) differs" % (j, k)):
            return


def main(argv):
    kind = argv[1]
    if kind == "shim":
        check_shim(argv[2])
    elif kind == "tin":
        check_tin(argv[2], argv[3], argv[4], int(argv[5]))
    elif kind == "tiles":
        check_tiles(argv[2], argv[3], argv[4], argv[5], argv[6], int(argv[7]))
    elif kind == "grid":
        check_grid(argv[2], argv[3], *(argv[4:6] if len(argv) > 4 else ()))
    elif kind == "points":
        check_points(argv[2], argv[3], argv[4], argv[5])
    elif kind == "snap":
        snap(argv[2], argv[3], argv[4])
    else:
        fail("unknown check " + kind)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
