#!/usr/bin/env bash
# CLI behaviour: outputs, one-line error messages and exit codes (0 ok, 1 usage,
# 2 data error).  Usage: cli_test.sh PATH/TO/voroterra
set -u
bin="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0

# expect CODE PATTERN(stdout+stderr, grep -E) -- ARGS...
expect() {
    local code="$1" pat="$2"
    shift 3
    "$bin" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null
    local rc=$?
    if [ "$rc" -ne "$code" ]; then
        echo "FAIL: voroterra $*: exit $rc, expected $code"; cat "$tmp/err"; fails=$((fails + 1)); return
    fi
    if ! cat "$tmp/out" "$tmp/err" | grep -Eq -- "$pat"; then
        echo "FAIL: voroterra $*: output does not match /$pat/"; cat "$tmp/out" "$tmp/err"
        fails=$((fails + 1)); return
    fi
    if [ "$code" -ne 0 ] && [ "$(wc -l <"$tmp/err")" -lt 1 ]; then
        echo "FAIL: voroterra $*: no error message"; fails=$((fails + 1))
    fi
}

expect 0 '^voroterra [0-9]+\.[0-9]+\.[0-9]+$' -- --version
expect 0 'commands:' -- --help
expect 1 'usage: voroterra' --
expect 1 "^voroterra: unknown command 'bogus'" -- bogus
for c in demo triangulate; do
    expect 0 "usage: voroterra $c" -- "$c" --help
done
expect 1 'voroterra triangulate: give exactly one of --random N and --grid WxH' -- triangulate
expect 1 'voroterra triangulate: --random needs a count' -- triangulate --random abc
expect 1 'voroterra triangulate: --random needs a count' -- triangulate --random 2
expect 1 'voroterra triangulate: --grid needs WxH' -- triangulate --grid 10by10
expect 1 "voroterra triangulate: unknown option '--frobnicate'" -- triangulate --grid 5x5 --frobnicate
expect 1 'give exactly one of' -- triangulate --grid 5x5 --random 10
expect 2 'voroterra triangulate: fewer than 3 non-collinear points: all 50 distinct points are collinear' \
    -- triangulate --grid 1x50
expect 2 'all 3 distinct points are collinear' -- triangulate --grid 3x1 --incremental
# 50x40 grid: n = 2000, h = 176, triangles = 2n - 2 - h = 3822; tiles must sum to the hull
expect 0 '"triangles":3822,"hull_sites":176,.*"check":"ok".*"tile_area_rel_error":0[,}]' \
    -- triangulate --grid 50x40 --json --tiles
expect 0 'self-check +ok' -- triangulate --random 3000 --incremental --seed 7
expect 0 'sites +1363 \(duplicate points merged: 1637\)' -- triangulate --random 3000 --extent 40
expect 0 'self-check +ok.*' -- demo
expect 0 '"points":154224,.*"check":"ok"' -- demo --json
expect 1 "voroterra demo: unknown option '--bogus'" -- demo --bogus

if [ "$fails" -ne 0 ]; then
    echo "cli_test: $fails failures"
    exit 1
fi
echo "cli_test: all passed"
