#!/usr/bin/env bash
# results.sh: the measured figures of docs/RESULTS.md, regenerated or checked.
#
#   bash tests/bench/results.sh [DATA_DIR]               rewrite every marked region of
#        docs/RESULTS.md and docs/results/rate_distortion.csv (a long run: about an hour)
#   bash tests/bench/results.sh --only REGION... [DATA_DIR]   rewrite only these regions
#   bash tests/bench/results.sh --check [--no-timings] [DATA_DIR]   recompute the reduced
#        set (the synthetic caldera, and crater when DATA_DIR has it) and compare it with
#        docs/RESULTS.md: errors and sizes must agree digit for digit, timings within a
#        factor VT_CHECK_TIME_FACTOR (default 6; --no-timings skips them); exit 1 if not.
#        Not recomputed there: the peers' rows, our 1:10, 1:30 and lossless rows (a minute
#        of encoding) and the data sets outside the reduced set: taken as documented.
#   bash tests/bench/results.sh --update [DATA_DIR]      recompute the reduced set (our
#        sizes searched again, our lossless rows included) and write it into
#        docs/RESULTS.md, every other row as documented: the quick fix after a change of
#        the coder, until the next full run refreshes the peers' columns.
#
# DATA_DIR defaults to ../shared/data.  A region is the text between
# "<!-- results:begin NAME -->" and "<!-- results:end NAME -->"; everything outside the
# regions is prose and left alone.  Environment: VT_BIN (directory of voroterra,
# vt-datagen and vt-haar; default build/bin), VT_PEERS (the peer kit's work dir, default
# /tmp/vt-peers: bash ../shared/bench/build.sh makes it), VT_BENCH_KIT (default
# ../shared/bench), VT_REPS (timing repetitions, default 3; the check uses 1),
# VT_RESULTS_DOC, VT_RESULTS_CSV.  Errors and sizes are deterministic; timings are wall
# times of whole CLI runs (process start and file I/O included) unless a table says
# otherwise.  Peer codecs that are missing leave their documented rows as they are.
set -euo pipefail
{ # (the whole script is one compound command: bash reads it completely before running
#   it, so editing the file during a long run cannot change the run)
cd "$(dirname "$0")/../.."

usage() {
    sed -n '2,/^set -euo/p' "$0" | grep '^#' | sed 's/^# \{0,1\}//' >&2
    exit 2
}
mode=write
timings=1
only=()
while [ $# -gt 0 ]; do
    case $1 in
    --check) mode=check; shift ;;
    --update) mode=update; shift ;;
    --compare) # --compare DOCUMENTED FRESH: only the comparison of two region texts (tests)
        [ $# -eq 3 ] || usage
        mode=compare cmp_a=$2 cmp_b=$3
        shift 3 ;;
    --no-timings) timings=0; shift ;;
    --only)
        shift
        while [ $# -gt 0 ] && [ "${1#-}" = "$1" ] && [ ! -d "$1" ]; do only+=("$1"); shift; done ;;
    -h | --help) usage ;;
    -*) usage ;;
    *) break ;;
    esac
