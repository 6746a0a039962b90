#!/usr/bin/env bash
# Conformance of the voroterra tool with the committed streams:  golden_test.sh VOROTERRA
#   1. each input of tests/golden/MANIFEST compresses, with its recorded command line,
#      to exactly its golden NAME.vtz (format stability and determinism; also with
#      --threads 1), and the golden decodes to exactly NAME.decoded.f32;
#   2. every golden decodes, and `report NAME.vtz --against INPUT` succeeds with the
#      same table as compress printed (the closed loop);
#   3. every damaged stream of tests/golden-errors/ (see its EXPECTED) makes
#      `voroterra decode` fail with no output file when no level (or not the requested
#      one) is complete, and succeed with a warning when the last complete level is used.
set -uo pipefail
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
here="$(cd "$(dirname "$0")" && pwd)"
errors="$here/../golden-errors"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0
format_changed=0

fail()
{
    echo "FAIL: $*"
    fails=$((fails + 1))
}

# Run voroterra with ARGS, into $tmp/out and $tmp/err; the exit status into $code.
run()
{
    "$bin" "$@" </dev/null >"$tmp/out" 2>"$tmp/err"
    code=$?
}

# The format version of a stream: u16 major, u16 minor at byte 16 (magic, chunk tag and
# length before the header payload).
version()
{
    od -An -tu2 -j16 -N4 "$1" | awk '{ printf "%s.%s", $1, $2 }'
}

cd "$here" || exit 2
while read -r name input opts; do
    case "$name" in '' | '#'*) continue ;; esac
    # shellcheck disable=SC2086  # the options are words
    run compress "$input" $opts -o "$tmp/$name.vtz" --report "$tmp/$name.c.csv" --quiet
    if [ "$code" != 0 ]; then
        fail "$name: compress $input $opts exits $code: $(head -3 "$tmp/err")"
        continue
    fi
    same=1
    if ! cmp -s "$tmp/$name.vtz" "$name.vtz"; then
        same=0
        fail "$name: 'voroterra compress $input $opts' no longer gives tests/golden/$name.vtz" \
            "($(wc -c <"$tmp/$name.vtz") bytes, golden $(wc -c <"$name.vtz")," \
            "first difference: $(cmp "$tmp/$name.vtz" "$name.vtz" 2>&1 | head -1))"
        format_changed=1
        echo "      stream version: golden $(version "$name.vtz"), this build $(version "$tmp/$name.vtz")"
    fi
    # shellcheck disable=SC2086
    run compress "$input" $opts --threads 1 -o "$tmp/$name.t1.vtz" --quiet
    cmp -s "$tmp/$name.vtz" "$tmp/$name.t1.vtz" || fail "$name: --threads 1 gives other bytes"

    # the golden itself: decode (its reconstruction is part of the format) and report
    case "$input" in
    *.xyz) grid=(--grid 16x16) ;;
    *) grid=() ;;
    esac
    run decode "$name.vtz" "${grid[@]}" -o "$tmp/$name.f32" --quiet
    if [ "$code" != 0 ] || [ ! -f "$tmp/$name.f32" ] || [ ! -f "$tmp/$name.json" ]; then
        fail "$name: decode $name.vtz exits $code: $(head -3 "$tmp/err")"
    elif ! cmp -s "$tmp/$name.f32" "$name.decoded.f32"; then
        fail "$name: $name.vtz no longer decodes to tests/golden/$name.decoded.f32"
        format_changed=1
    fi
    run report "$name.vtz" --against "$input" --report "$tmp/$name.r.csv" --quiet
    if [ "$code" != 0 ]; then
        fail "$name: report $name.vtz --against $input exits $code: $(head -3 "$tmp/err")"
    elif [ "$same" = 1 ] && ! cmp -s "$tmp/$name.c.csv" "$tmp/$name.r.csv"; then
        # closed loop: the errors measured on the decoded stream are the encoder's
        fail "$name: report's table differs from compress's: $(diff "$tmp/$name.c.csv" "$tmp/$name.r.csv" | head -4)"
    fi
done <MANIFEST

if [ "$format_changed" = 1 ]; then
    cat <<'EOF'

The golden streams changed: the stream format (or the encoder's choices) is no longer
what tests/golden/ records.  Streams written by earlier builds would decode
differently, so a deliberate change is a format change:
  1. bump VT_STREAM_VERSION_MAJOR (incompatible) or VT_STREAM_VERSION_MINOR (a reader
     of the old version still decodes the new streams) in include/voroterra/stream.h,
     and record the change in docs/FORMAT.md;
  2. regenerate the goldens, the damaged streams and the fuzz seeds in one command:
         bash tests/golden/make.sh [BUILD/bin]
     and review `git diff --stat tests/golden tests/golden-errors`.
If the change was not deliberate, it is a bug: the encoder or decoder is no longer
deterministic or no longer writes the documented format.
EOF
fi

# The damaged streams through the CLI.  decode's policy (cmd_decode.c): with no
# --level, the last complete level is written with a warning (exit 0) and no level at
# all is an error (exit 2); a requested level that is not complete is an error.  On
# failure no output file may exist.
while read -r name status levels _; do
    case "$name" in '' | '#'*) continue ;; esac
    f="$errors/$name.vtz"
    rm -f "$tmp/e.xyz" "$tmp/e.f32" "$tmp/e.json"
    run decode "$f" --grid 8x8 -o "$tmp/e.xyz" --quiet
    if [ "$levels" = 0 ]; then
        [ "$code" = 2 ] || fail "decode $name: exit $code, expected 2 (no level decodes)"
        [ ! -e "$tmp/e.xyz" ] || fail "decode $name: failed but wrote its output"
        grep -q "voroterra decode: .*$name.vtz" "$tmp/err" || fail "decode $name: no message naming the file"
    else
        [ "$code" = 0 ] || fail "decode $name: exit $code, expected 0 (level $((levels - 1)) decodes): $(head -2 "$tmp/err")"
        [ -s "$tmp/e.xyz" ] || fail "decode $name: no output"
        if [ "$status" = VT_OK ]; then
            [ ! -s "$tmp/err" ] || fail "decode $name: a valid stream gives a message: $(head -2 "$tmp/err")"
        else
            grep -q 'warning' "$tmp/err" || fail "decode $name: no warning that level $((levels - 1)) is used"
        fi
    fi
    # the last level (all streams of golden-errors list 3): only if it is complete
    rm -f "$tmp/e.f32" "$tmp/e.json"
    run decode "$f" --level 2 --grid 8x8 -o "$tmp/e.f32" --quiet
    if [ "$levels" -ge 3 ]; then
        [ "$code" = 0 ] || fail "decode $name --level 2: exit $code, expected 0: $(head -2 "$tmp/err")"
        { [ -s "$tmp/e.f32" ] && [ -s "$tmp/e.json" ]; } || fail "decode $name --level 2: no output"
    else
        [ "$code" = 2 ] || fail "decode $name --level 2: exit $code, expected 2 (level 2 is not complete)"
        { [ ! -e "$tmp/e.f32" ] && [ ! -e "$tmp/e.json" ]; } || fail "decode $name --level 2: failed but wrote output"
    fi
    for t in "$tmp"/*.tmp.*; do
        [ -e "$t" ] && fail "decode $name: left a temporary file ${t##*/}"
    done
done <"$errors/EXPECTED"

if [ "$fails" != 0 ]; then
    echo "golden_test: $fails failure(s)"
    exit 1
fi
echo "golden_test: all passed"
