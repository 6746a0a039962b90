#!/usr/bin/env bash
# The manual page docs/voroterra.1 against the tool's own --help texts: every command
# 'voroterra --help' lists has a section (.SS COMMAND) and every section is a listed
# command; every option 'voroterra COMMAND --help' prints (--long and -x) appears in
# that command's section; the global options and the version are there too.
# Usage: man_test.sh PATH/TO/voroterra PATH/TO/voroterra.1
set -u
bin="$1"
page="$2"
fails=0
fail() {
    echo "FAIL: $*"
    fails=$((fails + 1))
}

[ -r "$page" ] || { echo "FAIL: no manual page at $page"; exit 1; }
# roff source -> plain words: \- is a hyphen, font changes and \e go away
plain="$(sed -e 's/\\-/-/g' -e 's/\\f[BIRP]//g' -e 's/\\e//g' "$page")"

# section NAME: the lines from ".SS NAME" to the next .SS or .SH
section() {
    printf '%s\n' "$plain" | awk -v name="$1" '
        /^\.S[SH] / { on = ($1 == ".SS" && $2 == name); next }
        on { print }'
}

# has TEXT WORD: WORD occurs in TEXT, not as part of a longer option or word
has() {
    printf '%s\n' "$1" | grep -Eq -- "(^|[^[:alnum:]-])$2([^[:alnum:]-]|$)"
}

help="$("$bin" --help)" || fail "voroterra --help exits $?"
commands="$(printf '%s\n' "$help" |
    awk '/^commands:/ { on = 1; next } on && /^  [a-z]/ { print $1 } on && /^$/ { on = 0 }')"
[ -n "$commands" ] || fail "no commands parsed from voroterra --help"

for opt in --help --version; do
    printf '%s\n' "$help" | grep -q -- "$opt" || fail "voroterra --help does not mention $opt"
    has "$plain" "$opt" || fail "$page: global option $opt missing"
done
version="$("$bin" --version | awk '{ print $2 }')"
grep -q "^\.TH .*\"voroterra $version\"" "$page" ||
    fail "$page: .TH does not name voroterra $version (the version of the tool)"

nopts=0
for c in $commands; do
    text="$(section "$c")"
    if [ -z "$text" ]; then
        fail "$page: no section .SS $c for the command '$c'"
        continue
    fi
    [ "$c" = help ] && continue
    usage="$("$bin" "$c" --help)" || fail "voroterra $c --help exits $?"
    has "$text" "voroterra $c" || fail "$page: section $c has no synopsis 'voroterra $c'"
    opts="$(printf '%s\n' "$usage" | grep -oE -- '(^|[^[:alnum:]-])--?[a-z][a-z0-9-]*' |
        sed -E 's/^[^-]+//' | sort -u)"
    for o in $opts; do
        [ "$o" = --help ] && continue
        nopts=$((nopts + 1))
        has "$text" "$o" || fail "$page: option $o of 'voroterra $c --help' missing from section $c"
    done
done

# and nothing stale: every command section documents a command that exists
for s in $(printf '%s\n' "$plain" |
    awk '/^\.SH / { on = ($2 == "COMMANDS") } on && /^\.SS / { print $2 }'); do
    printf '%s\n' "$commands" | grep -qx -- "$s" ||
        fail "$page: section .SS $s documents a command 'voroterra --help' does not list"
done

if [ "$fails" -ne 0 ]; then
    echo "$fails manual page check(s) failed"
    exit 1
fi
echo "manual page: $(printf '%s\n' "$commands" | wc -l) commands, $nopts options, in sync"
