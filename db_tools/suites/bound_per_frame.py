"""db_tools accuracy bound-per-frame: The least error the random motion's
hidden joints force on any estimator that answers each frame from that frame
(renders)."""

import numpy as np

from .. import hpdb, poses, render
from .. import hand_model as hm
from ..accuracy import SUITE, suite_sequence, features_key, header_extractor
from ..accuracy import REPORTED, VALIDATION
from ..options import suite_options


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
    from .. import libhandpose as hp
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


def add(what):
    s = what.add_parser("bound-per-frame", help="the least error the random motion's hidden joints force on any "
                                                "estimator that answers each frame from that frame (renders)")
    suite_options(s, answer=False)
    s.add_argument("--validation", action="store_true", help="the five validation suites")
    s.add_argument("--features", action="store_true",
                   help="views told apart by the database's features, not the silhouette")
    s.add_argument("--jobs", type=int, default=2, help="worker processes")
    s.set_defaults(fn=cmd)


def cmd(a):
    suites = ([(v["seed"], v["shape_seed"]) for v in VALIDATION] if a.validation
              else [(REPORTED["seed"], REPORTED["shape_seed"])])
    print(bound_per_frame(suites, jobs=a.jobs, features_db=a.db if a.features else None)[0])
