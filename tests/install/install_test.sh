#!/usr/bin/env bash
# Install the build tree into a temporary prefix and use it from outside, as a user
# would: the installed files are where GNUInstallDirs puts them; the installed CLI
# runs; tests/install/consumer/ (public API only) builds once through
# find_package(voroterra) and once through pkg-config (--static) and both programs
# run; a shared library exports vt_ symbols only; the installed manual page renders
# without warnings (skipped without groff).
# Usage: install_test.sh BUILD_DIR SOURCE_DIR CMAKE C_COMPILER CONFIG [EXTRA_FLAGS]
#   EXTRA_FLAGS: compile and link flags the build itself uses everywhere (sanitizers),
#   which the consumers need too.
set -u
build="$1"
src="$2"
cmake="$3"
cc="$4"
config="$5"
extra="${6:-}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
prefix="$tmp/prefix"
fails=0
fail() {
    echo "FAIL: $*"
    fails=$((fails + 1))
}
# run LOG CMD...: run quietly, show the log when it fails
run() {
    local log="$1"
    shift
    local rc=0
    "$@" >"$tmp/$log.log" 2>&1 || rc=$?
    if [ "$rc" -ne 0 ]; then
        echo "FAIL: $* (exit $rc):"
        tail -30 "$tmp/$log.log"
        fails=$((fails + 1))
        return 1
    fi
}
finish() {
    if [ "$fails" -ne 0 ]; then
        echo "$fails install check(s) failed"
        exit 1
    fi
    echo "install: ok"
    exit 0
}

run install "$cmake" --install "$build" --prefix "$prefix" --config "$config" || finish

# ---- the installed tree -------------------------------------------------------------
pc="$(find "$prefix" -name voroterra.pc -path '*/pkgconfig/*' | head -1)"
config_file="$(find "$prefix" -name voroterraConfig.cmake | head -1)"
[ -n "$pc" ] || fail "no voroterra.pc installed"
[ -n "$config_file" ] || fail "no voroterraConfig.cmake installed"
if [ -z "$pc" ] || [ -z "$config_file" ]; then
    finish
fi
libdir="$(dirname "$(dirname "$pc")")"
cmakedir="$(dirname "$config_file")"
[ "$cmakedir" = "$libdir/cmake/voroterra" ] || fail "CMake package in $cmakedir, not $libdir/cmake/voroterra"
for f in voroterraConfigVersion.cmake voroterraTargets.cmake; do
    [ -f "$cmakedir/$f" ] || fail "$f not installed next to voroterraConfig.cmake"
done
[ -x "$prefix/bin/voroterra" ] || fail "no bin/voroterra"
[ -f "$prefix/share/man/man1/voroterra.1" ] || fail "no share/man/man1/voroterra.1"
[ -f "$prefix/include/voroterra.h" ] || fail "no include/voroterra.h"
for h in "$src"/include/voroterra/*.h; do
    cmp -s "$h" "$prefix/include/voroterra/$(basename "$h")" ||
        fail "include/voroterra/$(basename "$h") not installed (or differs)"
done
shared=""
if [ -e "$libdir/libvoroterra.so" ]; then
    shared=1
elif [ ! -f "$libdir/libvoroterra.a" ]; then
    fail "neither libvoroterra.a nor libvoroterra.so in $libdir"
fi
# only public headers are installed: no internal header, no source
if find "$prefix/include" -type f ! -name '*.h' | grep -q .; then
    fail "files other than headers under include/"
fi

# ---- the installed CLI, with nothing from the build tree ----------------------------
if ver="$(env -u LD_LIBRARY_PATH "$prefix/bin/voroterra" --version 2>&1)"; then
    case "$ver" in
    "voroterra "*) ;;
    *) fail "installed voroterra --version printed '$ver'" ;;
    esac
else
    fail "installed voroterra --version: $ver"
fi

# ---- consumer 1: CMake find_package ----------------------------------------------------
# with the formats of this build as required components (and one it cannot have must fail)
features="$(printf '%s\n' "$ver" | sed -n 's/.*optional formats: \([a-z ]*\)).*/\1/p' |
    sed 's/^none$//' | tr ' ' ';')"
if "$cmake" -S "$src/tests/install/consumer" -B "$tmp/cmake-nosuch" -DCMAKE_PREFIX_PATH="$prefix" \
    -DCMAKE_C_COMPILER="$cc" -DVT_CONSUMER_COMPONENTS=nosuch >"$tmp/nosuch.log" 2>&1; then
    fail "find_package(voroterra REQUIRED COMPONENTS nosuch) succeeded"