done
[ $# -le 1 ] || usage
data="${1:-../shared/data}"
bindir="${VT_BIN:-build/bin}"
vt="$bindir/voroterra"
dg="$bindir/vt-datagen"
haar="$bindir/vt-haar"
peers="${VT_PEERS:-/tmp/vt-peers}"
kit="${VT_BENCH_KIT:-../shared/bench}"
doc="${VT_RESULTS_DOC:-docs/RESULTS.md}"
csv="${VT_RESULTS_CSV:-docs/results/rate_distortion.csv}"
tfactor="${VT_CHECK_TIME_FACTOR:-6}"
reps="${VT_REPS:-3}"
[ "$mode" = check ] && reps=1
reduced=0 # 1: only the reduced set is computed, every other row is copied from the doc
[ "$mode" = write ] || reduced=1
if [ "$mode" != compare ]; then
    for b in "$vt" "$dg"; do
        [ -x "$b" ] || { echo "results: $b not found (build first, or set VT_BIN)" >&2; exit 2; }
    done
    [ -f "$doc" ] || { echo "results: $doc not found" >&2; exit 2; }
fi
have_haar=0
[ -x "$haar" ] && have_haar=1
have_peers=0
if [ "$mode" = write ] && [ -x "$peers/bin/gridtool" ] && [ -x "$peers/bin/lerc_codec" ] &&
    command -v opj_compress >/dev/null && command -v zfp >/dev/null && command -v zstd >/dev/null &&
    command -v node >/dev/null && [ -f "$kit/greedy_tin.mjs" ]; then
    have_peers=1
    export VT_PEERS="$peers"
fi
tmp="$(mktemp -d "${TMPDIR:-/tmp}/vt-results.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/cache" "$tmp/region"
# VT_RESULTS_CACHE=DIR keeps the tile counts found by the searches (deterministic for a
# given binary) between runs, e.g. to re-measure only the timings; never for --check.
if [ -n "${VT_RESULTS_CACHE:-}" ] && [ "$mode" = write ]; then
    mkdir -p "$VT_RESULTS_CACHE"
    cp "$VT_RESULTS_CACHE"/fit.* "$tmp/cache/" 2>/dev/null || true
fi
: >"$tmp/rd.csv"

RATIOS="10 30 100" # the codec tables: our one-level streams at these sizes, peers matched
GRIDS="${VT_RESULTS_SETS:-caldera crater westus ntc ashby ozark sthelens}" # (a subset: development runs)
CHECKED="caldera crater" # the reduced set of --check
CHECK_RATIOS="100"       # ... and its one-level sizes (1:10 and 1:30 take 20 s of encoding)

# ---- small helpers -------------------------------------------------------------------
now() { date +%s.%N; }
# wall CMD...: run CMD (output discarded), print its wall time in seconds
wall() {
    local a b
    a=$(now)
    "$@" >/dev/null 2>&1 || { echo "results: failed: $*" >&2; return 1; }
    b=$(now)
    awk -v a="$a" -v b="$b" 'BEGIN { printf "%.6f\n", b - a }'
}
median() { sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else printf "%.6f\n", (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
jget() { sed -E "s/.*\"$1\":\"?([^,\"}]*).*/\1/" <<<"$2"; } # jget KEY JSON_LINE
jnum() { sed -n "s/^ *\"$2\": *\([-0-9.eE+]*\).*/\1/p" "$1" | head -1; } # jnum FILE.json KEY
fmt_s() { awk -v s="$1" 'BEGIN { if (s == "") print "—"; else if (s < 0.01) printf "%.4f\n", s; else printf "%.3f\n", s }'; }
ratio_of() { awk -v n="$1" -v b="$2" 'BEGIN { r = 2 * n / b; if (r >= 100) printf "1:%.0f\n", r; else printf "1:%.1f\n", r }'; }
bps_of() { awk -v n="$1" -v b="$2" 'BEGIN { printf "%.3f\n", 8 * b / n }'; }
rd() { # rd CODEC DATASET BYTES RMS MAX ENC DEC SETTING: one rate-distortion point
    awk -v c="$1" -v d="$2" -v b="$3" -v r="$4" -v m="$5" -v e="$6" -v t="$7" -v s="$8" -v n="$DS_N" \
        'BEGIN { printf "%s,%s,%.6f,%.6f,%.6f,%d,%s,%s,%s\n", c, d, 8 * b / n, r, m, b, e, t, s }' >>"$tmp/rd.csv"
}
# doc_region NAME: the documented text of a region
doc_region() {
    awk -v n="$1" '$0 == "<!-- results:end " n " -->" { p = 0 } p { print } $0 == "<!-- results:begin " n " -->" { p = 1 }' "$doc"
}
# doc_row NAME PREFIX: the documented table row of region NAME that starts with PREFIX
doc_row() { doc_region "$1" | awk -v p="$2" 'index($0, p) == 1 { print; exit }'; }
doc_rows() { doc_region "$1" | awk -v p="$2" 'index($0, p) == 1'; } # every such row
# skip_ratio R: in --check, the rows at 1:R are taken as documented
skip_ratio() { [ "$mode" = check ] && ! grep -qw "$1" <<<"$CHECK_RATIOS"; }

# ---- data sets ------------------------------------------------------------------------
# ds NAME: DS_FILE DS_KIND (grid|points) DS_W DS_H DS_N (valid samples) DS_AMP DS_TITLE;
# returns 1 when the data set is not available.
ds() {
    DS_NAME=$1
    case $1 in
    caldera)
        DS_FILE="$tmp/caldera/caldera.f32"
        if [ ! -f "$DS_FILE" ]; then
            mkdir -p "$tmp/caldera"
            "$dg" default -o "$DS_FILE" >/dev/null
        fi
        DS_TITLE="synthetic caldera (\`vt-datagen default\`: the embedded default input)" ;;
    autzen_ground) DS_FILE="$data/$1/$1.xyz"; DS_TITLE="Autzen Stadium lidar, ground returns (scattered)" ;;
    crater) DS_FILE="$data/$1/$1.f32"; DS_TITLE="Crater Lake (Garland's cut)" ;;
    westus) DS_FILE="$data/$1/$1.f32"; DS_TITLE="western USA mountains (Scape sample)" ;;
    ntc) DS_FILE="$data/$1/$1.f32"; DS_TITLE="National Training Center desert ranges (Scape sample)" ;;
    ashby) DS_FILE="$data/$1/$1.f32"; DS_TITLE="Ashby Gap (Scape sample)" ;;
    ozark) DS_FILE="$data/$1/$1.f32"; DS_TITLE="Ozark low relief, 110 distinct heights (Scape sample)" ;;
    sthelens) DS_FILE="$data/$1/$1.f32"; DS_TITLE="Mount St. Helens 1980, with NaN holes" ;;
    *) return 1 ;;
    esac
    [ -f "$DS_FILE" ] || return 1
    local js="${DS_FILE%.*}.json"
    if [ "${DS_FILE##*.}" = xyz ]; then
        DS_KIND=points DS_W=0 DS_H=0
        DS_N=$(jnum "$js" count)
    else
        DS_KIND=grid
        DS_W=$(jnum "$js" width) DS_H=$(jnum "$js" height)
        DS_N=$((DS_W * DS_H - $(jnum "$js" nodata_count)))
    fi
    DS_AMP=$(awk -v a="$(jnum "$js" min)" -v b="$(jnum "$js" max)" 'BEGIN { print b - a }')
}
ds_size() { # "336 x 459 = 154,224 samples" or "26,107 points"
    local n=$DS_N
    if [ "$DS_KIND" = grid ]; then
        local nan=$((DS_W * DS_H - DS_N))
        if [ $nan -gt 0 ]; then echo "$DS_W x $DS_H, $n valid samples, $nan NaN"; else echo "$DS_W x $DS_H = $n samples"; fi
    else
        echo "$n points"
    fi
}
levels_of() { # the reported levels: Table 1's, then more while at most an eighth of the samples
    local out="100,200,300,400,500,1000" t
    for t in 2000 5000 10000 20000 50000 100000 200000; do
        [ $((t * 8)) -le "$DS_N" ] && out="$out,$t"
    done
    echo "$out"
}

