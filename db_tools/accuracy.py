"""The held-out accuracy suite: sequences of hand shapes that are NOT in the
database (their own per-bone draw, several sizes), every motion, all skin
tones, textured backgrounds, noise and mount offsets; estimated by
build/hp_sim (the board's code; or the same library call through ctypes,
via="library") and scored by db_tools.evaluate. Prints the table by motion
and the headline figures against the targets.

The answer scored is the product's (hp_pose_estimate's defaults) unless a
pose dict says otherwise: {"paper": True} for the best entry alone, or any
of k, parts (True/False), parts_mix, mean - libhandpose.pose_params' keys,
sim_flags() gives hp_sim's options for the same.
"""
import configparser
import contextlib
import hashlib
import json
import os
import subprocess
from pathlib import Path

import numpy as np

from . import build, camera, ellipsoid_hand, evaluate, hand_model as hm, hpdb, mesh_hand, poses, render

# motion, skin tone, background, size of the held-out hand
SUITE = [("grasp", "light", "stripes", 0.92), ("spread", "dark", "checks", 1.00),
         ("single", "medium", "noise", 1.08), ("pinch", "fair", "lab", 0.96),
         ("thumb", "brown", "stripes", 1.04), ("random", "olive", "checks", 1.00)]
# the suites choices are tuned on: five of them (2,700 frames), other hands,
# mounts and noise than the reported suite's, scored pooled
REPORTED = {"seed": 21, "shape_seed": 991}  # the suite the figures are reported on
VALIDATION = [{"seed": 121 + 100 * k, "shape_seed": 1991 + 1000 * k} for k in range(5)]
TARGETS = {"mae": 6.0, "index_pip_bias": 1.7, "index_pip_sd": 6.0, "thumb_cmc_sd": 6.0, "with_pose": 0.98}


# Where render_suite renders: None for this process; a dask.distributed
# address ("local:N", "tcp://host:8786") or Client to render the sequences
# on a cluster (set by the command line's --scheduler; docs/scaling.md).
SCHEDULER = None


def _ppm(rgb):
    h, w = rgb.shape[:2]
    return f"P6\n{w} {h}\n255\n".encode() + np.ascontiguousarray(rgb, dtype=np.uint8).tobytes()


def _render_sequence(task):
    """One sequence's frames as PPM bytes, and its truth rows (a task: what
    is expensive, nothing written, so a worker on another machine can do
    it): (calibration frames, frames, rows). The random streams are the
    sequence's own, so where it runs does not change a byte."""
    k, frames, seed, shape_seed, offspec, family = task
    motion, tone, bg, scale = SUITE[k]
    shape, cam, rng, seq = suite_sequence(k, frames, seed, shape_seed, offspec, family)
    cal = []
    if offspec:  # the operator's calibration recording: the same hand, camera and strap
        crng = np.random.default_rng(seed + 1000 + k)
        for p in poses.calibration_recording(90):
            cal.append(_ppm(render.render_frame(p, shape, cam, tone, bg, 4.0, crng)[0]))
    out, rows = [], []
    for i, p in enumerate(seq):
        out.append(_ppm(render.render_frame(p, shape, cam, tone, bg, 4.0, rng)[0]))
        rows.append(f"{i}," + ",".join(f"{v:.2f}" for v in p))
    return cal, out, rows


@contextlib.contextmanager
def local_pool(n):
    """A process pool of up to n workers, one per core."""
    import multiprocessing
    pool = multiprocessing.Pool(max(1, min(n, os.cpu_count() or 1)))
    try:
        yield pool
    finally:
        pool.terminate()
        pool.join()


def render_suite(out, frames=90, seed=REPORTED["seed"], shape_seed=REPORTED["shape_seed"], offspec=None,
                 scheduler=None, family="capsule"):
    """Render the suite into out/<motion>/ (once per MOTION_VERSION; kept for later runs).
    The default seeds give the suite the figures are reported on; a
    validation suite (other seeds: other hands, mounts and noise) is where
    choices are tuned, so the reported figures are not fitted to it.
    offspec (a name of OFFSPEC): the same hands and motions seen through
    another camera or a mount turned further; each sequence then also gets
    truth-profile.ini, its camera and the whole of its mount's rotation.
    scheduler (default SCHEDULER): render the sequences on a Dask cluster,
    one task each; the same files. family: the held-out hands' family
    (FAMILIES: capsule, mesh or ellipsoid)."""
    out = Path(out)
    scheduler = SCHEDULER if scheduler is None else scheduler
    todo = []
    for k, (motion, tone, bg, scale) in enumerate(SUITE):
        d = out / motion
        stamp = f"motion version {poses.MOTION_VERSION}\n" + (f"offspec {offspec}, with its calibration recording\n" if offspec else "") + \
            (f"family {family}\n" if family != "capsule" else "")
        if not ((d / "truth.csv").exists() and (d / "rendered").exists() and (d / "rendered").read_text() == stamp):
            todo.append((k, d, stamp))
    if not todo:
        return out
    tasks = [(k, frames, seed, shape_seed, offspec, family) for k, _, _ in todo]
    with contextlib.ExitStack() as stack:  # on leaving: the cluster's generator, then its client
        if scheduler is not None:
            from . import cluster
            client = stack.enter_context(cluster.using(scheduler))
            results = stack.enter_context(contextlib.closing(
                cluster.ordered_map(client, _render_sequence, tasks, chunk=1)))
        else:  # the sequences on this machine's cores (each is drawn from its own seed: the same files)
            results = stack.enter_context(local_pool(len(tasks))).imap(_render_sequence, tasks)
        for (k, d, stamp), (cal, frames_b, rows) in zip(todo, results):
            d.mkdir(parents=True, exist_ok=True)
            if offspec:
                cam = suite_sequence(k, frames, seed, shape_seed, offspec, family)[1]
                m = cam.mount
                camera.write_profile(d / "truth-profile.ini", cam.model or camera.spec_camera(),
                                     {"mount": {"yaw": float(m.yaw), "pitch": float(m.pitch), "roll": float(m.roll)}})
                camera.write_profile(d / "camera.ini", cam.model or camera.spec_camera())
                (d / "calibration").mkdir(exist_ok=True)
                for i, b in enumerate(cal):
                    (d / "calibration" / f"frame{i:05d}.ppm").write_bytes(b)
            for i, b in enumerate(frames_b):
                (d / f"frame{i:05d}.ppm").write_bytes(b)
            (d / "truth.csv").write_text("frame," + ",".join(hm.JOINTS) + "\n" + "\n".join(rows) + "\n")
            (d / "rendered").write_text(stamp)
    return out


# Off-spec suites: the suite's hands and motions through another camera,
# or with the mount turned further than the spec's +-3 deg: name ->
# (camera.CameraModel or None for the spec's, extra (pitch, yaw, roll) deg)
OFFSPEC = {
    "on-spec": (None, (0, 0, 0)),
    "pitch+6": (None, (6, 0, 0)),
    "pitch-6": (None, (-6, 0, 0)),
    "yaw+6": (None, (0, 6, 0)),
    "roll+6": (None, (0, 0, 6)),
    "pinhole-640-100deg": (camera.CameraModel("pinhole", 640, 480, 320 / np.tan(np.radians(50)),
                                              320 / np.tan(np.radians(50)), 319.5, 239.5, []), (0, 0, 0)),
    # equidistant: f = 360 px / (half the field of view in radians); the
    # 90-deg one sees 30 deg below the axis, less than the spec's 33.7
    "fisheye-90deg": (camera.CameraModel("fisheye", 720, 480, 360 / (np.pi / 4), 360 / (np.pi / 4), 359.5, 239.5,
                                         [0.0, 0.0, 0.0, 0.0]), (0, 0, 0)),
    "fisheye-110deg": (camera.CameraModel("fisheye", 720, 480, 360 / np.radians(55), 360 / np.radians(55), 359.5,
                                          239.5, [0.0, 0.0, 0.0, 0.0]), (0, 0, 0)),
}


