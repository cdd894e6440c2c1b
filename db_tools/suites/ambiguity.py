"""db_tools accuracy ambiguity: Frames whose features are bit-identical to
another frame's, and the least error that alone forces on any frame-by-frame
estimator built on these features."""
from pathlib import Path

import numpy as np

from .. import evaluate, hpdb
from .. import hand_model as hm
from ..accuracy import SUITE, sequence_features, features_key
from ..accuracy import render_suite, validation_dirs
from ..options import suite_dir, suite_options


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


def add(what):
    s = what.add_parser("ambiguity", help="frames whose features are bit-identical to another frame's, and the "
                                          "least error that forces on any frame-by-frame estimator")
    suite_options(s, answer=False)
    s.add_argument("--validation", action="store_true", help="the five validation suites, pooled")
    s.set_defaults(fn=cmd)


def cmd(a):
    d = suite_dir(a)
    dirs = validation_dirs(d, a.scheduler) if a.validation else [render_suite(d, scheduler=a.scheduler)]
    print(ambiguity(a.db, dirs)[0])
