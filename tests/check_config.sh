#!/bin/sh
# Every compile-time knob of lib/hp_config.h out of its range must refuse
# to compile, naming the knob; the edges of each range must compile.
# With a library, also: a program compiled against other values than the
# library's is refused by hp_config_check, one with the same accepted.
# Usage: tests/check_config.sh CC [LIBRARY.a [RUNNER]]
set -u
CC=${1:-cc}
LIB=${2:-}
RUN=${3:-}
fail=0
src=lib/pose.c # includes handpose.h, hence hp_config.h and its checks

try() { # expect (ok|refused), then -D flags
    want=$1
    shift
    if out=$($CC -std=c99 -fsyntax-only -Ilib "$@" "$src" 2>&1); then got=ok; else got=refused; fi
    if [ "$got" != "$want" ]; then
        echo "check_config: $* expected to be $want, was $got"
        echo "$out" | head -3
        fail=1
    elif [ "$got" = refused ] && ! echo "$out" | grep -q "#error.*HP_CONFIG_"; then
        echo "check_config: $* refused without naming the knob:"
        echo "$out" | head -3
        fail=1
    fi
}

try ok
try refused -DHP_CONFIG_SEARCH_MAX_K=1
try ok -DHP_CONFIG_SEARCH_MAX_K=2
try ok -DHP_CONFIG_SEARCH_MAX_K=1024
try refused -DHP_CONFIG_SEARCH_MAX_K=1025
try refused -DHP_CONFIG_SEARCH_MAX_K=abc
try refused -DHP_CONFIG_MAX_WIDTH=15
try refused -DHP_CONFIG_MAX_HEIGHT=8193
try refused -DHP_CONFIG_MAX_WIDTH=4096 -DHP_CONFIG_MAX_HEIGHT=2048
try ok -DHP_CONFIG_MAX_WIDTH=4096 -DHP_CONFIG_MAX_HEIGHT=2047
try refused -DHP_CONFIG_MIN_HAND_AREA=0
try refused -DHP_CONFIG_EDGE_REGION_AREA=-1
try ok -DHP_CONFIG_EDGE_REGION_AREA=0
try refused -DHP_CONFIG_SEARCH_PROBES=65
try refused -DHP_CONFIG_SEARCH_PROBES=-1
try ok -DHP_CONFIG_SEARCH_PROBES=0
try refused -DHP_CONFIG_SEARCH_AVX512=2
try refused -DHP_CONFIG_POSE_K=0
try refused -DHP_CONFIG_POSE_K=300
try ok -DHP_CONFIG_SEARCH_MAX_K=512 -DHP_CONFIG_POSE_K=300
try refused -DHP_CONFIG_PARTS_CANDIDATES=0
try refused -DHP_CONFIG_SEARCH_MAX_K=32 -DHP_CONFIG_PARTS_CANDIDATES=64 -DHP_CONFIG_POSE_K=32
try ok -DHP_CONFIG_SEARCH_MAX_K=32
try refused -DHP_CONFIG_PARTS_OTHERS_Q8=257
try ok -DHP_CONFIG_PARTS_OTHERS_Q8=0
if [ -n "$LIB" ]; then
    tmp=$(mktemp -d)
    printf '%s\n' '#include "handpose.h"' \
        'int main(void) { return hp_config_check(HP_CONFIG_SIGNATURE) == HP_OK ? 0 : 3; }' > "$tmp/p.c"
    link() { $CC -std=c99 -Ilib "$@" "$tmp/p.c" "$LIB" -lm -o "$tmp/p"; }
    if ! link || ! $RUN "$tmp/p"; then
        echo "check_config: a program with the library's own values was refused by hp_config_check"
        fail=1
    fi
    for d in -DHP_CONFIG_SEARCH_MAX_K=128 -DHP_CONFIG_MAX_WIDTH=1024 -DHP_CONFIG_POSE_BUDGET=0; do
        link "$d" && $RUN "$tmp/p"
        if [ $? != 3 ]; then
            echo "check_config: a program compiled with $d was not refused by hp_config_check"
            fail=1
        fi
    done
    rm -rf "$tmp"
fi
[ $fail = 0 ] && echo "check_config: every out-of-range knob refused, every edge compiles${LIB:+, other values refused at run time}"
exit $fail