def held_out_hand(k, shape_seed, family="capsule"):
    """The suite's k-th held-out hand of a family: never one of a
    database's shapes (those are drawn from seed 11), its own size and
    proportions."""
    scale = SUITE[k][3]
    if family == "capsule":
        shape = build.shapes(1, seed=shape_seed + k)[0]
        shape.length *= scale
        shape.radius *= scale
        return shape
    if family not in FAMILIES:
        raise ValueError(f"no hand family {family!r} (one of {', '.join(FAMILIES)})")
    module = mesh_hand if family == "mesh" else ellipsoid_hand
    return module.sample(np.random.default_rng(shape_seed + k), "heldout", size=scale)


FAMILIES = ("capsule", "mesh", "ellipsoid")  # the held-out hands' families; ellipsoid is never in a database


def suite_sequence(k, frames=90, seed=REPORTED["seed"], shape_seed=REPORTED["shape_seed"], offspec=None,
                   family="capsule"):
    """The held-out hand, camera and poses of the suite's k-th motion, and
    the random generator that then renders its frames (as render_suite
    draws them); offspec: through OFFSPEC's camera and extra rotation (the
    same draws: the same hands, poses and mount jitter); family: the hand's
    (FAMILIES)."""
    motion = SUITE[k][0]
    rng = np.random.default_rng(seed + k)
    shape = held_out_hand(k, shape_seed, family)
    mount = render.Mount("heldout", *rng.uniform(-3, 3, 3), *rng.uniform(-3, 3, 3))
    model = None
    if offspec:
        model, (pitch, yaw, roll) = OFFSPEC[offspec]
        mount.pitch += pitch
        mount.yaw += yaw
        mount.roll += roll
    cam = render.Camera(mount, model=model)
    cam.mount = mount
    return shape, cam, rng, poses.motion(motion, frames, rng)


def sim_flags(pose=None):
    """hp_sim's options for a pose dict (None or {}: none, the product's)."""
    pose = pose or {}
    unknown = set(pose) - {"paper", "k", "parts", "parts_mix", "mean"}
    if unknown:
        raise ValueError(f"unknown pose settings {sorted(unknown)}")
    flags = ["--paper"] if pose.get("paper") else []
    if pose.get("k") is not None:
        flags += ["--blend", str(pose["k"])]
    if pose.get("parts") is not None:
        flags.append("--parts" if pose["parts"] else "--no-parts")
    if pose.get("parts_mix") is not None:
        flags += ["--parts-mix", str(pose["parts_mix"])]
    if pose.get("mean"):
        flags.append("--blend-mean")
    return flags


def _run_sequence(task):
    """hp_sim over one sequence (a task: on a cluster, the worker's own
    hp_sim on the same paths - a shared file system); its CSV is written
    next to the frames. Returns the CSV's path."""
    cmd, est = task
    subprocess.run(cmd, check=True, capture_output=True)
    return est


def run(db, suite_dir, hp_sim="build/hp_sim", pose=None, tag="est", via="hp_sim", profile=None, extra=()):
    """The answer over each sequence: hp_sim with sim_flags(pose), or
    (via="library") db_tools estimate's hp_pose_estimate through ctypes
    with the same settings; profile: hp_sim --profile with that file, or
    "truth" for each sequence's truth-profile.ini. With SCHEDULER, the
    hp_sim runs are tasks on that cluster (one a sequence). Returns
    {motion: score}."""
    res, tasks = {}, []
    flags = sim_flags(pose)
    for motion, *_ in SUITE:
        d = Path(suite_dir) / motion
        est = d / f"{tag}.csv"
        if via == "library":
            evaluate.estimate(db, sorted(d.glob("*.ppm")), est, **(pose or {}))
        else:
            prof = [] if not profile else ["--profile", str(d / f"{profile}-profile.ini"
                                                             if not str(profile).endswith(".ini") else profile)]
            tasks.append(([hp_sim, "--db", str(db), *flags, *prof, *extra, "--csv", str(est), str(d)], est))
    if tasks and SCHEDULER is not None:
        from . import cluster
        with cluster.using(SCHEDULER) as client:
            list(cluster.ordered_map(client, _run_sequence, tasks, chunk=1))
    elif tasks:  # hp_sim processes, one per core at a time
        from concurrent.futures import ThreadPoolExecutor
        with ThreadPoolExecutor(max(1, min(len(tasks), os.cpu_count() or 1))) as ex:
            list(ex.map(_run_sequence, tasks))
    for motion, *_ in SUITE:
        d = Path(suite_dir) / motion
        res[motion] = evaluate.score(d / "truth.csv", d / f"{tag}.csv")
    return res


def pooled(res):
    """Errors over all frames of all sequences."""
    errs, ok = [], []
    for r in res.values():
        tf, truth, ef, est, okm = r["_series"]
        idx = {f: i for i, f in enumerate(tf)}
        t = truth[[idx[f] for f in ef]][okm]
        errs.append(est[okm] - t)
        ok.append(okm)
    e = np.concatenate(errs)
    ok = np.concatenate(ok)
    j = {n: e[:, k] for k, n in enumerate(hm.JOINTS)}
    vis = visibility(res)
    return {**vis, "mae": float(np.mean(np.abs(e))), "with_pose": float(ok.mean()),
            "index_pip_bias": float(j["index_pip_flex"].mean()), "index_pip_sd": float(j["index_pip_flex"].std()),
            "thumb_cmc_bias": float(j["thumb_cmc_flex"].mean()), "thumb_cmc_sd": float(j["thumb_cmc_flex"].std())}


HIDDEN_MCP = 45.0  # deg: past this MCP flexion a finger is behind the knuckles from the camera's mount (47 deg ray)


def visibility(res):
    """Errors of the four fingers' joints split by whether the finger is in
    sight: MCP flexion <= HIDDEN_MCP (seen) or beyond it (curled behind the
    knuckles). MAE and the share of finger-frames, pooled over sequences."""
    seen, hidden, ipip = [], [], []
    for r in res.values():
        tf, truth, ef, est, okm = r["_series"]
        idx = {f: i for i, f in enumerate(tf)}
        t = truth[[idx[f] for f in ef]][okm]
        err = est[okm] - t
        for f in range(4):
            cols = slice(4 + 4 * f, 8 + 4 * f)
            h = t[:, 4 + 4 * f] > HIDDEN_MCP
            hidden.append(np.abs(err[h, cols]).ravel())
            seen.append(np.abs(err[~h, cols]).ravel())
            if f == 0:
                ipip.append(err[~h, 6])
    hs, ss, ip = np.concatenate(hidden), np.concatenate(seen), np.concatenate(ipip)
    return {"fingers_seen_mae": float(ss.mean()) if ss.size else 0.0,
            "fingers_hidden_mae": float(hs.mean()) if hs.size else 0.0,
            "fingers_hidden_share": float(hs.size / max(hs.size + ss.size, 1)),
            "index_pip_seen_bias": float(ip.mean()) if ip.size else 0.0,
            "index_pip_seen_sd": float(ip.std()) if ip.size else 0.0}


