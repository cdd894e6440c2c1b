#!/usr/bin/env python3
"""make image BOARD=rpi-zero2w: an SD card image for the Raspberry Pi Zero 2 W
(docs/board.md), built without root and byte for byte reproducible.

    build/image/rpi-zero2w.img   MBR, sized to a power of two:
      1  FAT32 "HPBOOT" (64 MiB): the Pi's boot firmware (Debian's
         raspi-firmware, non-free-firmware), config.txt, cmdline.txt, the
         Debian arm64 kernel (its uncompressed Image), the Zero 2 W's device
         tree with our devices (board/rpi/hp-wrist-overlay.dts.in applied),
         the initramfs (busybox, the board's modules, board/rpi/init)
      2  the read-only root (squashfs, board/mkimage.sh: hp_wrist, the
         database, the configuration)
      3  ext4 "hplog" (32 MiB): the session log and what hp_wrist writes

The kernel and its modules are the virt board's (board_test.kernel: Debian
bookworm's linux-image-arm64); raspi-firmware is fetched by name with a
private apt source list (the host's lists need not have non-free-firmware).
"""
import argparse
import gzip
import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from board_test import kernel, module_subset, sh  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
HERE = ROOT / "board" / "rpi"
DTB = "bcm2837-rpi-zero-2-w.dtb"
# what the initramfs loads, in order: the SD card, the root's and the log's
# file systems, the USB host (camera, Maestro), SPI and the CAN controller,
# the watchdog (reboot)
BOOT_MODULES = ["bcm2835", "squashfs", "crc32c_generic", "ext4", "vfat", "nls_cp437", "nls_ascii", "phy-generic", "dwc2",
                "spi-bcm2835", "mcp251x", "bcm2835_wdt"]
ROOT_MODULES = ["can", "can-raw", "uvcvideo", "usbhid", "hid-generic"]  # loaded later, as devices come
BOOT_MIB, LOG_MIB = 64, 32
LABEL_ID = 0x48505a32  # "HPZ2": the MBR's disk identifier, fixed
CONFIG_TXT = """\
# The wrist unit on a Raspberry Pi Zero 2 W (docs/board.md). The firmware
# loads Debian's 64-bit kernel and initramfs and the device tree below.
arm_64bit=1
enable_uart=1
kernel=vmlinuz
initramfs initrd.img followkernel
# The Zero 2 W's tree from Debian's kernel package, with the CAN HAT
# (MCP2515 on SPI0, 16 MHz, INT on GPIO 25), the deadman (GPIO 17,
# HP_DEADMAN) and the LED (GPIO 27, HP_LED) already in it: the overlay
# hp-wrist-overlay.dts is applied at build time, because Debian's trees have
# no symbols for the firmware's dtoverlay= to resolve.
device_tree={dtb}
"""
CMDLINE = "console=ttyS1,115200 rdinit=/init panic=10 quiet"


def epoch():
    e = os.environ.get("SOURCE_DATE_EPOCH")
    if e:
        return int(e)
    r = subprocess.run(["git", "-C", str(ROOT), "log", "-1", "--format=%ct"], capture_output=True, text=True)
    return int(r.stdout.strip() or 0)


def firmware(work):
    """Debian's raspi-firmware, unpacked: fetched by name through a private
    apt source list of bookworm's non-free-firmware component."""
    apt = work / "apt"
    debs = sorted(work.glob("raspi-firmware_*.deb"))
    if not debs:
        for d in ("lists/partial", "cache/archives/partial"):
            (apt / d).mkdir(parents=True, exist_ok=True)
        (apt / "sources.list").write_text("deb [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] "
                                          "http://deb.debian.org/debian bookworm non-free-firmware\n")
        opts = [f"-oDir::Etc::sourcelist={apt / 'sources.list'}", "-oDir::Etc::sourceparts=-",
                f"-oDir::State::Lists={apt / 'lists'}", f"-oDir::Cache={apt / 'cache'}", "-oAPT::Get::List-Cleanup=0"]
        print("image: fetching raspi-firmware (non-free-firmware) through a private apt source list", flush=True)
        sh("apt-get", *opts, "update", stdout=subprocess.DEVNULL)
        sh("apt-get", *opts, "download", "raspi-firmware", cwd=work, stdout=subprocess.DEVNULL,
           stderr=subprocess.DEVNULL)
        debs = sorted(work.glob("raspi-firmware_*.deb"))
    out = work / "raspi-firmware"
    if not out.exists():
        sh("dpkg", "-x", debs[-1], out)
    return out, debs[-1].name


