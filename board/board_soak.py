#!/usr/bin/env python3
"""make board-soak MINUTES=N: hp_wrist for N minutes in the emulated board,
every output live, with faults on a schedule, checked from outside.

hp_wrist runs at 30 fps from vivid (its output looped back to its capture,
fed the held-out frames), sends on vcan0, drives a Maestro played by a
FunctionFS gadget, reads a gpio-sim deadman and drives its LED, and records
its session log. Every 20 s cycle: the camera unbound from its driver and
bound again, the Maestro unplugged from the UDC and plugged back, vcan0
taken down and up, the deadman released and pressed again. The guest
samples hp_wrist's resident memory and open descriptors from /proc at the
start of every cycle (all devices up).

Checks (the host's, on the console):
- memory and descriptors flat after warm-up: over the second half of the
  cycles (from the third at least), the anonymous memory (heap, stacks)
  grows by at most 256 KiB and the descriptor count not at all; the
  resident set, file-backed pages included, is reported beside it;
- the status frames on vcan0 never stop for longer than the watchdog (200
  ms) plus a frame, except once per CAN-down fault, for at most its second;
- no target moves faster than its channel's limit (max_speed, or the ramp
  speed while ramping), over any span of 0.2 s, after any fault;
- the session log replays to one record per processed frame.
Writes build/board-soak/result.json.
"""
import argparse
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from board_test import MODULES, between, decode, gpio_sim, kernel, module_subset, sh, test_files  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CYCLE_S = 20

