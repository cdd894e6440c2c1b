"""db_tools: kinematics against positions computed by hand, renderer
invariants, the builder's database in C, and a small build -> render ->
estimate -> eval run on a hand shape held out of the database."""
import csv
import os
import subprocess

import numpy as np
import pytest

from db_tools import accuracy, build, evaluate, hand_model as hm, hpdb, libhandpose as hp, poses, render, suites

C5, S5 = np.cos(np.radians(5)), np.sin(np.radians(5))


def pose(**angles):
    p = np.zeros(20)
    for k, v in angles.items():
        p[hm.JOINTS.index(k)] = v
    return p


def test_kinematics_straight_hand():
    j = hm.forward_kinematics(np.zeros(20))
    assert np.allclose(j["middle"][3], [92, 0, 0])
    assert np.allclose(j["index"][3], [-3 + 81 * C5, 21 + 81 * S5, 0])
    assert np.allclose(j["little"][0], [-12, -36, 0])
    # thumb: metacarpal at 45 deg in the palm plane, straight chain of 46 + 32 + 26
    r = np.sqrt(0.5)
    assert np.allclose(j["thumb"][3], [-55 + 104 * r, 22 + 104 * r, -12])


def test_kinematics_flexion_turns_towards_the_palm():
    j = hm.forward_kinematics(pose(middle_mcp_flex=90))
    assert np.allclose(j["middle"][1], [0, 0, -45])
    assert np.allclose(j["middle"][3], [0, 0, -92])
    j = hm.forward_kinematics(pose(middle_pip_flex=90))
    assert np.allclose(j["middle"][2], [45, 0, -27])
    j = hm.forward_kinematics(pose(index_mcp_abd=20))  # abduction towards +y
    assert j["index"][3][1] > hm.forward_kinematics(np.zeros(20))["index"][3][1]
    j = hm.forward_kinematics(pose(thumb_cmc_abd=60))  # lifts palmar, -z
    assert j["thumb"][1][2] < -12 - 30
    j0, j1 = hm.forward_kinematics(np.zeros(20)), hm.forward_kinematics(pose(thumb_cmc_flex=45))
    assert j1["thumb"][1][1] < j0["thumb"][1][1]  # swings ulnar
    # thumb flexion turns the chain towards q (palmar and ulnar): the tip goes down
    assert hm.forward_kinematics(pose(thumb_mcp_flex=60))["thumb"][3][2] < j0["thumb"][3][2]


def test_left_hand_is_the_mirror_image():
    p = poses.natural_pose(np.random.default_rng(1), "free")
    right = hm.forward_kinematics(p)
    left = hm.forward_kinematics(p, hm.HandShape(left=True))
    for name in right:
        for a, b in zip(right[name], left[name]):
            assert np.allclose(a * [1, -1, 1], b)


def test_flat_hand_fills_the_expected_region():
    sil = render.render_silhouette(np.zeros(20))
    area = sil.mean()
    assert 0.25 < area < 0.6
    assert sil[-1, 250:450].all()          # the back of the hand fills the bottom
    assert not sil[:60].any()              # fingertips end below the top of the frame
    assert sil[250:350, 0:60].any()        # the thumb on the left of the image
    assert not sil[250:350, 660:].any()    # and not on the right
    assert not sil[100:300, 680:].any()    # nothing beyond the little finger


def test_flexing_a_finger_shrinks_its_silhouette():
    base = render.render_silhouette(np.zeros(20)).sum()
    for name in hm.FINGERS:
        flexed = render.render_silhouette(pose(**{f"{name}_mcp_flex": 70, f"{name}_pip_flex": 90})).sum()
        assert flexed < base, name


def test_left_hand_renders_mirrored():
    p = poses.natural_pose(np.random.default_rng(2), "free")
    right = render.render_silhouette(p)
    left = render.render_silhouette(p, hm.HandShape(left=True))
    assert np.mean(left != right[:, ::-1]) < 1e-3


def test_sampled_poses_stay_in_range_and_apart():
    ps = poses.sample(300, np.random.default_rng(3))
    a = np.array(ps)
    assert (a >= hm.LOW - 1e-9).all() and (a <= hm.HIGH + 1e-9).all()
    assert not any(hm.fingers_intersect(p) for p in ps[::10])
    # natural poses couple DIP to about 2/3 of PIP
    nat = poses.natural_pose(np.random.default_rng(4), "grasp")
    assert abs(nat[7] - 2 / 3 * nat[6]) < 1e-6


