#!/usr/bin/env bash
# voroterra export and the VTK writers (voroterra/vtk.h), read back with VTK's own
# readers through Debian's python3-vtk9 (tests/cli/vtk_check.py): a grid with no-data
# and a scattered set with duplicates are compressed, every level kind is exported and
# compared with decode's outputs, the originals and brute-force references; then the
# error paths (exit codes, one-line messages, no file left behind).
# Usage: vtk_test.sh PATH/TO/voroterra PATH/TO/vt-datagen PATH/TO/test_io_vtk
# Exits 77 (ctest SKIP_RETURN_CODE) when the build has no VTK - after checking that
# export says so - or python3-vtk9 is missing.
set -u
bin="$1"
datagen="$2"
shimtest="$3"
py="${VT_PYTHON:-/usr/bin/python3}"
check="$(cd "$(dirname "$0")" && pwd)/vtk_check.py"
export VTK_SMP_BACKEND_IN_USE=Sequential
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0

fail() {
    echo "FAIL: $*"
    fails=$((fails + 1))
}

# expect CODE PATTERN(stderr+stdout, grep -E) -- ARGS...
expect() {
    local code="$1" pat="$2"
    shift 3
    "$bin" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null
    local rc=$?
    if [ "$rc" -ne "$code" ]; then
        fail "voroterra $*: exit $rc, expected $code"
        cat "$tmp/err"
        return
    fi
    if ! cat "$tmp/out" "$tmp/err" | grep -Eq -- "$pat"; then
        fail "voroterra $*: output does not match /$pat/"
        cat "$tmp/out" "$tmp/err"
        return
    fi
    # a failure is one line "voroterra export: ..." (usage errors may add the usage text)
    if [ "$code" -ne 0 ] && ! head -1 "$tmp/err" | grep -q '^voroterra export: '; then
        fail "voroterra $*: the first line on stderr is not the error"
        cat "$tmp/err"
    fi
    if [ "$code" -eq 2 ] && [ "$(grep -vc '^voroterra export: warning: ' "$tmp/err")" -ne 1 ]; then
        fail "voroterra $*: want one error line on stderr"
        cat "$tmp/err"
    fi
}

vcheck() {
    "$py" "$check" "$@" || fail "vtk_check.py $*"
}

if ! "$bin" --version | grep -Eq 'optional formats:.*\bvtk\b'; then
    "$datagen" plane --size 8x8 -o "$tmp/p.f32" >/dev/null 2>&1
    "$bin" compress "$tmp/p.f32" --tiles 10 -o "$tmp/p.vtz" --quiet >/dev/null 2>&1
    expect 2 'libvtk9-dev' -- export "$tmp/p.vtz" --tin "$tmp/p.vtp"
    [ -e "$tmp/p.vtp" ] && fail "export without VTK wrote a file"
    "$shimtest" || fail "test_io_vtk (without VTK)"
    [ "$fails" -eq 0 ] || exit 1
    echo "vtk_test: SKIP: this build has no VTK (export fails as it should)"
    exit 77
fi
if ! "$py" -c 'import vtk' 2>/dev/null; then
    echo "vtk_test: SKIP: $py cannot import vtk (apt-get install python3-vtk9)"
    exit 77
fi

# ---- the shim's own files: tetrahedra, mixed polydata, image with every array kind ----
mkdir "$tmp/shim"
"$shimtest" "$tmp/shim" >/dev/null || fail "test_io_vtk $tmp/shim"
vcheck shim "$tmp/shim"

# ---- a grid with no-data, dx != dy --------------------------------------------------
"$datagen" caldera --size 40x30 --holes 0.08 --box 0,0,117,58 -o "$tmp/g.f32" >/dev/null 2>&1 ||
    fail "vt-datagen grid"
"$bin" compress "$tmp/g.f32" --levels 10,30,80 --tiles 80 -o "$tmp/g.vtz" --quiet >/dev/null ||
    fail "compress grid"