def table(res, p):
    lines = ["| motion | frames | with pose | MAE (20 joints) | index PIP bias +- SD | thumb CMC bias +- SD |",
             "|---|---:|---:|---:|---:|---:|"]
    for motion, r in res.items():
        ip, tc = r["joints"]["index_pip_flex"]["raw"], r["joints"]["thumb_cmc_flex"]["raw"]
        lines.append(f"| {motion} | {r['frames']} | {100 * r['with_pose']:.0f} % | {r['mae_all']:.2f} | "
                     f"{ip['bias']:+.2f} +- {ip['sd']:.2f} | {tc['bias']:+.2f} +- {tc['sd']:.2f} |")
    lines.append(f"| **all** | {sum(r['frames'] for r in res.values())} | {100 * p['with_pose']:.1f} % | "
                 f"**{p['mae']:.2f}** | {p['index_pip_bias']:+.2f} +- {p['index_pip_sd']:.2f} | "
                 f"{p['thumb_cmc_bias']:+.2f} +- {p['thumb_cmc_sd']:.2f} |")
    hardest = max(res, key=lambda m: res[m]["mae_all"])
    lines.append("")
    lines.append(f"hardest: {hardest} (MAE {res[hardest]['mae_all']:.2f} deg); easiest: "
                 f"{min(res, key=lambda m: res[m]['mae_all'])}")
    misses = []
    if p["mae"] > TARGETS["mae"]:
        misses.append(f"MAE {p['mae']:.2f} > {TARGETS['mae']}")
    if abs(p["index_pip_bias"]) > TARGETS["index_pip_bias"]:
        misses.append(f"index PIP bias {p['index_pip_bias']:+.2f}")
    if p["index_pip_sd"] > TARGETS["index_pip_sd"]:
        misses.append(f"index PIP SD {p['index_pip_sd']:.2f}")
    if p["thumb_cmc_sd"] > TARGETS["thumb_cmc_sd"]:
        misses.append(f"thumb CMC SD {p['thumb_cmc_sd']:.2f}")
    if p["with_pose"] < TARGETS["with_pose"]:
        misses.append(f"pose on {100 * p['with_pose']:.1f} % of frames")
    lines.append("")
    lines.append(f"fingers in sight (MCP <= {HIDDEN_MCP:.0f} deg): MAE {p['fingers_seen_mae']:.2f} deg over their joints; "
                 f"curled behind the knuckles ({100 * p['fingers_hidden_share']:.0f} % of finger-frames): "
                 f"MAE {p['fingers_hidden_mae']:.2f} deg; index PIP while the index is in sight "
                 f"{p['index_pip_seen_bias']:+.2f} +- {p['index_pip_seen_sd']:.2f}")
    lines.append("this project's goals (MAE <= 6.0, index PIP |bias| <= 1.7 and SD <= 6.0, thumb CMC SD <= 6.0, "
                 "pose >= 98 %; the paper: index PIP -1.73 +- 8.21): "
                 + ("all reached" if not misses else "not yet reached: " + "; ".join(misses)))
    return "\n".join(lines)


def pool_suites(dirs, out, tag="est"):
    """The per-motion results of several rendered and estimated suites as
    one suite: under out/<motion>/ their truth and estimate rows
    concatenated (frames renumbered k * 100000 + frame), scored together:
    {motion: score}."""
    res = {}
    for motion, *_ in SUITE:
        d = Path(out) / motion
        d.mkdir(parents=True, exist_ok=True)
        for name in ("truth.csv", f"{tag}.csv"):
            head, rows = None, []
            for k, src in enumerate(dirs):
                lines = (Path(src) / motion / name).read_text().splitlines()
                head = lines[0]
                for line in lines[1:]:
                    frame, rest = line.split(",", 1)
                    rows.append(f"{k * 100000 + int(frame)},{rest}")
            (d / name).write_text(head + "\n" + "\n".join(rows) + "\n")
        res[motion] = evaluate.score(d / "truth.csv", d / f"{tag}.csv")
    return res


def validation_dirs(suite_dir):
    """The validation suites under suite_dir (1/ .. 5/), rendered once."""
    dirs = [Path(suite_dir) / str(k + 1) for k in range(len(VALIDATION))]
    for d, seeds in zip(dirs, VALIDATION):
        render_suite(d, **seeds)
    return dirs


def estimate_tag(pose=None, via="hp_sim"):
    """The estimate files' name in each sequence: est.csv for the product's
    answer through hp_sim (what make demo and db_tools picture read), else
    one of its own (est-paper.csv, est-k32.csv, ...), so that another answer
    never overwrites it."""
    parts = [f"{k}{'' if v is True else v}" for k, v in sorted((pose or {}).items())]
    if via != "hp_sim":
        parts.append(via)
    return "-".join(["est"] + parts)


def main_accuracy(db, suite_dir, hp_sim="build/hp_sim", pose=None, out_json=None, validation=False, via="hp_sim"):
    tag = estimate_tag(pose, via)
    if validation:
        dirs = validation_dirs(suite_dir)
        for d in dirs:
            run(db, d, hp_sim, pose, via=via, tag=tag)
        res = pool_suites(dirs, Path(suite_dir) / "pooled", tag=tag)
    else:
        render_suite(suite_dir)
        res = run(db, suite_dir, hp_sim, pose, via=via, tag=tag)
    p = pooled(res)
    text = table(res, p)
    if out_json:
        Path(out_json).write_text(json.dumps({"pooled": p, "by_motion": {
            m: {k: v for k, v in r.items() if k != "_series"} for m, r in res.items()}}, indent=2))
    return text


def header_extractor(header, width, height):
    """A feature extractor for width x height frames, set up as the
    database's header says (hp_params_for_db)."""
    from . import libhandpose as hp
    return hp.Extractor.for_db(width, height, header)


def features_key(f):
    """A digest of everything the search sees of features f (HLAC,
    silhouette, ridge): equal keys, views no search tells apart."""
    from . import libhandpose as hp
    return hashlib.sha256(bytes(f.hlac) + hp.bitmap_words(f.silhouette).tobytes()
                          + hp.bitmap_words(f.ridge).tobytes()).digest()


def sequence_features(header, seq_dir):
    """(frame index, features) for each PPM frame of seq_dir in name order
    that shows a hand, extracted as the database's header says."""
    from . import libhandpose as hp
    ext = None
    for i, path in enumerate(sorted(Path(seq_dir).glob("*.ppm"))):
        rgb = render.read_ppm(path)
        if ext is None:
            ext = header_extractor(header, rgb.shape[1], rgb.shape[0])
        st, f = ext(rgb, "rgb24")
        if st == hp.HP_OK:
            yield i, f