# ---- our side ---------------------------------------------------------------------------
# ours T: one-level stream of T tiles -> "tiles bytes E2 Einf" (errors of the decoded output)
ours() {
    local c="$tmp/cache/ours.$DS_NAME.$1"
    if [ ! -f "$c" ]; then
        "$vt" compress "$DS_FILE" --tiles "$1" --levels "$1" -o "$tmp/o.vtz" --report "$tmp/o.csv" --quiet >/dev/null
        awk -F, 'NR == 2 { printf "%d %d %.6f %.6f\n", $1, $4, $3, $2 }' "$tmp/o.csv" >"$c"
    fi
    cat "$c"
}
# ours_times T -> "enc_s dec_s": medians of $reps runs of compress (with its table) and of
# decode to the samples (the grid, or the input points); T = default: no stop option.  The
# first run also leaves the figures of `ours T`.
ours_times() {
    local c="$tmp/cache/ourt.$DS_NAME.$1" i e=() d=() at=() stop=(--tiles "$1" --levels "$1")
    if [ ! -f "$c" ]; then
        [ "$DS_KIND" = points ] && at=(--at "$DS_FILE")
        [ "$1" = default ] && stop=()
        for ((i = 0; i < reps; i++)); do
            e+=("$(wall "$vt" compress "$DS_FILE" "${stop[@]}" -o "$tmp/t.vtz" --report "$tmp/t.csv" --quiet)")
            d+=("$(wall "$vt" decode "$tmp/t.vtz" "${at[@]}" -o "$tmp/t.${DS_FILE##*.}" --quiet)")
            [ -f "$tmp/cache/ours.$DS_NAME.$1" ] ||
                awk -F, 'NR > 1 { l = sprintf("%d %d %.6f %.6f", $1, $4, $3, $2) } END { print l }' \
                    "$tmp/t.csv" >"$tmp/cache/ours.$DS_NAME.$1"
        done
        echo "$(printf '%s\n' "${e[@]}" | median) $(printf '%s\n' "${d[@]}" | median)" >"$c"
    fi
    cat "$c"
}
# fit_ours BUDGET: the largest one-level stream that fits BUDGET bytes, found by
# interpolation search on the tile count; prints T with bytes(T) <= BUDGET < bytes(T + 1)
fit_ours() {
    local c="$tmp/cache/fit.$DS_NAME.$1" B=$1 lo=0 blo=0 hi=-1 bhi=0 t b n=0 side="" prev=""
    if [ -f "$c" ]; then cat "$c"; return; fi
    t=$((B / 3)) # about 20 bits per site to start with
    [ $t -lt 4 ] && t=4
    [ $t -gt "$DS_N" ] && t=$DS_N
    while :; do
        b=$(ours "$t" | awk '{ print $2 }')
        n=$((n + 1))
        if [ "$b" -le "$B" ]; then lo=$t blo=$b side=lo; else hi=$t bhi=$b side=hi; fi
        if [ $hi -lt 0 ]; then
            [ $lo -ge "$DS_N" ] && break
            t=$(awk -v t="$t" -v b="$b" -v B="$B" 'BEGIN { printf "%d\n", t * B / b * 1.05 + 2 }')
            [ $t -gt "$DS_N" ] && t=$DS_N
            continue
        fi
        [ $((hi - lo)) -le 1 ] && break
        if [ "$side" = "$prev" ]; then
            t=$(((lo + hi) / 2)) # two steps on one side: bisect, so the bracket always shrinks
        else
            t=$(awk -v lo="$lo" -v hi="$hi" -v a="$blo" -v z="$bhi" -v B="$B" \
                'BEGIN { printf "%d\n", lo + (B - a) * (hi - lo) / (z - a) }')
        fi
        prev=$side
        [ $t -le $lo ] && t=$((lo + 1))
        [ $t -ge $hi ] && t=$((hi - 1))
        [ $n -gt 60 ] && { echo "results: fit_ours did not converge" >&2; return 1; }
    done
    echo "$lo" >"$c"
    [ -n "${VT_RESULTS_CACHE:-}" ] && [ "$mode" = write ] && cp "$c" "$VT_RESULTS_CACHE/"
    echo "$lo"
}
budget_of() { echo $((2 * DS_N / $1)); } # 1/R of the 16-bit raw size of the valid samples
# our_tiles R: the tile count of our 1:R point (found, or in --check read from the document)
our_tiles() {
    if [ "$mode" = check ]; then
        doc_row "codecs-$DS_NAME" "| 1:$1 | voroterra |" | awk -F'|' '{ print $4 + 0 }'
    else
        fit_ours "$(budget_of "$1")"
    fi
}

# ---- the regions -------------------------------------------------------------------------
gen_levels() { # levels-NAME: the paper's table (errors per tile count) with sizes
    ds "$1" || return 1
    local lv
    lv=$(levels_of)
    "$vt" compress "$DS_FILE" --tiles "${lv##*,}" --levels "$lv" -o "$tmp/l.vtz" --report "$tmp/l.$1.csv" --quiet >/dev/null
    echo "\`voroterra compress $(basename "$DS_FILE") --tiles ${lv##*,} --levels $lv -o $1.vtz\`"
    echo "($(ds_size), amplitude $DS_AMP): one progressive stream; bytes = the prefix that decodes"
    echo "the level, ratio against 16-bit heights (2 bytes per valid sample)."
    echo
    echo "| tiles | E∞ % | E₂ % | bytes | bits/site | bits/sample | ratio |"
    echo "|---:|---:|---:|---:|---:|---:|---:|"
    awk -F, -v n="$DS_N" 'NR > 1 { r = 2 * n / $4
        rs = (r >= 100) ? sprintf("%.0f", r) : sprintf("%.1f", r)
        printf "| %d | %.4f | %.4f | %d | %.1f | %.3f | 1:%s |\n", $1, $2, $3, $4, 8 * $4 / $1, 8 * $4 / n, rs }' "$tmp/l.$1.csv"
    echo
    echo "![E₂ and E∞ against tiles, $1 (voroterra report --plot)](results/$1-errors.svg)"
    if [ "$mode" != check ]; then
        mkdir -p "$(dirname "$doc")/results"
        "$vt" report "$tmp/l.vtz" --against "$DS_FILE" --plot "$(dirname "$doc")/results/$1-errors.svg" --quiet >/dev/null
    fi
    if [ "$mode" = write ]; then
        awk -F, -v d="$1" -v n="$DS_N" 'NR > 1 { printf "voroterra-progressive,%s,%.6f,%.6f,%.6f,%d,,,%d tiles (prefix)\n",
            d, 8 * $4 / n, $3, $2, $4, $1 }' "$tmp/l.$1.csv" >>"$tmp/rd.csv"
    fi
}

paper_row() {
    case "$1" in
    200) echo "17.1 | 1.96" ;; 300) echo "16.3 | 1.55" ;; 400) echo "13.9 | 1.33" ;;
    500) echo "11.9 | 1.21" ;; 1000) echo "10.38 | 0.80" ;; *) echo "— | —" ;;
    esac
}
gen_paper() { # paper-crater: Table 1 with the three rules, errors and stream sizes
    ds crater || return 1
    local rule t row
    for rule in l2 l2sum linf; do
        "$vt" compress "$DS_FILE" --tiles 1000 --levels 100,200,300,400,500,1000 --select "$rule" \
            -o "$tmp/p.vtz" --report "$tmp/paper.$rule.csv" --sites "$tmp/paper.$rule.xyz" --quiet >/dev/null
    done
    echo "| tiles | paper E∞ % | paper E₂ % | l2 E∞ % | l2 E₂ % | l2 bytes (ratio) | l2sum E∞ % | l2sum E₂ % | l2sum bytes (ratio) | linf E∞ % | linf E₂ % | linf bytes (ratio) |"
    echo "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    for t in 100 200 300 400 500 1000; do
        row="| $t | $(paper_row "$t")"
        for rule in l2 l2sum linf; do
            row="$row | $(awk -F, -v t="$t" -v n="$DS_N" 'NR > 1 && $1 == t {
                printf "%.4f | %.4f | %d (1:%.0f)", $2, $3, $4, 2 * n / $4 }' "$tmp/paper.$rule.csv")"
        done
        echo "$row |"
    done
}

