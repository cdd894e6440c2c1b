"""db_tools.inputs: the frame, folder and CSV readers. Valid files read as
OpenCV reads them; malformed, empty and truncated ones are refused with
InputError (one sentence), never a hang or another exception; the command
line says that sentence with exit 1. The frame readers are fuzzed for a few
seconds each (hypothesis), from the C frame reader's seeds and the kept
regressions (tests/fuzz/regress/py_frames/: a file there is replayed by
every run; add the input hypothesis reports when it finds one)."""
import os
import signal
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from db_tools import hand_model as hm
from db_tools import render
from db_tools.inputs import (InputError, frame_files, parse_pnm, parse_y4m, read_pnm, read_pose_csv,
                             read_ppm)

ROOT = Path(__file__).resolve().parents[2]
SEEDS = ROOT / "tests" / "fuzz" / "corpus" / "frame_read"
REGRESS = ROOT / "tests" / "fuzz" / "regress" / "py_frames"
FUZZ_EXAMPLES = int(os.environ.get("PY_FUZZ_EXAMPLES", "2500"))


@contextmanager
def time_limit(seconds):
    """Fails the test instead of hanging when a reader loops."""
    def on_alarm(*_):
        raise TimeoutError(f"a reader ran over {seconds} s")
    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def seeds():
    """The C frame reader's seeds (without their 3-byte fuzzer prefix) and
    the kept regressions."""
    out = [f.read_bytes()[3:] for f in sorted(SEEDS.iterdir()) if f.name != "yuyv"]
    if REGRESS.is_dir():
        out += [f.read_bytes() for f in sorted(REGRESS.iterdir())]
    return out


def rgb_image(w=7, h=5, seed=0):
    return np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)


def test_ppm_and_pgm_read_as_opencv_reads_them(tmp_path):
    rgb = rgb_image()
    ppm = b"P6\n# a comment\n7 5\n255\n" + rgb.tobytes()
    grey = rgb[:, :, 0].copy()
    pgm = b"P5 7\t5 255\n" + grey.tobytes()
    (tmp_path / "a.ppm").write_bytes(ppm)
    (tmp_path / "a.pgm").write_bytes(pgm)
    cv_rgb = cv2.imread(str(tmp_path / "a.ppm"), cv2.IMREAD_COLOR)[:, :, ::-1]
    cv_grey = cv2.imread(str(tmp_path / "a.pgm"), cv2.IMREAD_GRAYSCALE)
    assert np.array_equal(read_ppm(tmp_path / "a.ppm"), cv_rgb)
    assert np.array_equal(read_pnm(tmp_path / "a.pgm"), cv_grey)
    assert np.array_equal(render.read_ppm(tmp_path / "a.ppm"), rgb)


def test_y4m_reads_what_the_writer_wrote(tmp_path):
    frames = [rgb_image(8, 6, k) for k in range(3)]
    w = render.Y4MWriter(tmp_path / "v.y4m", 8, 6)
    for f in frames:
        w.write(f)
    w.close()
    got = parse_y4m((tmp_path / "v.y4m").read_bytes())
    assert len(got) == 3
    for f, y in zip(frames, got):
        assert np.array_equal(y, render.rgb_to_ycbcr(f)[0])


@pytest.mark.parametrize("data, says", [
    (b"", "empty file"),
    (b"hello, I am text\n", "not a binary PPM"),
    (b"P6\n720 480\n255\n", "truncated"),
    (b"P6\n720 480\n255\n" + bytes(1000), "truncated"),
    (b"P6\n720", "cut short"),
    (b"P6\n# a comment without its end", "inside a comment"),
    (b"P6\n7 5\n65535\n" + bytes(210), "maxval 65535"),
    (b"P6\n0 5\n255\n", "0 x 5 pixels"),
    (b"P6\n99999999 99999999\n255\n", "pixels"),
    (b"P6\nseven 5\n255\n", "not a number"),
    (b"P6\n7 5\n255", "no whitespace after the header"),
])
def test_malformed_pnm_is_refused(data, says):
    with time_limit(2), pytest.raises(InputError, match=says):
        parse_pnm(data, "f.ppm")


def test_a_pgm_where_rgb_is_needed_is_refused(tmp_path):
    (tmp_path / "g.ppm").write_bytes(b"P5\n2 2\n255\n" + bytes(4))
    with pytest.raises(InputError, match="PGM"):
        read_ppm(tmp_path / "g.ppm")


@pytest.mark.parametrize("data, says", [
    (b"", "empty"),
    (b"YUV4MPEG2 W8 H6 C420jpeg\n", "no frames"),
    (b"YUV4MPEG2 W8 H6 C420jpeg\nFRAME\n" + bytes(10), "truncated"),
    (b"YUV4MPEG2 W8 H6 C420jpeg\nJUNK\n" + bytes(72), "no FRAME"),
    (b"YUV4MPEG2 Wx H6\n", "not a number"),
    (b"YUV4MPEG2 H6\n", "no valid W and H"),
    (b"YUV4MPEG2 W8 H6 C444\nFRAME\n" + bytes(144), "only 4:2:0 and mono"),
    (b"RIFF....", "not a YUV4MPEG2"),
])
def test_malformed_y4m_is_refused(data, says):
    with time_limit(2), pytest.raises(InputError, match=says):
        parse_y4m(data, "v.y4m")