def headroom(db, suite_dir, ks=(1, 10, 32), motions=None):
    """What the features allow: for each frame the k best entries (exact,
    tracked as hp_sim does), and the one of them closest to the truth - an
    oracle choice no estimator can beat with these candidates; and the
    closest entry of the whole database (its coverage). MAE over 20 joints,
    index PIP and thumb CMC flexion SD, per motion and pooled. Returns the
    markdown text and {k: pooled MAE, "nearest": pooled MAE}."""
    from . import libhandpose as hp
    if motions is None:
        render_suite(suite_dir)
        motions = [m for m, *_ in SUITE]
    dbo = hp.Database.from_file(db)
    h, sec = hpdb.read(db, verify=False)
    joints = sec["joints"].astype(np.float64) / 100
    kmax = max(ks)
    ipip, tcmc = hm.JOINTS.index("index_pip_flex"), hm.JOINTS.index("thumb_cmc_flex")
    errs = {k: [] for k in ks}
    cover = []
    lines = ["| motion | " + " | ".join(f"best of {k}: MAE" for k in ks) + " | nearest entry: MAE |",
             "|---|" + "---:|" * (len(ks) + 1)]
    for motion in motions:
        d = Path(suite_dir) / motion
        _, _, truth = evaluate.read_csv(d / "truth.csv")
        last, row = -1, {k: [] for k in ks}
        for i, f in sequence_features(h, d):
            st, _, idx, _ = hp.search_k(dbo, f, kmax, seed=last)
            if st != hp.HP_OK:
                continue
            last = idx[0]
            for k in ks:
                c = joints[[j for j in idx[:k] if j >= 0]]
                row[k].append(c[np.abs(c - truth[i]).mean(1).argmin()] - truth[i])
        near = np.array([np.abs(joints - t).mean(1).min() for t in truth])
        cover.append(near)
        for k in ks:
            errs[k].append(np.array(row[k]))
        lines.append(f"| {motion} | " + " | ".join(f"{np.abs(errs[k][-1]).mean():.2f}" for k in ks) +
                     f" | {near.mean():.2f} |")
    pooled_e = {k: np.concatenate(errs[k]) for k in ks}
    lines.append("| **all** | " + " | ".join(f"**{np.abs(pooled_e[k]).mean():.2f}**" for k in ks) +
                 f" | {np.concatenate(cover).mean():.2f} |")
    lines.append("")
    for k in ks:
        e = pooled_e[k]
        lines.append(f"best of {k}: index PIP {e[:, ipip].mean():+.2f} +- {e[:, ipip].std():.2f}, "
                     f"thumb CMC {e[:, tcmc].mean():+.2f} +- {e[:, tcmc].std():.2f}")
    figs = {k: float(np.abs(pooled_e[k]).mean()) for k in ks}
    figs["nearest"] = float(np.concatenate(cover).mean())
    return "\n".join(lines), figs


def feature_bounds(truth, groups):
    """Lower bounds for ANY estimator that answers a frame from its features
    alone: frames whose features are bit-identical get the same answer, so
    within such a group the error varies exactly as the truth does. truth:
    (frames, 20) degrees; groups: lists of frame indices (together all the
    frames counted). The MAE is at least the mean over frames and joints of
    |truth - its group's median| (the median minimises a sum of absolute
    errors); a joint's error SD at least the root of the mean of (truth -
    its group's mean)^2 (the within-group part of the error's variance).
    Returns (MAE, index PIP SD, thumb CMC SD)."""
    ipip, tcmc = hm.JOINTS.index("index_pip_flex"), hm.JOINTS.index("thumb_cmc_flex")
    n, absdev, sq = 0, 0.0, np.zeros(20)
    for g in groups:
        x = np.asarray(truth, np.float64)[list(g)]
        n += len(g)
        absdev += np.abs(x - np.median(x, 0)).sum()
        sq += ((x - x.mean(0)) ** 2).sum(0)
    if n == 0:
        return 0.0, 0.0, 0.0  # no frame with a hand: nothing to bound
    return absdev / (20 * n), float(np.sqrt(sq[ipip] / n)), float(np.sqrt(sq[tcmc] / n))


def ambiguity(db, suite_dirs):
    """Frames of each motion whose features (HLAC, silhouette and ridge,
    extracted as the database's header says) are bit-identical to another
    frame's of the same sequence, and what that alone costs any
    frame-by-frame estimator built on these features (feature_bounds),
    per motion and pooled over the given suites. Returns the markdown text
    and the pooled (MAE, index PIP SD, thumb CMC SD) bounds."""
    h, _ = hpdb.read(db, verify=False)
    lines = ["| motion | frames with a hand | sharing their features with another frame | MAE at least | "
             "index PIP SD at least | thumb CMC SD at least |", "|---|---:|---:|---:|---:|---:|"]
    every = []
    for motion, *_ in SUITE:
        items = []
        for sd in suite_dirs:
            d = Path(sd) / motion
            _, _, truth = evaluate.read_csv(d / "truth.csv")
            groups = {}
            for i, f in sequence_features(h, d):
                groups.setdefault(features_key(f), []).append(i)
            items.append((np.asarray(truth), list(groups.values())))
        every += items
        frames = sum(len(g) for _, gs in items for g in gs)
        shared = sum(len(g) for _, gs in items for g in gs if len(g) > 1)
        b = _pooled_bounds(items)
        lines.append(f"| {motion} | {frames} | {shared} | {b[0]:.2f} | {b[1]:.2f} | {b[2]:.2f} |")
    b = _pooled_bounds(every)
    lines.append(f"| **all** | | | **{b[0]:.2f}** | **{b[1]:.2f}** | **{b[2]:.2f}** |")
    return "\n".join(lines), b


def _pooled_bounds(items):
    """feature_bounds over several sequences (truth, groups) at once."""
    truth = np.concatenate([t for t, _ in items])
    base = np.cumsum([0] + [len(t) for t, _ in items])
    return feature_bounds(truth, [[base[k] + i for i in g] for k, (_, gs) in enumerate(items) for g in gs])


# the joints bound_per_frame() bounds: name -> (range a free pose draws it
# from, the joint it carries along as the generator couples them)
BOUND_JOINTS = {"index_pip_flex": (poses.FREE_PIP, ("index_dip_flex", 2.0 / 3.0)),
                "thumb_cmc_flex": (poses.FREE_THUMB[0], None)}


def same_view_values(pose, joint, shape, cam, step=1.0, view=None):
    """The values v of joint (from its free range, on a grid of step deg)
    at which pose, every other joint unchanged, renders exactly the
    silhouette it renders itself. The frame is the silhouette shaded by
    where it lies in the image, a background and noise that do not depend
    on the pose: poses of one silhouette give frames alike in
    distribution, and no estimator can tell them apart. view(pose) -> a
    comparable value replaces the silhouette (features_view: what the
    database's features keep of it)."""
    (lo, hi), carry = BOUND_JOINTS[joint]
    j = hm.JOINTS.index(joint)
    view = view or (lambda q: render.render_silhouette(q, shape, cam).tobytes())
    ref = view(np.asarray(pose, np.float64))
    out = []
    for v in np.arange(lo, hi + step / 2, step):
        q = np.array(pose, np.float64)
        q[j] = v
        if carry:
            q[hm.JOINTS.index(carry[0])] = carry[1] * v
        if view(hm.clamp_pose(q)) == ref:
            out.append(v)
    return np.array(out)


def features_view(db, shape, cam, tone, bg):
    """view(pose) for same_view_values: the features (HLAC, silhouette,
    ridge) the database's header extracts from the pose's frame without
    noise, one background for all."""
    from . import libhandpose as hp
    ext = header_extractor(hpdb.read(db, verify=False)[0], cam.width, cam.height)

    def view(pose):
        rgb, _ = render.render_frame(pose, shape, cam, tone, bg, 0.0, np.random.default_rng(0))
        st, f = ext(rgb, "rgb24")
        return features_key(f) if st == hp.HP_OK else b"no hand"
    return view


