#!/usr/bin/env bash
# Geographic coordinates through the CLI (docs/IO.md): compress --crs of lon/lat points
# and lon/lat grids, the georeference record in `info`, decode --to lonlat and --at in
# lon/lat, report --against lon/lat originals, GeoConvert agreement, and clear errors
# (exit 1 usage, 2 data) for bad --crs values, far forced zones and impossible
# coordinates.
# Usage: geo_test.sh PATH/TO/voroterra PATH/TO/vt-datagen
set -u
bin="$1"
datagen="$2"
. "$(cd "$(dirname "$0")" && pwd)/harness.sh"

if ! "$bin" --version | grep -q geographiclib; then
    # without GeographicLib, --crs must say which library is missing
    "$datagen" franke --points 50 --box -123.5,45.2,-122.9,45.8 -o "$tmp/p.xyz" >/dev/null 2>&1
    expect 1 'GeographicLib.*libgeographiclib-dev' -- compress "$tmp/p.xyz" --crs lonlat
    echo "geo_test: this build has no GeographicLib: only its error was checked"
    [ "$fails" -eq 0 ] && echo "geo_test: all passed" || echo "geo_test: $fails failure(s)"
    exit $((fails > 0))
fi

# ---- lon/lat points: compress -> info -> decode --------------------------------------
"$datagen" franke --points 1500 --box -123.5,45.2,-122.9,45.8 -o "$tmp/ll.xyz" >/dev/null 2>&1 \
    || fail "vt-datagen points"
expect 0 'lon/lat projected to UTM zone 10n \(WGS84\); positions on a 0.001 m lattice' \
    -- compress "$tmp/ll.xyz" --crs lonlat --tiles 300 -o "$tmp/ll.vtz" --report "$tmp/ll.csv" \
    --sites "$tmp/ll_sites.xyz"
expect 0 '^  crs +utm$' -- info "$tmp/ll.vtz"
for key in 'datum +WGS84' 'zone +10' 'hemisphere +n' 'input +lonlat' 'step_m +0.001'; do
    grep -Eq "^  $key\$" "$tmp/out" || fail "info: no '$key' line in the georeference"
done
expect 0 '"georef":\{"crs":"utm","datum":"WGS84","zone":"10","hemisphere":"n","input":"lonlat"' \
    -- info "$tmp/ll.vtz" --json

# sites back in lon/lat within the lattice step (1 mm) of an input point: one degree of
# latitude is >= 110574 m, one of longitude >= 110574 cos(lat) m
expect 0 'level 2' -- decode "$tmp/ll.vtz" --to lonlat --sites "$tmp/d_sites.xyz" --grid 9x9 \
    -o "$tmp/d_grid.xyz"
# (the same sites: compress lists them in insertion order, decode in stream order)
cmp -s <(sort "$tmp/d_sites.xyz") <(sort "$tmp/ll_sites.xyz") \
    || fail "decode --sites --to lonlat differs from compress --sites"
awk -v step=0.001 'NR == FNR { x[NR] = $1; y[NR] = $2; n = NR; next }
    { best = 1e9
      for (i = 1; i <= n; i++) {
          dy = ($2 - y[i]) * 110574; dx = ($1 - x[i]) * 110574 * cos($2 * 3.14159265358979 / 180)
          d = dx * dx + dy * dy; if (d < best) { best = d; bi = i }
      }
      if (($2 - y[bi]) * 110574 > step || ($2 - y[bi]) * 110574 < -step ||
          ($1 - x[bi]) * 110574 * cos($2 * 3.14159265358979 / 180) > step ||
          ($1 - x[bi]) * 110574 * cos($2 * 3.14159265358979 / 180) < -step) bad++ }
    END { if (bad || FNR != 300) { print bad + 0, FNR; exit 1 } }' "$tmp/ll.xyz" "$tmp/d_sites.xyz" \
    || fail "decoded sites are not within the 1 mm lattice step of input points"
awk '$1 < -123.51 || $1 > -122.89 || $2 < 45.19 || $2 > 45.81 || $3 != $3 + 0 { bad = 1 }
     END { exit bad || NR < 10 }' "$tmp/d_grid.xyz" || fail "decode --grid --to lonlat: nodes not in lon/lat"
