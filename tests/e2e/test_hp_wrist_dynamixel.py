"""hp_wrist's Dynamixel bus end to end, against a servo chain simulated on
a pty from the official Dynamixel SDK's packet definitions (dxl_chain.py):
every packet byte-compared with the SDK's own for the same instruction;
torque only after the first confident frame, profile velocity from the
channels' speed limits, goals that are the channels' outputs, torque off
at exit (or held); servos that go silent, report a hardware error or send
bad CRCs are named and the loop goes on; an adapter that goes is reopened."""
import json
import math
import os
import re
import subprocess
from pathlib import Path

import pytest

pytest.importorskip("dynamixel_sdk")
from dxl_chain import ADDR_GOAL, ADDR_PROFILE_VELOCITY, ADDR_TORQUE, Chain  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
HP_WRIST = str(ROOT / os.environ.get("HP_BUILD", "build") / "hp_wrist")

JOINTS = ["index_mcp_flex", "index_pip_flex", "middle_mcp_flex", "thumb_mcp_flex"]
IDS = [1, 2, 5, 7]


def config(tmp_path, device, release="off", zero=2048, direction=1):
    text = f"""[pose]
binarize = auto
[safety]
watchdog_ms = 200
exit_ramp_ms = 300
[dynamixel]
enabled = yes
device = {device}
baud = 4000000
read_hz = 10
timeout_ms = 50
release = {release}
[json]
enabled = yes
"""
    for k, (j, i) in enumerate(zip(JOINTS, IDS)):
        text += (f"[channel {j}]\njoints = {j}\nmin = -10\nmax = 100\nmax_speed = 360\n"
                 f"dynamixel_id = {i}\ndynamixel_zero = {zero}\ndynamixel_direction = {direction}\n")
    p = tmp_path / "dxl.ini"
    p.write_text(text)
    return p


def run(cfg, db, frames, *extra, chains=()):
    r = subprocess.run([HP_WRIST, "--config", cfg, "--db", db, "--source", f"file:{frames}", "--realtime",
                        "--no-gpio", *map(str, extra)], capture_output=True, text=True, timeout=120)
    for c in chains:
        c.settle()
    lines = [json.loads(x) for x in r.stdout.splitlines()]
    return r, lines


@pytest.fixture
def chain():
    c = Chain(IDS)
    c.start()
    yield c
    c.stop()


def goal(deg, zero=2048, direction=1):
    return min(max(math.floor(zero + direction * deg * 4096 / 360 + 0.5), 0), 4095)


def near(sent, want):
    """Goals against the JSON line's channels (printed to 0.01 deg: 0.06 units, so at most 1 apart)."""
    return sent.keys() == want.keys() and all(abs(sent[i] - want[i]) <= 1 for i in want)


def test_packets_are_the_sdks_and_the_servos_follow(data, tmp_path, chain):
    d, db, frames, truth = data
    r, lines = run(config(tmp_path, chain.path), db, frames, chains=[chain])
    assert r.returncode == 0, r.stderr
    assert chain.mismatches == [] and chain.bad_packets == 0
    # torque: after the first confident frame, once; off at the exit
    torque = chain.writes(ADDR_TORQUE)
    assert [list(v.values()) for _, v in torque] == [[1] * 4, [0] * 4]
    first_tracking = next(k for k, x in enumerate(lines) if x["flags"] & 2)
    pv = chain.writes(ADDR_PROFILE_VELOCITY)
    assert pv == [(pv[0][0], {i: 262 for i in IDS})]  # 360 deg/s = 60 rpm = 262 x 0.229 rpm
    goals = chain.writes(ADDR_GOAL)
    assert goals[0][0] <= torque[0][0]  # the goal is there before torque comes on
    # one goal write a frame from the first tracking one, each the frame's channel outputs in servo units
    frame_goals = goals[:len(lines) - first_tracking]
    for x, (_, v) in zip(lines[first_tracking:], frame_goals):
        assert near(v, {i: goal(x["channels"][j]) for j, i in zip(JOINTS, IDS)})
    # the exit ramp's goals end at the safe pose (0 deg, the default), then torque goes
    assert goals[-1][1] == {i: 2048 for i in IDS}
    assert goals[-1][0] <= torque[-1][0]
    # reads at 10 Hz into the status: every servo answering, at the goal it was sent
    reads = [t for t, what, _ in chain.log if what == ("sync_read", 132)]
    span = reads[-1] - reads[0]
    assert 8 <= (len(reads) - 1) / span <= 11
    last = lines[-1]["dynamixel"]
    assert last["open"] and last["torque"] and last["answering"] == 4 and last["bad_packets"] == 0
    for s in last["servos"]:
        assert not s["missing"] and s["temperature"] == 36 and -10 <= s["position"] <= 100
    summary = r.stderr.strip().splitlines()[-1]
    assert re.search(r"; Dynamixel \S+ \d+ goal writes, \d+ reads, 4 of 4 servos answering, 0 missing, 0 bad packets",
                     summary), summary


