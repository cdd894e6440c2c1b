#!/usr/bin/env python3
"""make board-bench: the product's answer on the board's CPU, counted in
instructions.

Boots the firmware image (the full default database) in
qemu-system-aarch64 -M virt -cpu cortex-a53 -smp 1 with -icount
shift=0,align=off,sleep=off: every guest instruction advances the guest's
clock by exactly 1 ns, so a time the guest measures is an instruction
count (1 ms = 1 million instructions), repeatable to 0.02 %. In the guest,
hp_sim answers 60 held-out 720x480 frames with the paper's rule, the mean
of the 10 best and the product's answer, and times its own stages and the
database's opening; bench/hp_stages splits the product's frame into
features, search, per-part ranking and blend; hp_wrist runs the same frames and reports its
frame-to-commands figures; hp_calibrate fits a 90-frame calibration
recording; then hp_wrist runs 60 s of guest time from the camera at 30 fps
(vivid, looped back and fed the same frames) and the driver counts the
frames hp_wrist did not take in time. Writes bench/board.json (for comparison across
commits) and prints the table of docs/benchmarks.md.
"""
import argparse
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from board_test import kernel, module_subset, sh  # noqa: E402  the same Debian kernel and helpers
from db_tools import accuracy, render  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

# name -> hp_sim's flags
ANSWERS = {"paper": ["--paper"], "mean of 10": ["--blend", "10", "--blend-mean", "--no-parts"], "product": []}

RUN = """#!/bin/sh
# the board benchmark (board/board_bench.py): hp_sim's and hp_wrist's own
# timings, which under -icount shift=0 are instruction counts
cd /test
echo "BENCH-BEGIN $(uname -m)"
{answers}
/test/hp_stages --db /usr/share/handpose/hand.hpdb /test/frames | sed 's/^/BENCH stages /'
{paths}{robots}hp_wrist --config /test/hand.ini --source file:/test/frames --no-gpio --can-log /tmp/can.log 2> /tmp/wrist.err
echo "BENCH wrist $(tail -n 1 /tmp/wrist.err)"
hp_calibrate --db /usr/share/handpose/hand.hpdb --out /tmp/me.ini /test/calibration 2> /tmp/cal.err
echo "BENCH calibrate $(grep ' s$' /tmp/cal.err | tail -n 1)"
# keeping up: the camera at 30 fps (vivid, its output looped back to its
# capture, fed the held-out frames over and over) for {keepup} s of guest
# time, hp_wrist on the full database; the driver counts the frames it
# had to overwrite because hp_wrist had not taken the one before
node() {{ for n in /sys/class/video4linux/*; do grep -q "$1" "$n/name" && echo "/dev/${{n##*/}}"; done | head -n 1; }}
# until the feed has converted its frames and streams (at most 30 s)
streaming() {{ i=0; while ! grep -q streaming "$1" && [ $i -lt 300 ]; do sleep 0.1; i=$((i + 1)); done; }}
if modprobe vivid n_devs=1 node_types=0x101 num_inputs=1 input_types=0x2; then
    cap=$(node vid-cap)
    out=$(node vid-out)
    sed 's/^fps = .*/fps = 30/' /test/hand.ini > /tmp/keepup.ini
    frames=""
    for i in $(seq 1 40); do frames="$frames /test/frames/*.ppm"; done
    /test/v4l2_feed "$cap" "$out" 1 $frames 2> /tmp/feed.err &
    feed=$!
    streaming /tmp/feed.err
    hp_wrist --config /tmp/keepup.ini --source "v4l2:$cap" --no-gpio --can-log /tmp/can2.log 2> /tmp/keepup.err &
    wrist=$!
    sleep {keepup}
    kill -TERM $wrist
    wait $wrist
    kill $feed
    echo "BENCH keepup $(tail -n 1 /tmp/keepup.err)"
    if [ -f /test/robot-profile.ini ]; then
        # the same through the capsule hand's profile, driving a robot hand from the robots' database
        /test/v4l2_feed "$cap" "$out" 1 $frames 2> /tmp/feed2.err &
        feed=$!
        streaming /tmp/feed2.err
        hp_wrist --config /test/robot-profile.ini --source "v4l2:$cap" --no-gpio --can-log /tmp/can3.log \
            2> /tmp/keepup2.err &
        wrist=$!
        sleep {keepup}
        kill -TERM $wrist
        wait $wrist
        kill $feed
        echo "BENCH keepup-profile-robot $(tail -n 1 /tmp/keepup2.err)"
    fi
else
    echo "BENCH keepup: no vivid"
fi
# hp_wrist from files again (after the keep-ups: their figures without USB), with a Dynamixel chain of 16
# servos on the bus too: the board's cdc_acm to an ACM gadget on
# dummy_hcd played by dxl_gadget (as board_test's), frames at 30 fps on the guest's clock
d=/sys/kernel/config/usb_gadget/dxl
if modprobe configfs && mount -t configfs configfs /sys/kernel/config && modprobe dummy_hcd &&
    modprobe libcomposite && modprobe usb_f_acm && modprobe cdc-acm && mkdir -p $d/strings/0x409 $d/configs/c.1 \
    $d/functions/acm.usb0 && ln -s $d/functions/acm.usb0 $d/configs/c.1/ && ls /sys/class/udc > $d/UDC; then
    sleep 1
    /test/dxl_gadget /dev/ttyGS$(cat $d/functions/acm.usb0/port_num) $(seq 0 15) > /tmp/dxl.log 2>&1 &
    chain=$!
    hp_wrist --config /test/hand-dynamixel.ini --source file:/test/frames --realtime --no-gpio --can-log /tmp/can4.log \
        2> /tmp/wrist-dxl.err
    kill $chain
    echo "BENCH wrist-dynamixel $(tail -n 1 /tmp/wrist-dxl.err)"
    echo "" > $d/UDC
else
    echo "BENCH wrist-dynamixel: no ACM gadget"
fi
echo "BENCH-END"
"""


