#!/usr/bin/env python3
"""make board-test: the wrist unit's image booted in an emulated aarch64
board (qemu-system-aarch64 -M virt -cpu cortex-a53) on Debian's arm64
kernel, with real drivers in the loop.

Builds a test image (the firmware image plus /test: the cross-built unit
tests, a CAN listener, held-out frames, a small database, a config, and
the kernel modules it needs), boots it, and reads the console: every unit
test must pass on arm64; hp_wrist's frames on vcan0, read back through the
kernel's SocketCAN, are decoded with docs/handpose.dbc by cantools and must
follow the rendered motion; its session log must replay to them.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from db_tools import build, hand_model as hm, poses, render

ROOT = Path(__file__).resolve().parents[1]

MODULES = ["vcan", "can", "can-raw", "vivid", "configfs", "dummy_hcd", "libcomposite", "usb_f_fs", "usb_f_acm",
           "cdc-acm"]


def sh(*cmd, **kw):
    return subprocess.run([str(c) for c in cmd], check=True, **kw)


def kernel(work):
    """Debian's arm64 kernel package, unpacked, with modules.dep made here
    (the package has none)."""
    debs, kdir = work / "debs", work / "kernel"
    debs.mkdir(parents=True, exist_ok=True)
    dep = subprocess.run(["apt-cache", "depends", "linux-image-arm64:arm64"], capture_output=True, text=True,
                         check=True).stdout
    pkg = re.search(r"Depends: (linux-image-[0-9.]+-\d+-arm64)", dep).group(1)
    if not list(debs.glob(f"{pkg}_*.deb")):
        print(f"board-test: fetching {pkg}:arm64", flush=True)
        sh("apt-get", "download", f"{pkg}:arm64", cwd=debs, stdout=subprocess.DEVNULL)
    ver = pkg[len("linux-image-"):]
    if not (kdir / "lib" / "modules" / ver / "modules.dep").exists():
        shutil.rmtree(kdir, ignore_errors=True)
        sh("dpkg", "-x", next(debs.glob(f"{pkg}_*.deb")), kdir)
        sh("depmod", "-b", kdir, ver)
    return kdir, ver


def gpio_sim(work, ver):
    """gpio-sim.ko, built out of tree: the Debian kernel has neither it nor
    gpio-mockup. From Debian's linux-source (gpio-sim.c, gpiolib.h and
    irq_sim.c, whose irq_to_desc() is not exported: generic_handle_irq()
    does the same), the arm64 headers and the host's kbuild tools."""
    ko = work / "gpio-sim" / "gpio-sim.ko"
    if ko.exists():
        return ko
    debs, root = work / "debs", work / "kheaders"
    src_pkg = "linux-source-" + ".".join(ver.split(".")[:2])
    kb_pkg = "linux-kbuild-" + ".".join(ver.split(".")[:2])
    common = ver.rsplit("-", 1)[0] + "-common"
    pkgs = [f"linux-headers-{ver}:arm64", f"linux-headers-{common}", kb_pkg, src_pkg]
    for p in pkgs:
        if not list(debs.glob(p.split(":")[0] + "_*.deb")):
            print(f"board-test: fetching {p}", flush=True)
            sh("apt-get", "download", p, cwd=debs, stdout=subprocess.DEVNULL)
    shutil.rmtree(root, ignore_errors=True)
    for p in pkgs:
        sh("dpkg", "-x", next(debs.glob(p.split(":")[0] + "_*.deb")), root)
    hdr = root / "usr" / "src" / f"linux-headers-{ver}"
    mk = hdr / "Makefile"  # it includes the common part by absolute path
    mk.write_text(mk.read_text().replace("/usr/src/", f"{root}/usr/src/"))
    tree = work / "gpio-sim"
    shutil.rmtree(tree, ignore_errors=True)
    tree.mkdir()
    tarball = next((root / "usr" / "src").glob(f"{src_pkg}.tar.xz"))
    members = [f"{src_pkg}/drivers/gpio/gpio-sim.c", f"{src_pkg}/drivers/gpio/gpiolib.h",
               f"{src_pkg}/kernel/irq/irq_sim.c"]
    sh("tar", "-xJf", tarball, "-C", tree, "--strip-components=3", members[0], members[1])
    sh("tar", "-xJf", tarball, "-C", tree, "--strip-components=3", members[2])
    (tree / "gpio-sim.c").rename(tree / "gpio-sim-main.c")
    irq = (tree / "irq_sim.c").read_text()
    assert "handle_simple_irq(irq_to_desc(irqnum));" in irq
    (tree / "irq_sim.c").write_text(irq.replace("handle_simple_irq(irq_to_desc(irqnum));",
                                                "generic_handle_irq(irqnum);"))
    (tree / "Makefile").write_text("obj-m := gpio-sim.o\ngpio-sim-y := gpio-sim-main.o irq_sim.o\n")
    print("board-test: building gpio-sim.ko out of tree", flush=True)
    sh("make", "-s", "-C", hdr, f"M={tree}", "ARCH=arm64", "CROSS_COMPILE=aarch64-linux-gnu-", "modules",
       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return ko


def module_subset(kdir, ver, names, dest):
    """The named modules and what they depend on, under dest/lib/modules."""
    mdir = kdir / "lib" / "modules" / ver
    deps = {}
    for line in (mdir / "modules.dep").read_text().splitlines():
        path, _, rest = line.partition(":")
        deps[path] = rest.split()
    byname = {Path(p).name[:-3].replace("_", "-"): p for p in deps}
    want, todo = set(), [byname[n.replace("_", "-")] for n in names]
    while todo:
        p = todo.pop()
        if p not in want:
            want.add(p)
            todo += deps[p]
    out = dest / "lib" / "modules" / ver
    for p in sorted(want):
        (out / p).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(mdir / p, out / p)
    for f in ("modules.builtin", "modules.builtin.modinfo", "modules.order"):
        if (mdir / f).exists():
            shutil.copy2(mdir / f, out / f)
    sh("depmod", "-b", dest, ver)
    return sorted(want)


def test_files(work, cross, extra):
    """/test: programs, data, config, frames; returns the rendered truth."""
    t = extra / "test"
    (t / "bin").mkdir(parents=True)
    for b in sorted((cross / "tests").glob("test_*")) + sorted((cross / "tests" / "wrist").glob("test_*")):
        if b.is_file() and b.suffix != ".d":  # the test programs, not the compiler's dependency files
            sh("aarch64-linux-gnu-strip", "-o", t / "bin" / b.name, b)
    for tool in ("can_sniff", "v4l2_feed", "maestro_gadget", "dxl_gadget"):
        sh("aarch64-linux-gnu-strip", "-o", t / "bin" / tool, cross / "board" / tool)
    shutil.copy2(ROOT / "board" / "test" / "run", t / "run")
    shutil.copy2(ROOT / "board" / "test" / "keepup", t / "keepup")
    (t / "tests" / "wrist").mkdir(parents=True)
    shutil.copytree(ROOT / "tests" / "data", t / "tests" / "data")
    shutil.copy2(ROOT / "tests" / "wrist" / "session-v1.hplog", t / "tests" / "wrist")  # test_record's old log
    (t / "board").mkdir()
    for ini in (ROOT / "board").glob("*.ini"):
        shutil.copy2(ini, t / "board" / ini.name)
    cfg = (ROOT / "board" / "can-hand-16.ini").read_text()
    cfg = cfg.replace("interface = can0", "interface = vcan0").replace("[pose]\n", "[pose]\ndb = /test/test.hpdb\n")
    (t / "hand.ini").write_text(cfg)
    # the one-core keep-up boot's (board_test_rpi.py writes the Pi's own): no CAN interface, 30 fps
    (t / "keepup.ini").write_text(cfg.replace("interface = vcan0", "interface = vcan9"))
    (t / "keepup-seconds").write_text("10\n")
    cfg = (ROOT / "board" / "inmoov-maestro.ini").read_text()
    cfg = cfg.replace("[pose]\n", "[pose]\ndb = /test/test.hpdb\n").replace("fps = 30", "fps = 5")
    (t / "maestro.ini").write_text(cfg)
    # four servos of a chain on the board's cdc_acm (the test's gadget), 15 fps: 4 s of frames
    (t / "dynamixel.ini").write_text(
        "[camera]\nfps = 15\n[pose]\ndb = /test/test.hpdb\n[dynamixel]\nenabled = yes\ndevice = /dev/ttyACM0\n" +
        "".join(f"[channel {j}]\njoints = {j}\nmin = -10\nmax = 100\ndynamixel_id = {k + 1}\n"
                for k, j in enumerate(("index_mcp_flex", "index_pip_flex", "middle_pip_flex", "thumb_mcp_flex"))))
    db = work / "test.hpdb"
    if not db.exists():
        print("board-test: a 3,000-entry database", flush=True)
        build.build(db, entries=3000, n_shapes=2, n_mounts=2, seed=5, jobs=2, quiet=True)
    shutil.copy2(db, t / "test.hpdb")
    (t / "frames").mkdir()
    rng = np.random.default_rng(8)
    shape = build.shapes(1, seed=993)[0]
    truth = []
    for i, p in enumerate(poses.motion("grasp", 60, rng)):
        rgb, _ = render.render_frame(p, shape, render.Camera(), "medium", "checks", 3.0, rng)
        render.write_ppm(t / "frames" / f"f{i:03d}.ppm", rgb)
        truth.append(p)
    return np.array(truth)


def boot(kdir, ver, initrd, timeout, log, keepup=False):
    """The virt board with the test's image: two cores; keepup: one core
    under -icount shift=0,sleep=off (guest time is instructions) and
    hp.keepup, the keep-up run alone (board/test/keepup)."""
    cmd = ["qemu-system-aarch64", "-M", "virt", "-cpu", "cortex-a53", "-smp", "1" if keepup else "2", "-m", "1024",
           "-nographic", "-nic", "none", "-no-reboot", "-kernel", str(kdir / "boot" / f"vmlinuz-{ver}"),
           "-initrd", str(initrd),
           "-append", "console=ttyAMA0 rdinit=/init hp.test panic=-1 quiet" + (" hp.keepup" if keepup else "")]
    if keepup:
        cmd += ["-icount", "shift=0,align=off,sleep=off"]
    print("board-test: booting " + " ".join(cmd[:8]) + (" -icount shift=0 (the keep-up)" if keepup else "") + " ...",
          flush=True)
    return run_qemu(cmd, timeout, log, "the board powered off")


def run_qemu(cmd, timeout, log, ended):
    """QEMU with its console in log, killed after timeout seconds: (exit
    status or None when killed, the console), said on stdout."""
    t0 = time.monotonic()
    with open(log, "w") as f:
        try:
            p = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, timeout=timeout)
            code = p.returncode
        except subprocess.TimeoutExpired:
            code = None
    print(f"board-test: {ended if code is not None else 'TIMED OUT'} after {time.monotonic() - t0:.0f} s "
          f"(console: {log})", flush=True)
    return code, Path(log).read_text(errors="replace")


