"""hp_sim end to end: every input kind, both output formats, the dump, the
timing line, and each kind of bad input. Its CSV must be byte-identical to
db_tools estimate's (the same library call, hp_pose_estimate)."""
import json
import os
import re
import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest

from db_tools import build, evaluate, poses, render

ROOT = Path(__file__).resolve().parents[2]
HP_SIM = str(ROOT / os.environ.get("HP_BUILD", "build") / "hp_sim")
LAST = re.compile(r"^hp_sim: (\d+) frames, \d+\.\d{3} ms/frame \(features \d+\.\d{3} ms, search \d+\.\d{3} ms\); database opened in \d+\.\d{3} ms$")


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp("sim")
    db = d / "db.hpdb"
    build.build(db, entries=1500, n_shapes=2, n_mounts=2, seed=4, jobs=2, quiet=True)
    frames = d / "frames"
    frames.mkdir()
    rng = np.random.default_rng(3)
    shape = build.shapes(1, seed=991)[0]
    rgbs = []
    for i, p in enumerate(poses.motion("grasp", 12, rng)):
        rgb, _ = render.render_frame(p, shape, render.Camera(), "medium", "stripes", 3.0, rng)
        render.write_ppm(frames / f"f{i:03d}.ppm", rgb)
        rgbs.append(rgb)
    return d, db, frames, rgbs