def _bound_frame(task):
    seed, shape_seed, i, frames, features_db = task
    k = [m for m, *_ in SUITE].index("random")
    shape, cam, _, seq = suite_sequence(k, frames, seed, shape_seed)
    view = features_view(features_db, shape, cam, SUITE[k][1], SUITE[k][2]) if features_db else None
    res = {}
    for joint, ((lo, hi), _) in BOUND_JOINTS.items():
        v = same_view_values(seq[i], joint, shape, cam, view=view)
        if len(v) < 2:  # the view pins the joint down (or a grid too coarse to see)
            res[joint] = (0.0, 0.0, len(v))
            continue
        w = poses.random_motion_density(v, lo, hi, i)
        w = w / w.sum()
        mean = (w * v).sum()
        med = v[np.searchsorted(np.cumsum(w), 0.5)]
        res[joint] = (float((w * (v - mean) ** 2).sum()), float((w * np.abs(v - med)).sum()), len(v))
    return res


def bound_per_frame(suites, frames=90, jobs=2, features_db=None):
    """What the random motion alone costs ANY estimator that answers each
    frame from that frame. At each of its frames, every value of the joint
    that renders the very same silhouette (same_view_values) is as likely
    as the generator makes it (poses.random_motion_density, given every
    other joint), so no such estimator can do better than that conditional
    distribution: the expected error variance is at least its variance (law
    of total variance), the expected absolute error at least its mean
    deviation from its median. The other five motions are counted as
    known exactly (their poses follow from the frame number), so the
    pooled bound over six motions of equal length is sqrt(mean variance /
    6): conservative. suites: (seed, shape_seed) pairs. With features_db
    a view is what that database's features keep of the frame (without
    noise) instead of the silhouette: the bound for estimators built on
    those features. Returns the markdown table and {joint: pooled SD
    bound}."""
    import multiprocessing as mp
    tasks = [(seed, shape_seed, i, frames, features_db) for seed, shape_seed in suites for i in range(frames)]
    with mp.get_context("fork").Pool(jobs) as pool:
        per = pool.map(_bound_frame, tasks, chunksize=5)
    lines = ["| joint | random-motion frames | frames whose view other values share | its SD there "
             "(rms) | its MAE at least, random motion | its SD at least, six motions pooled |",
             "|---|---:|---:|---:|---:|---:|"]
    out = {}
    for joint in BOUND_JOINTS:
        var = np.array([r[joint][0] for r in per])
        mad = np.array([r[joint][1] for r in per])
        shared = var > 0
        out[joint] = float(np.sqrt(var.mean() / len(SUITE)))
        lines.append(f"| {joint} | {len(per)} | {shared.sum()} | "
                     f"{np.sqrt(var[shared].mean()) if shared.any() else 0:.2f} | {mad.mean():.2f} | "
                     f"**{out[joint]:.2f}** |")
    return "\n".join(lines), out


def _view_span(task):
    seed, shape_seed, k, i, frames = task
    shape, cam, _, seq = suite_sequence(k, frames, seed, shape_seed)
    v = same_view_values(seq[i], "index_pip_flex", shape, cam)
    return float(v.max() - v.min()) if len(v) else 0.0  # none on the grid: pinned finer than it


def pinned(db, suite_dir, hp_sim="build/hp_sim", pose=None, tol=4.0, jobs=2,
           seed=REPORTED["seed"], shape_seed=REPORTED["shape_seed"], frames=90):
    """The product's index PIP error split by what the camera shows of it:
    frames whose full-resolution view pins index PIP down (every value
    that renders the same silhouette, same_view_values, within tol deg)
    and the rest, per motion of the suite (rendered with these seeds).
    Returns the markdown table and the pooled {"pinned": (frames, bias,
    SD), "rest": (...)}."""
    import multiprocessing as mp
    render_suite(suite_dir, frames, seed, shape_seed)
    res = run(db, suite_dir, hp_sim, pose)
    tasks = [(seed, shape_seed, k, i, frames) for k in range(len(SUITE)) for i in range(frames)]
    with mp.get_context("fork").Pool(jobs) as pool:
        span = np.array(pool.map(_view_span, tasks, chunksize=6)).reshape(len(SUITE), frames)
    ip = hm.JOINTS.index("index_pip_flex")
    lines = [f"| motion | frames whose view pins index PIP to {tol:g} deg | index PIP bias +- SD there | "
             "frames it does not | index PIP bias +- SD there |", "|---|---:|---:|---:|---:|"]
    every = {"pinned": [], "rest": []}

    def cell(e):
        return f"{e.mean():+.2f} +- {e.std():.2f}" if len(e) else "-"
    for k, (motion, *_) in enumerate(SUITE):
        tf, truth, ef, est, okm = res[motion]["_series"]
        row = {f: r for f, r in zip(tf, truth)}
        err = np.full(frames, np.nan)
        for f, r, ok in zip(ef, est, okm):
            if ok and f in row and 0 <= f < frames:
                err[f] = r[ip] - row[f][ip]
        have = ~np.isnan(err)
        pin = have & (span[k] <= tol)
        rest = have & ~pin
        every["pinned"].append(err[pin])
        every["rest"].append(err[rest])
        lines.append(f"| {motion} | {pin.sum()} | {cell(err[pin])} | {rest.sum()} | {cell(err[rest])} |")
    p, r = (np.concatenate(every[n]) for n in ("pinned", "rest"))
    lines.append(f"| **all** | {len(p)} | **{cell(p)}** | {len(r)} | {cell(r)} |")
    return "\n".join(lines), {n: (len(e), float(e.mean()), float(e.std())) if len(e) else (0, 0.0, 0.0)
                              for n, e in (("pinned", p), ("rest", r))}


def confidence(db, suite_dir, hp_sim="build/hp_sim", pose=None, thresholds=(5, 10, 20)):
    """How well hp_sim's per-joint spread (how far the blended entries'
    angles lie from the answer, JSON "spread") tells a seen joint from a
    guessed one: MAE of the joint-frames at or below each spread threshold
    and above it, and for index PIP and thumb CMC the MAE at or below the
    median spread, above the 80th percentile, and the rank correlation of
    spread and error."""
    render_suite(suite_dir)
    spread, err = [], []
    for motion, *_ in SUITE:
        d = Path(suite_dir) / motion
        out = subprocess.run([hp_sim, "--db", str(db), *sim_flags(pose), "--json", str(d)],
                             check=True, capture_output=True).stdout.decode().splitlines()
        _, _, truth = evaluate.read_csv(d / "truth.csv")
        for row in map(json.loads, out):
            if row["status"] == "ok":
                spread.append([row["spread"][n] for n in hm.JOINTS])
                err.append([row["joints"][n] - truth[row["frame"]][k] for k, n in enumerate(hm.JOINTS)])
    s_, e_ = np.array(spread), np.abs(np.array(err))
    lines = ["| spread | share of joint-frames | MAE at or below | MAE above |", "|---:|---:|---:|---:|"]
    for t in thresholds:
        m = s_.ravel() <= t
        lines.append(f"| {t} deg | {100 * m.mean():.0f} % | {e_.ravel()[m].mean():.2f} | "
                     f"{e_.ravel()[~m].mean() if (~m).any() else 0:.2f} |")
    lines.append("")

    def ranks(v):
        return np.argsort(np.argsort(v))
    for name in ("index_pip_flex", "thumb_cmc_flex"):
        k = hm.JOINTS.index(name)
        q50, q80 = np.quantile(s_[:, k], [0.5, 0.8])
        lines.append(f"{name}: MAE {e_[s_[:, k] <= q50, k].mean():.2f} where the spread is at most its median "
                     f"({q50:.1f} deg), {e_[s_[:, k] > q80, k].mean():.2f} in its top fifth (> {q80:.1f} deg); "
                     f"rank correlation of spread and error {np.corrcoef(ranks(s_[:, k]), ranks(e_[:, k]))[0, 1]:.2f}")
    return "\n".join(lines)