def check_keepup(console, seconds, most_dropped=0.10):
    """The keep-up run's figures (board/test/keepup) and its faults: the
    camera must have given its frames at about 30 a second (at least 25, by
    its own timestamps, and 10 a second of the run), hp_wrist must have
    taken all but most_dropped of them, and the run must end."""
    m = re.search(r"KEEPUP hp_wrist: (\d+) frames .*processing median ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms; "
                  r"capture to command median ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms; "
                  r"camera (\d+) frames taken, (\d+) dropped, ([\d.]+) a second", console)
    if not m:
        return ["the keep-up run reported nothing (see the console)"], None
    g = m.groups()
    r = {"frames": int(g[0]), "processing": [float(v) for v in g[1:4]], "capture to command": [float(v) for v in g[4:7]],
         "taken": int(g[7]), "dropped": int(g[8]), "camera_fps": float(g[9])}
    cpus = re.search(r"KEEPUP-BEGIN (\d+) cpus online", console)
    r["cpus"] = int(cpus.group(1)) if cpus else None
    # guest seconds and where the guest's time went, from /proc/uptime and /proc/stat's cpu line (USER_HZ 100)
    st = [re.search(rf"KEEPUP-STAT-{w} ([\d.]+) [\d.]+ cpu +([\d ]+)", console) for w in ("BEFORE", "AFTER")]
    if all(st):
        t = [float(x.group(1)) for x in st]
        c = [[int(v) for v in x.group(2).split()] for x in st]
        d = [b - a for a, b in zip(*c)]
        r["guest_seconds"] = round(t[1] - t[0], 2)
        names = ["user", "nice", "system", "idle", "iowait", "irq", "softirq"]
        tot = sum(d[:7]) or 1
        r["cpu_share"] = {n: round(v / tot, 3) for n, v in zip(names, d[:7])}
    print(f"board-test: keep-up, {r['cpus']} core(s), 30 fps for {seconds} s of guest time (-icount shift=0: ms = "
          f"million instructions): {r['frames']} frames; processing median {g[1]}, p99 {g[2]}, max {g[3]}; capture to "
          f"command median {g[4]}, p99 {g[5]}, max {g[6]}; camera frames {r['taken']} taken, {r['dropped']} dropped"
          + f" (the camera's own timestamps: {r['camera_fps']} a second)" +
          ("; the guest's time: " + ", ".join(f"{k} {v:.0%}" for k, v in r["cpu_share"].items() if v)
           if "cpu_share" in r else ""), flush=True)
    fails = []
    given = r["taken"] + r["dropped"]
    if "KEEPUP-END" not in console:
        fails.append("the keep-up run did not end")
    if r["camera_fps"] < 25:
        fails.append(f"the camera gave only {r['camera_fps']} frames a second (30 set)")
    elif given < 10 * seconds:
        fails.append(f"the camera gave only {given} frames in {seconds} s")
    elif r["dropped"] > most_dropped * given:
        fails.append(f"hp_wrist did not take {r['dropped']} of the camera's {given} frames in time")
    return fails, r


