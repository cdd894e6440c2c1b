#!/bin/sh
# The shared library exports exactly what the public headers declare with
# HP_API (lib/handpose.h, the product, and lib/handpose_stages.h, the
# stages), nothing internal; and the product header stays small.
# Usage: tests/check_symbols.sh NM LIBRARY.so
set -u
NM=${1:-nm}
LIB=${2:-build/libhandpose.so}
PRODUCT_MAX=30 # handpose.h's symbols at most: the product's calls
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

declared() { # the names of a header's HP_API declarations, one per line
    sed -n 's/^HP_API [^(\[]*[ *]\(hp_[a-z0-9_]*\)[(\[].*/\1/p' "$1" | sort
}
declared lib/handpose.h > "$tmp/product"
declared lib/handpose_stages.h > "$tmp/stages"
sort -u "$tmp/product" "$tmp/stages" > "$tmp/declared"
# (a sanitized build adds the sanitizers' own markers: not ours)
"$NM" -D --defined-only "$LIB" | awk '$2 ~ /^[TDRBV]$/ && $3 !~ /^__(odr_asan|asan|ubsan|sancov)/ { print $3 }' |
    sort -u > "$tmp/exported"

fail=0
if [ ! -s "$tmp/exported" ]; then
    echo "check_symbols: $NM found no symbols in $LIB"
    exit 1
fi
extra=$(comm -13 "$tmp/declared" "$tmp/exported")
missing=$(comm -23 "$tmp/declared" "$tmp/exported")
both=$(comm -12 "$tmp/product" "$tmp/stages")
if [ -n "$extra" ]; then
    echo "check_symbols: $LIB exports symbols no public header declares with HP_API:" $extra
    fail=1
fi
if [ -n "$missing" ]; then
    echo "check_symbols: declared with HP_API but not exported by $LIB:" $missing
    fail=1
fi
if [ -n "$both" ]; then
    echo "check_symbols: declared in both headers:" $both
    fail=1
fi
n=$(wc -l < "$tmp/product")
if [ "$n" -gt "$PRODUCT_MAX" ]; then
    echo "check_symbols: lib/handpose.h declares $n symbols, more than the product's $PRODUCT_MAX"
    fail=1
fi
[ $fail = 0 ] && echo "check_symbols: $(wc -l < "$tmp/exported") exported = $n in handpose.h + $(wc -l < "$tmp/stages") in handpose_stages.h"
exit $fail
