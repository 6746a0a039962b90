#!/usr/bin/env bash
# The whole encoder against an independent brute force: tests/reference/paper_variants.c
# runs the paper's loop with plain polygon clipping (no triangulation, no shared code),
# and `voroterra compress` must insert the same sites in the same order, with the same
# values, and report the same E-inf and E2 per level, for both tile rules.  Inputs are
# rough data-gen fields rounded to integers, so that the default value step is 1 and
# the site values are exact: a smooth field's near-equal errors could be ordered
# differently by rounding, which is not what this test is about.
# Usage: paper_loop_test.sh PATH/TO/voroterra PATH/TO/vt-datagen PATH/TO/paper_variants
set -u
bin="$1"
datagen="$2"
brute="$3"
. "$(cd "$(dirname "$0")" && pwd)/harness.sh"
W=72
H=56
N=400
for field in fbm diamond-square ridged; do
    "$datagen" "$field" --size ${W}x${H} --seed 7 -o "$tmp/raw.f32" >/dev/null 2>&1 ||
        { fail "vt-datagen $field"; continue; }
    python3 - "$tmp/raw.f32" "$tmp/$field.f32" <<'PY' || { fail "rounding $field"; continue; }
import struct, sys
raw = open(sys.argv[1], 'rb').read()
v = struct.unpack('<%df' % (len(raw) // 4), raw)
open(sys.argv[2], 'wb').write(struct.pack('<%df' % len(v), *[float(round(x * 1000)) for x in v]))
PY
    for rule in l2 l2sum; do
        what="$field ${W}x${H}, $rule, $N tiles"
        "$bin" compress "$tmp/$field.f32" --size ${W}x${H} --tiles $N --levels 100,200,300,400 \
            --select $rule --sites "$tmp/sites.xyz" --report "$tmp/report.csv" --quiet \
            >/dev/null 2>"$tmp/err" </dev/null || { fail "$what: compress: $(cat "$tmp/err")"; continue; }
        "$brute" "$tmp/$field.f32" $W $H $N noclip $rule --seq >"$tmp/brute.txt" 2>"$tmp/err" ||
            { fail "$what: paper_variants: $(cat "$tmp/err")"; continue; }
        # the encoder's sites are L0 (4 corners) and then the insertions, in order
        tail -n +5 "$tmp/sites.xyz" | awk '{ print $1, $2, $3 + 0 }' >"$tmp/ours.seq"
        awk '$1 == "site" { print $2, $3, $4 + 0 }' "$tmp/brute.txt" >"$tmp/brute.seq"
        if [ "$(wc -l <"$tmp/ours.seq")" -ne $((N - 4)) ]; then
            fail "$what: $(wc -l <"$tmp/ours.seq") insertions, expected $((N - 4))"
        elif ! cmp -s "$tmp/ours.seq" "$tmp/brute.seq"; then
            fail "$what: insertion sequences differ, first at: $(diff "$tmp/ours.seq" "$tmp/brute.seq" | head -3 | tr '\n' ' ')"
        fi
        # per-level errors: the brute force prints "tiles | Einf | E2" to 4 decimals,
        # the report too; allow one unit of the last digit
        awk -F'|' '$1 + 0 > 0 { print $1 + 0, $2 + 0, $3 + 0 }' "$tmp/brute.txt" >"$tmp/brute.err"
        awk -F, 'NR > 1 { print $1 + 0, $2 + 0, $3 + 0 }' "$tmp/report.csv" >"$tmp/ours.err"
        if [ "$(wc -l <"$tmp/ours.err")" -ne 4 ] || [ "$(wc -l <"$tmp/brute.err")" -ne 4 ] ||
            ! paste -d' ' "$tmp/ours.err" "$tmp/brute.err" | awk '
                function d(a, b) { return a > b ? a - b : b - a }
                $1 != $4 || d($2, $5) > 1.5e-4 || d($3, $6) > 1.5e-4 { bad = 1 }
                END { exit bad }'; then
            fail "$what: level errors differ: ours $(tr '\n' ';' <"$tmp/ours.err") brute force $(tr '\n' ';' <"$tmp/brute.err")"
        fi
    done
done
finish paper_loop