def between(text, a, b):
    m = re.search(re.escape(a) + r"\r?\n(.*?)" + re.escape(b), text, re.S)
    return m.group(1).replace("\r", "").splitlines() if m else None


def decode(dump, dbc):
    """candump lines to loops: a status and the targets after it."""
    rows, cur = [], None
    for line in dump:
        mm = re.match(r"^\((\d+\.\d{6})\) vcan0 ([0-9A-F]{3})#([0-9A-F]*)$", line.strip())
        if not mm:
            continue
        msg = dbc.get_message_by_frame_id(int(mm.group(2), 16))
        sig = msg.decode(bytes.fromhex(mm.group(3)), decode_choices=False)
        if msg.name == "HP_STATUS":
            cur = {"status": sig, "targets": {}, "t": float(mm.group(1))}
            rows.append(cur)
        elif cur is not None:
            cur["targets"].update(sig)
    return rows


MCP = (4, 7, 10, 13)  # can-hand-16's finger MCP channels


def follows(rows, truth):
    """Correlation of the finger MCP targets with the truth, frame by frame,
    after the start ramp."""
    got = np.array([[r["targets"][f"ch{k}"] for k in MCP] for r in rows]).mean(1)
    want = truth[:, [hm.JOINTS.index(f"{f}_mcp_flex") for f in ("index", "middle", "ring", "little")]].mean(1)
    return float(np.corrcoef(got[10:], want[10:])[0, 1])


