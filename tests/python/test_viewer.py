"""db_tools view (docs/viewer.md), headless: hp_wrist's JSON lines (from a
file, over UDP, from a session log) into an .rrd file, read back: every
frame's skeleton is the keypoints of its pose, the silhouette the one
hp_wrist sent, the robot drawn at its joints; the .rrd draws to a PNG.
Needs the viewer extra (make check-extras); skipped without."""
import base64
import json
import os
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rerun", reason="the viewer extra is not installed (make check-extras runs this)")
pytest.importorskip("pinocchio", reason="the viewer extra is not installed (make check-extras runs this)")

from db_tools import keypoints as kpts  # noqa: E402
from db_tools import view  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
ALLEGRO = ROOT / "db_tools" / "robots" / "allegro_hand_right.yml"
HP_WRIST = ROOT / os.environ.get("HP_BUILD", "build") / "hp_wrist"


def messages(n=6):
    rng = np.random.default_rng(4)
    out = []
    for f in range(n):
        sil = np.zeros((64, 64), bool)
        sil[20 + f:50, 10:40 + f] = True
        out.append({"t": f / 30, "frame": f, "status": "ok", "db_index": 7 + f,
                    "pose": rng.uniform(0, 60, 20).round(2).tolist(), "spread": rng.uniform(0, 25, 20).tolist(),
                    "robot": {"joint_1.0": 10.0 * f, "joint_5.0": 45.0}, "channels": {"a": float(f)},
                    "silhouette": base64.b64encode(np.packbits(sil.reshape(-1), bitorder="little").tobytes()).decode()})
    return out


def test_json_lines_to_an_rrd_and_back(tmp_path):
    msgs = messages()
    src = tmp_path / "lines.jsonl"
    src.write_text("".join(json.dumps(m) + "\n" for m in msgs))
    rrd, png = tmp_path / "v.rrd", tmp_path / "v.png"
    r = subprocess.run([sys.executable, "-m", "db_tools", "view", "--json", str(src), "--robot", str(ALLEGRO),
                        "--save", str(rrd), "--png", str(png)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    e = view.rrd_entities(rrd)
    pts = [row for b in e["/hand/joints"] for row in b.column("Points3D:positions").to_pylist()]
    assert len(pts) == len(msgs)
    for row, m in zip(pts, msgs):
        assert np.allclose(np.array(row), kpts.keypoints(np.array(m["pose"])), atol=1e-6)
    bufs = [row for b in e["/silhouette"] for row in b.column("Image:buffer").to_pylist()]
    for buf, m in zip(bufs, msgs):
        assert np.array_equal(np.array(buf, np.uint8).reshape(64, 64), view.silhouette_image(m["silhouette"]))
    links = [row for b in e["/robot/links"] for row in b.column("LineStrips3D:strips").to_pylist()]
    assert len(links) == len(msgs) and len(links[0]) >= 16  # a segment per joint and fingertip
    assert not np.allclose(np.array(links[0][2]), np.array(links[-1][2]))  # joint_1.0 moved the next link
    spreads = [row for b in e["/spread_deg/index_pip_flex"] for row in b.column("Scalars:scalars").to_pylist()]
    assert np.allclose(np.array(spreads).reshape(-1), [m["spread"][6] for m in msgs])
    assert png.stat().st_size > 10000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the picture shows what the recording holds: every panel drawn
    assert view.render_png(rrd, tmp_path / "again.png") == {"hand": True, "robot": True, "silhouette": True,
                                                           "spread": True}
    bare = tmp_path / "bare.jsonl"
    bare.write_text("".join(json.dumps({k: v for k, v in m.items() if k not in ("silhouette", "robot")}) + "\n"
                            for m in msgs))
    r = subprocess.run([sys.executable, "-m", "db_tools", "view", "--json", str(bare), "--save", str(tmp_path / "b.rrd")],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert view.render_png(tmp_path / "b.rrd", tmp_path / "b.png") == {"hand": True, "robot": False,
                                                                      "silhouette": False, "spread": True}


def test_udp_lines_arrive(tmp_path):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    msgs = messages(4)

    def send():
        time.sleep(0.3)
        out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        out.sendto(b"not json", ("127.0.0.1", port))
        for m in msgs:
            out.sendto(json.dumps(m).encode(), ("127.0.0.1", port))
        out.close()

    threading.Thread(target=send).start()
    got = list(view.udp_lines(f"127.0.0.1:{port}", frames=4, timeout=5))
    assert [g["frame"] for g in got] == [0, 1, 2, 3]


def test_session_log_through_replay(tmp_path):
    from db_tools import build, poses, render
    d = tmp_path / "frames"
    d.mkdir()
    rng = np.random.default_rng(2)
    for i, p in enumerate(poses.motion("grasp", 5, rng)):
        rgb, _ = render.render_frame(p, build.shapes(1)[0], render.Camera(), "medium", "checks", 3.0, rng)
        render.write_ppm(d / f"f{i:03d}.ppm", rgb)
    db = tmp_path / "small.hpdb"
    subprocess.run([str(HP_WRIST.parent / "hp_dbgen"), "--entries", "200", "--seed", "3", "--out", str(db)],
                   check=True, capture_output=True)
    log = tmp_path / "s.hplog"
    cfg = ROOT / "board" / "joints-json.ini"
    r = subprocess.run([str(HP_WRIST), "--config", str(cfg), "--source", f"file:{d}", "--no-gpio", "--record",
                        str(log), "--db", str(db)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    got = list(view.log_lines(log, HP_WRIST, cfg))
    assert [g["frame"] for g in got] == list(range(5))
    assert any(g["status"] == "ok" for g in got) and all(len(g["pose"]) == 20 for g in got if "pose" in g)
    assert "index_pip_flex" in got[0]["channels"]
    v = view.Viewer(save=tmp_path / "log.rrd")
    for g in got:
        v.frame(g)
    v.close()
    assert "/hand/bones" in view.rrd_entities(tmp_path / "log.rrd")
