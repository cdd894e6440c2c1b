"""hp_wrist end to end, from frame files through the same loop the board
runs: the example configs in board/ drive it; its CAN frames (candump log)
are decoded with docs/handpose.dbc by cantools and must follow the rendered
motion within the retargeting limits; the session log replays to the same
commands; SIGTERM ends in the safe pose; every option and config key is
documented."""
import csv
import json
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import cantools
import numpy as np
import pytest

from db_tools import build, hand_model as hm, poses, render

ROOT = Path(__file__).resolve().parents[2]
HP_WRIST = str(ROOT / os.environ.get("HP_BUILD", "build") / "hp_wrist")
DBC = ROOT / "docs" / "handpose.dbc"


def run(*args, **kw):
    return subprocess.run([HP_WRIST, *map(str, args)], capture_output=True, text=True, **kw)


def read_candump(path):
    """(id, bytes) of every frame of a candump -l log."""
    out = []
    for line in Path(path).read_text().splitlines():
        m = re.match(r"^\((\d+\.\d{6})\) (\S+) ([0-9A-F]{3})#([0-9A-F]*)$", line)
        assert m, line
        out.append((int(m.group(3), 16), bytes.fromhex(m.group(4))))
    return out


def decoded(path, dbc):
    """Status and target rows, decoded with the DBC: one row per loop."""
    rows, cur = [], None
    for fid, data in read_candump(path):
        msg = dbc.get_message_by_frame_id(fid)
        sig = msg.decode(data, decode_choices=False)
        if msg.name == "HP_STATUS":
            cur = {"status": sig, "targets": {}}
            rows.append(cur)
        else:
            cur["targets"].update(sig)
    return rows


def config_channels(path):
    """The channels as hp_wrist reads them (--print-config: every default
    filled in), each with its joints as written."""
    from db_tools import commands
    chans = commands.effective_config(path, HP_WRIST)["channels"]
    for c in chans:
        c["joints"] = c.pop("joints_text")
    return chans


def test_generic_dbc_is_the_documented_one():
    r = run("--dbc")
    assert r.returncode == 0
    assert r.stdout == DBC.read_text()


def test_can_hand_follows_the_motion(data, tmp_path):
    d, db, frames, truth = data
    cfg = ROOT / "board" / "can-hand-16.ini"
    log, rec = tmp_path / "can.log", tmp_path / "session.hplog"
    # the example's interface (can0) does not exist here: the frames go to the log
    r = run("--config", cfg, "--db", db, "--source", f"file:{frames}", "--no-gpio", "--can-log", log,
            "--record", rec)
    assert r.returncode == 0, r.stderr
    last = r.stderr.strip().splitlines()[-1]
    assert re.match(r"^hp_wrist: 90 frames \(pose \d+, no hand 0, .*processing median \d+\.\d{3} ms", last), last
    dbc = cantools.database.load_file(str(DBC))
    rows = decoded(log, dbc)
    chans = config_channels(cfg)
    assert len(chans) == 16
    frames_rows = [x for x in rows if not x["status"]["safe_pose"]]
    assert len(frames_rows) == 90
    assert [x["status"]["sequence"] for x in rows] == [k % 256 for k in range(len(rows))]
    assert all(x["status"]["channels"] == 16 and x["status"]["enabled"] for x in frames_rows)
    assert sum(x["status"]["tracking"] for x in frames_rows) >= 85
    # within every channel's clamps and speed limit
    for k, ch in enumerate(chans):
        v = np.array([x["targets"][f"ch{k}"] for x in frames_rows])
        assert v.min() >= ch["min"] - 0.01 and v.max() <= ch["max"] + 0.01
        assert np.abs(np.diff(v)).max() <= float(ch["max_speed"]) / 30 + 0.011
    # the four fingers' MCP channels follow the grasp
    mcp = [k for k, ch in enumerate(chans) if ch["name"].endswith("_mcp") and not ch["name"].startswith("thumb")]
    got = np.array([[x["targets"][f"ch{k}"] for k in mcp] for x in frames_rows]).mean(1)
    want = truth[:, [hm.JOINTS.index(f"{f}_mcp_flex") for f in ("index", "middle", "ring", "little")]].mean(1)
    corr = np.corrcoef(got[10:], want[10:])[0, 1]  # after the start ramp
    print(f"finger MCP channels against the truth: r = {corr:.3f}, "
          f"mean |error| {np.abs(got[10:] - want[10:]).mean():.2f} deg")
    assert corr > 0.8
    # the session log replays to the commands that went out
    r = run("--config", cfg, "--replay", rec)
    assert r.returncode == 0, r.stderr
    table = list(csv.DictReader(r.stdout.splitlines()))
    assert len(table) == 90
    assert list(table[0])[9:29] == hm.JOINTS
    for row, x in zip(table, frames_rows):
        for k, ch in enumerate(chans):
            assert abs(float(row[ch["name"]]) - x["targets"][f"ch{k}"]) < 0.006
    lat = np.array([float(t["latency_ms"]) for t in table])
    assert (lat > 0).all() and np.median(lat) < 50