def dtw_corr(got, want):
    """Correlation of two sequences along their dynamic-time-warping path:
    whether got rises and falls with want when frames are dropped or
    repeated unevenly (a free-running capture under emulation)."""
    n, m = len(got), len(want)
    d = np.full((n + 1, m + 1), np.inf)
    d[0, 0] = 0
    cost = np.abs(got[:, None] - want[None, :])
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            d[i, j] = cost[i - 1, j - 1] + min(d[i - 1, j], d[i, j - 1], d[i - 1, j - 1])
    i, j, path = n, m, []
    while i > 0 and j > 0:
        path.append((i - 1, j - 1))
        k = int(np.argmin([d[i - 1, j - 1], d[i - 1, j], d[i, j - 1]]))
        i, j = (i - 1, j - 1) if k == 0 else (i - 1, j) if k == 1 else (i, j - 1)
    p = np.array(path[::-1])
    return float(np.corrcoef(got[p[:, 0]], want[p[:, 1]])[0, 1])


def check_v4l2(console, truth, dbc):
    fails = []
    m = re.search(r"HPTEST-WRIST2-EXIT (\d+)", console)
    if not m or m.group(1) != "0":
        fails.append("hp_wrist on V4L2 did not exit 0 on SIGTERM")
    rows = decode(between(console, "CANDUMP2-BEGIN", "CANDUMP2-END") or [], dbc)
    if not rows:
        return fails + ["no CAN frames from the V4L2 run"]
    st = [r["status"] for r in rows]
    tracking = [r for r in rows if r["status"]["tracking"]]
    lost = [k for k, s in enumerate(st) if s["camera_lost"]]
    print(f"board-test: V4L2 run: {len(rows)} status frames, {len(tracking)} tracking, "
          f"{len(lost)} with camera_lost, last safe_pose={st[-1]['safe_pose']}")
    first_lost = lost[0] if lost else len(rows)
    got = np.array([np.mean([r["targets"][f"ch{k}"] for k in MCP]) for r in rows[:first_lost]
                    if r["status"]["tracking"]])  # the first feed, before the unplug
    want = truth[:, [hm.JOINTS.index(f"{f}_mcp_flex") for f in ("index", "middle", "ring", "little")]].mean(1)
    corr = dtw_corr(got, want) if len(got) >= len(want) else -1
    print(f"board-test: V4L2 run: finger MCP targets against the fed grasp: r = {corr:.3f} along the time warp "
          "(a constant gives about 0.6)")
    if corr < 0.85:
        fails.append(f"the targets from captured frames do not follow the fed motion (r = {corr:.3f})")
    if not lost:
        fails.append("the disconnect was not reported (camera_lost)")
    elif not any(not s["camera_lost"] for s in st[lost[0] + 1:]):
        fails.append("the camera did not come back after the re-plug")
    else:  # tracking again after the re-plug is reported, not required (see docs/board.md)
        back = sum(s["tracking"] for s in st[lost[0] + 1:])
        print(f"board-test: V4L2 run: {back} tracking frames after the re-plug")
    if not st[-1]["safe_pose"]:
        fails.append("SIGTERM did not end in the safe pose")
    # the heartbeat goes on while the camera is gone (frames may be dropped
    # when the queue is full, by design: count what arrived)
    # between consecutive status frames of the same outage (there may be two:
    # see docs/board.md on the re-plug race)
    gaps = [b["t"] - a["t"] for a, b in zip(rows, rows[1:])
            if a["status"]["camera_lost"] and b["status"]["camera_lost"]]
    if gaps:
        rate = 1 / float(np.median(gaps))
        print(f"board-test: V4L2 run: status frames while the camera was lost: {rate:.1f} per second "
              f"(longest gap {max(gaps) * 1e3:.0f} ms)")
        if rate < 10:
            fails.append(f"the heartbeat fell to {rate:.1f} Hz while the camera was lost")
    return fails


