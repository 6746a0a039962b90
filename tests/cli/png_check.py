#!/usr/bin/env python3
"""Independent checks of voroterra's PNG and SVG output for tests/cli/render_test.sh.

PNG files are decoded here with zlib only (signature, chunk CRCs, IHDR, the five row
filters), so the tests do not trust libpng to read back what libpng wrote.  A command
exits 0 when its check holds, 1 (with the reason) when not; `batch FILE` runs many
(one per line: a description, then the command and its arguments, tab-separated),
prints each failure and exits with their count - Python starts once per test run.

  info FILE.png W H rgb|rgba             the PNG is valid and has this size and type
  uniform FILE.png VALUE                 every pixel is grey VALUE (opaque)
  plane FILE.png PLANE.f32 W H DX DY ZF|auto AZ ALT
                                         FILE is the Lambertian shade of the plane within 1
                                         (auto: the default z-factor, relief ratio 0.1)
  nodata FILE.png GRID.f32 W H transparent|RRGGBB
                                         no-data pixels (NaN in GRID) have the colour (or
                                         alpha 0), every other pixel is opaque and not it
  tiles BASE.png TILES.png SITES.xyz SX SY
                                         the pixels that differ are exactly the tile
                                         boundaries (nearest site differs from the right or
                                         lower neighbour's, ties to the smallest (x, y)) and
                                         3x3 dots at the sites, both on data pixels only;
                                         grids with x = col, y = -row
  differ A.png B.png                     the images have the same size and differ somewhere
  close A.png B.png TOL                  same size, no channel differs by more than TOL
  text FILE.png X0 Y0 X1 Y1              the box holds dark (text) pixels on white
  svg FILE.svg NAME=COUNT;...            well-formed, these series with these point counts
  svgpoints FILE.svg NAME X,Y...         the series' points (data-x,data-y), in order
  svgtable FILE.svg NAME TABLE.md COL    the series' points are (tiles, column COL) of a
                                         Markdown level table, to its 4 decimals
"""
import math
import struct
import sys
import xml.etree.ElementTree as ET
import zlib

SIG = b"\x89PNG\r\n\x1a\n"


class Failed(Exception):
    pass


def fail(msg):
    raise Failed(msg)