gen_cgal() { # cgal-crater: CGAL's Sibson on our 1000-tile site sets
    ds crater || return 1
    [ -x "$peers/bin/cgal_dt2" ] || return 1
    [ -f "$tmp/paper.l2.xyz" ] || gen_paper >/dev/null
    echo "| rule | CGAL E∞ % | CGAL E₂ % |"
    echo "|---|---:|---:|"
    local rule
    for rule in l2 l2sum linf; do
        "$peers/bin/cgal_dt2" eval-grid "$tmp/paper.$rule.xyz" "$DS_FILE" "$DS_W" "$DS_H" --conv auto 2>/dev/null |
            sed -n 's/.*"rms_pct":\([0-9.e+-]*\),"max_pct":\([0-9.e+-]*\).*/\2 \1/p' |
            awk -v r="$rule" '{ printf "| %s | %.4f | %.4f |\n", r, $1, $2 }'
    done
}

# haar_run ARGS...: vt-haar on the current grid -> its JSON line (cached)
haar_run() {
    local c="$tmp/cache/haar.$DS_NAME.$(echo "$*" | tr ' /' '__')"
    if [ ! -f "$c" ]; then
        "$haar" "$DS_FILE" "$DS_W" "$DS_H" "$@" --reps "$reps" >"$c" || { rm -f "$c"; return 1; }
    fi
    cat "$c"
}

gen_haar() { # haar: the paper's Haar figures, our Haar baseline and our stream at 1:10, 1:100
    echo "| data set | size | budget (bytes) | paper's Haar E₂ % | Haar + range coder E₂ % / E∞ % (bytes) | Haar + zstd E₂ % / E∞ % (bytes) | voroterra tiles | voroterra E₂ % / E∞ % (bytes) |"
    echo "|---|---:|---:|---:|---|---|---:|---|"
    local name r B pap hr hz t o key
    for name in $GRIDS; do
        for r in 10 100; do
            key="| $name | 1:$r |"
            if [ $reduced = 1 ] && { ! grep -qw "$name" <<<"$CHECKED" || ! ds "$name" || skip_ratio "$r"; }; then
                doc_row haar "$key"
                continue
            fi
            ds "$name" || continue
            B=$(budget_of "$r")
            pap="—"
            [ "$name" = crater ] && { [ "$r" = 10 ] && pap="0.89" || pap="4.01"; }
            hr="—" hz="—"
            if [ $have_haar = 1 ]; then
                o=$(haar_run --bytes "$B")
                hr=$(awk -v a="$(jget rms_pct "$o")" -v b="$(jget max_pct "$o")" -v c="$(jget bytes "$o")" 'BEGIN { printf "%.4f / %.4f (%d)", a, b, c }')
                if o=$(haar_run --bytes "$B" --coder zstd 2>/dev/null); then
                    hz=$(awk -v a="$(jget rms_pct "$o")" -v b="$(jget max_pct "$o")" -v c="$(jget bytes "$o")" 'BEGIN { printf "%.4f / %.4f (%d)", a, b, c }')
                fi
            else
                doc_row haar "$key"
                continue
            fi
            t=$(our_tiles "$r")
            read -r t b e2 ei < <(ours "$t")
            echo "$key $B | $pap | $hr | $hz | $t | $(awk -v a="$e2" -v b="$ei" -v c="$b" 'BEGIN { printf "%.4f / %.4f (%d)", a, b, c }') |"
        done
    done
}

gen_haar_rms() { # haar-rms-crater: the smallest stream reaching the paper's Haar errors
    ds crater || return 1
    echo "| paper's Haar | ours at equal E₂ (\`--rms E\`): tiles, bytes, ratio |"
    echo "|---|---|"
    local pair
    for pair in "4.01 100" "0.89 10"; do
        set -- $pair
        "$vt" compress "$DS_FILE" --rms "$1" -o "$tmp/h.vtz" --report "$tmp/h.csv" --quiet >/dev/null
        echo "| E₂ $1 % at 1:$2 ($(budget_of "$2") bytes) | $(awk -F, -v n="$DS_N" 'NR > 1 { t = $1; b = $4 }
            END { printf "%d tiles, %d bytes, 1:%.0f", t, b, 2 * n / b }' "$tmp/h.csv") |"
    done
}

