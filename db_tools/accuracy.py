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
import contextlib
import hashlib
import json
import os
import subprocess
from pathlib import Path

import numpy as np

from . import build, camera, ellipsoid_hand, evaluate, hand_model as hm, mesh_hand, paths, poses, render

# motion, skin tone, background, size of the held-out hand
SUITE = [("grasp", "light", "stripes", 0.92), ("spread", "dark", "checks", 1.00),
         ("single", "medium", "noise", 1.08), ("pinch", "fair", "lab", 0.96),
         ("thumb", "brown", "stripes", 1.04), ("random", "olive", "checks", 1.00)]
# the suites choices are tuned on: five of them (2,700 frames), other hands,
# mounts and noise than the reported suite's, scored pooled
REPORTED = {"seed": 21, "shape_seed": 991}  # the suite the figures are reported on
VALIDATION = [{"seed": 121 + 100 * k, "shape_seed": 1991 + 1000 * k} for k in range(5)]
TARGETS = {"mae": 6.0, "index_pip_bias": 1.7, "index_pip_sd": 6.0, "thumb_cmc_sd": 6.0, "with_pose": 0.98}


def hp_sim_path(hp_sim=None):
    """hp_sim as given, else the build's or the installed one (paths.program)."""
    return str(hp_sim or paths.program("hp_sim"))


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
    scheduler (None: this machine's cores; a dask.distributed address,
    "local:N" or "tcp://host:8786", or a Client; docs/scaling.md): render
    the sequences on that Dask cluster, one task each; the same files. family: the held-out hands' family
    (FAMILIES: capsule, mesh, ellipsoid or webxr)."""
    out = Path(out)
    todo = []
    for k, (motion, tone, bg, scale) in enumerate(SUITE):
        d = out / motion
        stamp = f"motion version {poses.MOTION_VERSION}\n" + \
            (f"offspec {offspec}, with its calibration recording\n" if offspec else "") + \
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
                m = suite_sequence(k, frames, seed, shape_seed, offspec, family)[1].mount
                # the suite's camera as OFFSPEC gives it (render.Camera drops a plain pinhole's model)
                model = OFFSPEC[offspec][0] or camera.spec_camera()
                camera.write_profile(d / "truth-profile.ini", model,
                                     {"mount": {"yaw": float(m.yaw), "pitch": float(m.pitch), "roll": float(m.roll)}})
                camera.write_profile(d / "camera.ini", model)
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
    if family == "ellipsoid":
        return ellipsoid_hand.sample(np.random.default_rng(shape_seed + k), "heldout", size=scale)
    return mesh_hand.sample(np.random.default_rng(shape_seed + k), "heldout", size=scale, family=family)


# the held-out hands' families; ellipsoid and webxr are never in a database
FAMILIES = ("capsule", "mesh", "ellipsoid", "webxr")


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


def run(db, suite_dir, hp_sim=None, pose=None, tag="est", via="hp_sim", profile=None, extra=(), scheduler=None):
    """The answer over each sequence: hp_sim with sim_flags(pose), or
    (via="library") db_tools estimate's hp_pose_estimate through ctypes
    with the same settings; profile: hp_sim --profile with that file, or
    "truth" for each sequence's truth-profile.ini. With a scheduler (as
    render_suite takes it), the hp_sim runs are tasks on that cluster (one
    a sequence). Returns {motion: score}."""
    res, tasks = {}, []
    flags = sim_flags(pose)
    hp_sim = hp_sim_path(hp_sim)
    for motion, *_ in SUITE:
        d = Path(suite_dir) / motion
        est = d / f"{tag}.csv"
        if via == "library":
            evaluate.estimate(db, sorted(d.glob("*.ppm")), est, **(pose or {}))
        else:
            prof = [] if not profile else ["--profile", str(d / f"{profile}-profile.ini"
                                                             if not str(profile).endswith(".ini") else profile)]
            tasks.append(([hp_sim, "--db", str(db), *flags, *prof, *extra, "--csv", str(est), str(d)], est))
    if tasks and scheduler is not None:
        from . import cluster
        with cluster.using(scheduler) as client:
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
    lines.append(f"fingers in sight (MCP <= {HIDDEN_MCP:.0f} deg): MAE {p['fingers_seen_mae']:.2f} deg over their "
                 "joints; "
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


def validation_dirs(suite_dir, scheduler=None):
    """The validation suites under suite_dir (1/ .. 5/), rendered once."""
    dirs = [Path(suite_dir) / str(k + 1) for k in range(len(VALIDATION))]
    for d, seeds in zip(dirs, VALIDATION):
        render_suite(d, scheduler=scheduler, **seeds)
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


def main_accuracy(db, suite_dir, hp_sim=None, pose=None, out_json=None, validation=False, via="hp_sim",
                  scheduler=None):
    """The table by motion (the reported suite, or the validation suites
    pooled), and its figures into out_json."""
    tag = estimate_tag(pose, via)
    if validation:
        dirs = validation_dirs(suite_dir, scheduler)
        for d in dirs:
            run(db, d, hp_sim, pose, via=via, tag=tag, scheduler=scheduler)
        res = pool_suites(dirs, Path(suite_dir) / "pooled", tag=tag)
    else:
        render_suite(suite_dir, scheduler=scheduler)
        res = run(db, suite_dir, hp_sim, pose, via=via, tag=tag, scheduler=scheduler)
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


def calibrate_sequences(db, suite_dir, hp_sim=None, name="calibrated"):
    """hp_calibrate on each sequence's own calibration recording (a suite
    rendered with offspec), into <motion>/<name>-profile.ini; a refused one
    gets its camera's profile alone (what the operator then keeps).
    Returns ({motion: fitted - true mount (yaw, pitch, roll)}, [refusals])."""
    fits, refused = {}, []
    for motion, *_ in SUITE:
        seq = Path(suite_dir) / motion
        out = seq / f"{name}-profile.ini"
        calibrate = paths.program("hp_calibrate") if hp_sim is None else Path(hp_sim).with_name("hp_calibrate")
        r = subprocess.run([str(calibrate), "--db", str(db), "--camera",
                            str(seq / "camera.ini"), "--out", str(out), str(seq / "calibration")],
                           capture_output=True, text=True)
        if r.returncode:
            out.write_text((seq / "camera.ini").read_text())
            refused.append(f"{motion}: {r.stderr.strip().split(': ', 2)[-1]}")
            continue
        got, true = camera.read_mount(out), camera.read_mount(seq / "truth-profile.ini")
        fits[motion] = np.array(got) - np.array(true)
    return fits, refused