# without --to lonlat: the stream's plane, UTM metres
expect 0 'level' -- decode "$tmp/ll.vtz" --grid 9x9 -o "$tmp/p_grid.xyz"
awk '$1 < 400000 || $1 > 600000 || $2 < 5000000 || $2 > 5080000 { bad = 1 } END { exit bad }' \
    "$tmp/p_grid.xyz" || fail "decode --grid: nodes not in UTM metres"
# --at reads lon/lat; with --to lonlat the points come back as given
expect 0 'level' -- decode "$tmp/ll.vtz" --at "$tmp/ll.xyz" --to lonlat -o "$tmp/at.xyz"
paste -d' ' "$tmp/ll.xyz" "$tmp/at.xyz" | awk '$1 != $4 || $2 != $5 || $6 != $6 + 0 { bad = 1 }
    END { exit bad || NR != 1500 }' || fail "decode --at --to lonlat: points not echoed, or no value"
expect 0 'level' -- decode "$tmp/ll.vtz" --at "$tmp/ll.xyz" -o "$tmp/at_plane.xyz"
awk '$1 < 400000 || $1 > 600000 { bad = 1 } END { exit bad }' "$tmp/at_plane.xyz" \
    || fail "decode --at without --to: not plane coordinates"
# report --against the lon/lat original reproduces the compress table
expect 0 'largest difference' -- report "$tmp/ll.vtz" --against "$tmp/ll.xyz" --report "$tmp/ll_r.csv"
cmp -s "$tmp/ll.csv" "$tmp/ll_r.csv" || fail "report --against lon/lat points differs from compress"

# ---- decimal input: the input's digits come back exactly ------------------------------
awk '{ printf "%.6f %.6f %s\n", $1, $2, $3 }' "$tmp/ll.xyz" >"$tmp/l6.xyz"
expect 0 '\(input: 6 decimals\)' -- compress "$tmp/l6.xyz" --crs lonlat --tiles 300 -o "$tmp/l6.vtz" \
    --report "$tmp/l6.csv"
expect 0 'level' -- decode "$tmp/l6.vtz" --to lonlat --sites "$tmp/l6_sites.xyz" --at "$tmp/l6.xyz" \
    -o "$tmp/l6_at.xyz"
awk 'NR == FNR { a[$1 " " $2] = 1; next } !(($1 " " $2) in a) { bad++ } END { exit bad > 0 || FNR != 300 }' \
    "$tmp/l6.xyz" "$tmp/l6_sites.xyz" || fail "6-decimal sites are not input positions, digit for digit"
expect 0 '^  decimals +6$' -- info "$tmp/l6.vtz"
expect 0 'largest difference' -- report "$tmp/l6.vtz" --against "$tmp/l6.xyz" --report "$tmp/l6_r.csv"
cmp -s "$tmp/l6.csv" "$tmp/l6_r.csv" || fail "report --against 6-decimal points differs from compress"

# ---- forced zone: the same projection as the automatic choice, the same bytes ---------
expect 0 'UTM zone 10n' -- compress "$tmp/l6.xyz" --crs utm:10n --tiles 300 -o "$tmp/u10.vtz"
cmp -s "$tmp/l6.vtz" "$tmp/u10.vtz" || fail "--crs utm:10n differs from the automatic zone 10n"
expect 0 'UTM zone 10n' -- compress "$tmp/l6.xyz" --crs utm:10 --tiles 300 -o "$tmp/u10b.vtz" --report "$tmp/x.md"
cmp -s "$tmp/l6.vtz" "$tmp/u10b.vtz" || fail "--crs utm:10 (hemisphere from the data) differs"
# GeoConvert agrees with the stream's plane positions (within the 1 mm lattice)
if command -v GeoConvert >/dev/null; then
    "$bin" decode "$tmp/u10.vtz" --sites "$tmp/u_plane.xyz" --grid 2x2 -o "$tmp/junk.xyz" -q 2>/dev/null
    "$bin" decode "$tmp/u10.vtz" --sites "$tmp/u_ll.xyz" --to lonlat --grid 2x2 -o "$tmp/junk.xyz" -q 2>/dev/null
    awk '{ print $2, $1 }' "$tmp/u_ll.xyz" | GeoConvert -u -z 10n -p 4 >"$tmp/gc.txt" \
        || fail "GeoConvert failed"
    paste -d' ' "$tmp/gc.txt" "$tmp/u_plane.xyz" |
        awk '{ dx = $2 - $4; dy = $3 - $5; if (dx * dx + dy * dy > 1e-6 || $1 != "10n") bad++ }
             END { exit bad > 0 || NR != 300 }' || fail "plane positions disagree with GeoConvert"