# ---- peers (write mode only) ----------------------------------------------------------
# fit_param EVAL BUDGET LO HI: EVAL P prints the bytes at parameter P (bytes fall as P
# grows); log-bisection for the smallest P that fits; prints "P bytes" of the largest
# fitting stream seen, or "none SMALLEST_BYTES" when even HI does not fit.
fit_param() {
    local f=$1 B=$2 lo=$3 hi=$4 i mid b best="" bb=-1
    b=$($f "$hi")
    if [ "$b" -gt "$B" ]; then echo "none $b"; return; fi
    best=$hi bb=$b
    for ((i = 0; i < 16; i++)); do
        mid=$(awk -v a="$lo" -v b="$hi" 'BEGIN { printf "%.6g\n", sqrt(a * b) }')
        b=$($f "$mid")
        if [ "$b" -le "$B" ]; then
            hi=$mid
            [ "$b" -gt "$bb" ] && best=$mid bb=$b
        else
            lo=$mid
        fi
    done
    echo "$best $bb"
}
peer_src() { # zfp and OpenJPEG get NaN replaced by the minimum (../shared/bench/codecs.sh)
    if [ $((DS_W * DS_H)) -gt "$DS_N" ]; then
        [ -f "$tmp/filled.$DS_NAME.f32" ] || "$peers/bin/gridtool" fill-nan "$DS_FILE" "$DS_W" "$DS_H" "$tmp/filled.$DS_NAME.f32"
        echo "$tmp/filled.$DS_NAME.f32"
    else
        echo "$DS_FILE"
    fi
}
opj_bytes() {
    opj_compress -i "$tmp/in.$DS_NAME.pgm" -o "$tmp/j.j2k" -I -r "$1" >/dev/null 2>&1
    stat -c %s "$tmp/j.j2k"
}
zfp_bytes() {
    zfp -q -f -2 "$DS_W" "$DS_H" -a "$1" -i "$(peer_src)" -z "$tmp/z.zfp"
    stat -c %s "$tmp/z.zfp"
}
lerc_bytes() { jget bytes "$("$peers/bin/lerc_codec" "$DS_FILE" "$DS_W" "$DS_H" "$1" "$tmp/l.f32" 1)"; }
cmp_grid() { "$peers/bin/gridtool" cmp "$DS_FILE" "$DS_W" "$DS_H" "$@"; }
# peer CODEC PARAM -> "bytes E2 Einf enc_s dec_s" (medians of $reps timed runs)
peer() {
    local c="$tmp/cache/peer.$DS_NAME.$1.$2" i e=() d=() o bytes cmp
    if [ -f "$c" ]; then cat "$c"; return; fi
    case $1 in
    openjpeg | opj-lossless)
        local opt=(-I -r "$2")
        [ "$1" = opj-lossless ] && opt=()
        for ((i = 0; i < reps; i++)); do
            e+=("$(wall opj_compress -i "$tmp/in.$DS_NAME.pgm" -o "$tmp/j.j2k" "${opt[@]}")")
            d+=("$(wall opj_decompress -i "$tmp/j.j2k" -o "$tmp/j.pgm")")
        done
        bytes=$(stat -c %s "$tmp/j.j2k") cmp=$(cmp_grid "$tmp/j.pgm" --pgm16) ;;
    zfp)
        for ((i = 0; i < reps; i++)); do
            e+=("$(wall zfp -q -f -2 "$DS_W" "$DS_H" -a "$2" -i "$(peer_src)" -z "$tmp/z.zfp")")
            d+=("$(wall zfp -q -f -2 "$DS_W" "$DS_H" -a "$2" -z "$tmp/z.zfp" -o "$tmp/z.f32")")
        done
        bytes=$(stat -c %s "$tmp/z.zfp") cmp=$(cmp_grid "$tmp/z.f32") ;;
    lerc) # in-process times, median of $reps inside lerc_codec
        o=$("$peers/bin/lerc_codec" "$DS_FILE" "$DS_W" "$DS_H" "$2" "$tmp/l.f32" "$reps")
        e=("$(jget enc_s "$o")") d=("$(jget dec_s "$o")")
        bytes=$(jget bytes "$o") cmp=$(cmp_grid "$tmp/l.f32") ;;
    zstd)
        for ((i = 0; i < reps; i++)); do
            e+=("$(wall zstd -q -f -19 "$DS_FILE" -o "$tmp/r.zst")")
            d+=("$(wall zstd -q -f -d "$tmp/r.zst" -o "$tmp/r.out")")
        done
        bytes=$(stat -c %s "$tmp/r.zst")
        if [ "$DS_KIND" = grid ]; then cmp=$(cmp_grid "$tmp/r.out"); else
            cmp -s "$DS_FILE" "$tmp/r.out" && cmp='{"rms_pct":0,"max_pct":0}' || cmp='{"rms_pct":-1,"max_pct":-1}'
        fi ;;
    esac
    echo "$bytes $(jget rms_pct "$cmp") $(jget max_pct "$cmp") $(printf '%s\n' "${e[@]}" | median) $(printf '%s\n' "${d[@]}" | median)" >"$c"
    cat "$c"
}
# delatin V -> "vertices E2 Einf seconds est_bytes" (the kit's greedy_tin.mjs; the size is
# the kit's estimate: log2 C(N, V) bits for the positions plus 16 bits per height)
delatin() {
    local c="$tmp/cache/delatin.$DS_NAME.$1" o
    if [ ! -f "$c" ]; then
        o=$(node "$kit/greedy_tin.mjs" "$DS_FILE" "$DS_W" "$DS_H" --vertices "$1")
        awk -v v="$(jget vertices "$o")" -v r="$(jget rms_pct "$o")" -v m="$(jget max_pct "$o")" \
            -v s="$(jget seconds "$o")" -v n="$DS_N" 'BEGIN { b = 0
                for (i = 0; i < v; i++) b += log((n - i) / (v - i)) / log(2)
                printf "%d %.6f %.6f %.6f %d\n", v, r, m, s, int((b + 16 * v + 7) / 8) }' >"$c"
    fi
    cat "$c"
}

row() { # row SIZE CODEC SETTING BYTES E2 EINF OURS_E2 ENC DEC
    awk -v z="$1" -v c="$2" -v s="$3" -v b="$4" -v r="$5" -v m="$6" -v o="$7" -v e="$(fmt_s "$8")" \
        -v d="$(fmt_s "$9")" -v n="$DS_N" 'BEGIN {
        vs = (o == "" || o <= 0) ? "—" : sprintf("%.2f", r / o)
        bn = b; gsub(/[^0-9.]/, "", bn)
        printf "| %s | %s | %s | %s | %.3f | %.4f | %.4f | %s | %s | %s |\n", z, c, s, b, 8 * bn / n, r, m, vs, e, d }'
}
none_row() { echo "| $1 | $2 | $3 | — | — | — | — | — | — | — |"; }

