#!/usr/bin/env bash
# PNG previews and plots: voroterra render, plot and report --plot.  Images are checked
# independently (tests/cli/png_check.py decodes PNGs with zlib, parses SVG with
# xml.etree): a plane shades uniformly with Lambert's law, no-data pixels get the
# no-data colour, --tiles changes exactly the tile-boundary and site pixels, the
# bytes repeat, SVG series hold the expected points, and errors are one line with exit
# codes 0 ok, 1 usage, 2 data/I/O, leaving no file behind.
# Usage: render_test.sh PATH/TO/voroterra PATH/TO/vt-datagen
set -u
bin="$1"
datagen="$2"
here="$(cd "$(dirname "$0")" && pwd)"
chk="python3 $here/png_check.py"
. "$(cd "$(dirname "$0")" && pwd)/harness.sh"
check() { # check DESCRIPTION -- png_check.py ARGS...: queued, run once at the end
    local what="$1"
    shift 2
    (IFS=$'\t'; printf '%s\n' "$what"$'\t'"$*") >>"$tmp/checks"
}
nothing_left() { # nothing_left DIR: no file in DIR (no output, no temporary)
    [ -z "$(ls -A "$1")" ] || fail "files left behind in $1: $(ls -A "$1")"
}

# ---- inputs ---------------------------------------------------------------------------
mkdir -p "$tmp/empty" # stays empty: failing commands write here
"$datagen" plane --size 40x30 -o "$tmp/plane.f32" >/dev/null 2>&1 || fail "vt-datagen plane"
"$datagen" caldera --size 60x50 -o "$tmp/cal.f32" >/dev/null 2>&1 || fail "vt-datagen caldera"
"$datagen" caldera --size 40x30 --holes 0.15 -o "$tmp/holes.f32" >/dev/null 2>&1 || fail "vt-datagen holes"
"$datagen" franke --points 800 --box 0,0,100,80 -o "$tmp/pts.xyz" >/dev/null 2>&1 || fail "vt-datagen points"
"$bin" compress "$tmp/cal.f32" --levels 30,100 --tiles 100 -o "$tmp/cal.vtz" --quiet >/dev/null 2>&1 ||
    fail "compress cal"
"$bin" compress "$tmp/holes.f32" --tiles 80 -o "$tmp/holes.vtz" --quiet >/dev/null 2>&1 || fail "compress holes"
"$bin" compress "$tmp/pts.xyz" --tiles 200 -o "$tmp/pts.vtz" --quiet >/dev/null 2>&1 || fail "compress points"
# level 0 ends at byte 318 of the 522, level 1 at 510 ('voroterra info'): cut inside level 1
head -c 400 "$tmp/cal.vtz" >"$tmp/trunc.vtz"

expect 0 'usage: voroterra render' -- render --help
expect 0 'usage: voroterra plot' -- plot --help
expect 0 '--plot FILE.svg\|FILE.png' -- report --help
expect 0 '  render  ' -- --help