else
    echo "geo_test: GeoConvert not installed (geographiclib-tools): agreement check skipped"
fi

# ---- a set across the zone 10/11 boundary: a transverse Mercator centred on it --------
"$datagen" franke --points 800 --box -120.4,45.2,-119.6,45.8 -o "$tmp/tm.xyz" >/dev/null 2>&1
expect 0 'transverse Mercator at lon0 -120 \(the points span UTM zones\)' \
    -- compress "$tmp/tm.xyz" --crs lonlat --tiles 200 -o "$tmp/tm.vtz" --report "$tmp/tm.csv"
expect 0 '^  lon0 +-120$' -- info "$tmp/tm.vtz"
grep -Eq '^  crs +tm$' "$tmp/out" || fail "info: crs tm"
expect 0 'level' -- decode "$tmp/tm.vtz" --to lonlat --sites "$tmp/tm_sites.xyz" --grid 2x2 -o "$tmp/junk.xyz"
awk 'NR == FNR { x[NR] = $1; y[NR] = $2; n = NR; next }
    { ok = 0; for (i = 1; i <= n; i++) if (($1 - x[i]) ^ 2 + ($2 - y[i]) ^ 2 < 1e-16) ok = 1; if (!ok) bad++ }
    END { exit bad > 0 }' "$tmp/tm.xyz" "$tmp/tm_sites.xyz" || fail "tm sites are not within 1e-8 degree of input points"
expect 0 'largest difference' -- report "$tmp/tm.vtz" --against "$tmp/tm.xyz" --report "$tmp/tm_r.csv"
cmp -s "$tmp/tm.csv" "$tmp/tm_r.csv" || fail "tm: report differs from compress"
expect 0 'transverse Mercator at lon0 -119.5' -- compress "$tmp/tm.xyz" --crs tm:-119.5 --tiles 50 -o "$tmp/tm2.vtz"

# ---- errors -----------------------------------------------------------------------
for bad in utm:61 utm:0 utm:10x utm: utm:n foo tm:abc tm:500 ups:q UTM:10; do
    expect 1 "voroterra compress: --crs $bad: " -- compress "$tmp/l6.xyz" --crs "$bad"
done
expect 1 'voroterra compress: --crs needs lonlat' -- compress "$tmp/l6.xyz" --crs ''
expect 1 'voroterra compress: --crs needs lonlat' -- compress "$tmp/l6.xyz" --crs
expect 2 "l6.xyz: --crs utm:14n: point 1 \(lon .*\): latitude .* out of legal range for UTM zone 14" \
    -- compress "$tmp/l6.xyz" --crs utm:14n -o "$tmp/far.vtz"
[ -e "$tmp/far.vtz" ] && fail "a failed compress left its output"
expect 2 'ups:n.*point 1 .*not in the north polar region|point 1.*ups' -- compress "$tmp/l6.xyz" --crs ups:s
{ head -4 "$tmp/l6.xyz"; echo "-123.1 91 5"; tail -3 "$tmp/l6.xyz"; } >"$tmp/lat91.xyz"
expect 2 'lat91.xyz: point 5: latitude 91 is outside \[-90, 90\]' -- compress "$tmp/lat91.xyz" --crs lonlat
{ head -4 "$tmp/l6.xyz"; echo "400 45.3 5"; } >"$tmp/lon400.xyz"
expect 2 'lon400.xyz: point 5: longitude 400 is outside \[-180, 360\]' -- compress "$tmp/lon400.xyz" --crs lonlat
{ echo "-10 0 1"; echo "61 0 2"; echo "20 1 3"; } >"$tmp/wide.xyz"
expect 2 'wide.xyz: .*degrees from the central meridian' -- compress "$tmp/wide.xyz" --crs lonlat
printf -- '-123.1 45.3 1\n-123.2 45.4 2\n-123.3 45.2 3\n-123.1 nan 4\n' >"$tmp/nanll.xyz"
expect 2 'nanll.xyz:4: coordinate is not finite' -- compress "$tmp/nanll.xyz" --crs lonlat
"$datagen" franke --points 200 --box 0,0,100,80 -o "$tmp/plain.xyz" >/dev/null 2>&1
"$bin" compress "$tmp/plain.xyz" --tiles 50 -o "$tmp/plain.vtz" --quiet >/dev/null
expect 0 '^georeference      0 bytes$' -- info "$tmp/plain.vtz"
expect 1 'plain.vtz has no georeference: --to lonlat needs a stream compressed with --crs' \
    -- decode "$tmp/plain.vtz" --grid 4x4 -o "$tmp/x.xyz" --to lonlat
