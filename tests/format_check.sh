#!/usr/bin/env bash
# Fail if any C source or header differs from .clang-format, or breaks the
# .editorconfig basics (no tabs in C code, no trailing whitespace, final newline).
set -euo pipefail
cd "$(dirname "$0")/.."
files=$(git ls-files '*.c' '*.h' '*.cpp' 2>/dev/null || find src include tests data-gen -name '*.[ch]' -o -name '*.cpp')
bad=0
if command -v clang-format >/dev/null; then
    for f in $files; do
        if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then
            echo "format: $f differs from .clang-format (run: clang-format -i $f)"
            bad=1
        fi
    done
else
    echo "format: clang-format not installed, skipping the layout check"
fi
for f in $files $(git ls-files '*.sh' '*.md' '*.txt' 'CMakeLists.txt' 2>/dev/null); do
    if grep -nP '[ \t]+$' "$f" >/dev/null; then
        echo "format: trailing whitespace in $f"; bad=1
    fi
    if [ -s "$f" ] && [ "$(tail -c1 "$f" | od -An -c | tr -d ' ')" != '\n' ]; then
        echo "format: $f does not end with a newline"; bad=1
    fi
done
for f in $files; do
    if grep -nP '\t' "$f" >/dev/null; then
        echo "format: tab character in $f"; bad=1
    fi
done
exit $bad