RUN = r"""#!/bin/sh
# the soak (board/board_soak.py)
cd /test
echo "SOAK-BEGIN"
modprobe can && modprobe can-raw && modprobe vcan && ip link add dev vcan0 type vcan && ip link set vcan0 up
node() { for n in /sys/class/video4linux/*; do grep -q "$1" "$n/name" && echo "/dev/${n##*/}"; done | head -n 1; }
modprobe vivid n_devs=1 node_types=0x101 num_inputs=1 input_types=0x2 || echo "SOAK-FAIL vivid"
feed() { # the held-out frames, over and over, into vivid's output
    while :; do /test/bin/v4l2_feed "$(node vid-cap)" "$(node vid-out)" 1 /test/frames/*.ppm 2>/dev/null || sleep 0.5; done
}
# the Maestro gadget
g=/sys/kernel/config/usb_gadget/maestro
modprobe configfs; mountpoint -q /sys/kernel/config || mount -t configfs configfs /sys/kernel/config
modprobe dummy_hcd && modprobe libcomposite && modprobe usb_f_fs && mkdir -p $g
echo 0x1ffb > $g/idVendor; echo 0x0089 > $g/idProduct
mkdir -p $g/strings/0x409 $g/configs/c.1 $g/functions/ffs.maestro
echo Pololu > $g/strings/0x409/manufacturer; echo "Micro Maestro 6" > $g/strings/0x409/product
ln -s $g/functions/ffs.maestro $g/configs/c.1/
mkdir -p /dev/ffs-maestro && mount -t functionfs maestro /dev/ffs-maestro
/test/bin/maestro_gadget /dev/ffs-maestro > /tmp/maestro.log 2>&1 &
sleep 0.5
udc=$(ls /sys/class/udc | head -n 1)
echo "$udc" > $g/UDC
# the deadman and LED
sim=/sys/kernel/config/gpio-sim/wrist
insmod /test/gpio-sim.ko && mkdir $sim && mkdir $sim/gpio-bank0 && echo 8 > $sim/gpio-bank0/num_lines &&
    mkdir $sim/gpio-bank0/line0 $sim/gpio-bank0/line1 && echo DEADMAN > $sim/gpio-bank0/line0/name &&
    echo LED > $sim/gpio-bank0/line1/name && echo 1 > $sim/live || echo "SOAK-FAIL gpio-sim"
chip=$(cat $sim/gpio-bank0/chip_name)
lines=/sys/devices/platform/$(cat $sim/dev_name)/$chip
sed -e "s/^chip = .*/chip = $chip/" /test/soak.ini > /tmp/soak.ini
/test/bin/can_sniff vcan0 > /tmp/can.log &
sniff=$!
feed &
feeder=$!
sleep 1
hp_wrist --config /tmp/soak.ini --source "v4l2:$(node vid-cap)" --record /tmp/soak.hplog 2> /tmp/wrist.err &
wrist=$!
# pressed (active low) once hp_wrist holds the line: its request pulls the
# input up, towards released, as a real switch's pull-up would
sleep 0.5
echo pull-down > $lines/sim_gpio0/pull
fault() { echo "SOAK-FAULT $(cut -d' ' -f1 /proc/uptime) $1"; }
cycles=$(( {seconds} / {cycle} ))
c=0
while [ $c -lt $cycles ]; do
    kib() { grep "^$1:" /proc/$wrist/status | tr -s ' ' | cut -d' ' -f2; }
    echo "SOAK-MEM $c $(kib VmRSS) $(ls /proc/$wrist/fd | wc -l) $(kib RssAnon) $(kib RssFile)"
    sleep 2
    fault camera-unbound; kill $feeder; echo vivid.0 > /sys/bus/platform/drivers/vivid/unbind
    sleep 2
    echo vivid.0 > /sys/bus/platform/drivers/vivid/bind; fault camera-bound; feed & feeder=$!
    sleep 3
    fault maestro-unplugged; echo "" > $g/UDC
    sleep 2
    echo "$udc" > $g/UDC; fault maestro-plugged
    sleep 2
    fault can-down; ip link set vcan0 down
    sleep 1
    ip link set vcan0 up; fault can-up
    sleep 2
    fault deadman-released; echo pull-up > $lines/sim_gpio0/pull
    sleep 2
    echo pull-down > $lines/sim_gpio0/pull; fault deadman-pressed
    sleep $(( {cycle} - 16 ))
    c=$((c + 1))
done
kill -TERM $wrist
wait $wrist
echo "SOAK-WRIST-EXIT $?"
kill $feeder $sniff 2>/dev/null
sleep 0.3
tail -n 1 /tmp/wrist.err | sed 's/^/SOAK-SUMMARY /'
grep -v "^hp_wrist: [0-9]* frames" /tmp/wrist.err | tail -n 40 | sed 's/^/SOAK-NOTE /'
echo "SOAK-REPLAY $(hp_wrist --config /tmp/soak.ini --replay /tmp/soak.hplog 2>/dev/null | wc -l)"
echo "CANDUMP-BEGIN"
cat /tmp/can.log
echo "CANDUMP-END"
echo "SOAK-END"
"""


def soak_config():
    """can-hand-16 on vcan0, its first six channels also on the Maestro, the gpio-sim lines."""
    ini = (ROOT / "board" / "can-hand-16.ini").read_text()
    ini = ini.replace("interface = can0", "interface = vcan0").replace("[pose]\n", "[pose]\ndb = /test/test.hpdb\n")
    out, k = [], 0
    for line in ini.splitlines():
        out.append(line)
        if line.startswith("[channel ") and k < 6:
            out += [f"maestro_channel = {k}", "us_min = 1000", "us_max = 2000"]
            k += 1
    text = "\n".join(out) + "\n"
    text = re.sub(r"\[gpio\][^\[]*", "", text)
    text += ("\n[maestro]\nenabled = yes\nserial_timeout_ms = 500\n\n[gpio]\nenabled = yes\nchip = gpiochip0\n"
             "deadman = DEADMAN\ndeadman_active = low\ndebounce_ms = 20\nled = LED\nled_active = high\n")
    return text


def limits(text):
    """Each channel's max_speed (units a second) and the ramp speed."""
    ramp = float(re.search(r"^ramp_speed = ([\d.]+)", text, re.M).group(1))
    speeds, cur = [], None
    for line in text.splitlines():
        if line.startswith("[channel "):
            speeds.append(None)
        m = re.match(r"max_speed = ([\d.]+)", line)
        if m and speeds:
            speeds[-1] = float(m.group(1))
    return ramp, speeds


