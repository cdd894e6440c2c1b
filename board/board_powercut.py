#!/usr/bin/env python3
"""make board-powercut: the session log through power cuts.

The emulated board gets a virtio disk with an ext4 file system (made here
with mkfs.ext4), mounted at /var/log as a real board's log partition would
be. hp_wrist runs at 30 fps (frames from files, paced on the clock) with
--record /var/log/session.hplog and its JSON lines on the console (--json -), which
carry the log's record count and how many of them a completed fdatasync
covers ("on_disk"). At a random moment the QEMU process is killed - the
power cut: whatever the guest's kernel had not written to the disk is
gone, as on the real board - and the board boots again: the file system
mounts (ext4's journal replays), hp_wrist --replay reads the log, and
hp_wrist appends to it again, cutting a torn tail first. CUTS times; a last
boot only checks.

Per cut: records lost beyond the last sync the console showed (must be 0:
those were on the disk), records lost in all (at most what the second
between two syncs wrote), whether a torn tail had to be cut, and that the
replay worked. Prints the table and writes build/board-powercut/result.json;
fails when a synced record is lost or a replay fails.
"""
import argparse
import json
import os
import random
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from board_test import kernel, module_subset, sh, test_files  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

RUN = r"""#!/bin/sh
# the power-cut test (board/board_powercut.py): mount the log's disk, say
# what the log holds, then record until the power goes
for m in virtio_mmio virtio_blk crc32c_generic ext4; do modprobe $m 2>/dev/null; done
for i in $(seq 1 50); do [ -b /dev/vda ] && break; sleep 0.1; done
if ! mount -t ext4 /dev/vda /var/log; then echo "PC-FAIL mount"; exit 1; fi
echo "PC-BOOT"
if [ -f /var/log/session.hplog ]; then
    hp_wrist --config /test/hand.ini --replay /var/log/session.hplog > /tmp/replay.csv 2> /tmp/replay.err
    echo "PC-REPLAY exit=$? rows=$(( $(wc -l < /tmp/replay.csv) - 1 ))"
    sed 's/^/PC-NOTE /' /tmp/replay.err
else
    echo "PC-REPLAY exit=0 rows=0 (no log yet)"
fi
if grep -q 'hp.pc=check' /proc/cmdline; then umount /var/log; echo "PC-CHECKED"; exit 0; fi
mkdir -p /tmp/frames
i=0
for n in $(seq 1 20); do for f in /test/frames/*.ppm; do
    ln -s "$f" /tmp/frames/$(printf 'f%05d.ppm' $i); i=$((i + 1))
done; done
echo "PC-RUN"
hp_wrist --config /test/hand.ini --source file:/tmp/frames --realtime --no-gpio --can-log /dev/null \
    --record /var/log/session.hplog --json - 2> /tmp/wrist.err
sed 's/^/PC-NOTE /' /tmp/wrist.err
echo "PC-ENDED"
"""


def qemu_cmd(kdir, ver, initrd, disk, check):
    return ["qemu-system-aarch64", "-M", "virt", "-cpu", "cortex-a53", "-smp", "2", "-m", "1024", "-nographic",
            "-nic", "none", "-no-reboot", "-kernel", str(kdir / "boot" / f"vmlinuz-{ver}"), "-initrd", str(initrd),
            "-drive", f"file={disk},if=none,format=raw,id=log,cache=writeback",
            "-device", "virtio-blk-device,drive=log",
            "-append", "console=ttyAMA0 rdinit=/init hp.test panic=-1 quiet" + (" hp.pc=check" if check else "")]


def one_boot(cmd, cut_after, timeout, log):
    """Boot; cut_after seconds after PC-RUN (None: let it end) kill QEMU.
    Returns the console text."""
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    lines, started = [], [None]

    def read():
        for raw in p.stdout:
            line = raw.decode("utf-8", "replace").rstrip("\r\n")
            lines.append(line)
            if line.startswith("PC-RUN") and started[0] is None:
                started[0] = time.monotonic()

    t = threading.Thread(target=read, daemon=True)
    t.start()
    t0 = time.monotonic()
    while p.poll() is None and time.monotonic() - t0 < timeout:
        if cut_after is not None and started[0] is not None and time.monotonic() - started[0] >= cut_after:
            p.kill()  # the power cut
            break
        time.sleep(0.02)
    if p.poll() is None:
        p.kill()
    p.wait()
    t.join(timeout=5)
    Path(log).write_text("\n".join(lines) + "\n")
    return lines


