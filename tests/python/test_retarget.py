"""Robot retargeting at build time (db_tools.retarget, docs/retargeting.md):
the vector objective's gradient against finite differences, the joints in
the URDF's order with the part each one follows, the stored joints against
dex-retargeting's own answer where it is installed, and `db_tools
retarget` adding and replacing robot sections that the library then
blends. Needs the retarget extra (make check-retarget); skipped without."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pinocchio", reason="the retarget extra is not installed (make check-extras runs this)")
pytest.importorskip("nlopt", reason="the retarget extra is not installed (make check-extras runs this)")
pytest.importorskip("yaml", reason="the retarget extra is not installed (make check-extras runs this)")

from db_tools import hand_model as hm  # noqa: E402
from db_tools import hpdb  # noqa: E402
from db_tools import keypoints as kpts  # noqa: E402
from db_tools import libhandpose as hp  # noqa: E402
from db_tools import retarget as rt  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = {f"{n}_{side}": ROOT / "db_tools" / "robots" / f"{n}_{side}.yml"
           for n in ("allegro_hand", "leap_hand", "shadow_hand") for side in ("right", "left")}
RNG = np.random.default_rng(21)
RANGE = np.array([60, 60, 60, 80] + [90, 20, 100, 80] * 4, float)  # a plausible span per joint, degrees


def keypoints(pose, r):
    """The human keypoints a robot follows: a left robot the left hand's (the mirror image)."""
    return kpts.keypoints(pose, hm.HandShape(left=r.cfg.left))


def random_pose():
    p = RNG.uniform(0, 1, 20) * RANGE
    p[[5, 9, 13, 17]] -= 10  # abduction both ways
    return p


@pytest.fixture(scope="module")
def robots():
    return {n: rt.VectorRetargeting(rt.load_config(c)) for n, c in CONFIGS.items()}


@pytest.mark.parametrize("name", list(CONFIGS))
def test_gradient_is_the_objectives(robots, name):
    r = robots[name]
    for _ in range(3):
        k = keypoints(random_pose(), r)
        target = r.human_vectors(k) * r.cfg.scaling
        q0 = r.rest.astype(float)
        f = r._objective(target, q0)
        x = RNG.uniform(r.lower, r.upper)
        g = np.zeros(len(x))
        f(x, g)
        g -= 2 * rt.NORM_DELTA * (x - q0)  # the pull to the start is in the gradient alone, as dex-retargeting's
        num = np.array([(f(x + e, np.zeros(0)) - f(x - e, np.zeros(0))) / 2e-6 for e in np.eye(len(x)) * 1e-6])
        assert np.allclose(g, num, atol=1e-6, rtol=1e-4)


def test_joints_in_the_urdfs_order_with_their_parts(robots):
    a = robots["allegro_hand_right"]
    assert a.names == [f"joint_{i}.0" for i in range(16)]
    # joints 0-3 the index finger's (link_3.0_tip), 4-7 middle, 8-11 ring, 12-15 thumb
    assert a.parts() == [1] * 4 + [2] * 4 + [3] * 4 + [0] * 4
    s = robots["shadow_hand_right"]
    assert s.names[:3] == ["WRJ2", "WRJ1", "FFJ4"]
    parts = dict(zip(s.names, s.parts()))
    assert parts["WRJ2"] == parts["WRJ1"] == hpdb.WHOLE_HAND  # the wrist moves every fingertip
    assert parts["LFJ5"] == 4 and parts["THJ5"] == 0 and parts["FFJ1"] == 1 and parts["RFJ3"] == 3
    lo, hi = a.limits_cdeg()
    assert lo[0] == -2693 and hi[0] == 2693  # +-0.47 rad, rounded outwards


@pytest.mark.parametrize("name", list(CONFIGS))
def test_retargeting_brings_the_vectors_closer(robots, name):
    r = robots[name]
    for _ in range(4):
        k = keypoints(random_pose(), r)
        q = r.solve(k)
        slack = rt.LIMIT_EPS + 1e-6  # the bounds, as float32 holds them
        assert np.all(q >= r.lower - slack) and np.all(q <= r.upper + slack)
        assert r.fingertip_error_mm(q, k).mean() < r.fingertip_error_mm(r.rest, k).mean()