expect 1 '--to needs lonlat' -- decode "$tmp/ll.vtz" --grid 4x4 -o "$tmp/x.xyz" --to utm
expect 1 '--to lonlat converts .xyz outputs' -- decode "$tmp/ll.vtz" --grid 4x4 -o "$tmp/x.f32" --to lonlat
{ echo "-123.2 45.5 0"; echo "-123.2 95 0"; } >"$tmp/at91.xyz"
expect 2 'at91.xyz: point 2: latitude 95 is outside' -- decode "$tmp/ll.vtz" --at "$tmp/at91.xyz" -o "$tmp/x.xyz"
[ -e "$tmp/x.xyz" ] && fail "a failed decode left its output"

# ---- lon/lat grids: ground proportions through sx:sy ---------------------------------
# a synthetic grid at 48-49.1 N in 0..360 longitudes (dx = 2/59 deg, dy = 1.1/49 deg)
"$datagen" caldera --size 60x50 --box 234,48,236,49.1 -o "$tmp/llg.f32" >/dev/null 2>&1 || fail "vt-datagen grid"
expect 0 'lon/lat grid: ground spacing [0-9.]+ m x [0-9.]+ m at lon 235, lat 48.55 \(WGS84\); lattice ratio sx:sy = [0-9]+:[0-9]+' \
    -- compress "$tmp/llg.f32" --crs lonlat --tiles 300 -o "$tmp/llg.vtz" --report "$tmp/llg.csv"
ratio="$(grep -Eo 'sx:sy = [0-9]+:[0-9]+' "$tmp/err" | grep -Eo '[0-9]+:[0-9]+')"
[ "$ratio" != "1:1" ] || fail "a lon/lat grid at 48.5 N got sx:sy = 1:1"
expect 0 '^lattice scale     sx [0-9]+, sy [0-9]+ ' -- info "$tmp/llg.vtz"
for key in 'crs +lonlat' 'dx_m +[0-9.]+' 'dy_m +[0-9.]+' "grid_sx +${ratio%%:*}" "grid_sy +${ratio##*:}" 'ratio_error +[0-9.e-]+'; do
    grep -Eq "^  $key\$" "$tmp/out" || fail "info: no '$key' line in the grid's georeference"
done
# ground spacing: 2/59 deg of longitude at 48.55 N ~ 2502 m, 1.1/49 deg of latitude ~ 2496 m
grep -Eq '^  dx_m +250[0-9]\.' "$tmp/out" && grep -Eq '^  dy_m +249[0-9]\.' "$tmp/out" \
    || fail "grid ground spacing not about 2502 m x 2496 m"
expect 0 'largest difference' -- report "$tmp/llg.vtz" --against "$tmp/llg.f32" --report "$tmp/llg_r.csv"
cmp -s "$tmp/llg.csv" "$tmp/llg_r.csv" || fail "lon/lat grid: report --against differs from compress"
expect 0 'level' -- decode "$tmp/llg.vtz" --sites "$tmp/llg_sites.xyz" -o "$tmp/llg_out.f32" --to lonlat
awk '$1 < 234 || $1 > 236 || $2 < 48 || $2 > 49.1 { bad = 1 } END { exit bad || NR != 300 }' \
    "$tmp/llg_sites.xyz" || fail "lon/lat grid sites are not lon/lat"
expect 1 'a grid takes only --crs lonlat' -- compress "$tmp/llg.f32" --crs utm:10n
# the real one: topobathy (2 arc-minute lon/lat, Vancouver Island)
topo="$(dirname "$0")/../../../shared/data/topobathy/topobathy.f32"
if [ -f "$topo" ]; then
    expect 0 'lattice ratio sx:sy = 651:649' -- compress "$topo" --crs lonlat --tiles 500 -o "$tmp/tb.vtz" \
        --report "$tmp/tb.csv"
    expect 0 'largest difference' -- report "$tmp/tb.vtz" --against "$topo" --report "$tmp/tb_r.csv"
    cmp -s "$tmp/tb.csv" "$tmp/tb_r.csv" || fail "topobathy: report --against differs from compress"
fi

finish geo_test