def blended(sec, idx, scores, mean=False):
    """The pose and spread hp_pose_estimate gives for these entries and their
    scores (ascending), in degrees: the median of each joint with entry i
    weighted by the poses behind it times round(65535 exp(-x / 32)),
    x = floor(32 (s_i - s_0) / max(s_0, 1)), none from x = 256 (or, mean:
    their mean weighted by the poses alone), and the weighted mean distance
    of the entries from it."""
    n = len([e for e in idx if e >= 0])
    idx = list(idx[:n])
    sc = [int(v) for v in scores[:n]]
    w = sec["weights"][idx].astype(np.int64)
    if not mean:
        x = [(v - sc[0]) * 32 // max(sc[0], 1) for v in sc]
        w = w * np.array([int(np.floor(65535 * np.exp(-k / 32) + 0.5)) if k < 256 else 0 for k in x], np.int64)
    jt = sec["joints"][idx].astype(np.int64)
    ang = np.zeros(20)
    for j in range(20):
        if mean:
            ang[j] = (w * jt[:, j]).sum() / w.sum()
        else:  # the smallest value whose weight at or below it reaches half the total
            ang[j] = min(v for v in jt[:, j] if 2 * w[jt[:, j] <= v].sum() >= w.sum())
    spread = (w[:, None] * np.abs(jt - ang)).sum(0) / w.sum()
    return ang / 100, spread / 100


def run(*args, stdin=None):
    return subprocess.run([HP_SIM, *map(str, args)], capture_output=True, input=stdin)


def test_csv_equals_db_tools_estimate(data):
    d, db, frames, _ = data
    for flags, kw in (((), {}), (("--paper",), {"paper": True}), (("--blend", "7", "--no-parts"), {"k": 7, "parts": False})):
        r = run("--db", db, *flags, "--csv", d / "sim.csv", frames)
        assert r.returncode == 0, r.stderr
        lines = r.stderr.decode().strip().splitlines()
        assert LAST.match(lines[-1]) and LAST.match(lines[-1]).group(1) == "12"
        assert evaluate.estimate(db, sorted(frames.glob("*.ppm")), d / "py.csv", **kw) == 12
        assert (d / "sim.csv").read_bytes() == (d / "py.csv").read_bytes(), flags
        header = (d / "sim.csv").read_text().splitlines()[0]
        assert header == ",".join(evaluate.HEADER)
    # the default is the product's answer, not the paper's best entry
    assert run("--db", db, frames).stdout != run("--db", db, "--paper", frames).stdout


def test_json_lines_and_stdout(data):
    d, db, frames, _ = data
    r = run("--db", db, "--json", "--paper", frames / "f000.ppm", frames / "f001.ppm")
    assert r.returncode == 0, r.stderr
    rows = [json.loads(line) for line in r.stdout.decode().splitlines()]
    assert [x["frame"] for x in rows] == [0, 1]
    assert all(x["status"] == "ok" and len(x["joints"]) == 20 for x in rows)
    # one entry: nothing to spread over
    assert all(list(x["spread"]) == list(x["joints"]) and set(x["spread"].values()) == {0.0} for x in rows)
    # the answer is the rank-weighted median of the blended entries and the
    # spread their weighted mean distance from it (recomputed from the library calls)
    from db_tools import hpdb, libhandpose as hp
    h, sec = hpdb.read(db)
    st, f = hp.Extractor(720, 480, norm="fixed", fixed_rect=tuple(h.fixed_rect))(render.read_ppm(frames / "f006.ppm"), "rgb24")
    _, _, idx, e = hp.search_k(hp.Database.from_file(db), f, 6)
    answers = []
    for mode in ((), ("--blend-mean",)):
        r = run("--db", db, "--json", "--blend", "6", "--no-parts", *mode, frames / "f006.ppm")
        row = json.loads(r.stdout.decode())
        ang, spread = blended(sec, idx, e, mean=bool(mode))
        answers.append([row["joints"][n] for n in evaluate.HEADER[4:]])
        assert np.allclose(answers[-1], ang, atol=0.006)
        assert np.allclose([row["spread"][n] for n in evaluate.HEADER[4:]], spread, atol=0.006)
    assert not np.allclose(answers[0], answers[1], atol=0.006)  # median and mean differ here
    assert max(row["spread"].values()) > 0
    c = run("--db", db, frames / "f000.ppm").stdout.decode().splitlines()
    assert int(c[1].split(",")[2]) == rows[0]["db_index"]


def test_concatenated_ppm_on_stdin(data):
    d, db, frames, _ = data
    blob = b"".join((frames / f"f{i:03d}.ppm").read_bytes() for i in range(4))
    r = run("--db", db, "-", stdin=blob)
    assert r.returncode == 0, r.stderr
    assert len(r.stdout.decode().splitlines()) == 5


def yuv420(rgb):
    y, cb, cr = render.rgb_to_ycbcr(rgb)
    h, w = y.shape
    sub = [np.rint(p.reshape(h // 2, 2, w // 2, 2).astype(float).mean(axis=(1, 3))).astype(np.uint8) for p in (cb, cr)]
    return y, sub[0], sub[1]


def test_y4m_and_raw_yuyv(data):
    d, db, frames, rgbs = data
    y4m = b"YUV4MPEG2 W720 H480 F30:1 Ip A1:1 C420jpeg\n"
    yuyv = b""
    for rgb in rgbs[:5]:
        y, u, v = yuv420(rgb)
        y4m += b"FRAME\n" + y.tobytes() + u.tobytes() + v.tobytes()
        packed = np.zeros((480, 720, 2), np.uint8)
        packed[:, :, 0] = y
        packed[:, 0::2, 1] = np.repeat(u, 2, axis=0)
        packed[:, 1::2, 1] = np.repeat(v, 2, axis=0)
        yuyv += packed.tobytes()
    (d / "seq.yuyv").write_bytes(yuyv)
    a = run("--db", db, "-", stdin=y4m)
    b = run("--db", db, "--size", "720x480", d / "seq.yuyv")
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    # the same pixels as YUYV either way: the same answers
    assert a.stdout == b.stdout
    rows = a.stdout.decode().splitlines()[1:]
    assert len(rows) == 5 and all(r.split(",")[1] == "ok" for r in rows)


def test_pgm_and_binarize_options(data):
    d, db, frames, rgbs = data
    y = render.rgb_to_ycbcr(rgbs[0])[0]
    (d / "grey.pgm").write_bytes(b"P5\n# a comment\n720 480\n255\n" + y.tobytes())
    for opt in ([], ["--binarize", "otsu"], ["--binarize", "100"]):
        r = run("--db", db, *opt, d / "grey.pgm")
        assert r.returncode == 0, r.stderr
        assert len(r.stdout.decode().splitlines()) == 2
    assert run("--db", db, "--binarize", "skin", d / "grey.pgm").returncode == 1  # no chroma in grey
    assert run("--db", db, "--binarize", "300", d / "grey.pgm").returncode == 2  # bad usage


def test_dump_writes_readable_pngs(data):
    d, db, frames, _ = data
    out = d / "dump"
    out.mkdir()
    # named by their inputs, not by the order they were processed in
    r = run("--db", db, "--dump", out, frames / "f005.ppm", frames / "f000.ppm")
    assert r.returncode == 0, r.stderr
    pngs = sorted(out.glob("*.png"))
    assert [p.name for p in pngs] == ["f000.png", "f005.png"]
    two = d / "two.ppm"
    two.write_bytes((frames / "f000.ppm").read_bytes() + (frames / "f005.ppm").read_bytes())
    assert run("--db", db, "--dump", out, two).returncode == 0
    assert (out / "two.png").exists() and (out / "two-00001.png").exists()
    img = cv2.imread(str(pngs[0]))
    assert img is not None and img.shape == (480, 2 * 720 + 2 * 448, 3)
    assert (img[:, 720:1440] > 0).any()  # the mask panel shows the hand


def one_error_line(r):
    err = r.stderr.decode().strip().splitlines()
    return r.returncode == 1 and len(err) == 1 and err[0].startswith("hp_sim: ")


def test_bad_inputs(data, tmp_path):
    d, db, frames, _ = data
    good = (frames / "f000.ppm").read_bytes()
    (tmp_path / "short.ppm").write_bytes(good[:len(good) // 2])
    (tmp_path / "junk.bin").write_bytes(b"\x00\x01garbage" * 10)
    (tmp_path / "bad.yuyv").write_bytes(b"\x80" * (720 * 480 * 2 + 10))
    (tmp_path / "p3.ppm").write_bytes(b"P3\n2 2\n255\n0 0 0 0 0 0 0 0 0 0 0 0\n")
    (tmp_path / "db_short.hpdb").write_bytes(Path(db).read_bytes()[:5000])
    assert one_error_line(r := run("--db", db, tmp_path / "short.ppm")) and b"truncated" in r.stderr
    assert one_error_line(r := run("--db", db, tmp_path / "junk.bin")) and b"unknown" in r.stderr
    assert one_error_line(run("--db", db, "--size", "720x480", tmp_path / "bad.yuyv"))
    assert one_error_line(run("--db", db, tmp_path / "p3.ppm"))
    # Y4M: a stream cut inside a FRAME tag is damaged, not ended; a size
    # with trailing junk is refused, not read as its leading digits
    y4m = b"YUV4MPEG2 W720 H480 C420jpeg\n" + b"FRAME\n" + bytes(720 * 480 * 3 // 2)
    (tmp_path / "cut.y4m").write_bytes(y4m + b"FRA")
    (tmp_path / "size.y4m").write_bytes(y4m.replace(b"W720", b"W720x"))
    assert one_error_line(r := run("--db", db, tmp_path / "cut.y4m")) and b"truncated frame header" in r.stderr
    assert one_error_line(r := run("--db", db, tmp_path / "size.y4m")) and b"bad frame size" in r.stderr
    assert one_error_line(run("--db", db, tmp_path / "missing.ppm"))
    assert one_error_line(r := run("--db", tmp_path / "db_short.hpdb", frames)) and b"truncated" in r.stderr
    assert one_error_line(run("--db", tmp_path / "nothere.hpdb", frames))
    # bad usage is status 2, with a line saying what is wrong
    for args in (("--db", db), ("--db", db, "--size", "7x", frames), ("--bogus", frames),
                 ("--db", db, "--blend", "0", frames), ("--db", db, "--blend", "5x", frames),
                 ("--db", db, "--candidates", "257", frames)):
        r = run(*args)
        assert r.returncode == 2 and r.stderr.decode().startswith("hp_sim: "), args


def test_bad_frame_in_a_directory_is_skipped(data, tmp_path):
    d, db, frames, _ = data
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    for i in range(3):
        (mixed / f"f{i}.ppm").write_bytes((frames / f"f00{i}.ppm").read_bytes())
    (mixed / "f1b.ppm").write_bytes(b"P6\n720 480\n255\nshort")
    r = run("--db", db, mixed)
    assert r.returncode == 3
    err = r.stderr.decode().strip().splitlines()
    assert any("f1b.ppm" in e and "skipped" in e for e in err)
    assert LAST.match(err[-1]).group(1) == "3"
    assert len(r.stdout.decode().splitlines()) == 4


def test_parts_equal_the_library_calls(data, tmp_path):
    # --parts: the 256 best of the tracked search, each part's 5 best of them
    # by hp_parts_rank, each part's joints their median weighted by the
    # poses behind them and a kernel of their part score; recomputed here
    from db_tools import hpdb, libhandpose as hp
    d, db, frames, _ = data
    r = run("--db", db, "--track", "--blend", "5", "--parts", "--csv", tmp_path / "parts.csv", frames)
    assert r.returncode == 0, r.stderr
    dbo = hp.Database.from_file(db)
    h, sec = hpdb.read(db)
    assert len(h.part_blocks) == 5 and sec["weights"].max() > 1  # some entries merge several poses
    ext = hp.Extractor(720, 480, norm="fixed", fixed_rect=tuple(h.fixed_rect))
    rows, last = [], -1
    for i, p in enumerate(sorted(frames.glob("*.ppm"))):
        st, f = ext(render.read_ppm(p), "rgb24")
        st, m, cand, _ = hp.search_k(dbo, f, 256, seed=last)
        last = cand[0]
        best, score = hp.parts_rank(dbo, f, cand, 5, 20, scores=True)
        ang = [blended(sec, best[j // 4], score[j // 4])[0][j] for j in range(20)]
        rows.append(f"{i},ok,{m.index},{m.e_q8 / 256.0:.2f}," + ",".join(f"{v:.2f}" for v in ang))
    assert (tmp_path / "parts.csv").read_text().splitlines()[1:] == rows
    # per-part answers differ from the whole hand's somewhere (else the test shows nothing)
    r2 = run("--db", db, "--blend", "5", "--no-parts", "--csv", tmp_path / "whole.csv", frames)
    assert (tmp_path / "whole.csv").read_text() != (tmp_path / "parts.csv").read_text()
    # a database without a part table: one clear line, no output
    h2 = hpdb.Header(**{k: getattr(h, k) for k in ("norm_mode", "fixed_rect", "description")})
    hpdb.write(tmp_path / "noparts.hpdb", h2, sec["silhouettes"], sec["ridges"], sec["hlac"], sec["joints"],
               sec["weights"])
    r3 = run("--db", tmp_path / "noparts.hpdb", "--parts", "--csv", tmp_path / "x.csv", frames)
    assert r3.returncode != 0 and b"no part table" in r3.stderr
    assert run("--db", db, "--parts-mix", "300", frames).returncode != 0


def test_profile(data, tmp_path):
    # --profile: the spec's camera without a correction reads exactly what
    # the downscale reads (the same bytes); a turned mount changes the
    # answer; frames of another size than the profile's camera, a bad
    # profile and a profile with a non-fixed database are refused
    from db_tools import camera
    d, db, frames, _ = data
    spec = camera.write_profile(tmp_path / "spec.ini", camera.spec_camera())
    turned = camera.write_profile(tmp_path / "turned.ini", camera.spec_camera(), {"mount": {"pitch": 6.0}})
    small = camera.write_profile(tmp_path / "small.ini", camera.CameraModel("pinhole", 640, 480, 268.5, 268.5,
                                                                              319.5, 239.5, []))
    plain = run("--db", db, frames)
    assert plain.returncode == 0
    r = run("--db", db, "--profile", spec, frames)
    assert r.returncode == 0, r.stderr
    assert r.stdout == plain.stdout
    r = run("--db", db, "--profile", turned, frames)
    assert r.returncode == 0 and r.stdout != plain.stdout
    assert one_error_line(r := run("--db", db, "--profile", small, frames)) and b"640x480" in r.stderr
    (tmp_path / "bad.ini").write_text("[camera]\nmodel = lens\n")
    assert one_error_line(r := run("--db", db, "--profile", tmp_path / "bad.ini", frames)) and b"bad.ini:2" in r.stderr
    assert one_error_line(run("--db", db, "--profile", tmp_path / "none.ini", frames))


def test_an_empty_folder_is_an_error(data, tmp_path):
    d, db, frames, _ = data
    (tmp_path / "empty").mkdir()
    r = run("--db", db, tmp_path / "empty")
    assert one_error_line(r) and b"no .pgm or .ppm files" in r.stderr, r.stderr



def test_budget(data):
    """--budget: within what a frame needs, the unbounded answer; below it
    the JSON says the frame was cut, and how much was spent and ruled on;
    a budget out of range is bad usage."""
    d, db, frames, _ = data
    rows = {}
    for b in ("0", "1000000", "1"):
        r = run("--db", db, "--json", "--budget", b, frames)
        assert r.returncode == 0, r.stderr
        rows[b] = [json.loads(line) for line in r.stdout.decode().splitlines()]
    assert all("cut" not in x and x["work"] > 1 for x in rows["0"])
    assert [x["joints"] for x in rows["1000000"]] == [x["joints"] for x in rows["0"]]
    # one unit: cut before the first entry was ruled on, no answer
    assert all(x["status"] == "cut" and x["work"] == 1 and x["scanned"] == 0 and "joints" not in x for x in rows["1"])
    r = run("--db", db, "--json", "--budget", "2000", frames)  # about 200 entries in full, then cut: an answer
    cut = [json.loads(line) for line in r.stdout.decode().splitlines()]
    assert all(x["status"] == "ok" and x["cut"] is True and x["work"] == 2000 and 0 < x["scanned"] < 1500
               for x in cut), [(x["status"], x.get("cut"), x.get("work"), x.get("scanned")) for x in cut]
    for bad in ("-1", "10000001", "many"):
        r = run("--db", db, "--budget", bad, frames)
        assert r.returncode == 2 and b"--budget" in r.stderr, (bad, r.stderr)


def test_left_hand_is_the_mirror_image(data, tmp_path):
    """hp_sim --left: a left hand's frame gives the right hand's answer for
    its mirror image, bit for bit where the mirror is exact: the right
    frames mirrored, and a left hand rendered by db_tools' renderer (its
    silhouette is the right one's mirror image exactly) in flat colours; in
    the renderer's shaded, textured, noisy frames (shading and background
    are not symmetric) the answers stay close."""
    d, db, frames, rgbs = data
    right, mirrored, flat_r, flat_l, shaded_l = (tmp_path / n for n in ("r", "m", "fr", "fl", "sl"))
    for p in (right, mirrored, flat_r, flat_l, shaded_l):
        p.mkdir()
    rng = np.random.default_rng(5)
    shape = build.shapes(1, seed=991)[0]
    left_shape = build.shapes(1, seed=991)[0]
    left_shape.left = True
    for i, p in enumerate(poses.motion("pinch", 10, rng)):
        rgb, sil = render.render_frame(p, shape, render.Camera(), "medium", "stripes", 3.0, np.random.default_rng(i))
        render.write_ppm(right / f"f{i:03d}.ppm", rgb)
        render.write_ppm(mirrored / f"f{i:03d}.ppm", rgb[:, ::-1])
        lrgb, lsil = render.render_frame(p, left_shape, render.Camera(), "medium", "stripes", 3.0,
                                         np.random.default_rng(i))
        render.write_ppm(shaded_l / f"f{i:03d}.ppm", lrgb)
        assert np.array_equal(lsil, sil[:, ::-1])
        for out, s in ((flat_r, sil), (flat_l, lsil)):
            img = np.where(s[..., None], np.array([200, 140, 110], np.uint8), np.array([40, 90, 50], np.uint8))
            render.write_ppm(out / f"f{i:03d}.ppm", img.astype(np.uint8))

    def answers(folder, *extra):
        r = run("--db", db, "--json", *extra, folder)
        assert r.returncode == 0, r.stderr
        return [{k: v for k, v in json.loads(x).items() if k != "file"} for x in r.stdout.decode().splitlines()]
    want = answers(right)
    assert len(want) == 10 and all(a["status"] == "ok" for a in want)
    assert answers(mirrored, "--left") == want
    assert answers(flat_l, "--left") == answers(flat_r)
    assert answers(mirrored) != want  # the mirror image read as a right hand is another hand
    shaded = answers(shaded_l, "--left")
    err = np.mean([np.abs(np.array(list(a["joints"].values())) - np.array(list(b["joints"].values()))).mean()
                   for a, b in zip(shaded, want)])
    assert err < 2.0, err
