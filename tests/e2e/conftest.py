"""Shared by the end-to-end tests: a small database and a rendered motion
of a hand that is not one of its own."""
import numpy as np
import pytest

from db_tools import build, poses, render


@pytest.fixture(scope="session")
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp("wrist")
    db = d / "db.hpdb"
    build.build(db, entries=3000, n_shapes=2, n_mounts=2, seed=5, jobs=2, quiet=True)
    frames = d / "frames"
    frames.mkdir()
    rng = np.random.default_rng(8)
    shape = build.shapes(1, seed=993)[0]  # not one of the database's hands
    truth = []
    for i, p in enumerate(poses.motion("grasp", 90, rng)):
        rgb, _ = render.render_frame(p, shape, render.Camera(), "medium", "checks", 3.0, rng)
        render.write_ppm(frames / f"f{i:03d}.ppm", rgb)
        truth.append(p)
    return d, db, frames, np.array(truth)