def test_maestro_hand_runs_without_its_device(data, tmp_path):
    d, db, frames, truth = data
    r = run("--config", ROOT / "board" / "inmoov-maestro.ini", "--db", db, "--source", f"file:{frames}",
            "--no-gpio", "--json", "-", "--frames", 30)
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("Maestro: no device") == 1  # said once, not every frame
    import json
    lines = [json.loads(s) for s in r.stdout.splitlines()]
    assert len(lines) == 30
    assert set(lines[-1]["channels"]) == {"thumb_flex", "thumb_opposition", "index", "middle", "ring", "little"}
    assert lines[0]["status"] == "ok" and len(lines[0]["pose"]) == 20
    # the per-joint confidence: blend 256 spreads somewhere, never below 0
    ok = [x for x in lines if x["status"] == "ok"]
    assert all(len(x["spread"]) == 20 and min(x["spread"]) >= 0 for x in ok)
    assert max(max(x["spread"]) for x in ok) > 0
    assert "per-part answers (median of 256)" in r.stderr  # the database has a part table: [pose] parts = auto


def test_sigterm_ends_in_the_safe_pose(data, tmp_path):
    d, db, frames, truth = data
    cfg = tmp_path / "hand.ini"
    cfg.write_text("[safety]\nexit_ramp_ms = 3000\n[channel a]\njoints = index_mcp_flex\nmin = 0\nmax = 90\n"
                   "safe = 5\nmax_speed = 400\n[channel b]\njoints = index_pip_flex\nsafe = 80\nmax_speed = 400\n")
    log = tmp_path / "can.log"
    p = subprocess.Popen([HP_WRIST, "--config", str(cfg), "--db", str(db), "--source", f"file:{frames}",
                          "--realtime", "--can-log", str(log)], stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=20)
    assert p.returncode == 0, err
    rows = decoded(log, cantools.database.load_file(str(DBC)))
    n = len([x for x in rows if not x["status"]["safe_pose"]])
    assert 20 <= n < 90, n  # stopped part way through the sequence
    last = rows[-1]
    assert last["status"]["safe_pose"] == 1
    assert last["targets"]["ch0"] == pytest.approx(5, abs=0.01)
    assert last["targets"]["ch1"] == pytest.approx(80, abs=0.01)
    steps = [x["targets"]["ch1"] for x in rows[n - 1:]]
    assert np.abs(np.diff(steps)).max() <= 400 * 0.02 + 0.011  # ramped, not jumped


def test_bad_configs_and_options_are_refused(tmp_path):
    bad = tmp_path / "bad.ini"
    bad.write_text("[camera]\nwidth = 720\nframerate = 30\n")
    r = run("--config", bad)
    assert r.returncode == 1 and f"{bad}:3: unknown key 'framerate' in [camera]" in r.stderr
    r = run("--bogus")
    assert r.returncode == 2 and "unknown or incomplete option '--bogus'" in r.stderr
    r = run("--config", ROOT / "board" / "can-hand-16.ini", "--db", tmp_path / "missing.hpdb")
    assert r.returncode == 1 and "missing.hpdb" in r.stderr
    r = run("--replay", bad)
    assert r.returncode == 1 and "not a session log" in r.stderr


