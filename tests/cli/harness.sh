# harness.sh - shared by the CLI test scripts that hold every failure to one stderr
# line (exr, geo, render, tetra): sourced after `bin` is set.  Gives a scratch
# directory $tmp (removed on exit), the failure counter, and
#   fail MESSAGE                      count and print one failure
#   expect CODE PATTERN -- ARGS...    run "$bin" ARGS with no stdin: exit CODE, stdout +
#                                     stderr matching PATTERN (grep -E) and, for CODE != 0,
#                                     exactly one line on stderr
#   finish NAME                       the summary line; exit 1 if anything failed
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0

fail() {
    echo "FAIL: $*"
    fails=$((fails + 1))
}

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
    if [ "$code" -ne 0 ] && [ "$(wc -l <"$tmp/err")" -ne 1 ]; then
        fail "voroterra $*: want a one-line error, got $(wc -l <"$tmp/err") lines"
        cat "$tmp/err"
    fi
}

finish() {
    if [ "$fails" -ne 0 ]; then
        echo "$1: $fails failure(s)"
        exit 1
    fi
    echo "$1: all passed"
    exit 0
}