def test_folders_missing_empty_or_a_file_are_errors(tmp_path):
    with pytest.raises(InputError, match="no such folder"):
        frame_files(tmp_path / "typo")
    with pytest.raises(InputError, match="no PPM frames"):
        frame_files(tmp_path)
    (tmp_path / "f.ppm").write_bytes(b"P6\n1 1\n255\n\0\0\0")
    with pytest.raises(InputError, match="not a folder"):
        frame_files(tmp_path / "f.ppm")
    assert frame_files(tmp_path) == [tmp_path / "f.ppm"]


def test_pose_csvs_are_checked(tmp_path):
    cols = "frame," + ",".join(hm.JOINTS)
    good = tmp_path / "t.csv"
    good.write_text(cols + "\n0," + ",".join(["1.5"] * 20) + "\n1," + ",".join([""] * 20) + "\n")
    frames, ok, ang = read_pose_csv(good, hm.JOINTS)
    assert frames.tolist() == [0, 1] and ang.shape == (2, 20) and ang[0, 3] == 1.5 and np.isnan(ang[1, 0])
    cases = {"": "no rows", cols + "\n": "no rows", "a,b\n1,2\n": "no column frame",
             cols + "\nx," + ",".join(["1"] * 20) + "\n": "line 2", cols + "\n0," + ",".join(["deg"] * 20) + "\n":
             "line 2"}
    for text, says in cases.items():
        good.write_text(text)
        with pytest.raises(InputError, match=says):
            read_pose_csv(good, hm.JOINTS)
    good.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(InputError):
        read_pose_csv(good, hm.JOINTS)
    with pytest.raises(InputError, match="no such file"):
        read_pose_csv(tmp_path / "none.csv", hm.JOINTS)


def run_tools(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "db_tools", *args], capture_output=True, text=True, env=env,
                          timeout=60, cwd=ROOT)


def test_the_command_line_says_one_line_and_exits_1(tmp_path):
    frames = tmp_path / "frames"
    frames.mkdir()
    (frames / "0001.ppm").write_text("not a picture\n")
    db = tmp_path / "not.hpdb"
    db.write_bytes(b"HPDB but not one")
    cases = [
        (["estimate", "--db", str(db), "--frames", str(frames), "--out", str(tmp_path / "e.csv")], "not.hpdb"),
        (["estimate", "--db", str(tmp_path / "none.hpdb"), "--frames", str(frames), "--out", str(tmp_path / "e.csv")],
         "none.hpdb"),
        (["estimate", "--db", str(db), "--frames", str(tmp_path / "typo"), "--out", str(tmp_path / "e.csv")],
         "no such folder"),
        (["eval", "--truth", str(frames / "0001.ppm"), "--estimate", str(frames / "0001.ppm"), "--out",
          str(tmp_path / "r")], "0001.ppm"),
        (["info", str(frames / "0001.ppm")], "0001.ppm"),
    ]
    for args, says in cases:
        r = run_tools(*args)
        assert r.returncode == 1, (args, r.stdout, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and says in lines[0] and "Traceback" not in r.stderr, (args, r.stderr)


def test_a_bad_frame_in_the_folder_is_named(tmp_path):
    """Not a hang at 100 % CPU, as a text file named .ppm once was."""
    import db_tools.libhandpose as hp  # noqa: F401  (the library must load for estimate)
    frames = tmp_path / "frames"
    frames.mkdir()
    (frames / "0001.ppm").write_text("not a picture\n")
    db = ROOT / os.environ.get("HP_BUILD", "build") / "hand.hpdb"
    if not db.exists():
        pytest.skip(f"{db} not built (make db)")
    r = run_tools("estimate", "--db", str(db), "--frames", str(frames), "--out", str(tmp_path / "e.csv"))
    assert r.returncode == 1 and "0001.ppm: not a binary PPM" in r.stderr, r.stderr


def _never_more_than_refused(parse, data):
    with time_limit(2):
        try:
            out = parse(data)
        except InputError:
            return
    imgs = out if isinstance(out, list) else [out]
    for im in imgs:
        assert im.dtype == np.uint8 and im.ndim in (2, 3) and 0 < im.size <= len(data)


def mutated(seed_list):
    """A seed with a few bytes replaced, cut, or duplicated."""
    @st.composite
    def one(draw):
        data = bytearray(draw(st.sampled_from(seed_list)))
        for _ in range(draw(st.integers(0, 4))):
            op = draw(st.integers(0, 3))
            if not data:
                break
            i = draw(st.integers(0, len(data) - 1))
            if op == 0:
                data[i] = draw(st.integers(0, 255))
            elif op == 1:
                del data[i:]
            elif op == 2:
                data[i:i] = draw(st.binary(max_size=8))
            else:
                data[i:i + 1] = b""
        return bytes(data)
    return st.one_of(one(), st.binary(max_size=64))


FUZZ = settings(max_examples=FUZZ_EXAMPLES, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@FUZZ
@given(mutated(seeds()))
def test_fuzz_pnm(data):
    _never_more_than_refused(parse_pnm, data)


@FUZZ
@given(mutated(seeds()))
def test_fuzz_y4m(data):
    _never_more_than_refused(parse_y4m, data)


@pytest.mark.parametrize("path", sorted(REGRESS.iterdir()) if REGRESS.is_dir() else [], ids=lambda p: p.name)
def test_kept_regressions(path):
    data = path.read_bytes()
    _never_more_than_refused(parse_pnm, data)
    _never_more_than_refused(parse_y4m, data)