def test_every_option_and_key_is_documented():
    doc = (ROOT / "docs" / "hp_wrist.md").read_text()
    help_text = run("--help").stdout
    for opt in sorted(set(re.findall(r"--[a-z][a-z0-9-]+", help_text))):
        assert f"`{opt}" in doc, opt
    src = (ROOT / "app" / "wrist" / "config.c").read_text()
    for key in sorted(set(re.findall(r'strcmp\(n, "([a-z_0-9]+)"\)', src))):
        assert f"`{key}`" in doc, key
    for sec in ("camera", "pose", "safety", "can", "maestro", "dynamixel", "json", "gpio", "robot", "channel NAME"):
        assert f"[{sec}]" in doc, sec


def test_json_lines_over_udp(data):
    import json
    import socket
    d, db, frames, truth = data
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.settimeout(5)
    port = s.getsockname()[1]
    r = run("--config", ROOT / "board" / "can-hand-16.ini", "--db", db, "--source", f"file:{frames}", "--no-gpio",
            "--json", f"127.0.0.1:{port}", "--frames", 5)
    assert r.returncode == 0, r.stderr
    got = [json.loads(s.recv(65536)) for _ in range(5)]
    s.close()
    assert [g["frame"] for g in got] == [0, 1, 2, 3, 4]
    assert len(got[0]["channels"]) == 16


def test_commands_scorer_maps_channels_as_hp_wrist_does(data, tmp_path):
    # db_tools.commands computes the truth's channels from the config; with
    # the filter off and no speed limit hp_wrist's commands are the pose
    # through the same map, so the two maps must agree to the 0.01 deg
    # the JSON prints (weights, gain, offset, clamps, defaults)
    from db_tools import accuracy, commands
    d, db, frames, truth = data
    cfg = tmp_path / "map.ini"
    cfg.write_text("[safety]\nramp_speed = 10000\n[json]\nenabled = yes\n"
                   "[channel grip]\njoints = index_mcp_flex*0.5 + middle_mcp_flex*0.5\ngain = 1.2\noffset = -5\n"
                   "min = 0\nmax = 60\nmax_speed = 10000\nmin_cutoff = 0\n"
                   "[channel pip] ; the default clamps, 0..90\njoints = index_pip_flex\ngain = 4\noffset = -10\n"
                   "max_speed = 10000\n"
                   "min_cutoff = 0\n")
    chans = commands.channels(cfg)
    assert [c[0] for c in chans] == ["grip", "pip"]
    assert chans[0][1:] == ([(4, 0.5), (8, 0.5)], 1.2, -5.0, 0.0, 60.0) and chans[1][4:] == (0.0, 90.0)
    pose, cmd = commands.run_wrist(cfg, db, frames, HP_WRIST)
    assert len(cmd) == 90 and not np.isnan(pose).any()
    want = commands.channel_values(chans, pose)
    assert (want[:, 0] == 60).any() and (want[:, 1] == 90).any() and (want[:, 1] == 0).any()  # clamps bite
    assert np.abs(cmd[1:] - want[1:]).max() <= 0.011
    # the whole score over a suite of six copies of the grasp: commands
    # that are the pose score as the pose does; the default filter moves less
    for motion, *_ in accuracy.SUITE:
        (tmp_path / "suite" / motion).mkdir(parents=True)
        for f in frames.iterdir():
            (tmp_path / "suite" / motion / f.name).symlink_to(f)
        evaluate_rows = "\n".join(f"{i}," + ",".join(f"{v:.2f}" for v in p) for i, p in enumerate(truth))
        (tmp_path / "suite" / motion / "truth.csv").write_text("frame," + ",".join(hm.JOINTS) + "\n"
                                                                 + evaluate_rows + "\n")
    _, figs = commands.score(cfg, db, [tmp_path / "suite"], HP_WRIST)
    assert abs(figs["cmd_mae"] - figs["pose_mae"]) < 0.01 and abs(figs["cmd_moves"] - figs["pose_moves"]) < 0.01
    _, figs = commands.score(ROOT / "board" / "joints-json.ini", db, [tmp_path / "suite"], HP_WRIST)
    assert figs["cmd_moves"] < figs["pose_moves"]