@pytest.mark.parametrize("name", list(CONFIGS))
def test_stored_joints_equal_dex_retargetings_answer(robots, name):
    dr = pytest.importorskip("dex_retargeting.retargeting_config",
                             reason="dex-retargeting (and the torch it imports) is not installed: "
                                    "pip install dex-retargeting==0.5.0 torch six to compare")
    dr.RetargetingConfig.set_default_urdf_dir(str(rt.ROBOTS))
    r = robots[name]
    poses = np.array([random_pose() for _ in range(6)])
    stored = rt.robot_section(r.cfg, np.round(poses * 100).astype(np.int16), jobs=1).values
    for pose, row in zip(np.round(poses * 100) / 100, stored):
        theirs = dr.RetargetingConfig.load_from_file(str(CONFIGS[name])).build()  # from rest, as each entry
        k = keypoints(pose, r)
        q = theirs.retarget(k[r.cfg.human_task] - k[r.cfg.human_origin])
        by_name = dict(zip(theirs.joint_names, q))
        want = r.to_cdeg(np.array([by_name[n] for n in r.pin_names]))
        assert np.abs(row.astype(int) - want.astype(int)).max() <= 1, (name, row, want)


@pytest.mark.parametrize("name", ["allegro_hand", "leap_hand", "shadow_hand"])
def test_left_robots_follow_the_left_hand_as_well_as_the_right(robots, name):
    """Each entry's left robot joints: the left hand of the same angles, as well matched as the right robot
    to the right hand (vector residuals); where the left URDF is the right one's mirror image (the Shadow
    hand's; the Allegro's fingers, numbered the other way round, abduction mirrored) the same joints."""
    right, left = robots[f"{name}_right"], robots[f"{name}_left"]
    assert left.cfg.left and not right.cfg.left
    poses = [random_pose() for _ in range(12)]
    qr = [right.solve(keypoints(p, right)) for p in poses]
    ql = [left.solve(keypoints(p, left)) for p in poses]
    er = np.mean([right.fingertip_error_mm(q, keypoints(p, right)).mean() for q, p in zip(qr, poses)])
    el = np.mean([left.fingertip_error_mm(q, keypoints(p, left)).mean() for q, p in zip(ql, poses)])
    assert el < 1.1 * er + 1.0, (er, el)
    a = np.degrees(np.array([right.joints_urdf_order(q) for q in qr]))
    b = np.degrees(np.array([left.joints_urdf_order(q) for q in ql]))
    if name == "shadow_hand":
        assert np.abs(a - b).mean() < 0.5
    if name == "allegro_hand":  # index 0-3 <-> 8-11, middle 4-7; abduction (0, 4, 8) mirrored
        perm, sign = [8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3], np.array([-1, 1, 1, 1] * 3)
        assert np.abs(a[:, :12] - sign * b[:, perm]).mean() < 1.0


def small_db(tmp_path, n=40):
    sil, rid, hl = [], [], []
    for _ in range(n):
        img = np.zeros((64, 64), bool)
        y, x = np.mgrid[0:64, 0:64]
        cx, cy, rad = RNG.integers(10, 54), RNG.integers(10, 54), RNG.integers(4, 12)
        img |= (x - cx) ** 2 + (y - cy) ** 2 <= rad * rad
        f = hp.features_of_silhouette(img)
        sil.append(hp.bitmap_words(f.silhouette))
        rid.append(hp.bitmap_words(f.ridge))
        hl.append(np.frombuffer(bytes(f.hlac), np.uint8))
    joints = np.round(np.array([random_pose() for _ in range(n)]) * 100).astype(np.int16)
    path = tmp_path / "small.hpdb"
    hpdb.write(path, hpdb.Header(), np.array(sil), np.array(rid), np.array(hl), joints)
    return path


def db_tools(*args):
    return subprocess.run([sys.executable, "-m", "db_tools", *args], capture_output=True, text=True, cwd=ROOT)


