"""db_tools report on a session with faults: hp_wrist records 90 frames
from files at 30 fps on the real clock, with frames of no hand in the
middle (holds, the watchdog), two frames that do not read (a camera gap)
and a Dynamixel chain whose servo goes silent and comes back (events); the
page must be self-contained and say all of it, in agreement with the log
as hp_wrist's replay reads it. Also: a version 1 log, a damaged tail, a
file that is not a log."""
import base64
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from db_tools import report, session_log

pytest.importorskip("dynamixel_sdk")
from dxl_chain import Chain  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
HP_WRIST = str(ROOT / os.environ.get("HP_BUILD", "build") / "hp_wrist")


def db_tools(*args):
    return subprocess.run([sys.executable, "-m", "db_tools", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT)


@pytest.fixture(scope="module")
def session(data, tmp_path_factory):
    d, db, frames, truth = data
    tmp = tmp_path_factory.mktemp("report")
    src = tmp / "frames"
    src.mkdir()
    files = sorted(frames.iterdir())
    head = files[0].read_bytes().split(b"\n255\n")[0] + b"\n255\n"
    w, h = (int(v) for v in head.split()[1:3])
    blank = head + np.full((h, w, 3), (40, 90, 50), np.uint8).tobytes()
    for k, f in enumerate(files):
        if 40 <= k < 52:
            (src / f.name).write_bytes(blank)       # no hand: holds, then the watchdog
        elif k in (70, 71):
            (src / f.name).write_bytes(b"P6\nbroken")  # frames that do not read: a gap
        else:
            (src / f.name).write_bytes(f.read_bytes())
    chain = Chain([1, 2])
    chain.start()

    def faults(c, n):
        if n == 3:
            c.silent.add(2)
        if n == 9:
            c.silent.discard(2)
    chain.on_sync_read = faults
    cfg = tmp / "s.ini"
    cfg.write_text(f"[dynamixel]\nenabled = yes\ndevice = {chain.path}\n"
                   "[channel a]\njoints = index_pip_flex\ndynamixel_id = 1\n"
                   "[channel b]\njoints = middle_pip_flex\ndynamixel_id = 2\n")
    log = tmp / "s.hplog"
    r = subprocess.run([HP_WRIST, "--config", cfg, "--db", db, "--source", f"file:{src}", "--realtime", "--no-gpio",
                        "--record", log], capture_output=True, text=True, timeout=120)
    chain.settle()
    chain.stop()
    assert r.returncode == 3, r.stderr  # frames of a directory that did not read
    return log, r.stderr


def test_the_page_says_what_the_log_holds(session, tmp_path):
    log, stderr = session
    r = db_tools("report", log, "--out", tmp_path / "page")
    assert r.returncode == 0, r.stderr
    page = (tmp_path / "page" / "index.html").read_text()
    assert (tmp_path / "page" / "timeline.png").stat().st_size > 10000
    # self-contained: the one image is inline, nothing is fetched
    srcs = re.findall(r'src="([^"]+)"', page)
    assert len(srcs) == 1 and srcs[0].startswith("data:image/png;base64,")
    assert base64.b64decode(srcs[0].split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    assert "http" not in page.replace("http-equiv", "")
    s = session_log.read(log)
    replayed = subprocess.run([HP_WRIST, "--replay", log], capture_output=True, text=True).stdout.splitlines()
    assert len(s.t_capture) == len(replayed) - 1 == 88
    cell = lambda k: re.search(rf"<th>{re.escape(k)}</th><td>([^<]*)</td>", page).group(1)  # noqa: E731
    assert cell("frames").startswith("88,")
    assert int(cell("no hand").replace(",", "")) == np.count_nonzero(s.status == 1) >= 10
    assert int(cell("watchdog holds (frames)")) >= 5
    assert cell("camera gaps").startswith("1, 2 frames missing")
    assert s.version == 2 and np.isfinite(s.spread).all() and s.spread[s.status == 0].max() > 0
    # the servo's silence and return: events, in the page and in time
    assert "Dynamixel servo 2 (channel b) is not answering" in page and "answers again" in page
    assert "Dynamixel 2" in cell("events")
    times = report.event_times(s)
    assert all(s.t_capture[0] - 1 <= t <= s.t_capture[-1] + 2 for t in times)


def test_old_damaged_and_foreign_files(tmp_path):
    v1 = ROOT / "tests" / "wrist" / "session-v1.hplog"
    assert db_tools("report", v1, "--out", tmp_path / "v1").returncode == 0
    assert "version 1" in (tmp_path / "v1" / "index.html").read_text()
    cut = ROOT / "tests" / "fuzz" / "corpus" / "session_log" / "cut.hplog"
    assert db_tools("report", cut, "--out", tmp_path / "cut").returncode == 0
    assert "damaged from byte 616" in (tmp_path / "cut" / "index.html").read_text()
    r = db_tools("report", ROOT / "README.md", "--out", tmp_path / "no")
    assert r.returncode == 1 and "not a session log" in r.stderr and not (tmp_path / "no").exists()
    empty = tmp_path / "empty.hplog"
    empty.write_bytes(v1.read_bytes()[:16])
    r = db_tools("report", empty)
    assert r.returncode == 1 and "no frame records" in r.stderr