def calibrate_sequences(db, suite_dir, hp_sim="build/hp_sim", name="calibrated"):
    """hp_calibrate on each sequence's own calibration recording (a suite
    rendered with offspec), into <motion>/<name>-profile.ini; a refused one
    gets its camera's profile alone (what the operator then keeps).
    Returns ({motion: fitted - true mount (yaw, pitch, roll)}, [refusals])."""
    fits, refused = {}, []
    for motion, *_ in SUITE:
        seq = Path(suite_dir) / motion
        out = seq / f"{name}-profile.ini"
        r = subprocess.run([str(Path(hp_sim).with_name("hp_calibrate")), "--db", str(db), "--camera",
                            str(seq / "camera.ini"), "--out", str(out), str(seq / "calibration")],
                           capture_output=True, text=True)
        if r.returncode:
            out.write_text((seq / "camera.ini").read_text())
            refused.append(f"{motion}: {r.stderr.strip().split(': ', 2)[-1]}")
            continue
        got, true = camera.read_mount(out), camera.read_mount(seq / "truth-profile.ini")
        fits[motion] = np.array(got) - np.array(true)
    return fits, refused


def families(dbs, out_dir, suite_families=FAMILIES, hp_sim="build/hp_sim", frames=90, seed=REPORTED["seed"],
             shape_seed=REPORTED["shape_seed"]):
    """The family table: each database (dbs: [(name, path)]) on the
    held-out suite of each hand family (rendered once under
    out_dir/<family>/, the spec camera, each hand with its calibration
    recording), uncalibrated and calibrated (hp_calibrate on each hand's
    own recording). Returns the markdown table and
    {db: {family: {"mae", "by_motion", "calibrated", "calibrated_by_motion", "refused", "fit_error"}}}."""
    rows, figs = [], {}
    for fam in suite_families:
        d = Path(out_dir) / fam
        render_suite(d, frames, seed, shape_seed, offspec="on-spec", family=fam)
    for name, db in dbs:
        figs[name] = {}
        for fam in suite_families:
            d = Path(out_dir) / fam
            res = run(db, d, hp_sim, tag=f"est-{name}")
            fits, refused = calibrate_sequences(db, d, hp_sim, f"cal-{name}")
            cal = run(db, d, hp_sim, tag=f"est-{name}-cal", profile=f"cal-{name}")
            f = {"mae": pooled(res)["mae"], "by_motion": {m: r["mae_all"] for m, r in res.items()},
                 "calibrated": pooled(cal)["mae"], "calibrated_by_motion": {m: r["mae_all"] for m, r in cal.items()},
                 "refused": refused, "fit_error": {m: v.tolist() for m, v in fits.items()}}
            figs[name][fam] = f
            worse = sum(f["calibrated_by_motion"][m] > f["by_motion"][m] for m in f["by_motion"])
            rows.append(f"| {name} | {fam} | {f['mae']:.2f} | " + " / ".join(f"{f['by_motion'][m]:.1f}" for m, *_ in SUITE)
                        + f" | {f['calibrated']:.2f} | {len(refused)} of {len(SUITE)} | {worse} |")
    head = ["| database | held-out hands (6 x 90 frames) | MAE | by motion: " + " / ".join(m for m, *_ in SUITE) +
            " | calibrated MAE | calibrations refused | hands worse calibrated |",
            "|---|---|---:|---|---:|---:|---:|"]
    return "\n".join(head + rows), figs


def offspec(db, out_dir, names=None, hp_sim="build/hp_sim", frames=90, seed=REPORTED["seed"],
            shape_seed=REPORTED["shape_seed"]):
    """The reported suite's hands and motions through each OFFSPEC camera
    or mount (rendered once under out_dir/<name>/), the product's answer
    three ways: as the frames are (hp_sim alone), with the profile of the
    suite's camera and its systematic rotation (what one calibration per
    camera and strap can know), and with each sequence's true camera and
    whole rotation, the hand's own +-3 deg jitter too (the most a mount
    correction can do with this database). Returns the markdown table and
    {name: {"seen": MAE, "nominal": MAE, "truth": MAE}}."""
    names = names or list(OFFSPEC)
    rows, figs, notes = [], {}, []
    for name in names:
        d = Path(out_dir) / name
        render_suite(d, frames, seed, shape_seed, offspec=name)
        model, (pitch, yaw, roll) = OFFSPEC[name]
        nominal = camera.write_profile(d / "nominal-profile.ini", model or camera.spec_camera(),
                                       {"mount": {"yaw": float(yaw), "pitch": float(pitch), "roll": float(roll)}})
        f = {}
        fits, refused = calibrate_sequences(db, d, hp_sim)
        fits = np.array(list(fits.values())) if fits else np.full((1, 3), np.nan)
        f["fit_error"] = np.abs(fits).max(axis=0).tolist()  # largest error over the hands calibrated, yaw, pitch, roll
        f["refused"] = refused
        for how, prof in (("seen", None), ("nominal", nominal), ("truth", "truth"), ("calibrated", "calibrated")):
            res = run(db, d, hp_sim, tag=f"est-{how}", profile=prof)
            p = pooled(res)
            f[how] = p["mae"]
            f[how + "_index_pip"] = (p["index_pip_bias"], p["index_pip_sd"])
        from . import libhandpose as hp
        smp = hp.sampler((model or camera.spec_camera()).to_hp(), (float(yaw), float(pitch), float(roll)))
        f["covered"] = float(np.mean(np.array(list(smp.x)) >= 0))
        figs[name] = f
        e = f["fit_error"]
        rows.append(f"| {name} | {100 * f['covered']:.1f} % | {f['seen']:.2f} | {f['calibrated']:.2f}"
                    f"{' (%d of 6 refused)' % len(refused) if refused else ''} | "
                    f"{e[0]:.2f} / {e[1]:.2f} / {e[2]:.2f} | {f['nominal']:.2f} | {f['truth']:.2f} | "
                    f"{f['calibrated_index_pip'][0]:+.2f} +- {f['calibrated_index_pip'][1]:.2f} |")
        notes += [f"{name}, {r}" for r in refused]
    head = ["| held-out suite (540 frames) | database view the camera covers | MAE as seen | "
            "calibrated (hp_calibrate, each hand's recording) | its largest error, yaw / pitch / roll deg | "
            "--profile: camera + systematic rotation | --profile: each sequence's true rotation | "
            "index PIP bias +- SD, calibrated |",
            "|---|---:|---:|---:|---:|---:|---:|---:|"]
    tail = ["", "Calibrations refused (the sequence then runs with its camera's profile alone):"] + \
        [f"- {n}" for n in notes] if notes else []
    return "\n".join(head + rows + tail), figs