"$bin" info "$tmp/g.vtz" >"$tmp/info" 2>&1
for row in '| 0 | 10 |' '| 1 | 30 |' '| 2 | 80 |'; do
    grep -qF "$row" "$tmp/info" || fail "grid stream: no level row '$row'"
done
"$bin" decode "$tmp/g.vtz" --level 0 -o "$tmp/d0.xyz" --sites "$tmp/s0.xyz" --quiet
"$bin" decode "$tmp/g.vtz" --level 1 -o "$tmp/d1.xyz" --sites "$tmp/s1.xyz" --quiet
"$bin" decode "$tmp/g.vtz" --level 1 -o "$tmp/d1.f32" --quiet
"$bin" decode "$tmp/g.vtz" -o "$tmp/d2.f32" --sites "$tmp/s2.xyz" --quiet
"$bin" decode "$tmp/g.vtz" -o "$tmp/d2.xyz" --quiet

expect 0 'usage: voroterra export' -- export --help
expect 0 'level 2 of 0\.\.2, 80 tiles; TIN 80 points' -- export "$tmp/g.vtz" --tin "$tmp/tin.vtp" \
    --tiles "$tmp/tiles.vtp" --grid "$tmp/grid.vti" --against "$tmp/g.f32"
vcheck tin "$tmp/tin.vtp" "$tmp/s2.xyz" 10,30,80 2
vcheck tiles "$tmp/tiles.vtp" "$tmp/s2.xyz" grid "$tmp/g.f32" "$tmp/d2.xyz" 2
vcheck grid "$tmp/grid.vti" "$tmp/d2.f32" "$tmp/g.f32" "$tmp/d2.xyz"
expect 0 'residuals \(e2, einf\) need --against' -- export "$tmp/g.vtz" --level 1 \
    --tiles "$tmp/tiles1.vtp" --grid "$tmp/grid1.vti"
vcheck tiles "$tmp/tiles1.vtp" "$tmp/s1.xyz" grid "$tmp/g.f32" - 1
vcheck grid "$tmp/grid1.vti" "$tmp/d1.f32"
"$bin" export "$tmp/g.vtz" --level 0 --tin "$tmp/tin0.vtp" --quiet 2>"$tmp/err" ||
    fail "export --level 0"
[ -s "$tmp/err" ] && fail "export --quiet printed: $(cat "$tmp/err")"
vcheck tin "$tmp/tin0.vtp" "$tmp/s0.xyz" 10,30,80 0
# the same export twice gives the same bytes
"$bin" export "$tmp/g.vtz" --tin "$tmp/tin_b.vtp" --quiet
cmp -s "$tmp/tin.vtp" "$tmp/tin_b.vtp" || fail "two exports of the same TIN differ"
# a stream from stdin
"$bin" export - --tin "$tmp/tin_c.vtp" --quiet <"$tmp/g.vtz" || fail "export from stdin"
cmp -s "$tmp/tin.vtp" "$tmp/tin_c.vtp" || fail "export from stdin differs"

# ---- a lon/lat grid: an anisotropic lattice (column c, row r at (c*sx, r*sy), sx != sy) --
if "$bin" --version | grep -Eq 'optional formats:.*\bgeographiclib\b'; then
    "$datagen" caldera --size 60x50 --box 234,48,236,49.1 -o "$tmp/ll.f32" >/dev/null 2>&1
    "$bin" compress "$tmp/ll.f32" --crs lonlat --levels 40,150 --tiles 150 -o "$tmp/ll.vtz" \
        --quiet >/dev/null || fail "compress lon/lat grid"
    "$bin" info "$tmp/ll.vtz" | grep -Eq '^lattice scale +sx [0-9]+, sy [0-9]+' ||
        fail "lon/lat grid: no lattice scale in info"
    "$bin" info "$tmp/ll.vtz" | grep -Eq '^lattice scale +sx ([0-9]+), sy \1 ' &&
        fail "lon/lat grid: sx = sy, the anisotropic case is not exercised"
    "$bin" decode "$tmp/ll.vtz" -o "$tmp/lld.f32" --sites "$tmp/lls.xyz" --quiet
    "$bin" decode "$tmp/ll.vtz" -o "$tmp/lld.xyz" --quiet
    expect 0 'TIN 150 points' -- export "$tmp/ll.vtz" --tin "$tmp/lltin.vtp" \
        --tiles "$tmp/lltiles.vtp" --grid "$tmp/llgrid.vti" --against "$tmp/ll.f32"
    vcheck tin "$tmp/lltin.vtp" "$tmp/lls.xyz" 40,150 1
    vcheck tiles "$tmp/lltiles.vtp" "$tmp/lls.xyz" grid "$tmp/ll.f32" "$tmp/lld.xyz" 1
    vcheck grid "$tmp/llgrid.vti" "$tmp/lld.f32" "$tmp/ll.f32" "$tmp/lld.xyz"