def held_out_frames(dest, n=60):
    """n frames of the reported suite's first motion (a hand not in the database)."""
    src = accuracy.render_suite(ROOT / "build" / "accuracy") / accuracy.SUITE[0][0]
    dest.mkdir(parents=True)
    for f in sorted(src.glob("frame*.ppm"))[:n]:
        shutil.copy2(f, dest / f.name)


def calibration_frames(dest):
    """The on-spec calibration recording of the suite's first hand (90 frames)."""
    src = ROOT / "build" / "accuracy-offspec" / "on-spec"
    accuracy.render_suite(src, offspec="on-spec")
    shutil.copytree(src / accuracy.SUITE[0][0] / "calibration", dest)


# Every path a user runs, on the frames of the database's family and of a
# second one: (family, answer, format, budget) -> hp_stages flags; a
# family's profile is hp_calibrate's on that hand's own recording.
FAMILIES = ("capsule", "mesh")
PATHS = [(fam, how, fmt, budget) for fam in FAMILIES for how in ("box", "profile") for fmt in ("yuyv", "rgb")
         for budget in ("default", "none")]


def path_flags(fam, how, fmt, budget):
    return ((["--profile", f"/test/{fam}.ini"] if how == "profile" else []) + (["--yuyv"] if fmt == "yuyv" else []) +
            (["--budget", "0", "--each-frame"] if budget == "none" else []))


def family_frames(dest, fam, n=60):
    """n frames of the family suite's first motion (docs/accuracy.md, "Hand
    families"), and its hand's calibration recording beside them."""
    src = accuracy.render_suite(ROOT / "build" / "accuracy-families" / fam, offspec="on-spec", family=fam)
    seq = src / accuracy.SUITE[0][0]
    dest.mkdir(parents=True)
    for f in sorted(seq.glob("frame*.ppm"))[:n]:
        shutil.copy2(f, dest / f.name)
    return seq / "calibration"