def personal(db, out_dir, names, hp_sim="build/hp_sim", entries=20448, jobs=None):
    """Personal databases against the correction alone, on off-spec suites
    already calibrated by offspec(): for each sequence, a database built
    (db_tools build --profile) from its hand's calibrated profile, kept as
    personal.hpdb in the sequence's directory. Both it and the default
    database are then read through the profile its header records (the
    camera and mount it was built for: the same correction for both, the
    skin box for both), the personal database so up to rounding as the
    identity. Returns the markdown table and {name: {"calibrated": MAE,
    "personal": MAE}}."""
    rows, figs = [], {}
    for name in names:
        d = Path(out_dir) / name
        missing = [m for m, *_ in SUITE if not (d / m / "calibrated-profile.ini").exists()]
        if missing:
            raise FileNotFoundError(f"{d}: no calibrated profile for {missing}: run accuracy offspec --names {name}")
        res_p, res_c = {}, {}
        for motion, *_ in SUITE:
            seq = d / motion
            pdb = seq / "personal.hpdb"
            if not pdb.exists():
                build.build(pdb, entries, jobs=jobs, quiet=True, profile=seq / "calibrated-profile.ini")
            h = hpdb.read_header(np.memmap(pdb, dtype=np.uint8, mode="r"))
            model, fx, fy, cx, cy, k = h.camera_or_spec()
            prof = camera.write_profile(seq / "personal-profile.ini",
                                        camera.CameraModel(model, h.frame_width, h.frame_height, fx, fy, cx, cy,
                                                           list(k)[:4 if model == "fisheye" else 5]),
                                        {"mount": dict(zip(("yaw", "pitch", "roll"), map(float, h.mount)))})
            for tag, use, res in (("est-personal", pdb, res_p), ("est-correction", db, res_c)):
                est = seq / f"{tag}.csv"
                subprocess.run([hp_sim, "--db", str(use), "--profile", str(prof), "--csv", str(est), str(seq)],
                               check=True, capture_output=True)
                res[motion] = evaluate.score(seq / "truth.csv", est)
        p, c = pooled(res_p), pooled(res_c)
        figs[name] = {"calibrated": c["mae"], "personal": p["mae"],
                      "calibrated_index_pip": (c["index_pip_bias"], c["index_pip_sd"]),
                      "personal_index_pip": (p["index_pip_bias"], p["index_pip_sd"])}
        rows.append(f"| {name} | {c['mae']:.2f} | {p['mae']:.2f} | {c['index_pip_bias']:+.2f} +- "
                    f"{c['index_pip_sd']:.2f} | {p['index_pip_bias']:+.2f} +- {p['index_pip_sd']:.2f} |")
    head = ["| held-out suite (540 frames, each hand calibrated from its recording) | MAE, default database + "
            "correction | MAE, personal database | index PIP, correction | index PIP, personal |",
            "|---|---:|---:|---:|---:|"]
    return "\n".join(head + rows), figs


def personal_families(db, out_dir, suite_families=FAMILIES, name="default", hp_sim="build/hp_sim", entries=20448,
                      jobs=None):
    """The operator's own database against the default one, on the family
    suites families() rendered and calibrated under out_dir (database
    `name`): for each held-out hand, the database db_tools build --profile
    makes from its calibrated profile (the hand the fit matched, at
    build.PERSONAL_SIZES, through its camera and mount; kept as
    personal-<name>.hpdb), read through that profile, against the default
    database through the same profile (the correction and the learned
    skin for both). Returns the markdown table and {family: {"calibrated",
    "personal", "by_motion": {motion: (calibrated, personal)}}}."""
    rows, figs = [], {}
    for fam in suite_families:
        d = Path(out_dir) / fam
        res_p, res_c = {}, {}
        for motion, *_ in SUITE:
            seq = d / motion
            prof = seq / f"cal-{name}-profile.ini"
            if not (seq / f"est-{name}-cal.csv").exists():
                raise FileNotFoundError(f"{seq}: not calibrated with {name}: run accuracy families first")
            pdb = seq / f"personal-{name}.hpdb"
            if not pdb.exists():
                build.build(pdb, entries, jobs=jobs, quiet=True, profile=prof, family="mix")
            est = seq / f"est-{name}-personal.csv"
            subprocess.run([hp_sim, "--db", str(pdb), "--profile", str(prof), "--csv", str(est), str(seq)],
                           check=True, capture_output=True)
            res_p[motion] = evaluate.score(seq / "truth.csv", est)
            res_c[motion] = evaluate.score(seq / "truth.csv", seq / f"est-{name}-cal.csv")
        p, c = pooled(res_p), pooled(res_c)
        by = {m: (res_c[m]["mae_all"], res_p[m]["mae_all"]) for m in res_p}
        figs[fam] = {"calibrated": c["mae"], "personal": p["mae"], "by_motion": by}
        rows.append(f"| {fam} | {c['mae']:.2f} | {p['mae']:.2f} | " +
                    " / ".join(f"{a:.1f} -> {b:.1f}" for a, b in by.values()) +
                    f" | {sum(b > a for a, b in by.values())} |")
    head = ["| held-out hands (6 x 90 frames, each calibrated from its recording) | default database, calibrated | "
            "operator's own database | by motion: " + " / ".join(m for m, *_ in SUITE) + " | hands worse |",
            "|---|---:|---:|---|---:|"]
    return "\n".join(head + rows), figs


def joints_at_rest(shape):
    """The flat hand's joint positions in H (mm), any family: {'thumb':
    [CMC, MCP, IP, tip], 'index': [MCP, PIP, DIP, tip], ...}."""
    fam = render.family(shape)
    if fam == "capsule":
        return hm.forward_kinematics(poses.FLAT_HAND, shape)
    if fam == "mesh":
        return mesh_hand.forward_kinematics(poses.FLAT_HAND, shape)
    mcp, lengths, cmc = ellipsoid_hand.skeleton(shape)
    return mesh_hand.chain_kinematics(poses.FLAT_HAND, mcp, lengths, cmc, shape.scale)[0]


def hand_measures(shape):
    """(15 segment lengths, mm: each finger's three phalanges then the
    thumb's metacarpal and two phalanges, joint to joint; the middle
    finger's length, MCP to tip; knuckle breadth, index MCP to little
    MCP), of the flat hand."""
    j = joints_at_rest(shape)
    seg = [np.linalg.norm(np.subtract(j[c][i + 1], j[c][i])) for c in hm.FINGERS + ["thumb"] for i in range(3)]
    return (np.array(seg), float(np.linalg.norm(j["middle"][3])),
            float(np.linalg.norm(np.subtract(j["index"][0], j["little"][0]))))