# ---- render ---------------------------------------------------------------------------
if "$bin" --version | grep -q ' png'; then
    # a plane: one grey everywhere, edges included, the value of Lambert's law with the
    # documented default z-factor (relief ratio 0.1) and light from 315/45
    expect 0 'plane.f32 -> .*plane.png: 40x30 RGB, z-factor 2.242' -- render "$tmp/plane.f32" -o "$tmp/plane.png"
    check "plane, defaults" -- plane "$tmp/plane.png" "$tmp/plane.f32" 40 30 1 1 auto 315 45
    expect 0 'z-factor 1,' -- render "$tmp/plane.f32" -o "$tmp/plane2.png" --zfactor 1 --azimuth 135 --altitude 30
    check "plane, options" -- plane "$tmp/plane2.png" "$tmp/plane.f32" 40 30 1 1 1 135 30
    expect 0 'RGB' -- render "$tmp/plane.f32" -o "$tmp/flat.png" --altitude 90 --zfactor 1e-9
    check "flat light from the zenith" -- uniform "$tmp/flat.png" 255
    expect 0 'RGB' -- render "$tmp/plane.f32" -o "$tmp/plane_c.png" --color
    check "colour ramp varies" -- differ "$tmp/plane.png" "$tmp/plane_c.png"

    # no-data: transparent by default (RGBA), or the given colour (RGB); originals and
    # the stream's levels alike
    expect 0 '40x30 RGBA, .*[1-9][0-9]* no-data pixels' -- render "$tmp/holes.f32" -o "$tmp/h.png"
    check "no-data transparent" -- nodata "$tmp/h.png" "$tmp/holes.f32" 40 30 transparent
    expect 0 '40x30 RGB,' -- render "$tmp/holes.f32" -o "$tmp/h2.png" --nodata 336699
    check "no-data colour" -- nodata "$tmp/h2.png" "$tmp/holes.f32" 40 30 336699
    expect 0 'level 0 \(80 tiles\).*RGBA' -- render "$tmp/holes.vtz" -o "$tmp/hs.png" --color
    check "stream no-data" -- nodata "$tmp/hs.png" "$tmp/holes.f32" 40 30 transparent
    expect 0 'RGBA' -- render "$tmp/holes.vtz" -o "$tmp/hst.png" --tiles
    check "tiles keep no-data transparent" -- nodata "$tmp/hst.png" "$tmp/holes.f32" 40 30 transparent

    # levels: 0-based, default the last; the overlay changes exactly the tile boundaries
    # and the sites' dots (brute-force nearest sites of decode --sites)
    expect 0 'level 1 \(100 tiles\) -> .*60x50 RGB' -- render "$tmp/cal.vtz" -o "$tmp/last.png"
    expect 0 'level 1 \(100 tiles\)' -- render "$tmp/cal.vtz" --level 1 -o "$tmp/l1.png"
    cmp -s "$tmp/last.png" "$tmp/l1.png" || fail "default level is not the last one"
    expect 0 'level 0 \(30 tiles\)' -- render "$tmp/cal.vtz" --level 0 -o "$tmp/l0.png"
    check "levels differ" -- differ "$tmp/l0.png" "$tmp/l1.png"
    for k in 0 1; do
        "$bin" decode "$tmp/cal.vtz" --level $k -o "$tmp/d$k.f32" --sites "$tmp/s$k.xyz" --quiet 2>/dev/null ||
            fail "decode --level $k"
        expect 0 'RGB' -- render "$tmp/cal.vtz" --level $k --tiles -o "$tmp/t$k.png"
        check "tiles of level $k" -- tiles "$tmp/l$k.png" "$tmp/t$k.png" "$tmp/s$k.xyz" 1 1
    done
    # a level renders like the decoded raster of that level rendered as an original (to
    # within the float32 rounding of the decoded file)
    "$bin" render "$tmp/d1.f32" -o "$tmp/d1.png" --zfactor 0.5 -q 2>/dev/null || fail "render decoded f32"
    "$bin" render "$tmp/cal.vtz" -o "$tmp/v1.png" --zfactor 0.5 -q 2>/dev/null || fail "render vtz"
    check "level vs its decoded raster" -- close "$tmp/d1.png" "$tmp/v1.png" 1
    # every raster format compress reads renders the same samples the same
    "$bin" decode "$tmp/cal.vtz" -o "$tmp/d1.asc" --quiet 2>/dev/null || fail "decode -o .asc"
    expect 0 'd1.asc -> ' -- render "$tmp/d1.asc" -o "$tmp/d1a.png" --zfactor 0.5
    cmp -s "$tmp/d1a.png" "$tmp/d1.png" || fail "render of .asc and .f32 of the same samples differ"
    if "$bin" --version | grep -q ' exr'; then
        "$bin" decode "$tmp/cal.vtz" -o "$tmp/d1.exr" --quiet 2>/dev/null || fail "decode -o .exr"
        expect 0 'd1.exr -> ' -- render "$tmp/d1.exr" -o "$tmp/d1e.png" --zfactor 0.5 --channel Z
        cmp -s "$tmp/d1e.png" "$tmp/d1.png" || fail "render of .exr and .f32 of the same samples differ"
        expect 1 "render: .*d1.exr: no channel 'Q'" -- render "$tmp/d1.exr" --channel Q -o "$tmp/empty/x.png"
    fi
    "$bin" render "$tmp/cal.f32" -o "$tmp/o.png" 2>"$tmp/o.err" && "$bin" render "$tmp/cal.vtz" -o "$tmp/v.png" 2>"$tmp/v.err"
    [ "$(grep -o 'z-factor [0-9.e+-]*' "$tmp/o.err")" = "$(grep -o 'z-factor [0-9.e+-]*' "$tmp/v.err")" ] ||
        fail "the original and its stream get different default z-factors"
    # --size on a grid stream; scattered streams: default raster (long side 256 for 800
    # samples), RGBA outside the hull, --tiles
    expect 0 '120x100 RGB' -- render "$tmp/cal.vtz" --size 120x100 --tiles -o "$tmp/big.png"
    check "size" -- info "$tmp/big.png" 120 100 rgb
    expect 0 'level [0-9]+ \(200 tiles\) -> .*256x[0-9]+ RGBA' -- render "$tmp/pts.vtz" -o "$tmp/p.png"
    expect 0 '64x48 RGBA' -- render "$tmp/pts.vtz" --size 64x48 -o "$tmp/p64.png" --color
    expect 0 'RGBA' -- render "$tmp/pts.vtz" --tiles -o "$tmp/pt.png"
    check "scattered tiles" -- differ "$tmp/p.png" "$tmp/pt.png"
    # stdin, and stdout
    "$bin" render - -o - -q <"$tmp/cal.vtz" >"$tmp/stdout.png" 2>/dev/null || fail "render - -o -"
    cmp -s "$tmp/stdout.png" "$tmp/last.png" || fail "render from stdin to stdout differs"

    # deterministic bytes
    for f in plane.f32 holes.f32 cal.vtz pts.vtz; do
        "$bin" render "$tmp/$f" --color -o "$tmp/r1.png" -q 2>/dev/null
        "$bin" render "$tmp/$f" --color -o "$tmp/r2.png" -q 2>/dev/null
        cmp -s "$tmp/r1.png" "$tmp/r2.png" || fail "render $f: bytes differ between runs"
    done
    "$bin" render "$tmp/cal.vtz" --tiles -o "$tmp/r1.png" -q 2>/dev/null
    cmp -s "$tmp/r1.png" "$tmp/t1.png" || fail "render --tiles: bytes differ between runs"

    # truncated streams: the last complete level with a warning, or exit 2 for a level
    expect 0 'warning: .*rendering level 0 \(30 tiles\)' -- render "$tmp/trunc.vtz" -o "$tmp/tr.png"
    expect 2 'render: .*trunc.vtz: level 1 is not available' -- render "$tmp/trunc.vtz" --level 1 -o "$tmp/tr1.png"
    [ ! -e "$tmp/tr1.png" ] || fail "a failed render left its output"
    # errors found in the input (a build without libpng stops before reading it)
    expect 1 'render: --level 2 is out of range: .*cal.vtz has 2 levels, 0..1' -- render "$tmp/cal.vtz" --level 2 -o "$tmp/empty/x.png"
    expect 2 'render: .*missing.vtz: cannot open' -- render "$tmp/missing.vtz" -o "$tmp/empty/x.png"
    expect 2 'render: .*plane.json: not a voroterra stream \(bad magic\)' -- render "$tmp/plane.json" -o "$tmp/empty/x.png"