def parse(console):
    out = {}
    for line in console.replace("\r", "").splitlines():
        m = re.match(r"BENCH path (\w+) (\w+) (\w+) (\w+) stage (\w+) median_us ([-\d.]+) p99_us ([-\d.]+) "
                     r"max_us ([-\d.]+)", line)
        if m:  # thousands of instructions -> millions
            key = " ".join(m.group(1, 2, 3, 4))
            out.setdefault("paths", {}).setdefault(key, {})[m.group(5)] = {
                k: round(float(v) / 1000, 3) for k, v in zip(("median", "p99", "max"), m.group(6, 7, 8))}
        m = re.match(r"BENCH path (\w+) (\w+) (\w+) (\w+) frame \d+ work (\d+) cut \d features_us ([\d.]+) "
                     r"estimate_us ([\d.]+)", line)
        if m:  # the unbounded search's frames: what a unit of work costs (fitted below)
            out.setdefault("_frames", []).append((int(m.group(5)), float(m.group(7))))
        m = re.match(r"BENCH path (\w+) (\w+) (\w+) (\w+) work median (\d+) p99 (\d+) max (\d+) cut (\d+)", line)
        if m:
            key = " ".join(m.group(1, 2, 3, 4))
            out.setdefault("paths", {}).setdefault(key, {})["work"] = {
                k: int(v) for k, v in zip(("median", "p99", "max", "cut"), m.group(5, 6, 7, 8))}
        m = re.match(r"BENCH answer (.+?): hp_sim: (\d+) frames, ([\d.]+) ms/frame \(features ([\d.]+) ms, "
                     r"search ([\d.]+) ms\); database opened in ([\d.]+) ms", line)
        if m:
            out[m.group(1)] = {"frames": int(m.group(2)), "frame": float(m.group(3)),
                               "features": float(m.group(4)), "search": float(m.group(5)),
                               "open": float(m.group(6))}
        m = re.match(r"BENCH (wrist|wrist-dynamixel) hp_wrist: (\d+) frames.*processing median ([\d.]+) ms, "
                     r"p99 ([\d.]+) ms, max ([\d.]+) ms", line)
        if m:
            out["hp_wrist" if m.group(1) == "wrist" else "hp_wrist, Dynamixel bus"] = {
                "frames": int(m.group(2)), "median": float(m.group(3)), "p99": float(m.group(4)),
                "max": float(m.group(5))}
        m = re.search(r"BENCH wrist-dynamixel .*; Dynamixel \S+ (\d+) goal writes, (\d+) reads, (\d+) of (\d+) servos "
                      r"answering.*write median (\d+) us, max (\d+) us", line)
        if m:
            out["Dynamixel bus"] = dict(zip(("goal writes", "reads", "answering", "servos", "write median",
                                             "write max"), map(int, m.groups())))
        m = re.match(r"BENCH (keepup|keepup-profile-robot) hp_wrist: (\d+) frames .*processing median ([\d.]+) ms, "
                     r"p99 ([\d.]+) ms, max ([\d.]+) ms; capture to command median ([\d.]+) ms, p99 ([\d.]+) ms, "
                     r"max ([\d.]+) ms; camera (\d+) frames taken, (\d+) dropped, ([\d.]+) a second", line)
        if m:
            g = [float(v) for v in m.groups()[1:]]
            out["keep-up" if m.group(1) == "keepup" else "keep-up, profile and robot"] = {
                "frames": int(g[0]), "processing": {"median": g[1], "p99": g[2], "max": g[3]},
                "capture to command": {"median": g[4], "p99": g[5], "max": g[6]},
                "camera frames": int(g[7]), "camera dropped": int(g[8]), "camera fps": g[9]}
        m = re.match(r"BENCH stages stage (\w+) median_us ([-\d.]+)", line)
        if m:  # thousands of instructions -> millions
            out.setdefault("product stages", {})[m.group(1)] = round(float(m.group(2)) / 1000, 3)
        m = re.match(r"BENCH robot (\S+) stage (\w+) median_us ([-\d.]+)", line)
        if m:
            out.setdefault("robots", {}).setdefault(m.group(1), {})[m.group(2)] = round(float(m.group(3)) / 1000, 3)
        m = re.match(r"BENCH calibrate hp_calibrate: .* from (\d+) still frames.*; ([\d.]+) s$", line)
        if m:
            out["hp_calibrate"] = {"still_frames": int(m.group(1)), "seconds": float(m.group(2))}
    frames = out.pop("_frames", [])
    if len(frames) > 10:  # the estimate's instructions against its search's work, every unbounded frame
        w, t = np.array(frames, dtype=float).T
        b, a = np.polyfit(w, t / 1000, 1)
        out["budget unit"] = {"frames": len(frames), "million instructions": round(float(a), 3),
                              "thousand instructions per unit": round(float(b * 1000), 3),
                              "largest residual": round(float(np.abs(t / 1000 - (a + b * w)).max()), 3)}
    return out