def shape_fit(out_dir, name="default", suite_families=FAMILIES, seed=REPORTED["seed"],
              shape_seed=REPORTED["shape_seed"]):
    """The fitted hand against the true one on the family suites families()
    calibrated under out_dir (database `name`, the default database's
    calibration hands): per family, the mean absolute error of the 15
    segments (mm), its largest, and the errors of the middle finger's
    length and the knuckle breadth (fitted - true, mm, mean and largest magnitude); the fitted
    mount's error per axis (deg, fitted - the sequence's true rotation).
    Returns the markdown table and {family: {...}}."""
    import configparser
    hands = [h for h, _ in build.calibration_views(build.shapes(3, family="mix") + build.atlas_shapes("mix"))]
    rows, figs = [], {}
    for fam in suite_families:
        seg, length, breadth, mount, fams = [], [], [], [], []
        for k, (motion, *_) in enumerate(SUITE):
            seq = Path(out_dir) / fam / motion
            cp = configparser.ConfigParser()
            cp.read(seq / f"cal-{name}-profile.ini")
            if "fit" not in cp or int(cp["fit"].get("hand_entry", -1)) < 0:
                continue  # refused, or no hand matched
            got = hands[int(cp["fit"]["hand_entry"])]
            true = held_out_hand(k, shape_seed, fam)
            (sg, lg, bg), (st, lt, bt) = hand_measures(got), hand_measures(true)
            seg.append(sg - st)
            length.append(lg - lt)
            breadth.append(bg - bt)
            fams.append(render.family(got))
            mount.append(np.subtract(camera.read_mount(seq / f"cal-{name}-profile.ini"),
                                     camera.read_mount(seq / "truth-profile.ini")))
        if not seg:
            continue
        seg, mount = np.abs(np.array(seg)), np.abs(np.array(mount))
        f = {"hands": len(length), "segment_mae_mm": float(seg.mean()), "segment_max_mm": float(seg.max()),
             "length_mean_mm": float(np.mean(length)), "length_max_mm": float(np.max(np.abs(length))),
             "breadth_mean_mm": float(np.mean(breadth)), "breadth_max_mm": float(np.max(np.abs(breadth))),
             "mount_mae_deg": mount.mean(axis=0).tolist(), "mount_max_deg": mount.max(axis=0).tolist(),
             "matched_families": fams}
        figs[fam] = f
        rows.append(f"| {fam} | {f['hands']} | {f['segment_mae_mm']:.1f} ({f['segment_max_mm']:.1f}) | "
                    f"{f['length_mean_mm']:+.1f} ({f['length_max_mm']:.1f}) | "
                    f"{f['breadth_mean_mm']:+.1f} ({f['breadth_max_mm']:.1f}) | " +
                    " / ".join(f"{a:.1f} ({b:.1f})" for a, b in zip(f["mount_mae_deg"], f["mount_max_deg"])) +
                    f" | {', '.join(sorted(set(fams)))} |")
    head = ["| held-out hands | calibrated | 15 segments: mean abs error, mm (largest) | middle finger: mean error, mm "
            "(largest) | knuckle breadth: mean error, mm (largest) | mount: mean abs error yaw / pitch / roll, deg "
            "(largest) | atlas family matched |", "|---|---:|---:|---:|---:|---|---|"]
    return "\n".join(head + rows), figs


# Lighting suites: the reported suite's frames and calibration recordings
# (the on-spec off-spec suite's, rendered once) under ordinary camera and
# light changes: name -> (gains per R, G, B; contrast factor about 128;
# noise sigma). The recording is taken under the same light.
LIGHTS = {
    "as rendered": ((1.0, 1.0, 1.0), 1.0, 0.0),
    "exposure x0.5": ((0.5, 0.5, 0.5), 1.0, 0.0),
    "exposure x1.5": ((1.5, 1.5, 1.5), 1.0, 0.0),
    "cool light": ((0.8, 1.0, 1.25), 1.0, 0.0),
    "warm light": ((1.2, 1.0, 0.75), 1.0, 0.0),
    "contrast halved": ((1.0, 1.0, 1.0), 0.5, 0.0),
    "noise sigma 20": ((1.0, 1.0, 1.0), 1.0, 20.0),
}


def relit(rgb, light, rng):
    gains, contrast, sigma = LIGHTS[light]
    v = rgb.astype(float) * np.array(gains)
    if contrast != 1.0:
        v = 128 + (v - 128) * contrast
    if sigma:
        v = v + rng.normal(0, sigma, v.shape)
    return np.clip(np.rint(v), 0, 255).astype(np.uint8)


def _relight_dir(src, dst, light, seed):
    dst.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    for f in sorted(src.glob("frame*.ppm")):
        render.write_ppm(dst / f.name, relit(render.read_ppm(f), light, rng))


def lighting(db, out_dir, names=None, hp_sim="build/hp_sim", source=None, majority=False):
    """Each light of LIGHTS over the reported suite and its calibration
    recordings: the product's answer with the fixed skin box (no profile),
    and with the profile hp_calibrate learns from the recording under the
    same light (its mount and skin). Frames with a hand and MAE, pooled and
    for the two lightest hands. majority: hp_sim --majority for the box too
    (with a learned skin it is on anyway; files named so). Returns the markdown table and
    {light: figures}."""
    sfx, extra = ("-majority", ["--majority"]) if majority else ("", [])
    source = Path(source or Path(out_dir).parent / "accuracy-offspec" / "on-spec")
    render_suite(source, offspec="on-spec")
    names = names or list(LIGHTS)
    calibrate = str(Path(hp_sim).with_name("hp_calibrate"))
    lightest = [m for m, tone, *_ in SUITE if tone in ("light", "fair")]
    rows, figs, notes = [], {}, []
    for k, light in enumerate(names):
        d = Path(out_dir) / light.replace(" ", "-")
        f = {}
        for motion, *_ in SUITE:
            seq, src = d / motion, source / motion
            stamp = f"{light} {LIGHTS[light]} from {(src / 'rendered').read_text()}"
            if not ((seq / "relit").exists() and (seq / "relit").read_text() == stamp):
                _relight_dir(src, seq, light, 500 + 10 * k)
                _relight_dir(src / "calibration", seq / "calibration", light, 501 + 10 * k)
                (seq / "truth.csv").write_text((src / "truth.csv").read_text())
                (seq / "camera.ini").write_text((src / "camera.ini").read_text())
                (seq / "relit").write_text(stamp)
            r = subprocess.run([calibrate, "--db", str(db), "--camera", str(seq / "camera.ini"), "--out",
                                str(seq / f"calibrated{sfx}-profile.ini"), str(seq / "calibration")],
                               capture_output=True, text=True)
            if r.returncode:
                notes.append(f"{light}, {motion}: {r.stderr.strip().split(': ', 2)[-1]}")
                (seq / f"calibrated{sfx}-profile.ini").write_text((seq / "camera.ini").read_text())
        for motion, *_ in SUITE:  # the learned skin alone: the profile without its mount correction
            cal = d / motion / f"calibrated{sfx}-profile.ini"
            cp = configparser.ConfigParser()
            cp.read(cal)
            camera.write_profile(d / motion / f"skin{sfx}-profile.ini", camera.read_profile(cal),
                                 {"skin": dict(cp["skin"])} if "skin" in cp else None)
        for how, prof in (("box", None), ("skin", f"skin{sfx}"), ("learned", f"calibrated{sfx}")):
            res = run(db, d, hp_sim, tag=f"est-{how}{sfx}", profile=prof, extra=extra)
            p = pooled(res)
            light_pose = np.mean([res[m]["with_pose"] for m in lightest])
            f[how] = {"mae": p["mae"], "with_pose": p["with_pose"], "lightest_with_pose": float(light_pose)}
        figs[light] = f
        b, k_, l = f["box"], f["skin"], f["learned"]
        rows.append(f"| {light} | {100 * b['with_pose']:.1f} % ({100 * b['lightest_with_pose']:.0f} %) | "
                    f"{b['mae']:.2f} | {100 * k_['with_pose']:.1f} % ({100 * k_['lightest_with_pose']:.0f} %) | "
                    f"{k_['mae']:.2f} | {100 * l['with_pose']:.1f} % | {l['mae']:.2f} |")
    head = ["| same frames (540, six held-out hands), changed | with a hand, fixed box (two lightest hands) | "
            "MAE, box | with a hand, learned skin (two lightest) | MAE, learned skin | with a hand, skin and "
            "mount correction | MAE, skin and mount |",
            "|---|---:|---:|---:|---:|---:|---:|"]
    tail = ["", "Calibrations refused (that sequence then runs with the box):"] + [f"- {n}" for n in notes] \
        if notes else []
    return "\n".join(head + rows + tail), figs