def read_png(path):
    data = open(path, "rb").read()
    if data[:8] != SIG:
        fail(f"{path}: not a PNG signature")
    pos, idat, ihdr, seen_end = 8, b"", None, False
    while pos < len(data):
        if pos + 8 > len(data):
            fail(f"{path}: truncated chunk header at {pos}")
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        crc = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0]
        if zlib.crc32(kind + body) & 0xffffffff != crc:
            fail(f"{path}: bad CRC in {kind!r}")
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            seen_end = True
            pos += 12 + n
            break
        elif kind in (b"tIME", b"tEXt", b"zTXt", b"iTXt"):
            fail(f"{path}: has a {kind.decode()} chunk (bytes would not be reproducible)")
        pos += 12 + n
    if not ihdr or not seen_end or pos != len(data):
        fail(f"{path}: missing IHDR/IEND or trailing bytes")
    w, h, depth, ctype, _, _, interlace = ihdr
    if depth != 8 or ctype not in (2, 6) or interlace != 0:
        fail(f"{path}: want 8-bit RGB/RGBA non-interlaced, got depth {depth} type {ctype}")
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    if len(raw) != h * (stride + 1):
        fail(f"{path}: {len(raw)} bytes of image data for {w}x{h}")
    out, prev = [], bytearray(stride)
    for r in range(h):
        f = raw[r * (stride + 1)]
        row = bytearray(raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)])
        for i in range(stride):
            a = row[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                row[i] = (row[i] + a) & 255
            elif f == 2:
                row[i] = (row[i] + b) & 255
            elif f == 3:
                row[i] = (row[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                row[i] = (row[i] + pr) & 255
            elif f != 0:
                fail(f"{path}: unknown filter {f} in row {r}")
        out.append(bytes(row))
        prev = row
    px = [[tuple(row[c * bpp:(c + 1) * bpp]) for c in range(w)] for row in out]
    return w, h, bpp, px


def read_f32(path, w, h):
    data = open(path, "rb").read()
    if len(data) != 4 * w * h:
        fail(f"{path}: {len(data)} bytes, want {4 * w * h}")
    v = struct.unpack(f"<{w * h}f", data)
    return [list(v[r * w:(r + 1) * w]) for r in range(h)]


def opaque(p):
    return len(p) == 3 or p[3] == 255


def cmd_info(a):
    w, h, bpp, _ = read_png(a[0])
    got = f"{w} {h} {'rgb' if bpp == 3 else 'rgba'}"
    if got != f"{a[1]} {a[2]} {a[3]}":
        fail(f"{a[0]}: {got}, want {a[1]} {a[2]} {a[3]}")


def cmd_uniform(a):
    w, h, bpp, px = read_png(a[0])
    want = int(a[1])
    for r in range(h):
        for c in range(w):
            p = px[r][c]
            if p[:3] != (want, want, want) or not opaque(p):
                fail(f"{a[0]}: pixel ({c}, {r}) is {p}, want grey {want}")


def cmd_plane(a):
    path, f32 = a[0], a[1]
    w, h = int(a[2]), int(a[3])
    dx, dy = float(a[4]), float(a[5])
    az, alt = float(a[7]), float(a[8])
    z = read_f32(f32, w, h)
    if a[6] == "auto":  # the documented default: relief ratio 0.1
        flat = [v for row in z for v in row]
        zf = 0.1 * math.sqrt((w - 1) * dx * (h - 1) * dy) / (max(flat) - min(flat))
    else:
        zf = float(a[6])
    # the plane's gradient from its corners: east, and north (row 0 is north)
    gx = (z[0][w - 1] - z[0][0]) / ((w - 1) * dx)
    gy = (z[0][0] - z[h - 1][0]) / ((h - 1) * dy)
    az, alt = math.radians(az), math.radians(alt)
    lx, ly, lz = math.sin(az) * math.cos(alt), math.cos(az) * math.cos(alt), math.sin(alt)
    nx, ny = -zf * gx, -zf * gy
    s = max(0.0, (nx * lx + ny * ly + lz) / math.sqrt(nx * nx + ny * ny + 1))
    want = 255 * s
    pw, ph, bpp, px = read_png(path)
    if (pw, ph) != (w, h):
        fail(f"{path}: {pw}x{ph}, want {w}x{h}")
    vals = {px[r][c][:3] for r in range(h) for c in range(w)}
    if len(vals) != 1:
        fail(f"{path}: {len(vals)} different pixel values on a plane: {sorted(vals)[:4]}")
    v = vals.pop()
    if v[0] != v[1] or v[1] != v[2] or abs(v[0] - want) > 1:
        fail(f"{path}: plane shaded {v}, Lambert's law gives {want:.2f}")


def cmd_nodata(a):
    path, f32 = a[0], a[1]
    w, h, spec = int(a[2]), int(a[3]), a[4]
    z = read_f32(f32, w, h)
    pw, ph, bpp, px = read_png(path)
    if (pw, ph) != (w, h):
        fail(f"{path}: {pw}x{ph}, want {w}x{h}")
    col = None if spec == "transparent" else tuple(bytes.fromhex(spec))
    if col is None and bpp != 4:
        fail(f"{path}: transparent no-data needs RGBA")
    n = 0
    for r in range(h):
        for c in range(w):
            p = px[r][c]
            if math.isnan(z[r][c]):
                n += 1
                ok = (p[3] == 0) if col is None else (p[:3] == col and opaque(p))
                if not ok:
                    fail(f"{path}: no-data pixel ({c}, {r}) is {p}")
            elif not opaque(p) or (col is not None and p[:3] == col):
                fail(f"{path}: data pixel ({c}, {r}) is {p}")
    if n == 0:
        fail(f"{f32}: no no-data sample to check")


def cmd_tiles(a):
    base, tiles, sites_path = a[0], a[1], a[2]
    sx, sy = int(a[3]), int(a[4])
    w, h, _, pb = read_png(base)
    w2, h2, _, pt = read_png(tiles)
    if (w, h) != (w2, h2):
        fail("sizes differ")
    sites = []
    for line in open(sites_path):
        x, y, _ = line.split()
        sites.append((int(round(float(x))), int(round(-float(y)))))
    # brute-force owners on the lattice (c*sx, r*sy); ties to the smallest (x, y)
    own = [[None] * w for _ in range(h)]
    lat = sorted((c * sx, r * sy) for c, r in sites)
    for r in range(h):
        for c in range(w):
            X, Y = c * sx, r * sy
            own[r][c] = min(lat, key=lambda s: ((s[0] - X) ** 2 + (s[1] - Y) ** 2, s))
    want = set()
    for r in range(h):
        for c in range(w):
            if (c + 1 < w and own[r][c + 1] != own[r][c]) or \
               (r + 1 < h and own[r + 1][c] != own[r][c]):
                if opaque(pb[r][c]):
                    want.add((c, r))
    for c0, r0 in sites:
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if 0 <= c0 + dc < w and 0 <= r0 + dr < h and opaque(pb[r0 + dr][c0 + dc]):
                    want.add((c0 + dc, r0 + dr))
    got = {(c, r) for r in range(h) for c in range(w) if pb[r][c] != pt[r][c]}
    if got != want:
        extra, missing = sorted(got - want)[:5], sorted(want - got)[:5]
        fail(f"changed pixels differ from boundaries+dots: extra {extra}, missing {missing}")


def cmd_differ(a):
    wa, ha, _, pa = read_png(a[0])
    wb, hb, _, pb = read_png(a[1])
    if (wa, ha) != (wb, hb):
        fail("sizes differ")
    if pa == pb:
        fail("the images are identical")


def cmd_close(a):
    wa, ha, _, pa = read_png(a[0])
    wb, hb, _, pb = read_png(a[1])
    tol = int(a[2])
    if (wa, ha) != (wb, hb):
        fail("sizes differ")
    worst = max(abs(x - y) for ra, rb in zip(pa, pb) for p, q in zip(ra, rb) for x, y in zip(p, q))
    if worst > tol:
        fail(f"{a[0]} and {a[1]} differ by up to {worst} > {tol}")


def cmd_text(a):
    w, h, _, px = read_png(a[0])
    x0, y0, x1, y1 = (int(v) for v in a[1:5])
    dark = sum(1 for r in range(y0, y1) for c in range(x0, x1) if max(px[r][c][:3]) < 96)
    if dark < 20:
        fail(f"{a[0]}: only {dark} dark pixels in ({x0},{y0})-({x1},{y1})")
    if px[0][0][:3] != (255, 255, 255):
        fail(f"{a[0]}: background {px[0][0]} is not white")


def svg_series(path):
    ns = "{http://www.w3.org/2000/svg}"
    root = ET.parse(path).getroot()
    if root.tag != ns + "svg":
        fail(f"{path}: root is {root.tag}")
    out = []
    for g in root.iter(ns + "g"):
        if g.get("class") == "series":
            pts = [e for e in g if e.get("class") == "point"]
            out.append((g.get("data-name"), pts))
    return root, out


def cmd_svg(a):
    _, series = svg_series(a[0])
    got = ";".join(f"{n}={len(p)}" for n, p in series)
    if got != a[1]:
        fail(f"{a[0]}: series {got}, want {a[1]}")


def series_points(path, name):
    _, series = svg_series(path)
    for n, pts in series:
        if n == name:
            return [(float(p.get("data-x")), float(p.get("data-y"))) for p in pts]
    fail(f"{path}: no series {name!r}")


def cmd_svgpoints(a):
    got = series_points(a[0], a[1])
    want = [tuple(map(float, p.split(","))) for p in a[2].split()]
    if got != want:
        fail(f"{a[0]}: series {a[1]} has {got}, want {want}")


def cmd_svgtable(a):
    got = series_points(a[0], a[1])
    lines = [l for l in open(a[2]) if l.startswith("|") and l[1:].strip()[:1].isdigit()]
    head = [c.strip() for c in open(a[2]).readline().strip().strip("|").split("|")]
    col = head.index(a[3])
    want = []
    for l in lines:
        cells = [c.strip() for c in l.strip().strip("|").split("|")]
        want.append((float(cells[0]), float(cells[col])))
    if len(got) != len(want) or any(g[0] != w[0] or abs(g[1] - w[1]) > 5e-5
                                    for g, w in zip(got, want)):
        fail(f"{a[0]}: series {a[1]} {got} is not the table's {want}")


if __name__ == "__main__":
    cmds = {"info": cmd_info, "uniform": cmd_uniform, "plane": cmd_plane,
            "nodata": cmd_nodata, "tiles": cmd_tiles, "differ": cmd_differ, "close": cmd_close,
            "text": cmd_text, "svg": cmd_svg, "svgpoints": cmd_svgpoints}
    cmds["svgtable"] = cmd_svgtable
    if len(sys.argv) >= 3 and sys.argv[1] == "batch":
        nbad = 0
        for line in open(sys.argv[2], encoding="utf-8"):
            f = line.rstrip("\n").split("\t")
            try:
                if len(f) < 2 or f[1] not in cmds:
                    fail("unknown check")
                cmds[f[1]](f[2:])
            except (Failed, OSError, ValueError, IndexError, ET.ParseError) as e:
                print(f"FAIL: {f[0]}: {e}")
                nbad += 1
        sys.exit(min(nbad, 100))
    if len(sys.argv) < 2 or sys.argv[1] not in cmds:
        print("usage: png_check.py batch FILE | " + "|".join(cmds) + " ...")
        sys.exit(1)
    try:
        cmds[sys.argv[1]](sys.argv[2:])
    except Failed as e:
        print(f"FAIL: {e}")
        sys.exit(1)
