"""db_tools accuracy confidence: How well the answer's per-joint spread
predicts its error."""
import json
import subprocess
from pathlib import Path

import numpy as np

from .. import evaluate
from .. import hand_model as hm
from ..accuracy import SUITE, render_suite, sim_flags
from ..accuracy import hp_sim_path
from ..options import pose_settings, suite_dir, suite_options


def confidence(db, suite_dir, hp_sim=None, pose=None, thresholds=(5, 10, 20), scheduler=None):
    """How well hp_sim's per-joint spread (how far the blended entries'
    angles lie from the answer, JSON "spread") tells a seen joint from a
    guessed one: MAE of the joint-frames at or below each spread threshold
    and above it, and for index PIP and thumb CMC the MAE at or below the
    median spread, above the 80th percentile, and the rank correlation of
    spread and error."""
    render_suite(suite_dir, scheduler=scheduler)
    hp_sim = hp_sim_path(hp_sim)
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


def add(what):
    s = what.add_parser("confidence", help="how well the per-joint spread predicts the error (reported suite)")
    suite_options(s)
    s.set_defaults(fn=cmd, validation=False)


def cmd(a):
    print(confidence(a.db, suite_dir(a), a.hp_sim, pose_settings(a), scheduler=a.scheduler))
