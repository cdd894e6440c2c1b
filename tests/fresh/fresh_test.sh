#!/bin/sh
# fresh_test.sh - the README's two commands on really fresh Debian systems.
#
#   sh tests/fresh/fresh_test.sh WORKDIR RELEASE:COMMAND[,COMMAND...] ...
#   e.g. trixie:demo,check bookworm:demo
#
# For each release: a minimal root from Debian's own packages (mmdebstrap
# --variant=minbase) holding nothing but what a fresh server has (make, git,
# ca-certificates), this repository's committed HEAD cloned into it, and the
# README's commands run there exactly as written (`make demo`, `make
# check`), as root, in a chroot of their own mount namespace. The host's
# package-client settings are passed in as they are: the CA bundles and pip
# settings the environment names (a CA bundle file is copied in, since the
# root's own does not hold a site's CA). Nothing else of the host is.
# Fails when any command fails; each command's output is in
# WORKDIR/RELEASE-COMMAND.log and its time is printed.
set -eu

[ "$(id -u)" = 0 ] || { echo "fresh-test: needs root (mmdebstrap and chroot)" >&2; exit 2; }
[ $# -ge 2 ] || { echo "usage: fresh_test.sh WORKDIR RELEASE:COMMAND[,COMMAND] ..." >&2; exit 2; }
work=$1; shift
repo=$(git rev-parse --show-toplevel)
mkdir -p "$work"
work=$(cd "$work" && pwd)
failed=0
passed=0
summary=""

# the variables of the host's package clients, with CA bundle files copied
# into the root; prints them as NAME=VALUE lines
client_env() {
    root=$1
    for v in SSL_CERT_FILE REQUESTS_CA_BUNDLE CURL_CA_BUNDLE GIT_SSL_CAINFO PIP_CERT NODE_EXTRA_CA_CERTS; do
        eval "f=\${$v:-}"
        [ -n "$f" ] && [ -f "$f" ] || continue
        mkdir -p "$root/etc/fresh-test"
        cp "$f" "$root/etc/fresh-test/$v.pem"
        echo "$v=/etc/fresh-test/$v.pem"
    done
    env | grep -E '^PIP_(INDEX_URL|EXTRA_INDEX_URL|TRUSTED_HOST|DEFAULT_TIMEOUT|DISABLE_PIP_VERSION_CHECK|FIND_LINKS|RETRIES)=' || true
}

run_in_root() { # ROOT LOG COMMAND: the command in the clone, in the root
    root=$1 log=$2 cmd=$3
    # a mount namespace of its own: the root's mounts go when it ends
    unshare --mount --propagation private sh -c '
        root=$1
        mount -t proc proc "$root/proc"
        mount --rbind /dev "$root/dev"
        mount -t sysfs sys "$root/sys"
        mount -t tmpfs tmpfs "$root/tmp"
        exec chroot "$root" env -i HOME=/root LANG=C.UTF-8 TERM=dumb \
            PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
            $(cat "$root/etc/fresh-test/env") \
            sh -c "cd /root/libhandpose && $2"' sh "$root" "$cmd" > "$log" 2>&1 < /dev/null
}

for spec in "$@"; do
    rel=${spec%%:*}
    cmds=$(echo "${spec#*:}" | tr , ' ')
    root=$work/$rel
    rm -rf --one-file-system "$root" # never into a file system mounted there
    echo "fresh-test: $rel: a minimal root (mmdebstrap --variant=minbase, with make git ca-certificates)"
    t0=$(date +%s)
    if ! mmdebstrap --quiet --variant=minbase --include=make,git,ca-certificates "$rel" "$root" \
        > "$work/$rel-mmdebstrap.log" 2>&1; then
        echo "fresh-test: $rel: mmdebstrap failed:"; tail -n 20 "$work/$rel-mmdebstrap.log"
        failed=$((failed + 1)); summary="$summary\n  $rel: root FAILED"; continue
    fi
    cp /etc/resolv.conf "$root/etc/resolv.conf"
    mkdir -p "$root/etc/fresh-test"
    client_env "$root" > "$root/etc/fresh-test/env"
    git clone -q "$repo" "$root/root/libhandpose"
    echo "fresh-test: $rel: root ready in $(( $(date +%s) - t0 )) s; cloned $(git -C "$repo" rev-parse --short HEAD)"
    for c in $cmds; do
        log=$work/$rel-$c.log
        echo "fresh-test: $rel: make $c (log: $log)"
        t0=$(date +%s)
        if run_in_root "$root" "$log" "make $c"; then r=ok; passed=$((passed + 1)); else r=FAILED; failed=$((failed + 1)); fi
        dt=$(( $(date +%s) - t0 ))
        echo "fresh-test: $rel: make $c $r in $(( dt / 60 )) min $(( dt % 60 )) s; its last lines:"
        tail -n 40 "$log" | sed 's/^/    /'
        summary="$summary\n  $rel: make $c $r ($(( dt / 60 )) min $(( dt % 60 )) s)"
    done
    # the database a root built, for the board tests on the host (the same
    # commit's; they build one only when build/hand.hpdb is missing)
    [ -f "$root/root/libhandpose/build/hand.hpdb" ] && [ ! -f "$work/hand.hpdb" ] &&
        cp "$root/root/libhandpose/build/hand.hpdb" "$work/hand.hpdb"
    if [ "$failed" = 0 ] && [ -z "${FRESH_KEEP:-}" ]; then rm -rf --one-file-system "$root"; fi
done
printf "fresh-test:$summary\n"
echo "fresh-test: $passed passed, $failed failed"
[ "$failed" = 0 ]