fi

# ---- scattered points with duplicates -------------------------------------------------
"$datagen" franke --points 600 --box 0,0,100,80 --duplicates 0.05 -o "$tmp/p.xyz" \
    >/dev/null 2>&1 || fail "vt-datagen points"
"$datagen" franke --points 60 --box -10,-10,110,90 --seed 5 -o "$tmp/at.xyz" >/dev/null 2>&1
"$bin" compress "$tmp/p.xyz" --levels 40,100 --tiles 200 -o "$tmp/p.vtz" --quiet >/dev/null ||
    fail "compress points"
"$bin" decode "$tmp/p.vtz" --grid 2x2 -o "$tmp/x.xyz" --sites "$tmp/sp.xyz" --quiet 2>/dev/null
"$bin" decode "$tmp/p.vtz" --at "$tmp/at.xyz" -o "$tmp/ra.xyz" --quiet 2>/dev/null
"$bin" decode "$tmp/p.vtz" --grid 50x40 -o "$tmp/pr.f32" --quiet 2>/dev/null
"$bin" decode "$tmp/p.vtz" --level 1 --sites "$tmp/sp1.xyz" --grid 2x2 -o "$tmp/x.xyz" --quiet \
    2>/dev/null

expect 0 'skipped [0-9]+ point\(s\) that share a lattice position' -- export "$tmp/p.vtz" \
    --tin "$tmp/ptin.vtp" --tiles "$tmp/ptiles.vtp" --points "$tmp/ppts.vtp" \
    --grid "$tmp/pgrid.vti" --raster 50x40 --against "$tmp/p.xyz"
grep -q 'no error array' "$tmp/err" || fail "export --raster --against: no note on the error array"
vcheck tin "$tmp/ptin.vtp" "$tmp/sp.xyz" 40,100,200 2
# the original where the encoder measured it (on the stream's lattice, repeats dropped)
vcheck snap "$tmp/p.xyz" "$tmp/ptiles.vtp" "$tmp/psnap.xyz"
"$bin" decode "$tmp/p.vtz" --at "$tmp/psnap.xyz" -o "$tmp/rp.xyz" --quiet
vcheck tiles "$tmp/ptiles.vtp" "$tmp/sp.xyz" points "$tmp/psnap.xyz" "$tmp/rp.xyz" 2
vcheck points "$tmp/ppts.vtp" "$tmp/rp.xyz" against "$tmp/psnap.xyz"
vcheck grid "$tmp/pgrid.vti" "$tmp/pr.f32"
expect 0 'points lie outside the sites. hull, left out' -- export "$tmp/p.vtz" \
    --points "$tmp/pat.vtp" --at "$tmp/at.xyz"
vcheck points "$tmp/pat.vtp" "$tmp/ra.xyz" at "$tmp/at.xyz"
expect 0 'residuals \(e2, einf\) and sample counts need --against' -- export "$tmp/p.vtz" \
    --level 1 --tiles "$tmp/ptiles1.vtp"
vcheck tiles "$tmp/ptiles1.vtp" "$tmp/sp1.xyz" points "$tmp/p.xyz" - 1

# ---- errors: exit codes, one-line messages, nothing written ---------------------------
expect 1 'no input stream' -- export
expect 1 'no output: give --tin' -- export "$tmp/g.vtz"
expect 1 '--level 3 is out of range: .* has 3 levels, 0\.\.2' -- export "$tmp/g.vtz" --level 3 \
    --tin "$tmp/e1.vtp"