def test_camera_profile(data, tmp_path):
    # [camera] profile: the spec camera's profile gives the very poses of no
    # profile; a pitched one other poses; a profile of another frame size
    # than [camera]'s is refused at start, with its sizes named
    import json
    from db_tools import camera
    d, db, frames, _ = data
    base = (ROOT / "board" / "joints-json.ini").read_text()
    assert "[camera]" in base
    camera.write_profile(tmp_path / "spec.ini", camera.spec_camera())
    camera.write_profile(tmp_path / "pitched.ini", camera.spec_camera(), {"mount": {"pitch": 6.0}})
    camera.write_profile(tmp_path / "small.ini", camera.CameraModel("pinhole", 640, 480, 268.5, 268.5, 319.5, 239.5, []))
    poses_of = {}
    for name in ("none", "spec", "pitched", "small"):
        cfg = tmp_path / f"{name}.cfg"
        cfg.write_text(base if name == "none" else base.replace("[camera]", f"[camera]\nprofile = {name}.ini", 1))
        r = run("--config", cfg, "--db", db, "--source", f"file:{frames}", "--no-gpio", "--json", "-", "--frames", 20)
        if name == "small":
            assert r.returncode == 1 and "640x480" in r.stderr and "720x480" in r.stderr
            continue
        assert r.returncode == 0, r.stderr
        poses_of[name] = [json.loads(line).get("pose") for line in r.stdout.splitlines()]
    assert poses_of["spec"] == poses_of["none"]
    assert poses_of["pitched"] != poses_of["none"]


def test_calibrate_at_strap_on(data, tmp_path):
    # --calibrate 3: the first 3 s (the spec's calibration recording, worn
    # pitched 6 deg) hold the outputs at the safe pose with the status
    # saying so; the fitted mount is written into [camera] profile and used
    # from the next frame. A recording without a still flat hand is refused:
    # the previous profile stays, byte for byte, and the status says so.
    d, db, _, _ = data
    shape = build.shapes(2)[0]  # one of the database's hands: its flat hand is in it
    cam = render.Camera(render.Mount("worn", 0, 0, 0, 6.0, 0, 0))
    rng = np.random.default_rng(21)

    def frames_of(out, ps):
        out.mkdir()
        for i, p in enumerate(ps):
            rgb, _ = render.render_frame(p, shape, cam, "medium", "checks", 3.0, rng)
            render.write_ppm(out / f"f{i:03d}.ppm", rgb)
        return out

    good = frames_of(tmp_path / "good", list(poses.calibration_recording(90)) + list(poses.motion("grasp", 30, rng)))
    moving = frames_of(tmp_path / "moving", list(poses.motion("random", 120, rng)))
    base = (ROOT / "board" / "can-hand-16.ini").read_text()
    cfg = tmp_path / "hand.ini"
    cfg.write_text(base.replace("[camera]", "[camera]\nprofile = me.ini", 1))
    cfg_chans = config_channels(cfg)
    dbc = cantools.database.load_file(str(DBC))
    for name, frames in (("good", good), ("moving", moving)):
        before = (tmp_path / "me.ini").read_bytes() if name == "moving" else None
        log = tmp_path / f"{name}.log"
        rec = tmp_path / f"{name}.hplog"
        r = run("--config", cfg, "--db", db, "--source", f"file:{frames}", "--no-gpio", "--can-log", log,
                "--calibrate", 3, "--record", rec)
        assert r.returncode == 0, r.stderr
        # the calibration's frames are recorded as such, and holding the
        # outputs while it records is not a watchdog hold
        replay = run("--config", cfg, "--replay", rec)
        statuses = [line.split(",")[4] for line in replay.stdout.splitlines()[1:]]
        assert statuses.count("calibrating") >= 85 and "no_hand" not in statuses[:85], statuses[:90]
        holds = int(re.search(r"watchdog holds (\d+)", r.stderr).group(1))
        assert holds < 10, r.stderr
        rows = [x for x in decoded(log, dbc) if x["status"]["frame"] or x["status"]["calibration"]]
        cal = [x["status"]["calibration"] for x in rows]
        assert cal[0] == 1 and cal.count(1) >= 85, cal
        during = [x for x in rows if x["status"]["calibration"] == 1]
        assert all(x["status"]["safe_pose"] and not x["status"]["tracking"] for x in during)
        for k, ch in enumerate(cfg_chans):  # towards the safe pose, never faster than allowed
            v = np.array([x["targets"][f"ch{k}"] for x in during])
            assert np.all(np.abs(np.diff(v)) <= float(ch["max_speed"]) / 30 + 0.011)
            safe = min(max(ch["safe"], ch["min"]), ch["max"])
            assert abs(v[-1] - safe) < 0.011, (ch["name"], v[-1], safe)
        after = [x["status"]["calibration"] for x in rows if x["status"]["calibration"] != 1]
        if name == "good":
            assert "calibrated from" in r.stderr and set(after) == {2}, r.stderr
            assert "db_tools build --profile " in r.stderr, r.stderr  # the hand's own database: how

            got = np.array(camera_mount(tmp_path / "me.ini"))
            assert np.abs(got - [0.0, 6.0, 0.0]).max() <= 1.0, got
            assert sum(x["status"]["tracking"] for x in rows if x["status"]["calibration"] == 2) >= 20
        else:
            assert "calibration refused, the previous profile stays in use" in r.stderr and set(after) == {3}
            assert (tmp_path / "me.ini").read_bytes() == before
    assert not list(tmp_path.glob("*.tmp"))