def device_tree(kdir, ver, work):
    """The Zero 2 W's tree with our overlay applied (and the overlay's source
    as compiled)."""
    base = kdir / "usr" / "lib" / f"linux-image-{ver}" / "broadcom" / DTB
    phandle = sh("fdtget", base, "/soc/gpio@7e200000", "phandle", capture_output=True, text=True).stdout.strip()
    names = sh("fdtget", "-t", "s", base, "/soc/gpio@7e200000", "gpio-line-names", capture_output=True,
               text=True).stdout.split()
    if len(names) != 54:
        raise SystemExit(f"image: {base}: {len(names)} GPIO line names, not the BCM2837's 54")
    names[17], names[27] = "HP_DEADMAN", "HP_LED"
    src = (HERE / "hp-wrist-overlay.dts.in").read_text()
    src = src.replace("@GPIO_PHANDLE@", phandle).replace("@LINE_NAMES@", ", ".join(f'"{n}"' for n in names))
    dts, dtbo, dtb = work / "hp-wrist-overlay.dts", work / "hp-wrist-overlay.dtbo", work / DTB
    dts.write_text(src)
    sh("dtc", "-q", "-@", "-Wno-gpios_property", "-Wno-interrupts_property", "-I", "dts", "-O", "dtb", "-o", dtbo, dts)
    sh("fdtoverlay", "-i", base, "-o", dtb, dtbo)
    return dtb, dts


def cpio_gz(tree, out, t):
    """tree as a reproducible newc cpio, gzip -9 -n."""
    for p in [tree, *tree.rglob("*")]:
        os.utime(p, (t, t), follow_symlinks=False)
    names = sorted(str(p.relative_to(tree)) for p in tree.rglob("*"))
    data = subprocess.run(["cpio", "--quiet", "-o", "-H", "newc", "-R", "0:0", "--reproducible"], cwd=tree,
                          input=("\n".join(["."] + names) + "\n").encode(), capture_output=True, check=True).stdout
    with open(out, "wb") as f, gzip.GzipFile(fileobj=f, mode="wb", compresslevel=9, mtime=0) as g:
        g.write(data)


def initramfs(kdir, ver, busybox, work, t):
    """busybox, the boot modules and board/rpi/init."""
    tree = work / "initramfs"
    shutil.rmtree(tree, ignore_errors=True)
    for d in ("bin", "sbin", "proc", "sys", "dev", "root", "etc"):
        (tree / d).mkdir(parents=True)
    shutil.copy2(busybox, tree / "bin" / "busybox")
    for app in ("sh", "mount", "modprobe", "sleep", "cat", "echo", "switch_root", "ls", "dmesg"):
        (tree / "bin" / app).symlink_to("busybox")
    module_subset(kdir, ver, BOOT_MODULES, tree)
    (tree / "etc" / "modules-boot").write_text(" ".join(BOOT_MODULES) + "\n")
    shutil.copy2(HERE / "init", tree / "init")
    (tree / "init").chmod(0o755)
    out = work / "initrd.img"
    cpio_gz(tree, out, t)
    return out


def fat(files, mib, out, t):
    """A FAT32 file system of mib MiB holding files ({name: path})."""
    out.unlink(missing_ok=True)
    sh("mkfs.vfat", "-F", "32", "-n", "HPBOOT", "-i", f"{LABEL_ID:08x}", "--invariant", "-C", out, str(mib * 1024),
       stdout=subprocess.DEVNULL)
    env = {**os.environ, "MTOOLS_SKIP_CHECK": "1", "SOURCE_DATE_EPOCH": str(t), "TZ": "UTC"}
    for name, path in sorted(files.items()):
        os.utime(path, (t, t))
        sh("mcopy", "-i", out, "-m", path, f"::{name}", env=env)


def ext4(mib, out, t):
    out.unlink(missing_ok=True)
    env = {**os.environ, "E2FSPROGS_FAKE_TIME": str(t)}
    uuid = "48505a32-6c6f-6700-0000-000000000003"
    sh("mkfs.ext4", "-q", "-F", "-L", "hplog", "-U", uuid, "-E", f"hash_seed={uuid},root_owner=100:100",
       "-m", "0", out, f"{mib}M", env=env)