def table(r):
    lines = ["| answer | per frame, million aarch64 instructions (features + search) |", "|---|---:|"]
    for name in ANSWERS:
        if name in r:
            a = r[name]
            lines.append(f"| {name} | {a['frame']:.2f} ({a['features']:.2f} + {a['search']:.2f}) |")
    if "product stages" in r:
        st = r["product stages"]
        lines.append("| product, stage by stage (bench/hp_stages, medians): " +
                     ", ".join(f"{k} {st[k]:.2f}" for k in ("features", "search", "rank", "blend") if k in st) +
                     f" | {st.get('features', 0) + st.get('estimate', 0):.2f} |")
    base = r.get("robots", {}).get("none")
    for name, st in sorted(r.get("robots", {}).items()):
        if name != "none" and base:
            lines.append(f"| product with robot {name}'s joints: blend {st['blend']:.2f} (without: {base['blend']:.2f}) "
                         f"| {st['features'] + st['estimate']:.2f} (+{st['estimate'] - base['estimate']:.2f}) |")
    if "product" in r:
        lines.append(f"| opening the database (hp_db_open: CRC and derived checks) | {r['product']['open']:.0f} once |")
    if "hp_wrist" in r:
        w = r["hp_wrist"]
        lines.append(f"| hp_wrist, frame in hand to commands sent (product) | median {w['median']:.2f}, p99 "
                     f"{w['p99']:.2f}, max {w['max']:.2f} |")
    if "hp_wrist, Dynamixel bus" in r:
        w, d = r["hp_wrist, Dynamixel bus"], r.get("Dynamixel bus", {})
        lines.append(f"| the same with 16 Dynamixel servos on the bus too (cdc_acm; {d.get('goal writes')} goal "
                     f"writes, {d.get('reads')} Sync Reads, {d.get('answering')} of {d.get('servos')} answering; "
                     f"write() of a goal packet median {d.get('write median')} us) | median {w['median']:.2f}, "
                     f"p99 {w['p99']:.2f}, max {w['max']:.2f} |")
    for key, what in (("keep-up", ""), ("keep-up, profile and robot", ", through a profile, the Allegro hand")):
        if key in r:
            k = r[key]
            lines.append(f"| hp_wrist at 30 fps from the camera (vivid){what}, {k['frames']} frames: capture to "
                         f"command | median {k['capture to command']['median']:.2f}, p99 "
                         f"{k['capture to command']['p99']:.2f}, max {k['capture to command']['max']:.2f}; "
                         f"{k['camera dropped']} of {k['camera frames'] + k['camera dropped']} camera frames dropped |")
    if "hp_calibrate" in r:
        lines.append(f"| hp_calibrate, a 90-frame recording (mount and skin), process time | "
                     f"{r['hp_calibrate']['seconds'] * 1000:.0f} once |")
    if "budget unit" in r:
        u = r["budget unit"]
        lines.append(f"| the estimate against its search's work ({u['frames']} unbounded frames): a + b units | "
                     f"{u['million instructions']:.2f} + {u['thousand instructions per unit']:.3f} / 1000 units "
                     f"(largest residual {u['largest residual']:.2f}) |")
    return "\n".join(lines) + ("\n\n" + paths_table(r["paths"]) if "paths" in r else "")