def camera_mount(path):
    from db_tools import camera
    return camera.read_mount(path)


def test_light_change_advises_calibrating_again(data, tmp_path):
    # Calibrated (skin learned) under neutral light; halfway through the
    # session a warm lamp comes on: the learned table loses the hand, and
    # within the advice's window the status says to calibrate again, never
    # before the change.
    import json
    from db_tools.suites import lighting
    d, db, _, _ = data
    shape = build.shapes(2)[0]
    rng = np.random.default_rng(31)
    frames = tmp_path / "session"
    frames.mkdir()
    seq = [(p, "as rendered") for p in poses.calibration_recording(90)]
    seq += [(p, "as rendered") for p in poses.motion("grasp", 90, rng)]
    seq += [(p, "warm light") for p in poses.motion("grasp", 90, rng)]
    for i, (p, light) in enumerate(seq):
        rgb, _ = render.render_frame(p, shape, render.Camera(), "light", "stripes", 3.0, rng)
        render.write_ppm(frames / f"f{i:03d}.ppm", lighting.relit(rgb, light, rng))
    cfg = tmp_path / "hand.ini"
    cfg.write_text((ROOT / "board" / "joints-json.ini").read_text().replace("[camera]", "[camera]\nprofile = me.ini", 1))
    r = run("--config", cfg, "--db", db, "--source", f"file:{frames}", "--no-gpio", "--json", "-", "--calibrate", 3)
    assert r.returncode == 0, r.stderr
    states = [json.loads(line)["calibration"] for line in r.stdout.splitlines()]
    assert len(states) == 270 and set(states[:90]) == {"recording"}, states[:95]
    assert set(states[91:180]) == {"in_use"}, states[90:180]
    first = next(i for i, s in enumerate(states) if s == "advised")
    assert 180 < first <= 180 + WINDOW, first
    print(f"light turned warm at frame 180: calibration advised from frame {first}")
    assert "calibrate again" in r.stderr


WINDOW = 60  # WR_DRIFT_WINDOW


