"""Two hands end to end (docs/two-hands.md): two hp_wrist processes at
once, a right hand and a left one ([camera] handedness = left), on one
CAN bus with distinct base ids and each driving its own Dynamixel chain
(simulated on a pty, dxl_chain.py). The left hand's frames are the right
hand's mirrored, so both hands must command the same. The bus is the two
candump logs merged in time, decoded with the one DBC hp_wrist writes for
both configs (cantools)."""
import json
import os
import re
import subprocess
from pathlib import Path

import cantools
import numpy as np
import pytest

pytest.importorskip("dynamixel_sdk")
from dxl_chain import ADDR_GOAL, ADDR_TORQUE, Chain  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
HP_WRIST = str(ROOT / os.environ.get("HP_BUILD", "build") / "hp_wrist")
JOINTS = ["index_mcp_flex", "index_pip_flex", "middle_mcp_flex", "thumb_mcp_flex"]


def config(path, base_id, device, left):
    # frames on each process's virtual clock (30 fps): the same time steps, so the same commands
    text = (f"[camera]\nhandedness = {'left' if left else 'right'}\n[can]\nbase_id = {base_id:#x}\n"
            f"[dynamixel]\nenabled = yes\ndevice = {device}\n")
    for k, j in enumerate(JOINTS):
        text += f"[channel {j}]\njoints = {j}\nmin = -10\nmax = 100\ndynamixel_id = {k + 1}\n"
    path.write_text(text)
    return path


def candump(path):
    out = []
    for line in Path(path).read_text().splitlines():
        m = re.match(r"^\((\d+\.\d{6})\) \S+ ([0-9A-F]{3})#([0-9A-F]*)$", line)
        assert m, line
        out.append((float(m.group(1)), int(m.group(2), 16), bytes.fromhex(m.group(3))))
    return out


def test_two_hands_on_one_bus(data, tmp_path):
    d, db, frames, truth = data
    mirrored = tmp_path / "left_frames"
    mirrored.mkdir()
    for f in sorted(frames.iterdir()):  # the left hand: the same motion, its mirror image
        head, body = f.read_bytes().split(b"\n255\n", 1)
        w, h = (int(v) for v in head.split()[1:3])
        rgb = np.frombuffer(body, np.uint8).reshape(h, w, 3)[:, ::-1]
        (mirrored / f.name).write_bytes(head + b"\n255\n" + rgb.tobytes())
    chains = [Chain([1, 2, 3, 4]), Chain([1, 2, 3, 4])]
    for c in chains:
        c.start()
    try:
        cfgs = [config(tmp_path / "right.ini", 0x300, chains[0].path, False),
                config(tmp_path / "left.ini", 0x310, chains[1].path, True)]
        procs = [subprocess.Popen([HP_WRIST, "--config", cfg, "--db", db, "--source", f"file:{src}",
                                   "--no-gpio", "--can-log", tmp_path / f"{n}.candump", "--json", "-"],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                 for n, cfg, src in (("right", cfgs[0], frames), ("left", cfgs[1], mirrored))]
        outs = [p.communicate(timeout=120) for p in procs]
        for c in chains:
            c.settle()
    finally:
        for c in chains:
            c.stop()
    for p, (_, err) in zip(procs, outs):
        assert p.returncode == 0, err
    assert "a left hand: its frames read as their mirror image" in outs[1][1]
    # one bus: both logs in time order, every frame decoded by the one DBC
    r = subprocess.run([HP_WRIST, "--config", cfgs[0], "--config", cfgs[1], "--dbc"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    dbc = cantools.database.load_string(r.stdout, "dbc")
    bus = sorted(candump(tmp_path / "right.candump") + candump(tmp_path / "left.candump"))
    rows = {0x300: [], 0x310: []}
    for _, fid, payload in bus:
        msg = dbc.get_message_by_frame_id(fid)
        sig = msg.decode(payload, decode_choices=False)
        base = 0x300 if fid < 0x310 else 0x310
        assert msg.name.endswith(f"_{base:03X}") or f"_{base:03X}_" in msg.name, msg.name
        if msg.name.startswith("HP_STATUS"):
            rows[base].append({"status": sig, "targets": {}})
        else:
            rows[base][-1]["targets"].update(sig)
    for base in rows:
        assert [x["status"]["sequence"] for x in rows[base]] == [k % 256 for k in range(len(rows[base]))]
    # a row per frame (a step without a frame, a heartbeat, repeats the last one's counter)
    per_frame = {b: list({x["status"]["frame"]: x["targets"] for x in reversed(rows[b])
                          if not x["status"]["safe_pose"]}.values())[::-1] for b in rows}
    assert len(per_frame[0x300]) == len(per_frame[0x310]) == 90
    # the mirror image answered as the right hand: the same poses, the same commands
    poses = [[json.loads(x).get("pose") for x in out.splitlines()] for out, _ in outs]
    assert len(poses[0]) == 90 and poses[0] == poses[1]
    assert per_frame[0x300] == per_frame[0x310]
    # two chains, the same commands
    goals = [[v for _, v in c.writes(ADDR_GOAL)] for c in chains]
    assert len(goals[0]) > 80 and goals[0] == goals[1]
    for c in chains:
        assert [list(v.values()) for _, v in c.writes(ADDR_TORQUE)] == [[1] * 4, [0] * 4]
        assert c.mismatches == []
    # ids that overlap on the bus have no DBC
    config(tmp_path / "clash.ini", 0x301, chains[1].path, True)
    r = subprocess.run([HP_WRIST, "--config", cfgs[0], "--config", tmp_path / "clash.ini", "--dbc"],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "base ids" in r.stderr
