#!/usr/bin/env bash
# results_compare_test.sh: the comparison behind `results.sh --check` (ctest
# results_compare): documented and fresh region texts must agree exactly, except timing
# columns (header ending in " s"), which may move within a factor.  Each case says what
# must pass and what must fail; runs in well under a second, no build needed.
set -euo pipefail
script="$(dirname "$0")/results.sh"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0

cat >"$tmp/doc" <<'EOF'
Some prose, 336 x 459 = 154224 samples.

| size | codec | setting | bytes | E₂ % | E∞ % | enc s | dec s |
|---|---|---|---:|---:|---:|---:|---:|
| 1:30 | voroterra | 6892 tiles | 10281 | 0.2202 | 1.4172 | 2.216 | 0.382 |
| 1:100 | voroterra | 1512 tiles | 3083 | 0.7134 | 3.9854 | 1.386 | 0.0052 |
EOF

# expect STATUS MESSAGE_PATTERN DESCRIPTION [OPTIONS...]: compare $tmp/doc with $tmp/fresh
expect() {
    local want=$1 pat=$2 what=$3 got=0 out
    shift 3
    out=$(bash "$script" "$@" --compare "$tmp/doc" "$tmp/fresh" 2>&1) || got=$?
    if [ "$got" != "$want" ] || { [ -n "$pat" ] && ! grep -q -- "$pat" <<<"$out"; }; then
        echo "FAIL: $what: exit $got (expected $want), output: $out"
        fails=$((fails + 1))
    else
        echo "ok: $what"
    fi
}
fresh() { sed "$1" "$tmp/doc" >"$tmp/fresh"; } # the fresh text: the documented one, edited

fresh 's/^//'
expect 0 "" "identical texts agree"
fresh 's/| 0.2202 |/| 0.2203 |/'
expect 1 'column "E₂ %": documented 0.2202, fresh 0.2203' "an error differing in the last digit fails"
fresh 's/| 10281 |/| 10280 |/'
expect 1 'column "bytes"' "a size differing by one byte fails"
fresh 's/1512 tiles/1513 tiles/'
expect 1 'column "setting"' "a different setting fails"
fresh 's/| 2.216 |/| 9.100 |/; s/| 0.0052 |/| 0.0301 |/'
expect 0 "" "timings within the factor (and 0.05 s of start-up noise) pass"
fresh 's/| 2.216 |/| 0.300 |/'
expect 1 "beyond a factor" "a timing far below the documented one fails"
fresh 's/| 0.382 |/| 3.000 |/'
expect 1 "beyond a factor" "a timing far above the documented one fails"
expect 0 "" "timings are ignored with --no-timings" --no-timings
fresh 's/| 0.382 |/| — |/'
expect 1 "beyond a factor" "a timing that is no number fails"
fresh 's/154224 samples/154225 samples/'
expect 1 "documented" "a changed prose line fails"
fresh '$a | lossless | voroterra | x | 1 | 0 | 0 | 1 | 1 |'
expect 1 "documented lines" "an extra row fails"
fresh '$d'
expect 1 "documented lines" "a missing row fails"
fresh 's/| 1.4172 | 2.216 |/| 1.4172 | 2.216 | 7 |/'
expect 1 "" "a row with another number of cells fails"

if [ $fails -gt 0 ]; then
    echo "$fails case(s) failed"
    exit 1
fi
echo "all cases passed"