def paths_table(paths):
    """Features + estimate per frame on every path: median / p99 / max."""
    lines = ["| frames | answer | format | budget | features | search, rank and blend | frame: median / p99 / max | "
             "search work (units): median / max, frames cut |", "|---|---|---|---|---:|---:|---:|---:|"]
    for fam, how, fmt, budget in PATHS:
        p = paths.get(f"{fam} {how} {fmt} {budget}")
        if not p or "features" not in p or "estimate" not in p:
            continue
        fe, es, w = p["features"], p["estimate"], p.get("work", {})
        lines.append(f"| {fam} | {how} | {fmt} | {budget} | {fe['median']:.2f} | {es['median']:.2f} | "
                     f"{fe['median'] + es['median']:.2f} / {p['frame']['p99']:.2f} / {p['frame']['max']:.2f} | "
                     f"{w.get('median', 0)} / {w.get('max', 0)}, {w.get('cut', 0)} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cross", default="build/aarch64-linux-gnu")
    ap.add_argument("--work", default="build/board-bench")
    ap.add_argument("--db", default="build/hand.hpdb")
    ap.add_argument("--robots-db", default="build/hand-robots.hpdb",
                    help="a database with robot sections (db_tools retarget): the blend each robot adds; "
                         "skipped when the file is not there")
    ap.add_argument("--json", default="bench/board.json")
    ap.add_argument("--timeout", type=int, default=3600)
    ap.add_argument("--keep-up", type=int, default=60, help="seconds of guest time hp_wrist runs from the camera")
    a = ap.parse_args()
    work, cross = ROOT / a.work, ROOT / a.cross
    kdir, ver = kernel(ROOT / "build" / "board")  # the board test's download, shared
    extra = work / "extra"
    shutil.rmtree(extra, ignore_errors=True)
    t = extra / "test"
    held_out_frames(t / "frames")
    calibration_frames(t / "calibration")
    for fam in FAMILIES:  # each family's frames and its hand's profile, fitted here against the same database
        rec = family_frames(t / f"frames-{fam}", fam)
        sh(str(ROOT / "build" / "hp_calibrate"), "--db", str(ROOT / a.db), "--out", str(t / f"{fam}.ini"), str(rec))
    paths = "".join(f"/test/hp_stages --db /usr/share/handpose/hand.hpdb {' '.join(path_flags(*p))} "
                    f"/test/frames-{p[0]} | sed 's/^/BENCH path {' '.join(p)} /'\n" for p in PATHS)
    answers = "\n".join(f'hp_sim --db /usr/share/handpose/hand.hpdb {" ".join(flags)} /test/frames > /dev/null '
                        f'2> /tmp/sim.err; echo "BENCH answer {name}: $(tail -n 1 /tmp/sim.err)"'
                        for name, flags in ANSWERS.items())
    robots = ""
    rdb = ROOT / a.robots_db
    if rdb.is_file():  # the same frames on the database with robots, without one and with each
        from db_tools import hpdb
        shutil.copy2(rdb, t / "hand-robots.hpdb")
        names = ["none"] + [r.name for r in hpdb.read(rdb, verify=False)[1]["robots"]]
        robots = "".join(f"/test/hp_stages --db /test/hand-robots.hpdb {'' if n == 'none' else '--robot ' + n} "
                         f"/test/frames | sed 's/^/BENCH robot {n} /'\n" for n in names)
    else:
        print(f"board-bench: no {rdb}: the robots' blend is not measured (docs/retargeting.md makes one)")
    if rdb.is_file():  # the keep-up through a profile with a robot: the Allegro hand on CAN, the capsule hand's profile
        cfg = (ROOT / "board" / "allegro-can.ini").read_text()
        cfg = cfg.replace("[pose]\n", "[pose]\ndb = /test/hand-robots.hpdb\n")
        cfg = cfg.replace("fps = 30\n", "fps = 30\nprofile = /test/capsule.ini\n", 1)
        (t / "robot-profile.ini").write_text(cfg)
    (t / "run").write_text(RUN.format(answers=answers, keepup=a.keep_up, robots=robots, paths=paths))
    shutil.copy2(cross / "hp_stages", t / "hp_stages")
    shutil.copy2(cross / "board" / "v4l2_feed", t / "v4l2_feed")
    shutil.copy2(cross / "board" / "dxl_gadget", t / "dxl_gadget")
    module_subset(kdir, ver, ["vivid", "configfs", "dummy_hcd", "libcomposite", "usb_f_acm", "cdc-acm"], extra)
    (t / "run").chmod(0o755)
    # the CAN hand's configuration; its can0 is not there, the frames go to --can-log
    shutil.copy2(ROOT / "board" / "can-hand-16.ini", t / "hand.ini")
    # and with its 16 channels on Dynamixel servos 0-15 too
    hand = (ROOT / "board" / "can-hand-16.ini").read_text()
    k = iter(range(16))
    hand = re.sub(r"^(\[channel [^\]]+\])$", lambda m: f"{m.group(1)}\ndynamixel_id = {next(k)}", hand, flags=re.M)
    (t / "hand-dynamixel.ini").write_text(hand + "\n[dynamixel]\nenabled = yes\ndevice = /dev/ttyACM0\n")
    sh("sh", ROOT / "board" / "mkimage.sh", work / "image", cross, ROOT / a.db, ROOT / "board" / "can-hand-16.ini",
       extra)
    cmd = ["qemu-system-aarch64", "-M", "virt", "-cpu", "cortex-a53", "-smp", "1", "-m", "2048", "-nographic",
           "-nic", "none", "-no-reboot", "-icount", "shift=0,align=off,sleep=off",
           "-kernel", str(kdir / "boot" / f"vmlinuz-{ver}"), "-initrd", str(work / "image" / "initramfs.cpio.gz"),
           "-append", "console=ttyAMA0 rdinit=/init hp.test panic=-1 quiet"]
    print("board-bench: booting " + " ".join(cmd[:14]) + " ...", flush=True)
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, errors="replace", stdin=subprocess.DEVNULL,
                       timeout=a.timeout)
    (work / "console.log").write_text(p.stdout)
    print(f"board-bench: the board powered off after {time.monotonic() - t0:.0f} s (console: {work / 'console.log'})")
    r = parse(p.stdout)
    if not all(k in r for k in list(ANSWERS) + ["product stages", "hp_wrist", "hp_calibrate", "keep-up"]):
        print("board-bench: FAILED: the guest did not report every figure (see the console)")
        return 1
    r["what"] = ("million aarch64 instructions (-icount shift=0: 1 ms of guest time = 1e6 instructions), "
                 "medians over 60 held-out 720x480 frames; open: once")
    Path(ROOT / a.json).write_text(json.dumps(r, indent=1, sort_keys=True) + "\n")
    print(table(r))
    return 0


if __name__ == "__main__":
    sys.exit(main())
