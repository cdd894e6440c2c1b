#!/bin/sh
# mkimage.sh - the wrist unit's root filesystem, as an initramfs and as a
# read-only squashfs, byte for byte reproducible (fixed timestamps and
# owners, sorted archive).
#
#   sh board/mkimage.sh OUT CROSS_BUILD DB CONFIG [EXTRA_DIR]
#
# OUT: where rootfs/, initramfs.cpio.gz, rootfs.squashfs and SHA256SUMS go;
# CROSS_BUILD: the aarch64 build (build/aarch64-linux-gnu); DB, CONFIG: the
# database and hp_wrist configuration installed; EXTRA_DIR: copied over the
# root as it is (the board test adds its files so).
set -eu
OUT=$1 CROSS=$2 DB=$3 CONFIG=$4 EXTRA=${5:-}
HERE=$(cd "$(dirname "$0")" && pwd)
DEBS=$HERE/../build/board/debs
EPOCH=${SOURCE_DATE_EPOCH:-$(git -C "$HERE" log -1 --format=%ct 2>/dev/null || echo 0)}
ROOT=$OUT/rootfs

say() { echo "image: $*"; }

mkdir -p "$DEBS"
if ! ls "$DEBS"/busybox-static_*_arm64.deb >/dev/null 2>&1; then
    say "fetching busybox-static:arm64"
    (cd "$DEBS" && apt-get download busybox-static:arm64 >/dev/null)
fi

rm -rf "$ROOT"
mkdir -p "$ROOT"
for d in bin sbin usr/bin usr/sbin usr/share/handpose etc/handpose etc/init.d lib proc sys dev tmp run var/log \
         sys/kernel/config; do
    mkdir -p "$ROOT/$d"
done

# busybox and its applet links (made here, not at boot, so the image is complete)
TMP=$OUT/tmp.busybox
rm -rf "$TMP" && mkdir -p "$TMP"
dpkg -x "$DEBS"/busybox-static_*_arm64.deb "$TMP"
cp "$TMP/bin/busybox" "$ROOT/bin/busybox"
rm -rf "$TMP"
qemu-aarch64-static "$ROOT/bin/busybox" --list-full | LC_ALL=C sort | while read -r app; do
    [ "$app" = bin/busybox ] && continue
    [ -e "$ROOT/$app" ] || ln -s /bin/busybox "$ROOT/$app"
done

# our programs, stripped, and the shared libraries they need
for p in hp_wrist hp_sim hp_calibrate; do
    aarch64-linux-gnu-strip -o "$ROOT/usr/bin/$p" "$CROSS/$p"
done
libdir=/lib/aarch64-linux-gnu
mkdir -p "$ROOT$libdir"
cp -L /lib/ld-linux-aarch64.so.1 "$ROOT/lib/ld-linux-aarch64.so.1"
need() { aarch64-linux-gnu-readelf -d "$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'; }
todo="$ROOT/usr/bin/hp_wrist $ROOT/usr/bin/hp_sim $ROOT/usr/bin/hp_calibrate ${EXTRA_BINS:-}"
while [ -n "$todo" ]; do
    next=""
    for f in $todo; do
        for lib in $(need "$f"); do
            [ -e "$ROOT$libdir/$lib" ] && continue
            src=""
            for d in /lib/aarch64-linux-gnu /usr/lib/aarch64-linux-gnu /usr/aarch64-linux-gnu/lib; do
                [ -e "$d/$lib" ] && { src="$d/$lib"; break; }
            done
            [ -n "$src" ] || { echo "image: $lib (needed by $f) not found" >&2; exit 1; }
            aarch64-linux-gnu-strip --strip-unneeded -o "$ROOT$libdir/$lib" "$(readlink -f "$src")"
            next="$next $ROOT$libdir/$lib"
        done
    done
    todo=$next
done

install -m 0644 "$DB" "$ROOT/usr/share/handpose/hand.hpdb"
# the record of a full check, made here: on the board's read-only root it
# spares hp_db_open the derived-section checks (docs/database.md)
"${PYTHON:-$HERE/../build/venv/bin/python}" -m db_tools check "$ROOT/usr/share/handpose/hand.hpdb" \
    --record "$ROOT/usr/share/handpose/hand.hpdb.checked" >/dev/null
install -m 0644 "$CONFIG" "$ROOT/etc/handpose/hand.ini"
install -m 0755 "$HERE/rootfs/init" "$ROOT/init"
install -m 0755 "$HERE/rootfs/hp_wrist.sh" "$ROOT/etc/init.d/hp_wrist"
# hp_wrist runs as its own user (uid and gid 100), its devices given to its
# group by init and mdev (etc/mdev.conf), only the log directory its own
printf 'root:x:0:0:root:/:/bin/sh\nhpwrist:x:100:100:hp_wrist:/var/log:/bin/false\n' > "$ROOT/etc/passwd"
printf 'root:x:0:\nhpwrist:x:100:\n' > "$ROOT/etc/group"
install -m 0644 "$HERE/rootfs/mdev.conf" "$ROOT/etc/mdev.conf"
[ -n "$EXTRA" ] && cp -a "$EXTRA/." "$ROOT/"

# the same bytes every time: owners, modes, times
find "$ROOT" -type d -exec chmod 0755 {} +
find "$ROOT" -exec touch -h -d "@$EPOCH" {} +
# (SQUASHFS_ONLY: the Raspberry Pi's card has its own small initramfs, board/rpi_image.py)
if [ -z "${SQUASHFS_ONLY:-}" ]; then
    (cd "$ROOT" && find . | LC_ALL=C sort | cpio --quiet -o -H newc -R 0:0 --reproducible) | gzip -9 -n > "$OUT/initramfs.cpio.gz"
fi
rm -f "$OUT/rootfs.squashfs"
# (SQUASHFS_COMP: the emulated Pi's test card takes gzip, faster to make than xz)
env -u SOURCE_DATE_EPOCH mksquashfs "$ROOT" "$OUT/rootfs.squashfs" -quiet -noappend -all-root -comp "${SQUASHFS_COMP:-xz}" \
    -mkfs-time "$EPOCH" -all-time "$EPOCH" -processors 1 >/dev/null
if [ -z "${SQUASHFS_ONLY:-}" ]; then
    (cd "$OUT" && sha256sum initramfs.cpio.gz rootfs.squashfs > SHA256SUMS)
    say "$OUT/initramfs.cpio.gz $(stat -c %s "$OUT/initramfs.cpio.gz") bytes, $OUT/rootfs.squashfs $(stat -c %s "$OUT/rootfs.squashfs") bytes"
else
    (cd "$OUT" && sha256sum rootfs.squashfs > SHA256SUMS)
    say "$OUT/rootfs.squashfs $(stat -c %s "$OUT/rootfs.squashfs") bytes"
fi
