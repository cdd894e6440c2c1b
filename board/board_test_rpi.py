#!/usr/bin/env python3
"""make board-test BOARD=rpi-zero2w: the Raspberry Pi Zero 2 W card on the
emulated Pi (qemu-system-aarch64 -M raspi3b, the BCM2837 family).

A test card is built as make image BOARD=rpi-zero2w builds the real one
(board/rpi_image.py; the full default database and board/rpi-zero2w.ini;
its root compressed with gzip rather than xz, to be made sooner),
with the virt board's test files added to its root (board_test.test_files:
frames, a 3,000-entry database, the virtual drivers' modules, gpio-sim). QEMU
cannot run the Pi's boot firmware (start.elf), so the kernel, the device
tree and the initramfs are taken out of the card's FAT partition (mtools)
and given to QEMU, with the card on the SD controller; the console is the
mini UART (ttyS1, the second -serial). Two boots:

1. the card's devices (board/test/run-rpi): the root, boot and log
   partitions mounted from the card, the GPIO line names of the card's tree,
   the LED line driven by hp_wrist through libgpiod on the bcm2835 driver and
   read back, a USB device enumerated on the DWC2 host, the CAN overlay's
   MCP2515 probed on SPI0; then the virt board's checks of the virtual
   drivers on this kernel (vcan, vivid, the FunctionFS Maestro on dummy_hcd,
   gpio-sim; board/test/run without its unit tests);
2. under -icount shift=0,sleep=off (1 guest instruction = 1 ns; the four
   emulated cores share that one virtual 1 GHz): hp_wrist at 30 fps from
   the camera (vivid, looped back) on the full default database for KEEPUP
   seconds of guest time; the frames the driver had to drop because
   hp_wrist had not taken the previous one are counted, and must be at most
   10 % of those the camera gave (its four emulated cores share one
   virtual 1 GHz, so the feeder and vivid take hp_wrist's time).
"""
import argparse
import os
import re
import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import board_test as bt  # noqa: E402
import rpi_image  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def boot_files(card, dest):
    """vmlinuz, initrd.img, the tree and cmdline.txt out of the card's FAT
    partition (at sector 2048), as the firmware would load them."""
    dest.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "MTOOLS_SKIP_CHECK": "1"}
    for f in ("vmlinuz", "initrd.img", rpi_image.DTB, "cmdline.txt"):
        bt.sh("mcopy", "-o", "-i", f"{card}@@{2048 * 512}", f"::{f}", dest / f, env=env)
    return dest


def boot(files, card, extra_args, timeout, log, icount=False):
    cmd = ["qemu-system-aarch64", "-M", "raspi3b", "-m", "1024", "-nographic", "-monitor", "none", "-no-reboot",
           "-kernel", str(files / "vmlinuz"), "-dtb", str(files / rpi_image.DTB), "-initrd",
           str(files / "initrd.img"), "-append", (files / "cmdline.txt").read_text().strip() + " hp.test " +
           extra_args, "-drive", f"if=sd,format=raw,file={card}", "-serial", "null", "-serial", "stdio",
           "-usb"]
    if icount:
        cmd += ["-icount", "shift=0,sleep=off"]
    else:  # a USB device for the DWC2 host to enumerate (not in the timed run: QEMU's DWC2 model's
        cmd += ["-device", "usb-kbd"]  # polling of it costs the guest's time)
    print("board-test: booting " + " ".join(cmd[:4]) + (" -icount shift=0,sleep=off" if icount else "") + " ...",
          flush=True)
    return bt.run_qemu(cmd, timeout, log, "the Pi rebooted")


def check_rpi(console):
    fails = []
    if "RPI-BEGIN" not in console or "RPI-END" not in console:
        fails.append("the Pi's checks did not run to their end")
    want = ["rpi:root-squashfs-ro", "rpi:boot-partition", "rpi:log-partition-writable", "rpi:gpio-line-names",
            "rpi:gpiochip0-bcm2835", "rpi:led-by-hp_wrist", "rpi:usb-device-on-dwc2", "rpi:can-overlay-mcp2515"]
    got = dict(re.findall(r"^HPTEST (rpi:\S+) (PASS|FAIL)\r?$", console, re.M))
    for w in want:
        if got.get(w) != "PASS":
            fails.append(f"{w} {got.get(w, 'did not run')}")
    m = re.search(r"^RPI-BEGIN (.*?)\r?$", console, re.M)
    print(f"board-test: {m.group(1) if m else 'no model'}; the Pi's own checks: "
          f"{sum(v == 'PASS' for v in got.values())} of {len(want)} passed", flush=True)
    return fails


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cross", default="build/aarch64-linux-gnu")
    ap.add_argument("--work", default="build/board-rpi")
    ap.add_argument("--db", default="build/hand.hpdb")
    ap.add_argument("--timeout", type=int, default=1200)
    ap.add_argument("--keep-up", type=int, default=10, help="seconds of guest time of the 30 fps run")
    a = ap.parse_args()
    work, cross = ROOT / a.work, ROOT / a.cross
    kdir, ver = bt.kernel(ROOT / "build" / "board")
    extra = work / "extra"
    shutil.rmtree(extra, ignore_errors=True)
    extra.mkdir(parents=True)
    bt.module_subset(kdir, ver, bt.MODULES, extra)
    truth = bt.test_files(ROOT / "build" / "board", cross, extra)
    t = extra / "test"
    shutil.copy2(bt.gpio_sim(ROOT / "build" / "board", ver), t / "gpio-sim.ko")
    shutil.move(t / "run", t / "run-board")
    shutil.copy2(ROOT / "board" / "test" / "run-rpi", t / "run")
    (t / "run").chmod(0o755)
    for b in (t / "bin").glob("test_*"):  # the unit tests run on the virt board, not here
        b.unlink()
    cfg = (ROOT / "board" / "rpi-zero2w.ini").read_text()  # the card's own config, on the full database
    (t / "keepup.ini").write_text(cfg.replace("interface = can0", "interface = vcan9"))
    (t / "keepup-seconds").write_text(f"{a.keep_up}\n")
    card = work / "card.img"
    rpi_image.build(card, cross, ROOT / a.db, ROOT / "board" / "rpi-zero2w.ini", work / "build", extra=extra,
                    comp="gzip")
    files = boot_files(card, work / "boot")
    _, console = boot(files, card, "", a.timeout, work / "console.log")
    fails = check_rpi(console) + bt.check(console, truth, unit_tests=False)
    _, console2 = boot(files, card, "hp.keepup", min(a.timeout, 300), work / "console-keepup.log", icount=True)
    kf, _ = bt.check_keepup(console2, a.keep_up)
    return bt.report(fails + kf)


if __name__ == "__main__":
    sys.exit(main())