else
    expect 2 'render: .*no PNG support' -- render "$tmp/cal.vtz" -o "$tmp/x.png"
    echo "note: this build has no libpng: PNG checks skipped"
fi

# usage and data errors: one line, nothing written
e="$tmp/empty"
"$bin" render "$tmp/cal.vtz" --bogus -o "$e/x.png" 2>"$tmp/err" && fail "render --bogus succeeded"
head -1 "$tmp/err" | grep -q "^voroterra render: unknown option '--bogus'$" || fail "render --bogus: $(head -1 "$tmp/err")"
expect 1 'render: no output: give -o OUT.png' -- render "$tmp/cal.vtz"
expect 1 'render: .*x.jpg: unknown output format \(want .png\)' -- render "$tmp/cal.vtz" -o "$e/x.jpg"
expect 1 'render: --level needs a stream' -- render "$tmp/cal.f32" --level 0 -o "$e/x.png"
expect 1 'render: --tiles needs a stream' -- render "$tmp/cal.f32" --tiles -o "$e/x.png"
expect 1 'render: --channel applies to an .exr original' -- render "$tmp/cal.vtz" --channel Z -o "$e/x.png"
expect 1 'render: .*pts.xyz: scattered points have no raster' -- render "$tmp/pts.xyz" -o "$e/x.png"
expect 1 'render: --zfactor needs a number in \[1e-12, 1e12\]' -- render "$tmp/cal.vtz" --zfactor 0 -o "$e/x.png"
expect 1 'render: --nodata needs' -- render "$tmp/cal.vtz" --nodata blue -o "$e/x.png"
expect 1 'render: --altitude needs' -- render "$tmp/cal.vtz" --altitude 91 -o "$e/x.png"
expect 1 'render: --size needs' -- render "$tmp/cal.vtz" --size 0x5 -o "$e/x.png"
expect 2 'render: .*cal.f32' -- render "$tmp/cal.f32" -o "$tmp/cal.f32/x.png"
nothing_left "$e"