expect 1 '--level needs a level index' -- export "$tmp/g.vtz" --level -1 --tin "$tmp/e1.vtp"
expect 1 '--tin needs a FILE\.vtp' -- export "$tmp/g.vtz" --tin "$tmp/e1.vtk"
expect 1 '--grid needs a FILE\.vti' -- export "$tmp/g.vtz" --grid "$tmp/e1.vtp"
expect 1 '--points is for scattered streams' -- export "$tmp/g.vtz" --points "$tmp/e1.vtp" \
    --at "$tmp/at.xyz"
expect 1 'holds no raster: give --raster' -- export "$tmp/p.vtz" --grid "$tmp/e1.vti"
expect 1 '--points needs the positions' -- export "$tmp/p.vtz" --points "$tmp/e1.vtp"
expect 1 'grid stream: --against needs the grid' -- export "$tmp/g.vtz" --tiles "$tmp/e1.vtp" \
    --against "$tmp/p.xyz"
expect 1 'two outputs name the same file' -- export "$tmp/g.vtz" --tin "$tmp/e1.vtp" \
    --tiles "$tmp/e1.vtp"
expect 1 '--at gives the positions of --points' -- export "$tmp/p.vtz" --tin "$tmp/e1.vtp" \
    --at "$tmp/at.xyz"
expect 1 "unknown option '--bogus'" -- export "$tmp/g.vtz" --bogus
expect 1 '--channel describes --against ORIGINAL' -- export "$tmp/g.vtz" --tin "$tmp/e1.vtp" \
    --channel Z
"$datagen" caldera --size 20x20 -o "$tmp/small.f32" >/dev/null 2>&1
expect 2 'small\.f32: 20x20 samples, but .* is a 40x30 grid' -- export "$tmp/g.vtz" \
    --tiles "$tmp/e1.vtp" --against "$tmp/small.f32"
expect 2 'missing\.vtz: cannot open' -- export "$tmp/missing.vtz" --tin "$tmp/e1.vtp"
ls "$tmp"/e1.* >/dev/null 2>&1 && fail "a failed export left $(ls "$tmp"/e1.*)"
# an unwritable output: exit 2 naming it; no output at all, an existing file untouched
expect 2 "$tmp/nodir/t\.vtp: cannot create" -- export "$tmp/g.vtz" --tin "$tmp/nodir/t.vtp"
echo old >"$tmp/keep.vtp"
expect 2 "$tmp/nodir/g\.vti: cannot create" -- export "$tmp/g.vtz" --tin "$tmp/keep.vtp" \
    --tiles "$tmp/new.vtp" --grid "$tmp/nodir/g.vti"
[ "$(cat "$tmp/keep.vtp")" = old ] || fail "a failed export replaced an existing file"
[ -e "$tmp/new.vtp" ] && fail "a failed export left one of its outputs"
leftovers=$(find "$tmp" -name '*.part.*' -o -name '*.tmp.*')
[ -z "$leftovers" ] || fail "temporaries left behind: $leftovers"
# a truncated stream: the last complete level with a warning, a missing level is an error
size=$(wc -c <"$tmp/g.vtz")
head -c $((size - 20)) "$tmp/g.vtz" >"$tmp/trunc.vtz"
expect 0 'warning: .*trunc\.vtz: using level 1 \(30 tiles\)' -- export "$tmp/trunc.vtz" \
    --tin "$tmp/tr.vtp"
vcheck tin "$tmp/tr.vtp" "$tmp/s1.xyz" 10,30,80 1
expect 2 'level 2 is not available' -- export "$tmp/trunc.vtz" --level 2 --tin "$tmp/e2.vtp"
[ -e "$tmp/e2.vtp" ] && fail "export of a missing level wrote a file"

if [ "$fails" -ne 0 ]; then
    echo "vtk_test: $fails failure(s)"
    exit 1
fi
echo "vtk_test: ok"
