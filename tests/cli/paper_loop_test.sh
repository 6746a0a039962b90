#!/usr/bin/env bash
# The whole encoder against an independent brute force: tests/reference/paper_variants.c
# runs the paper's loop with plain polygon clipping (no triangulation, no shared code),
# and `voroterra compress` must insert the same sites in the same order, with the same
# values, and report the same E-inf and E2 per level, for both tile rules.  Inputs are
# rough data-gen fields rounded to integers, so that the default value step is 1 and
# the site values are exact: a smooth field's near-equal errors could be ordered
# differently by rounding, which is not what this test is about; and, when
# ../shared/data is there, a real DEM (volcano) up to where rounding first decides.
# Usage: paper_loop_test.sh PATH/TO/voroterra PATH/TO/vt-datagen PATH/TO/paper_variants
set -u
bin="$1"
datagen="$2"
brute="$3"
. "$(cd "$(dirname "$0")" && pwd)/harness.sh"
W=72
H=56
N=400
# compare GRID.f32 W H N WHAT: both rules, N tiles, levels 100, 200, ... N (step 100)
compare() {
    local f="$1" w="$2" h="$3" n="$4" name="$5" rule what levels nlev
    levels=$(seq -s, 100 100 "$n")
    nlev=$((n / 100))
    for rule in l2 l2sum; do
        what="$name ${w}x${h}, $rule, $n tiles"
        "$bin" compress "$f" --size ${w}x${h} --tiles "$n" --levels "$levels" \
            --select $rule --sites "$tmp/sites.xyz" --report "$tmp/report.csv" --quiet \
            >/dev/null 2>"$tmp/err" </dev/null || { fail "$what: compress: $(cat "$tmp/err")"; continue; }
        "$brute" "$f" "$w" "$h" "$n" noclip $rule --seq >"$tmp/brute.txt" 2>"$tmp/err" ||
            { fail "$what: paper_variants: $(cat "$tmp/err")"; continue; }
        # the encoder's sites are L0 (4 corners) and then the insertions, in order
        tail -n +5 "$tmp/sites.xyz" | awk '{ print $1, $2, $3 + 0 }' >"$tmp/ours.seq"
        awk '$1 == "site" { print $2, $3, $4 + 0 }' "$tmp/brute.txt" >"$tmp/brute.seq"
        if [ "$(wc -l <"$tmp/ours.seq")" -ne $((n - 4)) ]; then
            fail "$what: $(wc -l <"$tmp/ours.seq") insertions, expected $((n - 4))"
        elif ! cmp -s "$tmp/ours.seq" "$tmp/brute.seq"; then
            fail "$what: insertion sequences differ, first at: $(diff "$tmp/ours.seq" "$tmp/brute.seq" | head -3 | tr '\n' ' ')"
        fi
        # per-level errors: the brute force prints "tiles | Einf | E2" to 4 decimals,
        # the report too; allow one unit of the last digit
        awk -F'|' '$1 + 0 > 0 { print $1 + 0, $2 + 0, $3 + 0 }' "$tmp/brute.txt" >"$tmp/brute.err"
        awk -F, 'NR > 1 { print $1 + 0, $2 + 0, $3 + 0 }' "$tmp/report.csv" >"$tmp/ours.err"
        if [ "$(wc -l <"$tmp/ours.err")" -ne "$nlev" ] || [ "$(wc -l <"$tmp/brute.err")" -ne "$nlev" ] ||
            ! paste -d' ' "$tmp/ours.err" "$tmp/brute.err" | awk '
                function d(a, b) { return a > b ? a - b : b - a }
                $1 != $4 || d($2, $5) > 1.5e-4 || d($3, $6) > 1.5e-4 { bad = 1 }
                END { exit bad }'; then
            fail "$what: level errors differ: ours $(tr '\n' ';' <"$tmp/ours.err") brute force $(tr '\n' ';' <"$tmp/brute.err")"
        fi
    done
}

for field in fbm diamond-square ridged; do
    "$datagen" "$field" --size ${W}x${H} --seed 7 -o "$tmp/raw.f32" >/dev/null 2>&1 ||
        { fail "vt-datagen $field"; continue; }
    python3 - "$tmp/raw.f32" "$tmp/$field.f32" <<'PY' || { fail "rounding $field"; continue; }
import struct, sys
raw = open(sys.argv[1], 'rb').read()
v = struct.unpack('<%df' % (len(raw) // 4), raw)
open(sys.argv[2], 'wb').write(struct.pack('<%df' % len(v), *[float(round(x * 1000)) for x in v]))
PY
    compare "$tmp/$field.f32" $W $H $N "$field"
done
# Real heights: Maunga Whau (R's volcano, integer metres) in grid units.  Both programs
# agree to its 536th (l2sum) and 687th (l2) insertion; there two samples' errors are
# equal in exact arithmetic (4/3) and rounding orders them, differently in each.
volcano="$(dirname "$0")/../../../shared/data/volcano/volcano.f32"
if [ -r "$volcano" ]; then
    compare "$volcano" 61 87 500 volcano
else
    echo "paper_loop: ../shared/data absent: the real-data case (volcano) is skipped"
fi
finish paper_loop