# ---- report --plot ------------------------------------------------------------------
expect 0 '^\| 100 \|' -- report "$tmp/cal.vtz" --against "$tmp/cal.f32" --plot "$tmp/rep.svg" --quiet
cp "$tmp/out" "$tmp/rep.md"
check "report svg" -- svg "$tmp/rep.svg" 'E₂ %=2;E∞ %=2'
grep -q '<title>cal: error vs tiles</title>' "$tmp/rep.svg" || fail "report --plot title"
# the table prints 4 decimals; the plot keeps the exact values
check "report E2 points" -- svgtable "$tmp/rep.svg" 'E₂ %' "$tmp/rep.md" 'E₂ %'
check "report Einf points" -- svgtable "$tmp/rep.svg" 'E∞ %' "$tmp/rep.md" 'E∞ %'
"$bin" report "$tmp/cal.vtz" --against "$tmp/cal.f32" --plot "$tmp/rep2.svg" -q >/dev/null 2>&1
cmp -s "$tmp/rep.svg" "$tmp/rep2.svg" || fail "report --plot svg: bytes differ between runs"
expect 0 'levels, 800 samples' -- report "$tmp/pts.vtz" --against "$tmp/pts.xyz" --plot "$tmp/repp.svg" --report "$tmp/repp.csv"
[ -s "$tmp/repp.csv" ] && [ -s "$tmp/repp.svg" ] || fail "report --plot with --report: files missing"
expect 1 'report: --plot needs FILE.svg or FILE.png' -- report "$tmp/cal.vtz" --against "$tmp/cal.f32" --plot "$e/x.jpg"
expect 2 'report: .*cal.f32/p.svg' -- report "$tmp/cal.vtz" --against "$tmp/cal.f32" --plot "$tmp/cal.f32/p.svg" \
    --report "$e/t.csv"
expect 2 'report: ' -- report "$tmp/trunc.vtz" --against "$tmp/cal.f32" --plot "$e/p.svg" --report "$e/t.csv"
nothing_left "$e"
if "$bin" --version | grep -q ' png'; then
    expect 0 'tiles' -- report "$tmp/cal.vtz" --against "$tmp/cal.f32" --plot "$tmp/rep.png" --quiet
    check "report png" -- info "$tmp/rep.png" 800 500 rgb
    check "report png title text" -- text "$tmp/rep.png" 200 10 600 40
    "$bin" report "$tmp/cal.vtz" --against "$tmp/cal.f32" --plot "$tmp/rep2.png" -q >/dev/null 2>&1
    cmp -s "$tmp/rep.png" "$tmp/rep2.png" || fail "report --plot png: bytes differ between runs"
fi

# ---- plot ------------------------------------------------------------------------------
cat >"$tmp/rd.csv" <<'EOF'
codec,bits_per_sample,rms_pct,note
voroterra,0.05,2.1,"a, quoted"
voroterra,0.1,1.2,
voroterra,0.2,0.6,x
voroterra,0.4,0.3,
jpeg2000,0.05,3.5,
jpeg2000,0.1,1.9,
jpeg2000,0.4,0.5,

# a comment line and a blank line above
zfp,0.1,4,
zfp,0.2,2.5,
zfp,0.4,1,
zfp,0.8,0,
zfp,1.6,nan,
EOF
expect 0 'plot: .*rd.csv -> .*rd.svg: 3 series, 11 points' -- plot "$tmp/rd.csv" --x bits_per_sample --y rms_pct --series codec --logx -o "$tmp/rd.svg" \
    --title 'E₂ vs bits per sample'
check "plot svg" -- svg "$tmp/rd.svg" 'voroterra=4;jpeg2000=3;zfp=4'
check "plot points" -- svgpoints "$tmp/rd.svg" zfp '0.1,4 0.2,2.5 0.4,1 0.8,0'
expect 0 'note: .*1 row\(s\) with a missing value.*|note: .*1 point\(s\).*not drawn' -- \
    plot "$tmp/rd.csv" --x bits_per_sample --y rms_pct --series codec --logx --logy -o "$tmp/rd2.svg"
