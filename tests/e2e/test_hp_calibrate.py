"""hp_calibrate end to end: a rendered calibration recording (the spec's:
flat hand held, fist, spread) of a hand the database was built with, worn
with a known mount error: the fitted correction within 1 deg of it on each
axis, a profile hp_sim takes; each kind of recording that must be refused
is, with one line saying what to redo, and nothing is written."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from db_tools import build, camera, poses, render

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / os.environ.get("HP_BUILD", "build")


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    d = tmp_path_factory.mktemp("cal")
    path = d / "db.hpdb"
    build.build(path, entries=1500, n_shapes=2, n_mounts=2, seed=4, jobs=2, quiet=True)
    return path


def recording(out, motion_poses, turn=(0.0, 0.0, 0.0), shape_index=0, seed=2):
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    shape = build.shapes(2)[shape_index]
    yaw, pitch, roll = turn
    cam = render.Camera(render.Mount("worn", 0, 0, 0, pitch, yaw, roll))
    for i, p in enumerate(motion_poses):
        rgb, _ = render.render_frame(p, shape, cam, "medium", "checks", 3.0, rng)
        render.write_ppm(out / f"f{i:03d}.ppm", rgb)
    return out


def calibrate(db, frames, out, *extra):
    return subprocess.run([str(BUILD / "hp_calibrate"), "--db", str(db), "--out", str(out), *extra, str(frames)],
                          capture_output=True, text=True)


@pytest.mark.parametrize("turn", [(0.0, 6.0, 0.0), (5.0, -4.0, 2.0), (0.0, 0.0, 0.0)])
def test_recovers_the_mount_error(db, tmp_path, turn):
    frames = recording(tmp_path / "rec", poses.calibration_recording(90), turn)
    r = calibrate(db, frames, tmp_path / "me.ini")
    assert r.returncode == 0, r.stderr
    got = camera.read_mount(tmp_path / "me.ini")
    assert np.abs(np.array(got) - np.array(turn)).max() <= 1.0, (got, turn)
    assert camera.read_profile(tmp_path / "me.ini") == camera.CameraModel(k=[0.0] * 5)  # the spec camera
    # the profile is one hp_sim reads
    s = subprocess.run([str(BUILD / "hp_sim"), "--db", str(db), "--profile", str(tmp_path / "me.ini"), str(frames)],
                       capture_output=True, text=True)
    assert s.returncode == 0, s.stderr
    assert len(s.stdout.splitlines()) == 91


def test_refusals_write_nothing(db, tmp_path):
    fist = poses.calibration_recording(90)[36 + 13]  # the fist, held still
    closing = [poses.FLAT_HAND + (i / 59) * (fist - poses.FLAT_HAND) for i in range(60)]  # never still
    cases = [
        ("moving", closing, (0, 0, 0), "no still flat hand"),
        ("fist", [fist] * 40, (0, 0, 0), "the hand held still is not the flat hand"),
        ("turned", poses.calibration_recording(60), (35.0, 0.0, 0.0), "the camera has turned on its strap"),
    ]
    for name, seq, turn, says in cases:
        frames = recording(tmp_path / name, seq, turn)
        out = tmp_path / f"{name}.ini"
        r = calibrate(db, frames, out)
        assert r.returncode == 1, (name, r.stderr)
        err = r.stderr.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("hp_calibrate: refused, nothing written: ") and says in err[0], err
        assert not out.exists() and not Path(str(out) + ".tmp").exists()
    # bad usage
    r = subprocess.run([str(BUILD / "hp_calibrate"), "--db", str(db), str(tmp_path / "moving")], capture_output=True)
    assert r.returncode == 2
    # an empty folder is said, with the reason, and nothing is written
    (tmp_path / "empty").mkdir()
    r = calibrate(db, tmp_path / "empty", tmp_path / "e.ini")
    assert r.returncode == 1 and "empty: no .pgm or .ppm files" in r.stderr, r.stderr
    assert not (tmp_path / "e.ini").exists()


@pytest.fixture(scope="module")
def mix_db(tmp_path_factory):
    path = tmp_path_factory.mktemp("calmix") / "db.hpdb"
    build.build(path, entries=1500, n_shapes=2, n_mounts=2, seed=4, jobs=2, quiet=True, family="mix")
    return path


@pytest.mark.parametrize("family,size,turn", [("mesh", 1.0, (3.0, -2.0, 1.0)), ("mesh", 1.12, (0.0, 4.0, 0.0)),
                                              ("ellipsoid", 0.92, (-2.0, 0.0, 2.0))])
def test_a_hand_unlike_the_database_is_fitted_not_refused(mix_db, tmp_path, family, size, turn):
    """Hands of other families than the database's poses, one large enough
    to reach out of the view: calibrated, never refused for their shape
    (docs/calibration.md); the mount within 1.5 deg on each axis for the
    mesh hands the database's atlas knows. The ellipsoid hand, a family no
    database holds, is accepted, its mount not asserted: it is fitted
    against flat hands unlike it (docs/accuracy.md gives its errors)."""
    from db_tools import ellipsoid_hand, mesh_hand
    shape = (mesh_hand if family == "mesh" else ellipsoid_hand).sample(np.random.default_rng(8), size=size)
    out = tmp_path / "rec"
    out.mkdir()
    rng = np.random.default_rng(3)
    yaw, pitch, roll = turn
    cam = render.Camera(render.Mount("worn", 0, 0, 0, pitch, yaw, roll))
    for i, p in enumerate(poses.calibration_recording(90)):
        rgb, _ = render.render_frame(p, shape, cam, "medium", "checks", 3.0, rng)
        render.write_ppm(out / f"f{i:03d}.ppm", rgb)
    r = calibrate(mix_db, out, tmp_path / "me.ini")
    assert r.returncode == 0, r.stderr
    got = camera.read_mount(tmp_path / "me.ini")
    if family == "mesh":
        assert np.abs(np.array(got) - np.array(turn)).max() <= 1.5, (got, turn, r.stderr)
        # the profile names the atlas's flat hand it matched: one of the mesh family
        import configparser
        prof = configparser.ConfigParser()
        prof.read(tmp_path / "me.ini")
        matched = build.calibration_hands(2, "mix")[int(prof["fit"]["hand_entry"])]
        assert matched.family == "mesh", prof["fit"]["hand_entry"]
        # its segments near the hand's own: within 3 mm on average over the
        # 15, the middle finger within 9 mm (on the validation suite's mesh
        # hands: 1.7 mm and at most 8.9, docs/calibration.md)
        from db_tools.suites import shape_fit
        (sg, lg, _), (st, lt, _) = shape_fit.hand_measures(matched), shape_fit.hand_measures(shape)
        assert np.abs(sg - st).mean() <= 3.0 and abs(lg - lt) <= 9.0, (sg - st, lg - lt)
    if size > 1.1:
        assert "reaches out of the view" in r.stderr


def test_personal_database(tmp_path):
    # db_tools build --profile: rendered through the profile's camera at
    # its mount, both in the header; a calibration against it gives the
    # correction against the spec's nominal mount, as with the default
    # database (the personal one's flat hand is rendered turned); hp_sim
    # reads it through the profile it was built from.
    from db_tools import hpdb
    fish = camera.CameraModel("fisheye", 640, 480, 640 / np.pi * 1.9, 640 / np.pi * 1.9, 319.5, 239.5, [0.0] * 4)
    prof = camera.write_profile(tmp_path / "op.ini", fish, {"mount": {"yaw": 0.0, "pitch": 6.0, "roll": 0.0}})
    path = tmp_path / "op.hpdb"
    build.build(path, entries=300, n_shapes=2, n_mounts=2, seed=4, jobs=2, quiet=True, profile=prof)
    h, sec = hpdb.read(path)
    assert (h.frame_width, h.frame_height) == (640, 480) and h.mount == (0.0, 6.0, 0.0)
    assert h.camera[0] == "fisheye" and h.camera[1:5] == (fish.fx, fish.fy, 319.5, 239.5)
    assert h.description.startswith("personal: fisheye camera 640x480")
    # a recording through that camera, worn 2 deg further down than the profile says
    out = tmp_path / "rec"
    out.mkdir()
    rng = np.random.default_rng(5)
    cam = render.Camera(render.Mount("worn", 0, 0, 0, 8.0, 0, 0), model=fish)
    for i, p in enumerate(poses.calibration_recording(90)):
        rgb, _ = render.render_frame(p, build.shapes(2)[0], cam, "medium", "checks", 3.0, rng)
        render.write_ppm(out / f"f{i:03d}.ppm", rgb)
    r = calibrate(path, out, tmp_path / "again.ini", "--camera", str(prof))
    assert r.returncode == 0, r.stderr
    got = camera.read_mount(tmp_path / "again.ini")
    assert np.abs(np.array(got) - [0.0, 8.0, 0.0]).max() <= 1.0, got
    s = subprocess.run([str(BUILD / "hp_sim"), "--db", str(path), "--profile", str(prof), str(out)],
                       capture_output=True, text=True)
    assert s.returncode == 0, s.stderr
    assert len(s.stdout.splitlines()) == 91
    # refused: a profile that is none
    (tmp_path / "bad.ini").write_text("[camera]\nmodel = pinhole\n")
    b = subprocess.run([sys.executable, "-m", "db_tools", "build", "--profile", str(tmp_path / "bad.ini"), "--out",
                        str(tmp_path / "bad.hpdb"), "--entries", "10"], capture_output=True, text=True)
    assert b.returncode == 1 and "not an operator profile" in b.stderr and not (tmp_path / "bad.hpdb").exists()


def test_personal_database_of_the_fitted_hand(db, tmp_path):
    # the profile names the database it was fitted against and the hand it
    # matched there; db_tools build --profile with that database's
    # arguments renders that hand at PERSONAL_SIZES, with others refuses
    import configparser
    from db_tools import hpdb
    frames = recording(tmp_path / "rec", poses.calibration_recording(90), (0.0, 3.0, 0.0), shape_index=1)
    r = calibrate(db, frames, tmp_path / "me.ini")
    assert r.returncode == 0, r.stderr
    # and it says how to build that database
    assert f"db_tools build --profile {tmp_path / 'me.ini'} --out" in r.stderr, r.stderr
    prof = configparser.ConfigParser()
    prof.read(tmp_path / "me.ini")
    assert prof["fit"]["database"] == bytes(hpdb.read(db)[0].build_id).hex()
    hand = build.calibration_hands(2, "capsule")[int(prof["fit"]["hand_entry"])]
    path = tmp_path / "me.hpdb"
    build.build(path, entries=1500, n_shapes=2, n_mounts=2, seed=4, jobs=2, quiet=True, profile=tmp_path / "me.ini")
    desc = hpdb.read(path)[0].description
    assert all(f"{hand.name}x{f:g}: " in desc for f in build.PERSONAL_SIZES), desc
    with pytest.raises(ValueError, match="fitted against another database"):
        build.build(tmp_path / "other.hpdb", entries=1500, n_shapes=2, n_mounts=2, seed=5, jobs=2, quiet=True,
                    profile=tmp_path / "me.ini")
    assert not (tmp_path / "other.hpdb").exists()


def relit_recording(out, motion_poses, light, background=None, seed=3):
    """A recording of the database's first hand at the nominal mount under
    one of db_tools.suites.lighting.LIGHTS; background: an RGB colour painted (with noise)
    over everything that is not hand."""
    from db_tools.suites import lighting
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    for i, p in enumerate(motion_poses):
        rgb, sil = render.render_frame(p, build.shapes(2)[0], render.Camera(), "light", "stripes", 3.0, rng)
        if background is not None:
            rgb[~sil] = np.clip(np.array(background) + rng.normal(0, 6, ((~sil).sum(), 3)), 0, 255)
        render.write_ppm(out / f"f{i:03d}.ppm", lighting.relit(rgb, light, rng))
    return out


def test_skin_learned_under_cool_light(db, tmp_path):
    # Under cool light the fixed box loses the light hand; the calibration
    # under the same light learns its skin, writes [skin], and hp_sim with
    # the profile finds the hand in every frame of a motion. A background
    # of the hand's own colour is refused, saying what to change.
    rec = relit_recording(tmp_path / "rec", poses.calibration_recording(90), "cool light")
    motion = relit_recording(tmp_path / "motion", poses.motion("grasp", 30, np.random.default_rng(4)), "cool light", seed=5)
    r = calibrate(db, rec, tmp_path / "me.ini")
    assert r.returncode == 0, r.stderr
    assert "skin learned" in r.stderr
    text = (tmp_path / "me.ini").read_text()
    assert "[skin]" in text and text.count("\nlit_") == 32
    found = {}
    for name, extra in (("box", []), ("learned", ["--profile", str(tmp_path / "me.ini")])):
        s = subprocess.run([str(BUILD / "hp_sim"), "--db", str(db), *extra, str(motion)], capture_output=True, text=True)
        assert s.returncode == 0, s.stderr
        rows = s.stdout.splitlines()[1:]
        found[name] = sum(1 for row in rows if row.split(",")[1] == "ok")
    assert found["box"] <= 3 and found["learned"] == 30, found
    # --no-skin: the mount alone
    r = calibrate(db, rec, tmp_path / "mount-only.ini", "--no-skin")
    assert r.returncode == 0 and "[skin]" not in (tmp_path / "mount-only.ini").read_text()
    # the background painted the hand's colour under the same light
    hand_colour = render.SKIN_TONES["light"]
    rec2 = relit_recording(tmp_path / "alike", poses.calibration_recording(60), "as rendered", background=hand_colour)
    r = calibrate(db, rec2, tmp_path / "alike.ini")
    assert r.returncode == 1 and not (tmp_path / "alike.ini").exists(), r.stderr
    assert "look alike in colour" in r.stderr and "background of another colour" in r.stderr, r.stderr


@pytest.fixture(scope="module")
def neutral_session(db, tmp_path_factory):
    """A calibration recording and 12 frames of a motion of the database's
    first (light-skinned) hand, rendered once; relit per test."""
    d = tmp_path_factory.mktemp("lights")
    rng = np.random.default_rng(9)
    frames = []
    for p in list(poses.calibration_recording(90)) + list(poses.motion("spread", 12, rng)):
        rgb, _ = render.render_frame(p, build.shapes(2)[0], render.Camera(), "light", "stripes", 3.0, rng)
        frames.append(rgb)
    return frames


@pytest.mark.parametrize("light", ["as rendered", "exposure x0.5", "exposure x1.5", "cool light", "warm light",
                                   "contrast halved", "noise sigma 20"])
def test_skin_learned_under_each_light(db, neutral_session, tmp_path, light):
    # each light of the lighting suites: the recording under it calibrates,
    # with a [skin], and the motion's frames under the same light all give
    # a hand through the profile
    from db_tools.suites import lighting
    rng = np.random.default_rng(10)
    rec, motion = tmp_path / "rec", tmp_path / "motion"
    rec.mkdir()
    motion.mkdir()
    for i, rgb in enumerate(neutral_session):
        render.write_ppm((rec if i < 90 else motion) / f"f{i:03d}.ppm", lighting.relit(rgb, light, rng))
    r = calibrate(db, rec, tmp_path / "me.ini")
    assert r.returncode == 0 and "skin learned" in r.stderr, r.stderr
    s = subprocess.run([str(BUILD / "hp_sim"), "--db", str(db), "--profile", str(tmp_path / "me.ini"), str(motion)],
                       capture_output=True, text=True)
    assert s.returncode == 0, s.stderr
    assert [row.split(",")[1] for row in s.stdout.splitlines()[1:]] == ["ok"] * 12