def test_test_motions_move_like_a_hand():
    # at 30 fps no joint of a test motion steps more than 15 deg a frame (a
    # brisk finger tap, 400 deg/s) and each motion's fingers start at rest:
    # a sequence that jumped (the single finger's did, by up to 95 deg, when
    # it handed over in mid-flexion) would charge a filter for a motion no
    # hand makes
    for kind in ("grasp", "spread", "single", "pinch", "thumb", "random"):
        a = np.array(poses.motion(kind, 90, np.random.default_rng(5)))
        assert np.abs(np.diff(a, axis=0)).max() <= 15.0, kind
    a = np.array(poses.motion("single", 90, np.random.default_rng(5)))
    # each finger in turn reaches the full flexion (MCP 80) and comes back
    for k, name in enumerate(hm.FINGERS):
        part = a[k * 90 // 4:(k + 1) * 90 // 4, poses.F[name]]
        assert part.max() > 79 and part[0] < 1 and part[-1] < 10, name

BUILT = {}
BOUND_PARTS = 9.5  # measured 8.71 (fixed seeds); the best entry alone 9.68


@pytest.fixture(scope="module")
def small_db(tmp_path_factory):
    path = tmp_path_factory.mktemp("db") / "small.hpdb"
    BUILT["small"] = build.build(path, entries=2000, n_shapes=3, n_mounts=2, seed=3, jobs=2, quiet=True)
    return path


def test_identical_views_are_merged_into_one_entry(small_db):
    # the search cannot tell entries with the same silhouette, ridge and HLAC
    # apart: the builder keeps one, with the mean of their poses
    _, sec = hpdb.read(small_db)
    key = np.concatenate([sec["silhouettes"].view(np.uint8).reshape(2000, -1),
                          sec["ridges"].view(np.uint8).reshape(2000, -1), sec["hlac"]], axis=1)
    assert len(np.unique(key, axis=0)) == 2000
    r = BUILT["small"]
    assert r["rendered"] > 2000 and r["largest_merge"] > 1


def test_views_merge_equal_features_into_their_mean_pose():
    v = build.Views(3)
    a, b = np.zeros(64, np.uint64), np.full(64, 5, np.uint64)
    h = np.zeros(1600, np.uint8)
    assert v.add(a, a, h, np.full(20, 10.0)) and v.add(b, a, h, np.full(20, 50.0))
    assert not v.add(a, a, h, np.full(20, 30.0))  # the first view again
    assert v.n == 2 and v.added == 3
    np.testing.assert_allclose(v.poses(), [np.full(20, 20.0), np.full(20, 50.0)])


def test_builder_is_deterministic(small_db, tmp_path):
    again = tmp_path / "again.hpdb"
    build.build(again, entries=2000, n_shapes=3, n_mounts=2, seed=3, jobs=1, quiet=True)
    assert again.read_bytes() == small_db.read_bytes()


def test_built_database_opens_in_c_and_entries_find_themselves(small_db):
    db = hp.Database.from_file(small_db)
    h, sec = hpdb.read(small_db)
    assert db.db.count == 2000 == h.entry_count
    ties = 0
    for i in range(0, 2000, 7):
        f = hp.Features()
        for y in range(64):
            f.silhouette.row[y] = int(sec["silhouettes"][i, y])
            f.ridge.row[y] = int(sec["ridges"][i, y])
        C_hlac = sec["hlac"][i]
        for k in range(1600):
            f.hlac[k] = int(C_hlac[k])
        st, m = db.search(f)
        assert st == hp.HP_OK and m.e_q8 == 0
        # an earlier entry with E = 0 too (same HLAC, ridges inside each
        # other's silhouettes) wins the tie, as the rule says
        assert m.index <= i
        if m.index != i:
            assert np.array_equal(sec["hlac"][m.index], sec["hlac"][i])
            ties += 1
    # coarse 64x64 features of the whole frame: poses differing only in what
    # the camera cannot see (or below a 11-pixel cell) give the same entry
    print(f"{ties} of {len(range(0, 2000, 7))} entries tie with an earlier one")


def test_end_to_end_on_a_held_out_hand(small_db, tmp_path):
    seq = tmp_path / "seq"
    seq.mkdir()
    rng = np.random.default_rng(9)
    shape = build.shapes(1, seed=991)[0]  # not one of the database's shapes
    cam = render.Camera(render.Mount("off", 1, -1, 1, 1, -1, 1))
    with open(seq / "truth.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["frame"] + hm.JOINTS)
        for i, p in enumerate(poses.motion("grasp", 40, rng)):
            rgb, _ = render.render_frame(p, shape, cam, "olive", "checks", 4.0, rng)
            render.write_ppm(seq / f"f{i:03d}.ppm", rgb)
            w.writerow([i] + [f"{v:.2f}" for v in p])
    est = tmp_path / "est.csv"
    evaluate.estimate(small_db, sorted(seq.glob("*.ppm")), est, paper=True)
    res = evaluate.score(seq / "truth.csv", est)
    report = evaluate.report(res, tmp_path / "report")
    assert report.exists()
    assert res["with_pose"] >= 0.95
    print(f"held-out grasp, 2,000 entries: MAE {res['mae_all']:.2f} deg")
    assert res["mae_all"] < 13.0, res["mae_all"]  # measured 9.92 (deterministic: fixed seeds)

    # the product's answer (board code: hp_sim, per part the kernel-weighted
    # median of the best; K 32 here: on this short sequence and 2,000
    # entries 32 gains 0.5 deg over each part's best entry and 256 0.4,
    # although 256 is as good on the full suites, docs/accuracy.md
    # "Database size") beats the paper's
    # single best entry on a short held-out sequence of three motions
    mix = tmp_path / "mix"
    mix.mkdir()
    with open(mix / "truth.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["frame"] + hm.JOINTS)
        i = 0
        for motion, n in (("grasp", 30), ("single", 30), ("random", 30)):
            for p in poses.motion(motion, n, rng):
                rgb, _ = render.render_frame(p, shape, cam, "olive", "checks", 4.0, rng)
                render.write_ppm(mix / f"f{i:03d}.ppm", rgb)
                w.writerow([i] + [f"{v:.2f}" for v in p])
                i += 1
    evaluate.estimate(small_db, sorted(mix.glob("*.ppm")), tmp_path / "best.csv", paper=True)
    best = evaluate.score(mix / "truth.csv", tmp_path / "best.csv")
    sim = os.path.join(os.environ.get("HP_BUILD", "build"), "hp_sim")
    subprocess.run([sim, "--db", str(small_db), "--blend", "32", "--csv",
                    str(tmp_path / "parts.csv"), str(mix)], check=True, capture_output=True)
    parts = evaluate.score(mix / "truth.csv", tmp_path / "parts.csv")
    print(f"held-out grasp+single+random, 2,000 entries: best entry MAE {best['mae_all']:.2f}, "
          f"hp_sim --blend 32 --parts MAE {parts['mae_all']:.2f} deg")
    assert parts["with_pose"] >= 0.95
    assert parts["mae_all"] < BOUND_PARTS, parts["mae_all"]
    assert parts["mae_all"] < best["mae_all"] - 0.5

    # headroom: the oracle among the 1 best is the tracked answer itself, and
    # choosing among more candidates can only get closer to the truth
    (seq.parent / "suite").mkdir()
    (seq.parent / "suite" / "grasp").symlink_to(seq)
    _, figs = suites.headroom.headroom(small_db, seq.parent / "suite", ks=(1, 4, 16), motions=["grasp"])
    assert abs(figs[1] - res["mae_all"]) < 0.01, (figs[1], res["mae_all"])
    assert figs[16] <= figs[4] <= figs[1]
    assert figs["nearest"] <= figs[16]


def test_render_writes_pgm_and_y4m(tmp_path):
    from db_tools import __main__ as cli
    cli.main(["render", "--out", str(tmp_path / "y"), "--frames", "3", "--format", "y4m"])
    data = (tmp_path / "y" / "frames.y4m").read_bytes()
    assert data.startswith(b"YUV4MPEG2 W720 H480 F30:1 Ip A1:1 C420jpeg\n")
    header = data.index(b"\n") + 1
    assert len(data) == header + 3 * (6 + 720 * 480 * 3 // 2)
    cli.main(["render", "--out", str(tmp_path / "g"), "--frames", "2", "--format", "pgm"])
    pgm = (tmp_path / "g" / "frame00001.pgm").read_bytes()
    assert pgm.startswith(b"P5\n720 480\n255\n") and len(pgm) == 15 + 720 * 480
    rows = (tmp_path / "g" / "truth.csv").read_text().splitlines()
    assert rows[0].split(",") == ["frame"] + hm.JOINTS and len(rows) == 3


def test_validation_suites_pool_into_one_score(tmp_path):
    # two suites of different errors: the pooled score is the score of all
    # their frames together, frames kept apart per suite
    rng = np.random.default_rng(4)
    dirs, truth, est = [tmp_path / "1", tmp_path / "2"], [], []
    for k, d in enumerate(dirs):
        for motion, *_ in accuracy.SUITE:
            (d / motion).mkdir(parents=True)
            t = rng.uniform(0, 60, (3, 20))
            e = t + (k + 1) * rng.normal(0, 2, (3, 20))
            (d / motion / "truth.csv").write_text("frame," + ",".join(hm.JOINTS) + "\n" + "".join(
                f"{i}," + ",".join(f"{v:.2f}" for v in row) + "\n" for i, row in enumerate(t)))
            (d / motion / "est.csv").write_text(",".join(evaluate.HEADER) + "\n" + "".join(
                f"{i},ok,0,1.00," + ",".join(f"{v:.2f}" for v in row) + "\n" for i, row in enumerate(e)))
            if motion == "grasp":
                truth.append(np.round(t, 2))
                est.append(np.round(e, 2))
    res = accuracy.pool_suites(dirs, tmp_path / "pooled")
    assert set(res) == {m for m, *_ in accuracy.SUITE}
    g = res["grasp"]
    assert g["frames"] == 6
    want = np.abs(np.concatenate(est) - np.concatenate(truth)).mean(0).mean()
    assert abs(g["mae_all"] - want) < 1e-9
    frames = [int(r.split(",")[0]) for r in (tmp_path / "pooled" / "grasp" / "est.csv").read_text().splitlines()[1:]]
    assert frames == [0, 1, 2, 100000, 100001, 100002]


def test_feature_bounds_by_hand():
    # frames 0 and 1 share their features, frame 2 stands alone: one answer
    # serves 0 and 1, so their index PIP (10 and 30) costs at least 10 deg
    # each, and nothing else costs anything
    ip = hm.JOINTS.index("index_pip_flex")
    t = np.zeros((3, 20))
    t[0, ip], t[1, ip], t[2, ip] = 10, 30, 70
    mae, ip_sd, tc_sd = suites.ambiguity.feature_bounds(t, [[0, 1], [2]])
    assert abs(mae - 20 / 60) < 1e-12
    assert abs(ip_sd - np.sqrt(200 / 3)) < 1e-12
    assert tc_sd == 0
    # no frame shares its features: no bound
    assert suites.ambiguity.feature_bounds(t, [[0], [1], [2]]) == (0, 0, 0)
    assert suites.ambiguity.feature_bounds(t, []) == (0, 0, 0)  # no frame with a hand


def test_ambiguity_groups_frames_of_identical_features(small_db, tmp_path):
    # each motion: a frame, the same file again under another truth, and a
    # different view; the two copies are one group, whatever the truth says
    rng = np.random.default_rng(8)
    shape = build.shapes(1, seed=77)[0]
    cam = render.Camera(render.Mount("nominal", 0, 0, 0, 0, 0, 0))
    open_hand, fist = np.zeros(20), np.zeros(20)
    for name in hm.FINGERS:
        poses.finger(fist, name, 85, 100)
    a, _ = render.render_frame(open_hand, shape, cam, "medium", "stripes", 0.0, rng)
    b, _ = render.render_frame(fist, shape, cam, "medium", "stripes", 0.0, rng)
    ip = hm.JOINTS.index("index_pip_flex")
    for motion, *_ in accuracy.SUITE:
        d = tmp_path / "suite" / motion
        d.mkdir(parents=True)
        for i, rgb in enumerate((a, a, b)):
            render.write_ppm(d / f"frame{i:05d}.ppm", rgb)
        rows = [np.zeros(20) for _ in range(3)]
        rows[1][ip] = 40.0
        (d / "truth.csv").write_text("frame," + ",".join(hm.JOINTS) + "\n" + "".join(
            f"{i}," + ",".join(f"{v:.2f}" for v in r) + "\n" for i, r in enumerate(rows)))
    text, (mae, ip_sd, tc_sd) = suites.ambiguity.ambiguity(small_db, [tmp_path / "suite"])
    assert "| grasp | 3 | 2 | " in text
    assert abs(mae - 40 / 60) < 1e-9  # |0 - 20| + |40 - 20| over 3 frames x 20 joints
    assert abs(ip_sd - np.sqrt(800 / 3)) < 1e-9
    assert tc_sd == 0


def test_random_motion_density_is_the_generators():
    # the density bound_per_frame weighs a joint's values by is the one the
    # random motion draws them from: a histogram of index PIP at frames
    # 0, 7 and 15 over 4,000 draws of the motion follows it
    ip = hm.JOINTS.index("index_pip_flex")
    lo, hi = poses.FREE_PIP
    draws = np.array([np.array(poses.motion("random", 30, np.random.default_rng(s)))[[0, 7, 15], ip]
                      for s in range(4000)])
    edges = np.linspace(lo, hi, 12)
    for col, i in enumerate((0, 7, 15)):
        hist, _ = np.histogram(draws[:, col], edges, density=True)
        x = np.linspace(lo, hi, 110001)
        dens = poses.random_motion_density(x, lo, hi, i)
        assert abs(dens.sum() * (x[1] - x[0]) - 1) < 1e-3
        want = [dens[(x >= a) & (x < b)].mean() for a, b in zip(edges[:-1], edges[1:])]
        assert np.abs(hist - want).max() < 0.0025, (i, hist, want)  # peak density 0.018


def test_same_view_values_of_a_hidden_and_a_seen_finger():
    shape = build.shapes(1, seed=77)[0]
    cam = render.Camera(render.Mount("nominal", 0, 0, 0, 0, 0, 0))
    seen, hidden = np.zeros(20), np.zeros(20)
    poses.finger(seen, "index", 0, 20)
    poses.finger(hidden, "index", 88, 60)
    # a straight finger in sight: its PIP changes the silhouette at once
    v = suites.bound_per_frame.same_view_values(seen, "index_pip_flex", shape, cam)
    assert 20 in v and v.min() >= 15 and v.max() <= 25, v
    # curled behind the knuckles: the image holds nothing of its PIP
    v = suites.bound_per_frame.same_view_values(hidden, "index_pip_flex", shape, cam)
    assert 60 in v and v.min() <= 20 and v.max() >= 100, v
    # the pooled bound: the root of the frames' mean conditional variance
    # over six motions (the other five counted as known)
    seeds = (accuracy.REPORTED["seed"], accuracy.REPORTED["shape_seed"])
    text, b = suites.bound_per_frame.bound_per_frame([seeds], frames=4, jobs=1)
    per = [suites.bound_per_frame._bound_frame((*seeds, i, 4, None)) for i in range(4)]
    for joint in ("index_pip_flex", "thumb_cmc_flex"):
        assert joint in text
        assert abs(b[joint] - np.sqrt(np.mean([r[joint][0] for r in per]) / 6)) < 1e-9


def test_pinned_splits_every_frame_by_its_view(small_db, tmp_path):
    # four frames of each motion: each lands on one side; the spread's
    # straight index shows its PIP at every frame, and the two sides'
    # errors are those of hp_sim's answer
    sim = os.path.join(os.environ.get("HP_BUILD", "build"), "hp_sim")
    text, figs = suites.pinned.pinned(small_db, tmp_path / "suite", sim, {"k": 32}, jobs=2, frames=4)
    assert figs["pinned"][0] + figs["rest"][0] == 24
    assert "| spread | 4 |" in text
    est = evaluate.score(tmp_path / "suite" / "spread" / "truth.csv", tmp_path / "suite" / "spread" / "est.csv")
    assert est["with_pose"] == 1.0


def test_features_keep_no_more_than_the_silhouette(small_db):
    # the features are computed from the frame, and the frame from the
    # silhouette: values of one silhouette are values of one feature view,
    # so the features' classes hold the silhouette's (and the seen
    # finger's stays narrow: the 64 x 64 features still see it bend)
    shape = build.shapes(1, seed=77)[0]
    cam = render.Camera(render.Mount("nominal", 0, 0, 0, 0, 0, 0))
    view = suites.bound_per_frame.features_view(small_db, shape, cam, "medium", "stripes")
    seen = np.zeros(20)
    poses.finger(seen, "index", 0, 20)
    sil = suites.bound_per_frame.same_view_values(seen, "index_pip_flex", shape, cam)
    feat = suites.bound_per_frame.same_view_values(seen, "index_pip_flex", shape, cam, view=view)
    assert set(sil) <= set(feat) and 20 in feat and feat.max() - feat.min() <= 20, feat


def test_calibration_picture_names_the_fitted_hand_of_the_default_build_only(small_db):
    from db_tools import picture, spec
    header, _ = hpdb.read(small_db, verify=False)
    assert picture._default_fitted_hand(header, {"hand_entry": "3"}) is None  # not the default build
    default_id = build.build_id(spec.DB_ENTRIES, spec.DB_SHAPES, 3, 1, "fixed", (0, 0, 0, 0), " family mix")
    header.build_id = default_id
    hands = build.calibration_hands(spec.DB_SHAPES, "mix")
    got = picture._default_fitted_hand(header, {"hand_entry": "30", "database": default_id.hex()})
    assert got.describe() == hands[30].describe()
    assert got.describe() != hands[0].describe()


def test_picture_refuses_an_unknown_held_out_hand(tmp_path, capsys):
    from db_tools import __main__ as cli
    with pytest.raises(SystemExit) as e:
        cli.main(["picture", "--calibration", str(tmp_path), "--profile", str(tmp_path / "p.ini"),
                  "--held-out", "wax:grasp", "--out", str(tmp_path / "x.png")])
    assert "FAMILY:MOTION" in str(e.value) and "mesh" in str(e.value)


def test_every_calibration_view_of_the_default_database_is_read_by_the_fit(tmp_path):
    # hp_calibrate_fit reads at most HP_CALIBRATE_MAX_VIEWS flat-hand views;
    # the builder's limit is the library's, the default atlas within it,
    # and a build of more views is refused before anything is written
    import re
    from pathlib import Path
    from db_tools import spec
    header = (Path(__file__).resolve().parents[2] / "lib" / "handpose.h").read_text()
    assert int(re.search(r"#define HP_CALIBRATE_MAX_VIEWS (\d+)", header).group(1)) == build.MAX_CALIBRATION_VIEWS
    n = len(build.calibration_hands(spec.DB_SHAPES, "mix"))
    assert 256 < n <= build.MAX_CALIBRATION_VIEWS  # 308: more than the fit read before the limit was raised
    out = tmp_path / "big.hpdb"
    with pytest.raises(ValueError, match="hp_calibrate reads at most 512"):
        build.build(out, 1000, 60, 1, quiet=True, family="mix")
    assert not out.exists() and not out.with_name("big.hpdb.tmp").exists()


def test_personal_database_of_a_hand_the_atlas_holds(tmp_path):
    # a profile whose fit matched one of the atlas's hands: its database
    # renders that hand at PERSONAL_SIZES and keeps the rest of the atlas
    # (the hand's own view is not rendered twice, which the build refuses)
    from db_tools import camera
    n_shapes, atlas = 2, build.atlas_shapes("capsule")
    entry = 7 * n_shapes  # the first atlas hand's nominal view
    built = build.build_id(300, n_shapes, 2, 4, "fixed", (0, 0, 0, 0), " family capsule")
    prof = camera.write_profile(tmp_path / "me.ini", camera.spec_camera(),
                                {"mount": {"yaw": 0.0, "pitch": 0.0, "roll": 0.0},
                                 "fit": {"hand_entry": entry, "database": built.hex()}})
    path = tmp_path / "me.hpdb"
    build.build(path, entries=300, n_shapes=n_shapes, n_mounts=2, seed=4, jobs=2, quiet=True, profile=prof)
    desc = hpdb.read(path)[0].description
    assert all(f"{atlas[0].name}x{f:g}: " in desc for f in build.PERSONAL_SIZES), desc