def check(console, ini, minutes):
    import cantools
    fails, out = [], {}
    if "SOAK-END" not in console:
        fails.append("the soak did not run to its end")
    mem = [tuple(int(v) for v in m)
           for m in re.findall(r"^SOAK-MEM (\d+) (\d+) (\d+) (\d+) (\d+)\r?$", console, re.M)]
    out["memory"] = [{"cycle": c, "rss_kib": r, "fds": f, "anon_kib": a, "file_kib": fb} for c, r, f, a, fb in mem]
    # warm-up is the first half of the run (at least two cycles): the first
    # reconnects grow a thread's arena or stack once, and a file-backed page
    # of the database or a library is mapped when first touched; a leak
    # grows every cycle, so it shows in the second half as well
    steady = mem[max(2, len(mem) // 2):]
    if len(steady) < 2:
        fails.append(f"{len(mem)} memory samples: too short a soak to judge growth (at least 4 cycles)")
    else:
        growth = max(m[3] for m in steady) - steady[0][3]
        out["anon_growth_kib"] = growth
        out["rss_growth_kib"] = max(m[1] for m in steady) - steady[0][1]
        out["fds"] = sorted({m[2] for m in steady})
        if growth > 256:
            fails.append(f"anonymous memory grew {growth} KiB after warm-up (cycles {steady[0][0]}-{steady[-1][0]})")
        if len(out["fds"]) > 1:
            fails.append(f"open descriptors changed after warm-up: {out['fds']}")
    dbc = cantools.database.load_file(str(ROOT / "docs" / "handpose.dbc"))
    rows = decode(between(console, "CANDUMP-BEGIN", "CANDUMP-END") or [], dbc)
    faults = re.findall(r"^SOAK-FAULT ([\d.]+) (\S+)\r?$", console, re.M)
    n_can_down = sum(1 for _, f in faults if f == "can-down")
    gaps = [b["t"] - a["t"] for a, b in zip(rows, rows[1:])]
    big = [g for g in gaps if g > 0.2 + 1 / 30]
    out.update(status_frames=len(rows), largest_gap_s=round(max(gaps or [0]), 3), gaps_over_watchdog=len(big),
               can_down_faults=n_can_down)
    if len(big) > n_can_down or any(g > 1.0 + 0.5 for g in big):
        fails.append(f"status frames stopped {len(big)} times beyond the watchdog (largest {max(big):.3f} s), "
                     f"{n_can_down} CAN-down faults")
    ramp, speeds = limits(ini)
    # speed over spans of at least 0.2 s (6 frames): the sniffer's
    # timestamps are when it read a frame, not when hp_wrist computed it, and
    # their jitter would swamp a single 33 ms step; over 0.15 s it read a
    # limited target at 0.97-1.046 of its limit in five CI runs (the last
    # run's frames: 1.046 over 0.15 s, 1.025 over 0.2; over 0.3 s, 0.78, the
    # limited moves are shorter than that and a check there would miss a
    # limit exceeded by a fifth)
    worst, span = 0.0, 0.2
    j = 0
    for i, a in enumerate(rows):
        j = max(j, i + 1)
        while j < len(rows) and rows[j]["t"] - a["t"] < span:
            j += 1
        if j == len(rows):
            break
        b = rows[j]
        dt = b["t"] - a["t"]
        if dt > 2 * span:
            continue  # across a gap (CAN down) the ramp's distance is its speed times the gap
        for k, sp in enumerate(speeds):
            name = f"ch{k}"
            if name in a["targets"] and name in b["targets"]:
                lim = max(sp or ramp, ramp)
                worst = max(worst, abs(b["targets"][name] - a["targets"][name]) / (lim * dt + 0.02))
    out["fastest_move_of_limit"] = round(worst, 3)
    if worst > 1.05:
        fails.append(f"a target moved {worst:.2f} times its limit")
    m = re.search(r"^SOAK-SUMMARY hp_wrist: (\d+) frames", console, re.M)
    r = re.search(r"^SOAK-REPLAY (\d+)", console, re.M)
    frames, replayed = (int(m.group(1)) if m else -1), (int(r.group(1)) - 1 if r else -1)
    out.update(frames=frames, replayed=replayed, minutes=minutes)
    if frames <= 0 or replayed != frames:
        fails.append(f"the session log replays to {replayed} records for {frames} frames")
    w = re.search(r"SOAK-WRIST-EXIT (\d+)", console)
    if not w or w.group(1) != "0":
        fails.append("hp_wrist did not exit 0 on SIGTERM")
    return fails, out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cross", default="build/aarch64-linux-gnu")
    ap.add_argument("--work", default="build/board-soak")
    ap.add_argument("--minutes", type=float, default=3)
    a = ap.parse_args()
    work, cross, board = ROOT / a.work, ROOT / a.cross, ROOT / "build" / "board"
    kdir, ver = kernel(board)
    shutil.rmtree(work, ignore_errors=True)
    extra = work / "extra"
    extra.mkdir(parents=True)
    module_subset(kdir, ver, MODULES, extra)
    test_files(board, cross, extra)
    shutil.copy2(gpio_sim(board, ver), extra / "test" / "gpio-sim.ko")
    ini = soak_config()
    (extra / "test" / "soak.ini").write_text(ini)
    seconds = max(CYCLE_S, int(a.minutes * 60) // CYCLE_S * CYCLE_S)
    (extra / "test" / "run").write_text(RUN.replace("{seconds}", str(seconds)).replace("{cycle}", str(CYCLE_S)))
    (extra / "test" / "run").chmod(0o755)
    bins = " ".join(str(p) for p in sorted((extra / "test" / "bin").iterdir()))
    import os
    sh("sh", ROOT / "board" / "mkimage.sh", work / "image", cross, board / "test.hpdb",
       ROOT / "board" / "can-hand-16.ini", extra, env={**os.environ, "EXTRA_BINS": bins}, stdout=subprocess.DEVNULL)
    cmd = ["qemu-system-aarch64", "-M", "virt", "-cpu", "cortex-a53", "-smp", "2", "-m", "1024", "-nographic",
           "-nic", "none", "-no-reboot", "-kernel", str(kdir / "boot" / f"vmlinuz-{ver}"),
           "-initrd", str(work / "image" / "initramfs.cpio.gz"),
           "-append", "console=ttyAMA0 rdinit=/init hp.test panic=-1 quiet"]
    print(f"board-soak: {seconds} s of faults, booting ...", flush=True)
    t0 = time.monotonic()
    with open(work / "console.log", "w") as f:
        subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, timeout=seconds * 3 + 600)
    console = (work / "console.log").read_text(errors="replace").replace("\r", "")
    print(f"board-soak: the board powered off after {time.monotonic() - t0:.0f} s (console: {work / 'console.log'})")
    fails, out = check(console, ini, seconds / 60)
    out["failures"] = fails
    (work / "result.json").write_text(json.dumps(out, indent=1) + "\n")
    print(f"board-soak: {out.get('frames')} frames in {seconds} s, {out.get('status_frames')} status frames, "
          f"largest gap {out.get('largest_gap_s')} s ({out.get('gaps_over_watchdog')} over the watchdog, "
          f"{out.get('can_down_faults')} CAN-down faults); memory growth after warm-up "
          f"{out.get('anon_growth_kib')} KiB anonymous, {out.get('rss_growth_kib')} KiB resident, descriptors {out.get('fds')}; fastest target move "
          f"{out.get('fastest_move_of_limit')} of its limit; log replays to {out.get('replayed')} records")
    for f in fails:
        print(f"board-soak: FAILED: {f}")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