def card(parts, out):
    """parts [(path, MiB, type, bootable)] after a 1 MiB gap, an MBR with a
    fixed identifier, the whole rounded up to a power of two."""
    used = 1 + sum(m for _, m, _, _ in parts)
    total = (1 << (used - 1).bit_length()) << 20
    out.unlink(missing_ok=True)
    with open(out, "wb") as f:
        f.truncate(total)
    lines = ["label: dos", f"label-id: 0x{LABEL_ID:08x}", "unit: sectors", ""]
    start = 2048
    for _, mib, kind, boot in parts:
        lines.append(f"start={start}, size={mib * 2048}, type={kind}" + (", bootable" if boot else ""))
        start += mib * 2048
    sh("sfdisk", "-q", out, input="\n".join(lines) + "\n", text=True)
    start = 2048
    with open(out, "r+b") as f:
        for path, mib, _, _ in parts:
            data = Path(path).read_bytes()
            if len(data) > mib << 20:
                raise SystemExit(f"image: {path} is larger than its {mib} MiB partition")
            f.seek(start * 512)
            f.write(data)
            start += mib * 2048
    return total


def build(out, cross, db, config, work, extra=None, comp="xz"):
    """The card image at out; returns its SHA256. comp: the root's squashfs
    compression (the test card's gzip is quicker to make)."""
    work.mkdir(parents=True, exist_ok=True)
    t = epoch()
    kdir, ver = kernel(ROOT / "build" / "board")  # the virt board's download, shared
    fw, fw_deb = firmware(work)
    # the root: board/mkimage.sh's, with the board's modules and a /boot to mount partition 1 on
    root_extra = work / "root-extra"
    shutil.rmtree(root_extra, ignore_errors=True)
    (root_extra / "boot").mkdir(parents=True)
    if extra:
        shutil.copytree(extra, root_extra, dirs_exist_ok=True, symlinks=True)
    module_subset(kdir, ver, BOOT_MODULES + ROOT_MODULES, root_extra)
    env = {**os.environ, "SQUASHFS_ONLY": "1", "SQUASHFS_COMP": comp}
    sh("sh", ROOT / "board" / "mkimage.sh", work / "root", cross, db, config, root_extra, env=env)
    squash = work / "root" / "rootfs.squashfs"
    dtb, dts = device_tree(kdir, ver, work)
    initrd = initramfs(kdir, ver, work / "root" / "rootfs" / "bin" / "busybox", work, t)
    boot = work / "boot"
    shutil.rmtree(boot, ignore_errors=True)
    boot.mkdir()
    (boot / "config.txt").write_text(CONFIG_TXT.format(dtb=DTB))
    (boot / "cmdline.txt").write_text(CMDLINE + "\n")
    files = {"config.txt": boot / "config.txt", "cmdline.txt": boot / "cmdline.txt",
             "vmlinuz": kdir / "boot" / f"vmlinuz-{ver}", "initrd.img": initrd, DTB: dtb,
             "hp-wrist-overlay.dts": dts}
    for name in ("bootcode.bin", "start.elf", "fixup.dat"):  # the Pi 3 family's boot stages
        files[name] = fw / "usr" / "lib" / "raspi-firmware" / name
    lic = fw / "usr" / "share" / "doc" / "raspi-firmware" / "copyright"
    if lic.exists():
        files["LICENCE.raspi-firmware"] = lic
    fat(files, BOOT_MIB, work / "boot.vfat", t)
    ext4(LOG_MIB, work / "log.ext4", t)
    root_mib = -(-squash.stat().st_size // (4 << 20)) * 4
    total = card([(work / "boot.vfat", BOOT_MIB, "c", True), (squash, root_mib, "83", False),
                  (work / "log.ext4", LOG_MIB, "83", False)], out)
    sha = hashlib.sha256(out.read_bytes()).hexdigest()
    (out.parent / (out.name + ".sha256")).write_text(f"{sha}  {out.name}\n")
    print(f"image: {out} {total} bytes ({total >> 20} MiB: boot {BOOT_MIB}, root {root_mib}, log {LOG_MIB}), "
          f"kernel {ver}, firmware {fw_deb}, sha256 {sha}", flush=True)
    return sha


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="build/image/rpi-zero2w.img")
    ap.add_argument("--cross", default="build/aarch64-linux-gnu")
    ap.add_argument("--db", default="build/hand.hpdb")
    ap.add_argument("--config", default="board/rpi-zero2w.ini")
    ap.add_argument("--work", default="build/rpi")
    a = ap.parse_args()
    out = ROOT / a.out
    out.parent.mkdir(parents=True, exist_ok=True)
    build(out, ROOT / a.cross, ROOT / a.db, ROOT / a.config, ROOT / a.work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
