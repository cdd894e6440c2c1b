#!/bin/sh
# An installed libhandpose and db_tools as a user would have them, nothing
# of the source tree: `make install DESTDIR=...` (the library, headers,
# programs, database, pkg-config file), `pip install .` into a fresh venv,
# then `db_tools estimate` from another directory finds the installed
# library through pkg-config and answers exactly as the build's does; a
# program compiled against the installed headers and pkg-config's flags
# runs, its configuration check accepted.
# Usage: tests/check_install.sh BUILD PYTHON (the build's venv: it renders
# the frames and gives the build's answer)
set -eu
BUILD=$1
PY=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
root=$(pwd)
stage=$tmp/stage
prefix=/usr/local

FRAMES=$tmp/frames
HP_BUILD=$BUILD "$PY" -m db_tools render --out "$FRAMES" --motion grasp --frames 12 --seed 3 > /dev/null
make --no-print-directory -s install DESTDIR="$stage" PREFIX=$prefix BUILD="$BUILD" > "$tmp/install.log"
for f in lib/libhandpose.so.0 lib/libhandpose.a lib/pkgconfig/libhandpose.pc include/handpose.h \
         include/handpose_stages.h include/hp_config.h bin/hp_sim share/handpose/hand.hpdb; do
    [ -e "$stage$prefix/$f" ] || { echo "check_install: make install did not install $prefix/$f"; exit 1; }
done
# the installed hp_config.h is the values the library was built with
grep -q '^#define HP_CONFIG_SEARCH_MAX_K 256$' "$stage$prefix/include/hp_config.h" ||
    { echo "check_install: the installed hp_config.h lacks the build's HP_CONFIG_SEARCH_MAX_K"; exit 1; }

export PKG_CONFIG_PATH="$stage$prefix/lib/pkgconfig" PKG_CONFIG_SYSROOT_DIR="$stage"
unset HP_LIB HP_LIBHANDPOSE HP_BUILD || true

# a program built against the installed headers and flags
printf '%s\n' '#include <stdio.h>' '#include <handpose.h>' 'int main(void) {' \
    '    int st = hp_config_check(HP_CONFIG_SIGNATURE);' \
    '    printf("%s %zu\n", hp_strerror(st), hp_pose_workspace_size());' '    return st != HP_OK; }' > "$tmp/p.c"
# shellcheck disable=SC2046
cc -std=c99 $(pkg-config --cflags libhandpose) "$tmp/p.c" -o "$tmp/p" $(pkg-config --libs libhandpose)
LD_LIBRARY_PATH="$stage$prefix/lib" "$tmp/p" > "$tmp/p.out" || { echo "check_install: $(cat "$tmp/p.out")"; exit 1; }

# db_tools installed from the tree into a fresh venv, run from elsewhere
"$PY" -m venv "$tmp/venv"
"$tmp/venv/bin/pip" install -q --disable-pip-version-check "$root" > "$tmp/pip.log" 2>&1 ||
    { tail -5 "$tmp/pip.log"; echo "check_install: pip install . failed"; exit 1; }
cd "$tmp"
lib=$("$tmp/venv/bin/python" -c 'from db_tools import paths; print(paths.library())')
case $lib in
    "$stage$prefix"/lib/libhandpose.so*) ;;
    *) echo "check_install: db_tools found $lib, not the installed library"; exit 1 ;;
esac
"$tmp/venv/bin/db_tools" estimate --db "$stage$prefix/share/handpose/hand.hpdb" --frames "$FRAMES" \
    --out "$tmp/installed.csv"
cd "$root"
HP_BUILD=$BUILD "$PY" -m db_tools estimate --db "$BUILD/hand.hpdb" --frames "$FRAMES" --out "$tmp/built.csv" > /dev/null
cmp -s "$tmp/installed.csv" "$tmp/built.csv" ||
    { echo "check_install: the installed library's estimates differ from the build's"; exit 1; }
echo "check_install: installed library, headers, pkg-config file and db_tools (pip install .) answer as the" \
    "build does ($(($(wc -l < "$tmp/built.csv") - 1)) frames)"
