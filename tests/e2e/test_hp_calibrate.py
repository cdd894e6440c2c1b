"""hp_calibrate end to end: a rendered calibration recording (the spec's:
flat hand held, fist, spread) of a hand the database was built with, worn
with a known mount error: the fitted correction within 1 deg of it on each
axis, a profile hp_sim takes; each kind of recording that must be refused
is, with one line saying what to redo, and nothing is written."""
import os
import subprocess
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
        ("fist", [fist] * 40, (0, 0, 0), "the fit is poor"),
        ("cut", poses.calibration_recording(60), (35.0, 0.0, 0.0), "cut off at the frame's"),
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