def check(console, truth, unit_tests=True):
    """The console's verdicts (unit_tests: the unit tests must have run: not
    on the Raspberry Pi, board_test_rpi.py)."""
    import cantools
    fails = []
    results = re.findall(r"^HPTEST (\S+) (PASS|FAIL)\r?$", console, re.M)
    units = [r for r in results if r[0].startswith("unit:")]
    if "HPTEST-BEGIN" not in console or "HPTEST-END" not in console:
        fails.append("the test did not run to its end")
    if unit_tests and len(units) < 20:
        fails.append(f"only {len(units)} unit tests ran")
    fails += [f"{n} failed" for n, r in results if r != "PASS"]
    m = re.search(r"HPTEST-WRIST-EXIT (\d+)", console)
    if not m or m.group(1) != "0":
        fails.append("hp_wrist on vcan0 did not exit 0")
    dbc = cantools.database.load_file(str(ROOT / "docs" / "handpose.dbc"))
    rows = decode(between(console, "CANDUMP-BEGIN", "CANDUMP-END") or [], dbc)
    live = [r for r in rows if not r["status"]["safe_pose"]]
    print(f"board-test: {len(units)} unit tests; {len(rows)} status frames read back from vcan0 "
          f"({len(live)} for frames, {len(rows) - len(live)} on the way to the safe pose)")
    if len(live) != len(truth):
        fails.append(f"{len(live)} frames on vcan0, {len(truth)} rendered")
    else:
        corr = follows(live, truth)
        print(f"board-test: finger MCP targets on vcan0 against the rendered grasp: r = {corr:.3f}")
        if not corr > 0.8:
            fails.append(f"the CAN targets do not follow the motion (r = {corr:.3f})")
        if [r["status"]["sequence"] for r in rows] != [k % 256 for k in range(len(rows))]:
            fails.append("status sequence numbers skip")
    replay = [r for r in between(console, "REPLAY-BEGIN", "REPLAY-END") or [] if r[:1].isdigit()]
    if len(replay) != len(truth):
        fails.append(f"the session log replays to {len(replay)} records, not {len(truth)}")
    return (fails + check_v4l2(console, truth, dbc) + check_maestro(console) + check_dynamixel(console) +
            check_gpio(console, dbc))