def test_robot_channels_take_the_robots_blended_joints(data, tmp_path):
    """[robot] name: the channels read a robot section's joints, which the
    library blends like the human ones (a robot whose joints copy human
    joints answers them); the JSON lines carry the robot's joints and, with
    [json] silhouette, the 64x64 silhouette; the same as hp_sim --robot."""
    import base64
    import json
    from db_tools import hpdb
    d, db, frames, truth = data
    rdb = tmp_path / "robot.hpdb"
    _, sec = hpdb.read(db)
    j = np.array(sec["joints"])
    robot = hpdb.Robot("copyhand", ["pip", "mcp", "abd", "wrist"], [-3000] * 4, [12000] * 4,
                       [1, 1, 0, hpdb.WHOLE_HAND], np.clip(j[:, [6, 4, 1, 0]], -3000, 12000), "test: copies")
    hpdb.set_robots(db, [robot], out=rdb)
    cfg = tmp_path / "robot.ini"
    cfg.write_text("[robot]\nname = copyhand\n[json]\nenabled = yes\nsilhouette = yes\n"
                   "[channel a]\njoints = pip\nmin = -30\nmax = 120\n[channel b]\njoints = mcp * 0.5 + abd\n"
                   "min = -30\nmax = 120\n")
    r = run("--config", cfg, "--db", rdb, "--source", f"file:{frames}", "--no-gpio", "--frames", 30)
    assert r.returncode == 0, r.stderr
    lines = [json.loads(x) for x in r.stdout.splitlines() if x.startswith("{")]
    sim = subprocess.run([str(ROOT / os.environ.get("HP_BUILD", "build") / "hp_sim"), "--db", str(rdb), "--robot",
                          "copyhand", "--json", str(frames)], capture_output=True, text=True, check=True)
    sim_lines = [json.loads(x) for x in sim.stdout.splitlines()][:30]
    posed = [(w, s) for w, s in zip(lines, sim_lines) if "robot" in w]
    assert len(posed) >= 20
    for w, s in posed:
        assert w["robot_name"] == "copyhand" and w["robot"] == s["robot"]
        assert w["robot"]["pip"] == s["joints"]["index_pip_flex"]  # index's list, index's column
        assert w["robot"]["abd"] == s["joints"]["thumb_cmc_abd"]
        sil = np.unpackbits(np.frombuffer(base64.b64decode(w["silhouette"]), np.uint8), bitorder="little")
        assert sil.size == 64 * 64 and sil.sum() > 100
    # the last channel targets follow the robot's joints (speed-limited, filtered: within a few degrees)
    last = posed[-1][0]
    assert abs(last["channels"]["a"] - last["robot"]["pip"]) < 15
    bad = tmp_path / "bad.ini"
    bad.write_text("[robot]\nname = nohand\n[channel a]\njoints = pip\n")
    r = run("--config", bad, "--db", rdb, "--source", f"file:{frames}", "--no-gpio", "--frames", 2)
    assert r.returncode != 0 and "no such robot (it has: copyhand" in r.stderr


@pytest.mark.parametrize("ini,urdf", [("allegro-can.ini", "allegro_hand/allegro_hand_right.urdf"),
                                      ("leap-json.ini", "leap_hand/leap_hand_right.urdf"),
                                      ("shadow-can.ini", "shadow_hand/shadow_hand_right.urdf")])
def test_robot_examples_name_the_urdfs_joints_within_their_limits(ini, urdf):
    import math
    import xml.etree.ElementTree as ET
    joints = {j.get("name"): j.find("limit") for j in ET.parse(ROOT / "db_tools" / "robots" / urdf).getroot()
              .iter("joint") if j.get("type") == "revolute"}
    chans = config_channels(ROOT / "board" / ini)
    assert [c["joints"] for c in chans] == list(joints)  # every joint once, in the URDF's order
    for c in chans:
        lim = joints[c["joints"]]
        assert float(c["min"]) == pytest.approx(math.degrees(float(lim.get("lower"))), abs=0.01)
        assert float(c["max"]) == pytest.approx(math.degrees(float(lim.get("upper"))), abs=0.01)