gen_codecs() { # codecs-NAME: at equal size against the codecs a user would pick instead
    ds "$1" || return 1
    echo "$(ds_size), amplitude $DS_AMP. bits/sample and ratios count valid samples; E₂ / ours < 1"
    echo "means the codec has the lower error at that size."
    echo
    echo "| size | codec | setting | bytes | bits/sample | E₂ % | E∞ % | E₂ / ours | enc s | dec s |"
    echo "|---|---|---|---:|---:|---:|---:|---:|---:|---:|"
    local r B t b e2 ei te td o p pb res name
    if [ "$DS_KIND" = grid ] && [ $have_peers = 1 ]; then
        "$peers/bin/gridtool" to-pgm16 "$(peer_src)" "$DS_W" "$DS_H" "$tmp/in.$DS_NAME.pgm"
    fi
    for r in $RATIOS; do
        if skip_ratio "$r"; then
            doc_rows "codecs-$1" "| 1:$r |"
            continue
        fi
        t=$(our_tiles "$r")
        [ -n "$t" ] || { echo "results: no documented 1:$r point for $1" >&2; return 1; }
        read -r te td < <(ours_times "$t")
        read -r t b e2 ei < <(ours "$t")
        row "1:$r" voroterra "$t tiles" "$b" "$e2" "$ei" "$e2" "$te" "$td"
        [ "$mode" = write ] && rd voroterra "$1" "$b" "$e2" "$ei" "$te" "$td" "$t tiles"
        if [ "$DS_KIND" = grid ]; then
            if [ $have_haar = 1 ]; then
                o=$(haar_run --bytes "$b")
                row "1:$r" "Haar baseline (range coder)" "step $(jget step "$o" | awk '{ printf "%.4g", $1 }')" \
                    "$(jget bytes "$o")" "$(jget rms_pct "$o")" "$(jget max_pct "$o")" "$e2" \
                    "$(jget enc_s "$o")" "$(jget dec_s "$o")"
                [ "$mode" = write ] && rd haar "$1" "$(jget bytes "$o")" "$(jget rms_pct "$o")" "$(jget max_pct "$o")" \
                    "$(jget enc_s "$o")" "$(jget dec_s "$o")" "step $(jget step "$o") (1:$r point)"
            else
                doc_row "codecs-$1" "| 1:$r | Haar baseline"
            fi
            if [ $have_peers = 0 ]; then
                for name in "JPEG 2000" "zfp" "LERC" "delatin"; do doc_row "codecs-$1" "| 1:$r | $name"; done
                continue
            fi
            # JPEG 2000: -r is against the 16-bit raster of W x H samples
            p=$(awk -v n="$((DS_W * DS_H))" -v b="$b" 'BEGIN { printf "%.6g", 2 * n / b }')
            read -r p pb < <(fit_param opj_bytes "$b" "$(awk -v p="$p" 'BEGIN { print p * 0.9 }')" "$(awk -v p="$p" 'BEGIN { print p * 3 }')")
            if [ "$p" = none ]; then none_row "1:$r" "JPEG 2000 (OpenJPEG 9/7)" "smallest at -r $p: $pb bytes"; else
                read -r pb e2p eip tep tdp < <(peer openjpeg "$p")
                row "1:$r" "JPEG 2000 (OpenJPEG 9/7)" "-I -r $p" "$pb" "$e2p" "$eip" "$e2" "$tep" "$tdp"
                rd openjpeg "$1" "$pb" "$e2p" "$eip" "$tep" "$tdp" "-I -r $p (1:$r point)"
            fi
            # (tolerances beyond the amplitude are not a setting anyone would use)
            read -r p pb < <(fit_param zfp_bytes "$b" "$(awk -v a="$DS_AMP" 'BEGIN { print a * 1e-5 }')" "$DS_AMP")
            if [ "$p" = none ]; then none_row "1:$r" "zfp (fixed accuracy)" "cannot get this small: $pb bytes at -a $DS_AMP (the amplitude)"; else
                read -r pb e2p eip tep tdp < <(peer zfp "$p")
                row "1:$r" "zfp (fixed accuracy)" "-a $p" "$pb" "$e2p" "$eip" "$e2" "$tep" "$tdp"
                rd zfp "$1" "$pb" "$e2p" "$eip" "$tep" "$tdp" "-a $p (1:$r point)"
            fi
            read -r p pb < <(fit_param lerc_bytes "$b" "$(awk -v a="$DS_AMP" 'BEGIN { print a * 1e-5 }')" "$DS_AMP")
            if [ "$p" = none ]; then none_row "1:$r" "LERC (max error)" "cannot get this small: $pb bytes at maxZErr $DS_AMP"; else
                read -r pb e2p eip tep tdp < <(peer lerc "$p")
                row "1:$r" "LERC (max error)" "maxZErr $p" "$pb" "$e2p" "$eip" "$e2" "$tep" "$tdp"
                rd lerc "$1" "$pb" "$e2p" "$eip" "$tep" "$tdp" "maxZErr $p (1:$r point)"
            fi
            if [ $((DS_W * DS_H)) -gt "$DS_N" ]; then
                none_row "1:$r" "delatin TIN, $t vertices" "n/a: the driver needs a grid without no-data"
            else
                read -r p e2p eip tep pb < <(delatin "$t")
                row "1:$r" "delatin TIN, $p vertices" "equal vertex count" "~$pb (est.)" "$e2p" "$eip" "$e2" "$tep" ""
            fi
        fi
    done
    # lossless references (ours is too slow for the check: taken as documented there)
    if [ "$mode" = check ]; then
        doc_row "codecs-$1" "| lossless | voroterra"
    else
        read -r te td < <(ours_times default)
        read -r t b e2 ei < <(ours default)
        row "lossless" "voroterra" "default stop (every error ≤ half the value step), $t tiles" "$b" "$e2" "$ei" "" "$te" "$td"
        [ "$mode" = write ] && rd voroterra "$1" "$b" "$e2" "$ei" "$te" "$td" "default stop ($t tiles)"
    fi
    if [ $have_peers = 1 ]; then
        read -r pb e2p eip tep tdp < <(peer zstd -)
        row "lossless" "zstd -19" "the $( [ "$DS_KIND" = grid ] && echo float32 file || echo xyz text)" "$pb" "$e2p" "$eip" "" "$tep" "$tdp"
        rd zstd "$1" "$pb" "$e2p" "$eip" "$tep" "$tdp" "-19 lossless"
        if [ "$DS_KIND" = grid ]; then
            read -r pb e2p eip tep tdp < <(peer opj-lossless -)
            row "lossless" "JPEG 2000 (OpenJPEG 5/3)" "reversible, 16-bit quantised" "$pb" "$e2p" "$eip" "" "$tep" "$tdp"
            rd openjpeg "$1" "$pb" "$e2p" "$eip" "$tep" "$tdp" "lossless 5/3 (16-bit)"
        fi
    else
        doc_row "codecs-$1" "| lossless | zstd"
        [ "$DS_KIND" = grid ] && doc_row "codecs-$1" "| lossless | JPEG 2000"
    fi
    echo
    echo "![E₂ against bits per sample, $1, every codec (voroterra plot)](results/$1-rd.svg)"
    return 0
}