def check_gpio(console, dbc):
    """Deadman and LED through gpio-sim: released holds, pressed follows
    (ramping in), released again holds; the LED flashes briefly while
    released and is steadily on while running."""
    fails = []
    m = re.search(r"HPTEST-WRIST5-EXIT (\d+)", console)
    if not m or m.group(1) != "0":
        fails.append("hp_wrist with GPIO did not exit 0")
    rows = [r for r in decode(between(console, "CANDUMP5-BEGIN", "CANDUMP5-END") or [], dbc)
            if not r["status"]["safe_pose"]]
    en = [r["status"]["enabled"] for r in rows]
    print(f"board-test: GPIO run: {len(rows)} frames, enabled pattern " +
          "".join("E" if e else "." for e in en))
    if not (en and not en[0] and any(en) and not en[-1]):
        fails.append("the deadman was not released, pressed and released as the test pulled it")
    for a, b in zip(rows, rows[1:]):
        if not b["status"]["enabled"] and b["targets"] != a["targets"]:
            fails.append("targets moved while the deadman was released")
            break
    first = en.index(1) if 1 in en else None
    if first is not None and first + 3 < len(rows):
        steps = [abs(rows[k + 1]["targets"][f"ch{c}"] - rows[k]["targets"][f"ch{c}"])
                 for k in range(first, first + 3) for c in range(16)]
        if max(steps) > 60 / 10 + 0.011:  # can-hand-16's ramp_speed at 10 fps
            fails.append(f"pressing the deadman did not ramp in (a step of {max(steps):.2f} deg)")
    led = [line.split() for line in between(console, "LED-BEGIN", "LED-END") or []]
    rel = [int(v) for _, ph, v in led if ph == "released"]
    run = [int(v) for _, ph, v in led if ph == "running"]
    print(f"board-test: GPIO run: LED on {sum(rel)}/{len(rel)} samples released, {sum(run)}/{len(run)} running")
    if not run or sum(run) < len(run) - 1:
        fails.append("the LED was not steadily on while running")
    if not rel or sum(rel) > len(rel) // 4:
        fails.append("the LED was not mostly off while the deadman was released")
    return fails