fi
if run consumer-configure "$cmake" -S "$src/tests/install/consumer" -B "$tmp/cmake-build" \
    -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_C_COMPILER="$cc" -DCMAKE_BUILD_TYPE="$config" \
    -DCMAKE_C_FLAGS="$extra" -DCMAKE_EXE_LINKER_FLAGS="$extra" \
    -DVT_CONSUMER_COMPONENTS="$features" &&
    run consumer-build "$cmake" --build "$tmp/cmake-build" --config "$config"; then
    exe="$(find "$tmp/cmake-build" -name consumer -type f -perm -u+x | head -1)"
    if out="$(env -u LD_LIBRARY_PATH "$exe" "$tmp" 2>&1)"; then
        echo "find_package: $out"
    else
        fail "the find_package consumer failed: $out"
    fi
    if [ -n "$shared" ] && command -v ldd >/dev/null &&
        ! ldd "$exe" | grep -q "$libdir/libvoroterra.so"; then
        fail "the find_package consumer does not use the installed libvoroterra.so"
    fi
fi

# ---- consumer 2: pkg-config ---------------------------------------------------------
if command -v pkg-config >/dev/null; then
    if flags="$(PKG_CONFIG_PATH="$libdir/pkgconfig" pkg-config --cflags --libs --static voroterra 2>&1)"; then
        # shellcheck disable=SC2086 # flags and extra are lists of flags
        if run pc-build "$cc" -std=c11 $extra "$src/tests/install/consumer/consumer.c" \
            -o "$tmp/pc-consumer" $flags -lm; then
            if out="$(LD_LIBRARY_PATH="$libdir" "$tmp/pc-consumer" "$tmp" 2>&1)"; then
                echo "pkg-config: $out"
            else
                fail "the pkg-config consumer failed: $out"
            fi
        fi
    else
        fail "pkg-config --static voroterra: $flags"
    fi
else
    fail "pkg-config is not installed (apt-get install pkg-config)"
fi

# ---- a shared library exports the public API only -----------------------------------
if [ -n "$shared" ] && command -v nm >/dev/null; then
    syms="$(nm -D --defined-only "$libdir/libvoroterra.so" | awk '{ print $NF }')"
    others="$(printf '%s\n' "$syms" | grep -v '^vt_' | grep -v '^_init$\|^_fini$' || true)"
    internal="$(printf '%s\n' "$syms" | grep '^vt__' || true)"
    [ -z "$others" ] || fail "libvoroterra.so exports non-vt_ symbols: $(printf '%s' "$others" | tr '\n' ' ' | head -c 300)"
    [ -z "$internal" ] || fail "libvoroterra.so exports internal vt__ symbols: $(printf '%s' "$internal" | tr '\n' ' ' | head -c 300)"
    # and all of it: every VT_API function of the installed headers
    declared="$(cat "$prefix"/include/voroterra.h "$prefix"/include/voroterra/*.h | tr '\n' ' ' |
        grep -oE 'VT_API[^;(]*\(' | grep -oE 'vt_[a-z0-9_]+ *\($' | tr -d ' (' | sort -u)"
    missing="$(comm -23 <(printf '%s\n' "$declared") <(printf '%s\n' "$syms" | sort -u))"
    [ -n "$declared" ] || fail "no VT_API declarations found in the installed headers"
    [ -z "$missing" ] || fail "libvoroterra.so lacks VT_API functions: $(printf '%s' "$missing" | tr '\n' ' ' | head -c 300)"
    soname="$(objdump -p "$libdir/libvoroterra.so" 2>/dev/null | awk '/SONAME/ { print $2 }')"
    [ -z "$soname" ] || [ -e "$libdir/$soname" ] || fail "SONAME $soname is not installed"
fi

# ---- the installed manual page renders cleanly --------------------------------------
if command -v groff >/dev/null; then
    if warn="$(groff -man -Tutf8 -ww -z "$prefix/share/man/man1/voroterra.1" 2>&1)" && [ -z "$warn" ]; then
        :
    else
        fail "groff warns about the installed voroterra.1: $warn"
    fi
    if command -v man >/dev/null; then
        man -l "$prefix/share/man/man1/voroterra.1" 2>/dev/null | grep -q "^EXIT STATUS" ||
            fail "man -l voroterra.1 shows no EXIT STATUS section"
    fi
else
    echo "install: groff not installed, manual page rendering not checked"
fi

finish