# rd_plots: one rate-distortion chart per data set from the CSV (write mode, at the end)
rd_plots() {
    local n out="$(dirname "$doc")/results"
    for n in $GRIDS autzen_ground; do
        awk -F, -v d="$n" 'BEGIN { split("voroterra voroterra-progressive haar haar-zstd openjpeg zfp lerc delatin-est zstd", o, " ")
                for (i in o) rank[o[i]] = i }
            NR > 1 && $2 == d && $4 > 0 { printf "%d,%s\n", rank[$1], $0 }' "$csv" |
            sort -t, -k1,1n -k4,4g | cut -d, -f2- >"$tmp/rd.$n.body"
        [ -s "$tmp/rd.$n.body" ] || continue
        { head -1 "$csv"; cat "$tmp/rd.$n.body"; } >"$tmp/rd.$n.csv"
        "$vt" plot "$tmp/rd.$n.csv" -o "$out/$n-rd.svg" --x bits_per_sample --y rms_pct --series codec \
            --logx --logy --title "$n: E2 against bits per sample" --xlabel "bits per sample" \
            --ylabel "E2, % of the amplitude" --quiet
    done
}

gen_pictures() { # pictures-crater: hillshaded previews of the original and of three levels
    ds crater || return 1
    local out="$(dirname "$doc")/results" k t
    if [ "$mode" = write ]; then
        "$vt" compress "$DS_FILE" --tiles 10000 --levels 100,1000,10000 -o "$tmp/pic.vtz" --quiet >/dev/null
        "$vt" render "$DS_FILE" -o "$out/crater-original.png" --quiet
        k=0
        for t in 100 1000 10000; do
            "$vt" render "$tmp/pic.vtz" --level $k --tiles -o "$out/crater-level-$t.png" --quiet
            k=$((k + 1))
        done
    fi
    echo "\`voroterra render crater.f32 -o crater-original.png\`; then"
    echo "\`voroterra compress crater.f32 --tiles 10000 --levels 100,1000,10000 -o crater.vtz\` and"
    echo "\`voroterra render crater.vtz --level K --tiles -o crater-level-T.png\` (K = 0, 1, 2): the"
    echo "reconstruction of each level, hillshaded, with its Voronoi tiles (red) and sites (blue)."
    echo
    echo "| original | 100 tiles |"
    echo "|---|---|"
    echo "| ![crater, original](results/crater-original.png) | ![crater, 100 tiles](results/crater-level-100.png) |"
    echo "| **1000 tiles** | **10000 tiles** |"
    echo "| ![crater, 1000 tiles](results/crater-level-1000.png) | ![crater, 10000 tiles](results/crater-level-10000.png) |"
}
# sweeps: rate-distortion points for the CSV only (one timed run each)
gen_sweeps() {
    ds "$1" || return 1
    [ "$DS_KIND" = grid ] || return 0
    local r o T p b
    if [ $have_haar = 1 ]; then
        for r in 5 10 20 50 100 200 500; do
            o=$(haar_run --bytes "$(budget_of "$r")") || continue
            rd haar "$1" "$(jget bytes "$o")" "$(jget rms_pct "$o")" "$(jget max_pct "$o")" "$(jget enc_s "$o")" "$(jget dec_s "$o")" "step $(jget step "$o") (1:$r sweep)"
            if o=$(haar_run --bytes "$(budget_of "$r")" --coder zstd 2>/dev/null); then
                rd haar-zstd "$1" "$(jget bytes "$o")" "$(jget rms_pct "$o")" "$(jget max_pct "$o")" "$(jget enc_s "$o")" "$(jget dec_s "$o")" "step $(jget step "$o") (1:$r sweep)"
            fi
        done
    fi
    [ $have_peers = 1 ] || return 0
    [ -f "$tmp/in.$DS_NAME.pgm" ] || "$peers/bin/gridtool" to-pgm16 "$(peer_src)" "$DS_W" "$DS_H" "$tmp/in.$DS_NAME.pgm"
    local save=$reps
    reps=1
    for r in 5 10 20 50 100 200 500; do
        read -r b e2p eip tep tdp < <(peer openjpeg "$r")
        rd openjpeg "$1" "$b" "$e2p" "$eip" "$tep" "$tdp" "-I -r $r (sweep)"
    done
    for T in 5 2 1 0.5 0.2 0.1; do
        p=$(awk -v t="$T" -v a="$DS_AMP" 'BEGIN { printf "%.9g", t / 100 * a }')
        read -r b e2p eip tep tdp < <(peer zfp "$p")
        rd zfp "$1" "$b" "$e2p" "$eip" "$tep" "$tdp" "-a $p ($T% sweep)"
        read -r b e2p eip tep tdp < <(peer lerc "$p")
        rd lerc "$1" "$b" "$e2p" "$eip" "$tep" "$tdp" "maxZErr $p ($T% sweep)"
    done
    reps=$save
    if [ $((DS_W * DS_H)) -eq "$DS_N" ]; then
        for T in $(levels_of | tr , ' '); do
            read -r p e2p eip tep b < <(delatin "$T")
            rd delatin-est "$1" "$b" "$e2p" "$eip" "$tep" "" "$p vertices (size estimated)"
        done
    fi
}

gen_versions() { # peer-versions: what produced the peers' rows
    [ -f "$peers/versions.txt" ] || return 1
    echo "Peers (\`$peers/versions.txt\`, written by \`bash ../shared/bench/build.sh\`):"
    echo
    sed 's/^/    /' "$peers/versions.txt"
    echo
    echo "voroterra: the binaries of \`$bindir\` (checkout at commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)),"
    echo "\`$("$vt" --version 2>/dev/null | head -1)\`; run of $(date -u +%Y-%m-%d);"
    echo "machine: $(nproc) cores, $(awk '/MemTotal/ { printf "%.0f GiB", $2 / 1048576 }' /proc/meminfo), $(. /etc/os-release && echo "$PRETTY_NAME"), $(gcc --version | head -1)."
}