def test_cli_adds_replaces_and_keeps_robots(tmp_path):
    path = small_db(tmp_path)
    entries = path.read_bytes()[hpdb.HEADER_SIZE:hpdb.layout(40)[1]]
    r = db_tools("retarget", "--robot", str(CONFIGS["allegro_hand_right"]), "--db", str(path), "--jobs", "2")
    assert r.returncode == 0, r.stderr
    first = hpdb.read(path)[1]["robots"]
    r = db_tools("retarget", "--robot", str(CONFIGS["leap_hand_right"]), "--robot",
                 str(CONFIGS["allegro_hand_right"]), "--db", str(path), "--jobs", "1")
    assert r.returncode == 0, r.stderr
    h, sec = hpdb.read(path)
    assert [x.name for x in sec["robots"]] == ["allegro_hand_right", "leap_hand_right"]
    assert np.array_equal(sec["robots"][0].values, first[0].values)  # the same, retargeted again, 2 or 1 jobs
    assert path.read_bytes()[hpdb.HEADER_SIZE:hpdb.layout(40)[1]] == entries
    db = hp.Database.from_file(path)
    st, pose = hp.PoseEstimator(db, robot=db.find_robot("leap_hand_right"))(
        hp.features_of_silhouette(np.pad(np.ones((20, 20), bool), 22)))
    leap = sec["robots"][1]
    assert pose.robot_joints == 16
    assert all(lo <= pose.robot_cdeg[j] <= hi for j, (lo, hi) in enumerate(zip(leap.lower_cdeg, leap.upper_cdeg)))
    info = db_tools("info", str(path))
    assert "robot leap_hand_right: 16 joints" in info.stdout


def test_bad_configs_are_one_clear_line(tmp_path):
    path = small_db(tmp_path, 4)
    before = path.read_bytes()
    bad = tmp_path / "pos.yml"
    bad.write_text(CONFIGS["leap_hand_right"].read_text().replace("type: vector", "type: position"))
    r = db_tools("retarget", "--robot", str(bad), "--db", str(path))
    assert r.returncode == 1 and "only vector retargeting" in r.stderr
    bad.write_text(CONFIGS["leap_hand_right"].read_text().replace("leap_hand/leap_hand_right.urdf", "nope.urdf"))
    r = db_tools("retarget", "--robot", str(bad), "--db", str(path))
    assert r.returncode == 1 and "nope.urdf" in r.stderr
    bad.write_text(CONFIGS["leap_hand_right"].read_text().replace('"thumb_tip_head"', '"no_link"'))
    r = db_tools("retarget", "--robot", str(bad), "--db", str(path))
    assert r.returncode == 1 and "no link 'no_link'" in r.stderr
    assert path.read_bytes() == before  # nothing written


def test_pinch_term_closes_pinches_and_leaves_the_rest(tmp_path):
    """db_tools pinch-figures on a few pinch poses: with the configs' pinch term the robot's thumb-index tips
    come to within 3 mm of the human's gap (from 10 mm or more off), the vectors not in the pinch get no
    worse than by 1.5 mm (16 poses), and a pose without a pinch gets the very same joints."""
    from db_tools import pinch
    out = tmp_path / "figures.txt"
    with open(out, "w") as f:
        rows = pinch.figures([CONFIGS["allegro_hand_right"], CONFIGS["leap_hand_left"]], n=16, out=f)
    assert len(rows) == 2 and "robot tips off -> on" in out.read_text()
    for name, m, same, tried in rows:
        assert m["human_mm"] < 15
        assert m["robot_mm_off"] > m["human_mm"] + 10, name
        assert abs(m["robot_mm_on"] - m["human_mm"]) < 3.0, (name, m)
        assert m["other_residual_on"] - m["other_residual_off"] < 1.5, (name, m)  # 16 poses: within their spread
        assert same == tried == 8
    cfg = rt.load_config(CONFIGS["leap_hand_right"])
    assert (cfg.pinch_below_mm, cfg.pinch_weight) == (20.0, 3.0)
    bad = tmp_path / "bad.yml"
    bad.write_text(CONFIGS["leap_hand_right"].read_text().replace("weight: 3", "weight: 0"))
    with pytest.raises(rt.RetargetError, match="pinch"):
        rt.load_config(bad)