def last_counts(lines):
    """The last complete JSON line's log counts: (records, on_disk), or (0, 0)."""
    for line in reversed(lines):
        if line.startswith("{"):  # hp_wrist's JSON lines, straight to the console
            try:
                j = json.loads(line)
            except ValueError:
                continue  # cut in the middle of the line
            if "log" in j:
                return j["log"]["records"], j["log"]["on_disk"]
    return 0, 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cross", default="build/aarch64-linux-gnu")
    ap.add_argument("--work", default="build/board-powercut")
    ap.add_argument("--cuts", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=int, default=300, help="seconds a boot may take")
    a = ap.parse_args()
    work, cross = ROOT / a.work, ROOT / a.cross
    board = ROOT / "build" / "board"
    kdir, ver = kernel(board)
    shutil.rmtree(work, ignore_errors=True)
    extra = work / "extra"
    extra.mkdir(parents=True)
    module_subset(kdir, ver, ["virtio_mmio", "virtio_blk", "crc32c_generic", "ext4"], extra)
    test_files(board, cross, extra)  # the board test's programs, frames and configurations
    (extra / "test" / "run").write_text(RUN)
    (extra / "test" / "run").chmod(0o755)
    bins = " ".join(str(p) for p in sorted((extra / "test" / "bin").iterdir()))
    sh("sh", ROOT / "board" / "mkimage.sh", work / "image", cross, board / "test.hpdb",
       ROOT / "board" / "can-hand-16.ini", extra, env={**os.environ, "EXTRA_BINS": bins}, stdout=subprocess.DEVNULL)
    disk = work / "log.img"
    with open(disk, "wb") as f:
        f.truncate(64 << 20)
    sh("mkfs.ext4", "-q", "-F", "-L", "hplog", disk)
    rng = random.Random(a.seed)
    initrd = work / "image" / "initramfs.cpio.gz"
    rows, fails = [], []
    prev = None  # (records, on_disk) the console showed before the last cut
    for k in range(a.cuts + 1):
        check = k == a.cuts
        cut = None if check else rng.uniform(0.5, 6.0)
        lines = one_boot(qemu_cmd(kdir, ver, initrd, disk, check), cut, a.timeout, work / f"console-{k}.log")
        text = "\n".join(lines)
        if "PC-BOOT" not in text:
            fails.append(f"boot {k}: the log's file system did not mount (console-{k}.log)")
            break
        m = re.search(r"PC-REPLAY exit=(\d+) rows=(-?\d+)", text)
        replayed = int(m.group(2)) if m else 0
        if prev is not None:
            torn = any("damaged or cut record" in ln for ln in lines if ln.startswith("PC-NOTE"))
            row = {"cut": k, "after_s": round(last_cut, 2), "records_shown": prev[0], "on_disk_shown": prev[1],
                   "replayed": replayed, "lost_beyond_sync": max(0, prev[1] - replayed),
                   "lost": max(0, prev[0] - replayed), "torn_tail": torn,
                   "replay_ok": bool(m) and m.group(1) == "0"}
            rows.append(row)
            if row["lost_beyond_sync"]:
                fails.append(f"cut {k}: {row['lost_beyond_sync']} records lost that a sync had covered")
            if not row["replay_ok"]:
                fails.append(f"cut {k}: the replay failed (console-{k}.log)")
        if not check:
            if "PC-RUN" not in text:
                fails.append(f"boot {k}: hp_wrist did not start (console-{k}.log)")
                break
            prev, last_cut = last_counts(lines), cut
    print("| cut | after s | records shown | on disk shown | replayed | lost beyond sync | lost | torn tail |")
    print("|---:|---:|---:|---:|---:|---:|---:|---|")
    for r in rows:
        print(f"| {r['cut']} | {r['after_s']} | {r['records_shown']} | {r['on_disk_shown']} | {r['replayed']} | "
              f"{r['lost_beyond_sync']} | {r['lost']} | {'yes' if r['torn_tail'] else 'no'} |")
    summary = {"cuts": len(rows), "lost_beyond_sync": sum(r["lost_beyond_sync"] for r in rows),
               "lost": sum(r["lost"] for r in rows), "max_lost": max([r["lost"] for r in rows] or [0]),
               "torn_tails": sum(r["torn_tail"] for r in rows), "rows": rows, "failures": fails}
    (work / "result.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(f"board-powercut: {summary['cuts']} cuts; records lost beyond the last sync {summary['lost_beyond_sync']}, "
          f"lost in all {summary['lost']} (at most {summary['max_lost']} in one cut); torn tails cut "
          f"{summary['torn_tails']}")
    for f in fails:
        print(f"board-powercut: FAILED: {f}")
    return 1 if fails or len(rows) < a.cuts else 0


if __name__ == "__main__":
    sys.exit(main())