check "zero on a log axis skipped" -- svg "$tmp/rd2.svg" 'voroterra=4;jpeg2000=3;zfp=3'
# defaults: x and y are the first two numeric columns, one series
expect 0 '1 series, 11 points' -- plot "$tmp/rd.csv" -o "$tmp/rd3.svg"
check "plot defaults" -- svg "$tmp/rd3.svg" 'rms_pct=11'
# several y columns
printf 'tiles,linf_pct,l2_pct\n100,20,3\n1000,6,0.9\n' >"$tmp/err.csv"
expect 0 '2 series, 4 points' -- plot "$tmp/err.csv" --x tiles --y l2_pct,linf_pct --logx --logy -o "$tmp/e.svg"
check "plot two y" -- svg "$tmp/e.svg" 'l2_pct=2;linf_pct=2'
"$bin" plot "$tmp/rd.csv" --x bits_per_sample --y rms_pct --series codec -o "$tmp/rd4.svg" 2>/dev/null
"$bin" plot "$tmp/rd.csv" --x bits_per_sample --y rms_pct --series codec -o "$tmp/rd5.svg" 2>/dev/null
cmp -s "$tmp/rd4.svg" "$tmp/rd5.svg" || fail "plot svg: bytes differ between runs"
if "$bin" --version | grep -q ' png'; then
    expect 0 'rd.png: 3 series' -- plot "$tmp/rd.csv" --x bits_per_sample --y rms_pct --series codec --logx -o "$tmp/rd.png" \
        --title 'E₂ vs bits per sample' --size 640x400
    check "plot png" -- info "$tmp/rd.png" 640 400 rgb
    check "plot png title text" -- text "$tmp/rd.png" 150 10 490 40
    "$bin" plot "$tmp/rd.csv" --x bits_per_sample --y rms_pct --series codec --logx -o "$tmp/rd6.png" \
        --title 'E₂ vs bits per sample' --size 640x400 2>/dev/null
    cmp -s "$tmp/rd.png" "$tmp/rd6.png" || fail "plot png: bytes differ between runs"
fi
# values at the ends of the double range: finite drawings (a division by zero once)
printf 'a,b\n1,1.7e308\n2,-1.7e308\n' >"$tmp/wide.csv"
printf 'a,b\n1,1.7e308\n2,1.7e308\n' >"$tmp/flat_huge.csv"
printf 'a,b\n-1.7e308,4.9e-324\n1.7e308,-4.9e-324\n' >"$tmp/tiny.csv"
for c in wide flat_huge tiny; do
    for lg in "" --logy; do
        if [ "$c$lg" = tiny--logy ]; then continue; fi
        expect 0 "$c.csv -> .*$c.svg: 1 series" -- plot "$tmp/$c.csv" $lg -o "$tmp/$c.svg"
        ! grep -qi 'nan\|inf' "$tmp/$c.svg" || fail "plot $c $lg: non-finite coordinates in the SVG"
    done
done
# errors
printf 'a,b\n1,2\n3\n' >"$tmp/ragged.csv"
printf 'a,b\n1,2\n3,x\n' >"$tmp/text.csv"
printf 'a,b\n' >"$tmp/header.csv"
: >"$tmp/empty.csv"
expect 1 "plot: .*rd.csv has no column 'nope'" -- plot "$tmp/rd.csv" --x nope --y rms_pct -o "$e/x.svg"
expect 1 "plot: .*rd.csv has no column 'nope'" -- plot "$tmp/rd.csv" --x bits_per_sample --y rms_pct,nope -o "$e/x.svg"
expect 1 "plot: .*rd.csv has no column 'kind'" -- plot "$tmp/rd.csv" --series kind -o "$e/x.svg"
expect 1 'plot: .*x.jpg: unknown plot format \(want .svg or .png\)' -- plot "$tmp/rd.csv" -o "$e/x.jpg"
expect 1 'plot: no output' -- plot "$tmp/rd.csv"
expect 1 'plot: --size needs' -- plot "$tmp/rd.csv" -o "$e/x.svg" --size 10x10
expect 2 'plot: .*ragged.csv:3: 1 field, but the header has 2' -- plot "$tmp/ragged.csv" -o "$e/x.svg"
expect 2 "plot: .*text.csv:3: column 'b': 'x' is not a number" -- plot "$tmp/text.csv" --x a --y b -o "$e/x.svg"
expect 2 'plot: .*header.csv: no data rows' -- plot "$tmp/header.csv" -o "$e/x.svg"
expect 2 'plot: .*empty.csv: empty' -- plot "$tmp/empty.csv" -o "$e/x.svg"
expect 2 'plot: .*missing.csv: cannot open' -- plot "$tmp/missing.csv" -o "$e/x.svg"
printf 'x,y\n1,0\n2,-1\n' >"$tmp/nonpos.csv"
expect 2 'plot: .*x.svg: nothing to draw: no point has finite coordinates \(positive on a log axis\)' -- \
    plot "$tmp/nonpos.csv" --logy -o "$e/x.svg"
expect 2 'plot: .*cal.f32/x.svg' -- plot "$tmp/rd.csv" -o "$tmp/cal.f32/x.svg"
nothing_left "$e"

# the queued image checks, in one python3 run
if [ -s "$tmp/checks" ]; then
    $chk batch "$tmp/checks"
    fails=$((fails + $?))
fi

finish render_test
