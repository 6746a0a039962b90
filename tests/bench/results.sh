#!/usr/bin/env bash
# Regenerates the measured tables of docs/RESULTS.md (printed to stdout; errors and
# sizes are deterministic, so a fresh run must reproduce them exactly).
#   bash tests/bench/results.sh [DATA_DIR=../shared/data] > /tmp/results.md
# Needs build/bin/voroterra; uses the kit's cgal_dt2 (../shared/bench) for the
# independent Sibson check when /tmp/vt-peers/env.sh exists.
set -euo pipefail
cd "$(dirname "$0")/../.."
data="${1:-../shared/data}"
bin=build/bin/voroterra
crater="$data/crater/crater.f32"
if [ ! -f "$crater" ]; then
    echo "results: $crater not found (the real data sets live in ../shared/data); nothing to do" >&2
    exit 0
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

for rule in l2 l2sum linf; do
    "$bin" compress "$crater" --tiles 1000 --levels 100,200,300,400,500,1000 --select "$rule" \
        --report "$tmp/$rule.csv" --sites "$tmp/$rule.xyz" --quiet >/dev/null
done

echo "### Crater Lake (\`crater\`, 336 x 459 = 154,224 samples), Table 1 of the paper"
echo
echo "| tiles | paper E∞ % | paper E₂ % | l2 E∞ % | l2 E₂ % | l2sum E∞ % | l2sum E₂ % | linf E∞ % | linf E₂ % |"
echo "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
paper() {
    case "$1" in
        200) echo "17.1 | 1.96" ;; 300) echo "16.3 | 1.55" ;; 400) echo "13.9 | 1.33" ;;
        500) echo "11.9 | 1.21" ;; 1000) echo "10.38 | 0.80" ;; *) echo "— | —" ;;
    esac
}
for t in 100 200 300 400 500 1000; do
    row="| $t | $(paper "$t")"
    for rule in l2 l2sum linf; do
        v=$(awk -F, -v t="$t" 'NR > 1 && $1 == t { printf "%.3f | %.3f", $2, $3 }' "$tmp/$rule.csv")
        row="$row | $v"
    done
    echo "$row |"
done
echo
if [ -f /tmp/vt-peers/env.sh ]; then
    # shellcheck disable=SC1091
    . /tmp/vt-peers/env.sh
    echo "Independent check (CGAL \`natural_neighbor_coordinates_2\` on the 1000-tile site sets,"
    echo "\`cgal_dt2 eval-grid SITES crater.f32 336 459 --conv auto\`):"
    echo
    echo "| rule | CGAL E∞ % | CGAL E₂ % |"
    echo "|---|---:|---:|"
    for rule in l2 l2sum linf; do
        cgal_dt2 eval-grid "$tmp/$rule.xyz" "$crater" 336 459 --conv auto 2>/dev/null |
            sed -n 's/.*"rms_pct":\([0-9.e+-]*\),"max_pct":\([0-9.e+-]*\).*/\2 \1/p' |
            awk -v r="$rule" '{ printf "| %s | %.3f | %.3f |\n", r, $1, $2 }'
    done
    echo
fi

# ---- the stream: sizes at the Table-1 levels, and the paper's Haar comparison -------
raw=$((336 * 459 * 2)) # the 16-bit raw DEM
"$bin" compress "$crater" --tiles 1000 --levels 100,200,300,400,500,1000 -o "$tmp/t1.vtz" \
    --report "$tmp/t1.csv" --quiet >/dev/null
echo "### The stream at the Table-1 levels (\`--select l2\`, value step 1 m: lossless heights)"
echo
echo "\`voroterra compress crater.f32 --tiles 1000 --levels 100,200,300,400,500,1000 -o crater.vtz\`;"
echo "bytes = the stream prefix that decodes the level (header included); ratio against the"
echo "16-bit raw DEM ($raw bytes)."
echo
echo "| tiles | E∞ % | E₂ % | bytes | bits/site | ratio |"
echo "|---:|---:|---:|---:|---:|---:|"
awk -F, 'NR > 1 { printf "| %d | %.3f | %.3f | %d | %.1f | 1:%.0f |\n", $1, $2, $3, $4, 8 * $4 / $1, $6 }' "$tmp/t1.csv"
echo
# smallest one-level stream with E2 <= target, and E2 of the largest one-level stream
# that fits in raw/ratio bytes (bisection on the tile count)
fit_bytes() { # limit -> "tiles e2 bytes"
    local lo=10 hi=60000 mid best="" out
    while [ $lo -le $hi ]; do
        mid=$(((lo + hi) / 2))
        "$bin" compress "$crater" --tiles $mid --levels $mid -o "$tmp/f.vtz" --report "$tmp/f.csv" --quiet >/dev/null
        out=$(awk -F, 'NR == 2 { print $1, $3, $4 }' "$tmp/f.csv")
        if [ "$(echo "$out" | awk '{ print $3 }')" -le "$1" ]; then best=$out; lo=$((mid + 1)); else hi=$((mid - 1)); fi
    done
    echo "$best"
}
echo "### Against the paper's Haar wavelet (E₂ 4.01 % at 1:100, 0.89 % at 1:10 of 16-bit)"
echo
echo "| Haar (paper) | ours at equal E₂: \`--rms\` → tiles, bytes, ratio | ours at equal size: tiles, E₂ % |"
echo "|---|---|---|"
for pair in "4.01 100" "0.89 10"; do
    set -- $pair
    "$bin" compress "$crater" --rms "$1" -o "$tmp/h.vtz" --report "$tmp/h.csv" --quiet >/dev/null
    eq=$(awk -F, -v r="$raw" 'NR > 1 { t = $1; b = $4 } END { printf "%d tiles, %d bytes, 1:%.0f", t, b, r / b }' "$tmp/h.csv")
    lim=$((raw / $2))
    fb=$(fit_bytes $lim)
    echo "| E₂ $1 % at 1:$2 ($lim bytes) | $eq | $(echo "$fb" | awk '{ printf "%d tiles, E₂ %.3f %% (%d bytes)", $1, $2, $3 }') |"
done
echo