def check_maestro(console):
    """What the gadget saw hp_wrist send: the serial timeout once, targets
    for the 6 channels within their pulse ranges, and targets again after
    the re-plug."""
    fails = []
    m = re.search(r"HPTEST-WRIST3-EXIT (\d+)", console)
    if not m or m.group(1) != "0":
        fails.append("hp_wrist with the Maestro did not exit 0")
    log = [line.strip() for line in between(console, "MAESTRO-BEGIN", "MAESTRO-END") or []]
    binds = [k for k, line in enumerate(log) if line == "ENABLE"]
    targets = [(k, *map(int, line.split()[1:])) for k, line in enumerate(log) if line.startswith("SET_TARGET")]
    sets = [line for line in log if line.startswith("SET_PARAMETER")]
    gets = [line for line in log if line.startswith("GET_PARAMETER")]
    chans = sorted({c for _, c, _ in targets})
    print(f"board-test: Maestro gadget: {len(targets)} SET_TARGET on channels {chans}, {len(gets)} GET_PARAMETER, "
          f"{len(sets)} SET_PARAMETER, {len(binds)} enables")
    if chans != [0, 1, 2, 3, 4, 5]:
        fails.append(f"SET_TARGET went to channels {chans}, not 0..5")
    if any(not 4000 <= v <= 8000 for _, _, v in targets):
        fails.append("a Maestro target outside 1000..2000 us")
    if sets != ["SET_PARAMETER 518 50"]:
        fails.append(f"the serial timeout was set as {sets}, not once as 50 x 10 ms on parameter 6")
    if len(gets) < 2:
        fails.append("the serial timeout was not read again after the re-plug")
    index = [v for _, c, v in targets if c == 2]
    if index and max(index) - min(index) < 400:
        fails.append("the index finger's servo did not move")
    if len(binds) < 2 or not any(k > binds[-1] for k, _, _ in targets):
        fails.append("no targets after the re-plug")
    err = console[console.find("HPTEST-WRIST3-EXIT"):console.find("MAESTRO-BEGIN")].splitlines()
    if sum("Maestro 1ffb:0089 open" in line for line in err) < 2:
        fails.append("hp_wrist did not open the Maestro again after the re-plug")
    return fails