def test_release_hold_keeps_torque_at_exit(data, tmp_path, chain):
    d, db, frames, truth = data
    r, lines = run(config(tmp_path, chain.path, release="hold", zero=1000, direction=-1), db, frames,
                   "--frames", 30, chains=[chain])
    assert r.returncode == 0, r.stderr
    assert [list(v.values()) for _, v in chain.writes(ADDR_TORQUE)] == [[1] * 4]
    first = next(x for x in lines if x["flags"] & 2)
    assert near(chain.writes(ADDR_GOAL)[0][1], {i: goal(first["channels"][j], 1000, -1) for j, i in zip(JOINTS, IDS)})
    assert chain.mismatches == []


def test_faults_are_named_and_the_loop_goes_on(data, tmp_path, chain):
    d, db, frames, truth = data

    def faults(c, n):
        if n == 3:
            c.silent.add(5)        # servo 5 stops answering ...
        if n == 9:
            c.silent.discard(5)    # ... and comes back (powered again: torque off)
            c.servos[5]["torque"] = 0
        if n == 12:
            c.servos[2]["hw_error"] = 0x20  # overload: torque off, refused
            c.servos[2]["torque"] = 0
        if n == 15:
            c.corrupt = 2          # two status packets with a bad CRC
        if n == 18:
            c.silent.update(IDS)   # the whole chain silent (its power gone)
    chain.on_sync_read = faults
    r, lines = run(config(tmp_path, chain.path), db, frames, chains=[chain])
    assert r.returncode == 0, r.stderr
    err = r.stderr
    assert "Dynamixel servo 5 (channel middle_mcp_flex) is not answering (3 reads in a row)" in err
    assert "Dynamixel servo 5 (channel middle_mcp_flex) answers again" in err
    assert "Dynamixel servo 2 (channel index_pip_flex): hardware error: overload" in err
    for j, i in zip(JOINTS, IDS):
        if i != 5:
            assert f"Dynamixel servo {i} (channel {j}) is not answering" in err
    # the servo that came back got its torque again, alone
    assert any(v == {5: 1} for _, v in chain.writes(ADDR_TORQUE))
    assert chain.servos[5]["torque"] == 0  # ... and off at the exit with the others
    # Hardware Error Status read once the alert bit came
    assert any(what == ("read", 70) and ids == [2] for _, what, ids in chain.log)
    assert max(x["dynamixel"]["bad_packets"] for x in lines) == 2
    hw = [s for s in lines[-1]["dynamixel"]["servos"] if s["id"] == 2][0]
    assert hw["hardware_error"] == 0x20
    assert lines[-1]["dynamixel"]["answering"] == 0
    # every frame still went out: the faults held no step
    assert len(lines) == 90 and chain.mismatches == []


def test_an_adapter_that_goes_is_reopened(data, tmp_path):
    d, db, frames, truth = data
    link = tmp_path / "ttyDXL"
    first, second = Chain(IDS), Chain(IDS)
    first.start()
    os.symlink(first.path, link)

    def unplug(c, n):
        if n == 5:  # the adapter goes; another appears under the same name
            os.unlink(link)
            os.symlink(second.path, link)
            second.start()
            c.unplug()
    first.on_sync_read = unplug
    r, lines = run(config(tmp_path, link), db, frames, chains=[second])
    second.stop()
    first.stop()
    assert r.returncode == 0, r.stderr
    assert re.search(r"Dynamixel \S+ttyDXL: \w+: .*; trying again while running \(torque enabled again then\)",
                     r.stderr), r.stderr
    assert "ttyDXL: open again" in r.stderr
    assert [list(v.values()) for _, v in second.writes(ADDR_TORQUE)] == [[1] * 4, [0] * 4]
    assert second.mismatches == [] and len(second.writes(ADDR_GOAL)) > 20
    assert re.search(r"1 reopens", r.stderr.strip().splitlines()[-1])


def test_the_leap_example_config_is_complete():
    text = (ROOT / "board" / "leap-dynamixel.ini").read_text()
    ids = [int(m) for m in re.findall(r"^dynamixel_id = (\d+)$", text, re.M)]
    assert ids == list(range(16))
    r = subprocess.run([HP_WRIST, "--config", ROOT / "board" / "leap-dynamixel.ini", "--dbc"], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