# ---- dispatch ---------------------------------------------------------------------------
gen() { # gen REGION: print the fresh content of REGION (status 1: cannot be made here)
    case $1 in
    levels-*) gen_levels "${1#levels-}" ;;
    paper-crater) gen_paper ;;
    cgal-crater) gen_cgal ;;
    haar) gen_haar ;;
    haar-rms-crater) gen_haar_rms ;;
    codecs-*) gen_codecs "${1#codecs-}" ;;
    peer-versions) [ $have_peers = 1 ] && gen_versions ;;
    pictures-crater) gen_pictures ;;
    *) echo "results: unknown region $1" >&2; return 1 ;;
    esac
}
regions_in_doc() { sed -n 's/^<!-- results:begin \(.*\) -->$/\1/p' "$doc"; }

write_doc() { # replace every region that has a file in $tmp/region
    awk -v dir="$tmp/region" '
        /^<!-- results:end / { skip = 0 }
        !skip { print }
        /^<!-- results:begin / { n = $3; f = dir "/" n
            if ((getline line < f) > 0) { print line; while ((getline line < f) > 0) print line; close(f); skip = 1 } }
    ' "$doc" >"$tmp/doc.md"
    cp "$tmp/doc.md" "$doc.tmp" && mv "$doc.tmp" "$doc"
    echo "results: wrote $doc" >&2
}

if [ "$mode" = write ]; then
    if [ ${#only[@]} -gt 0 ]; then list=("${only[@]}"); else mapfile -t list < <(regions_in_doc); fi
    for r in "${list[@]}"; do
        echo "results: $r" >&2
        if gen "$r" >"$tmp/region/$r"; then :; else
            echo "results: $r kept as documented (its data, tools or peers are missing)" >&2
            rm -f "$tmp/region/$r"
        fi
    done
    if [ ${#only[@]} -eq 0 ]; then
        for n in $GRIDS autzen_ground; do gen_sweeps "$n" || true; done
        mkdir -p "$(dirname "$csv")"
        { echo "codec,dataset,bits_per_sample,rms_pct,max_pct,bytes,enc_s,dec_s,setting"; cat "$tmp/rd.csv"; } >"$csv.tmp"
        mv "$csv.tmp" "$csv"
        echo "results: wrote $csv ($(wc -l <"$tmp/rd.csv") points)" >&2
        rd_plots
    fi
    write_doc
    exit 0
fi

# ---- --check ------------------------------------------------------------------------------
# compare DOC FRESH: every line equal, except cells of timing columns (header ending in
# " s"), which must agree within a factor (plus 0.05 s for process start-up).
compare() {
    awk -v f="$tfactor" -v t="$timings" -v name="$3" '
        function trim(s) { gsub(/^ +| +$/, "", s); return s }
        NR == FNR { d[++nd] = $0; next }
        { e[++ne] = $0 }
        END {
            bad = 0
            if (nd != ne) { printf "results check: %s: %d documented lines, %d fresh\n", name, nd, ne; bad = 1 }
            intab = 0
            for (i = 1; i <= (nd < ne ? nd : ne); i++) {
                a = d[i]; b = e[i]
                if (substr(b, 1, 1) == "|") { if (!intab) { split(b, hdr, "|"); intab = 1 } } else intab = 0
                if (a == b) continue
                if (substr(a, 1, 1) != "|" || substr(b, 1, 1) != "|") {
                    printf "results check: %s: documented \"%s\", fresh \"%s\"\n", name, a, b; bad = 1; continue }
                na = split(a, ca, "|"); nb = split(b, cb, "|")
                if (na != nb) { printf "results check: %s: documented \"%s\", fresh \"%s\"\n", name, a, b; bad = 1; continue }
                for (k = 2; k < na; k++) {
                    x = trim(ca[k]); y = trim(cb[k])
                    if (x == y) continue
                    h = trim(hdr[k])
                    if (h ~ / s$/) {
                        if (!t) continue
                        if (x ~ /^[0-9.]+$/ && y ~ /^[0-9.]+$/ && y + 0 <= f * x + 0.05 && x + 0 <= f * y + 0.05) continue
                        printf "results check: %s: %s: %s s documented, %s s now (beyond a factor %s)\n", name, trim(ca[2]) " " trim(ca[3]) " " h, x, y, f
                    } else
                        printf "results check: %s: row \"%s\", column \"%s\": documented %s, fresh %s\n", name, trim(ca[2]) " " trim(ca[3]), h, x, y
                    bad = 1
                }
            }
            exit bad
        }' "$1" "$2"
}
if [ "$mode" = compare ]; then
    compare "$cmp_a" "$cmp_b" "compare"
    exit
fi
fail=0
checked=0
GRIDS="caldera crater westus ntc ashby ozark sthelens" # haar rows of the others: as documented
checklist=(levels-caldera codecs-caldera paper-crater levels-crater haar haar-rms-crater codecs-crater)
[ ${#only[@]} -gt 0 ] && checklist=("${only[@]}")
for r in "${checklist[@]}"; do
    case $r in
    *crater) if ! ds crater; then echo "results check: $r skipped: $data/crater not found (the real data sets live in ../shared/data)"; continue; fi ;;
    esac
    if ! grep -qx "<!-- results:begin $r -->" "$doc"; then echo "results check: $r: region missing in $doc"; fail=1; continue; fi
    doc_region "$r" >"$tmp/doc.$r"
    if ! gen "$r" >"$tmp/fresh.$r"; then echo "results check: $r: could not be recomputed"; fail=1; continue; fi
    if [ "$mode" = update ]; then
        cp "$tmp/fresh.$r" "$tmp/region/$r"
        echo "results: updated $r" >&2
        continue
    fi
    if compare "$tmp/doc.$r" "$tmp/fresh.$r" "$r"; then
        echo "results check: $r ok ($(grep -c '^|' "$tmp/fresh.$r") table lines)"
        checked=$((checked + 1))
    else
        fail=1
    fi
done
[ $have_haar = 1 ] || echo "results check: $haar not built: the Haar baseline rows were taken as documented"
if [ "$mode" = update ]; then
    [ $fail = 0 ] && write_doc
    exit $fail
fi
[ $fail = 0 ] && echo "results check: $checked regions agree with $doc"
exit $fail
}