def check_dynamixel(console):
    """What the servo chain behind the board's cdc_acm saw: profile velocity and torque on, goals for the 4
    servos that move, reads answered, torque on again after the re-plug (hp_wrist reopened the port), and
    torque off at the exit."""
    fails = []
    m = re.search(r"HPTEST-WRIST4-EXIT (\d+)", console)
    if not m or m.group(1) != "0":
        fails.append("hp_wrist with the Dynamixel chain did not exit 0")
    log = [line.strip() for line in between(console, "DXL-BEGIN", "DXL-END") or []]
    writes = [line.split() for line in log if line.startswith("SYNC_WRITE")]
    by = lambda addr: [dict(kv.split("=") for kv in w[2:]) for w in writes if w[1] == str(addr)]  # noqa: E731
    torque, goals, pv = by(64), by(116), by(112)
    reads = [line.split() for line in log if line.startswith("SYNC_READ")]
    bad = [line for line in log if line.startswith(("BAD", "OTHER"))]
    print(f"board-test: Dynamixel chain on cdc_acm: {len(goals)} goal writes, {len(pv)} profile velocity, torque "
          f"{[t.get('1') for t in torque]}, {len(reads)} sync reads ({sum(int(r[3]) for r in reads)} answers), "
          f"{len(bad)} bad")
    if any(set(t) != {"1", "2", "3", "4"} for t in torque + goals + pv):
        fails.append("a sync write not to servos 1-4")
    if [t["1"] for t in torque][:1] != ["1"] or [t["1"] for t in torque][-1:] != ["0"]:
        fails.append("torque not on first and off at the exit")
    if sum(t["1"] == "1" for t in torque) < 2:
        fails.append("torque not enabled again after the re-plug")
    if len(goals) < 30 or any(not 0 <= int(v) <= 4095 for g in goals for v in g.values()):
        fails.append(f"{len(goals)} goal writes (or a goal outside the turn)")
    pip = [int(g["2"]) for g in goals]
    if pip and max(pip) - min(pip) < 300:
        fails.append("the index PIP's servo did not move")
    if len(reads) < 10 or not any(int(r[3]) == 4 for r in reads):
        fails.append("the sync reads were not answered by all 4 servos")
    if bad:
        fails.append(f"the chain got {len(bad)} packets it could not take: {bad[:3]}")
    err = console[console.find("HPTEST-WRIST4-EXIT"):console.find("DXL-BEGIN")]
    if "trying again while running" not in err or "/dev/ttyACM0: open again" not in err:
        fails.append("hp_wrist did not say the adapter went and opened it again")
    if not re.search(r"Dynamixel /dev/ttyACM0 \d+ goal writes, \d+ reads, 4 of 4 servos answering", err):
        fails.append("hp_wrist's summary does not have all 4 servos answering")
    return fails


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cross", default="build/aarch64-linux-gnu")
    ap.add_argument("--work", default="build/board")
    ap.add_argument("--timeout", type=int, default=1200)
    a = ap.parse_args()
    work, cross = ROOT / a.work, ROOT / a.cross
    kdir, ver = kernel(work)
    extra = work / "extra"
    shutil.rmtree(extra, ignore_errors=True)
    extra.mkdir(parents=True)
    mods = module_subset(kdir, ver, MODULES, extra)
    print(f"board-test: kernel {ver}, modules: {', '.join(Path(m).name for m in mods)}", flush=True)
    truth = test_files(work, cross, extra)
    shutil.copy2(gpio_sim(work, ver), extra / "test" / "gpio-sim.ko")
    bins = " ".join(str(p) for p in sorted((extra / "test" / "bin").iterdir()))
    env = {**os.environ, "EXTRA_BINS": bins}
    for out in ("image", "image-again"):  # twice: the same bytes
        sh("sh", ROOT / "board" / "mkimage.sh", work / out, cross, work / "test.hpdb",
           ROOT / "board" / "can-hand-16.ini", extra, env=env)
    same = (work / "image" / "SHA256SUMS").read_text() == (work / "image-again" / "SHA256SUMS").read_text()
    print(f"board-test: the image built twice is {'byte for byte the same' if same else 'DIFFERENT'}")
    code, console = boot(kdir, ver, work / "image" / "initramfs.cpio.gz", a.timeout, work / "console.log")
    fails = check(console, truth) + ([] if same else ["the image is not reproducible"])
    # one core: hp_wrist keeps up at 30 fps and its run ends (a hang of ours on one core shows here)
    _, console2 = boot(kdir, ver, work / "image" / "initramfs.cpio.gz", 300, work / "console-keepup.log", keepup=True)
    kf, _ = check_keepup(console2, 10, most_dropped=0.02)
    return report(fails + kf)


def report(fails):
    """Print the failures and the verdict; the exit status."""
    for f in fails:
        print(f"board-test: FAILED: {f}")
    print("board-test: " + ("all passed" if not fails else f"{len(fails)} failures"))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
