"""db_tools accuracy headroom: What the features allow: the best a chooser
among the K best entries could do (an oracle), per K."""
from pathlib import Path

import numpy as np

from .. import evaluate, hpdb
from .. import hand_model as hm
from ..accuracy import SUITE, render_suite, sequence_features
from ..options import suite_dir, suite_options


def headroom(db, suite_dir, ks=(1, 10, 32), motions=None, scheduler=None):
    """What the features allow: for each frame the k best entries (exact,
    tracked as hp_sim does), and the one of them closest to the truth - an
    oracle choice no estimator can beat with these candidates; and the
    closest entry of the whole database (its coverage). MAE over 20 joints,
    index PIP and thumb CMC flexion SD, per motion and pooled. Returns the
    markdown text and {k: pooled MAE, "nearest": pooled MAE}."""
    from .. import libhandpose as hp
    if motions is None:
        render_suite(suite_dir, scheduler=scheduler)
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


def add(what):
    s = what.add_parser("headroom", help="the best a chooser among the K best entries could do (oracle), per K")
    suite_options(s, answer=False)
    s.add_argument("ks", metavar="K,K,...")
    s.set_defaults(fn=cmd, validation=False)


def cmd(a):
    print(headroom(a.db, suite_dir(a), tuple(int(v) for v in a.ks.split(",")), scheduler=a.scheduler)[0])