def test_sources_and_targets_that_cannot_work_are_said(data, tmp_path):
    """A file source that does not open fails at start (exit 1), as does an
    empty folder; a bad file inside a folder is reported and the run exits
    3; a malformed --json is bad usage (2), :PORT is this machine; --frames
    ends the wait for a camera that is not there (exit 1)."""
    d, db, frames, _ = data
    cfg = ROOT / "board" / "inmoov-maestro.ini"
    (tmp_path / "junk.ppm").write_text("not a picture\n")
    (tmp_path / "empty").mkdir()
    r = run("--config", cfg, "--db", db, "--source", f"file:{tmp_path / 'junk.ppm'}", "--no-gpio", "--json", "-")
    assert r.returncode == 1 and "junk.ppm: unknown file type" in r.stderr, r.stderr
    r = run("--config", cfg, "--db", db, "--source", f"file:{tmp_path / 'empty'}", "--no-gpio", "--json", "-")
    assert r.returncode == 1 and "no .pgm or .ppm files" in r.stderr, r.stderr
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    for f in sorted(frames.glob("*.ppm"))[:3]:
        (mixed / f.name).write_bytes(f.read_bytes())
    (mixed / "f001b.ppm").write_bytes(b"P6\n720 480\n255\n")  # truncated
    r = run("--config", cfg, "--db", db, "--source", f"file:{mixed}", "--no-gpio", "--json", "-")
    assert r.returncode == 3 and "f001b.ppm" in r.stderr and len(r.stdout.splitlines()) == 3, r.stderr
    for bad in ("localhost", "host:", "host:0", "host:99999", "a:b:c"):
        r = run("--config", cfg, "--db", db, "--source", f"file:{frames}", "--no-gpio", "--json", bad)
        assert r.returncode == 2 and "--json wants" in r.stderr, (bad, r.stderr)
    r = run("--config", cfg, "--db", db, "--source", f"file:{mixed}", "--no-gpio", "--json", ":9", "--frames", "2")
    assert r.returncode == 0, r.stderr  # :PORT accepted (UDP to this machine; nothing need listen)
    t0 = time.time()
    r = run("--config", cfg, "--db", db, "--source", "v4l2:/dev/no-such-camera", "--no-gpio", "--frames", "5",
            timeout=30)
    assert r.returncode == 1 and "no frame from the camera" in r.stderr, r.stderr
    assert time.time() - t0 < 10


def test_print_config_is_the_effective_configuration(tmp_path):
    # every example prints as JSON, channels in file order; defaults filled
    # in where the file is silent; strings escaped; a bad file refused
    for ini in sorted((ROOT / "board").glob("*.ini")):
        r = run("--config", ini, "--print-config")
        assert r.returncode == 0, (ini, r.stderr)
        cfg = json.loads(r.stdout)
        names = [line.strip()[9:-1] for line in ini.read_text().splitlines() if line.strip().startswith("[channel ")]
        assert [c["name"] for c in cfg["channels"]] == names, ini
    cfg_path = tmp_path / "odd.ini"
    cfg_path.write_text('[camera]\ndevice = /dev/v"ideo\\0\n[channel pip]\njoints = index_pip_flex*0.5\nmax = 80\n')
    r = run("--config", cfg_path, "--print-config")
    assert r.returncode == 0, r.stderr
    cfg = json.loads(r.stdout)
    assert cfg["camera"]["device"] == '/dev/v"ideo\\0' and cfg["camera"]["width"] == 720
    assert cfg["pose"]["blend"] == 256 and cfg["pose"]["parts"] == "auto" and cfg["pose"]["budget"] == 8000
    (ch,) = cfg["channels"]
    assert ch["joints"] == [{"joint": "index_pip_flex", "index": 6, "weight": 0.5}]
    assert (ch["gain"], ch["offset"], ch["min"], ch["max"], ch["can_slot"], ch["dynamixel_id"]) == (1, 0, 0, 80, 0, -1)
    cfg_path.write_text("[channel pip]\njoints = index_pip_flex\nmax = 80\nmin = 90\n")
    r = run("--config", cfg_path, "--print-config")
    assert r.returncode == 1 and "min < max" in r.stderr and not r.stdout
