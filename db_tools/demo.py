"""The demo (make demo) for someone new to the project: the held-out suite
through hp_sim, said in plain words; pictures of three frames across the
error range, each with what the camera saw beside the true and the
estimated hand; one motion's estimates against the truth over time.
"""
import json
import time
from pathlib import Path

import numpy as np

from . import accuracy, evaluate, picture

# the paper's figures (Sugimura & Hoshino 2017), beside this project's goals
PAPER = "index PIP -1.73 +- 8.21 deg against a data glove, 30 fps on a Pentium IV"
PLOT_MOTION = "grasp"


def intro(p):
    return [
        "Each row below is one motion of a hand the database has never seen: 90 frames rendered with known "
        "joint angles, read by build/hp_sim as the wrist unit reads its camera; 'with pose' is how many "
        "frames found a hand, and MAE (mean absolute error) how far, on average, the 20 estimated joint "
        "angles were from the true ones.",
        f"Over all {p['frames']} frames a joint is off by about {p['mae']:.1f} deg on average; "
        "'bias +- SD' is the mean signed error of one joint and its spread (index PIP: the index finger's "
        "middle joint; thumb CMC: the thumb's base, at the wrist).",
        "",
    ]


def goals(p):
    """This project's goals, met or not yet, with the paper's figures beside them."""
    t = accuracy.TARGETS
    checks = [(f"MAE <= {t['mae']}", p["mae"] <= t["mae"], f"{p['mae']:.2f}"),
              (f"index PIP |bias| <= {t['index_pip_bias']}", abs(p["index_pip_bias"]) <= t["index_pip_bias"],
               f"{p['index_pip_bias']:+.2f}"),
              (f"index PIP SD <= {t['index_pip_sd']}", p["index_pip_sd"] <= t["index_pip_sd"],
               f"{p['index_pip_sd']:.2f}"),
              (f"thumb CMC SD <= {t['thumb_cmc_sd']}", p["thumb_cmc_sd"] <= t["thumb_cmc_sd"],
               f"{p['thumb_cmc_sd']:.2f}"),
              (f"a pose on >= {100 * t['with_pose']:.0f} % of frames", p["with_pose"] >= t["with_pose"],
               f"{100 * p['with_pose']:.1f} %")]
    met = [f"{name} ({got})" for name, ok, got in checks if ok]
    open_ = [f"{name} ({got})" for name, ok, got in checks if not ok]
    return [f"This project's goals (set past the paper's own result, {PAPER}):",
            "  reached: " + ("; ".join(met) if met else "none yet"),
            "  still open: " + ("; ".join(open_) if open_ else "none")]


def frames_across_range(suite, motions):
    """Every estimated frame of the suite as (mean error, motion, frame,
    truth, estimate), sorted by error."""
    out = []
    for m in motions:
        tf, _, truth = evaluate.read_csv(suite / m / "truth.csv")
        ef, ok, est = evaluate.read_csv(suite / m / "est.csv")
        row = {f: i for i, f in enumerate(tf)}
        out += [(float(np.mean(np.abs(e - truth[row[f]]))), m, int(f), truth[row[f]], e)
                for f, good, e in zip(ef, ok, est) if good and f in row]
    return sorted(out, key=lambda x: x[0])


def pictures(suite, out):
    """The good (10th percentile), median and hard (90th percentile)
    frames of the whole suite; [(label, motion, frame, error, path)]."""
    motions = [m for m, *_ in accuracy.SUITE]
    frames = frames_across_range(suite, motions)
    if not frames:
        return []
    done = []
    Path(out).mkdir(parents=True, exist_ok=True)
    for label, q in (("good", 0.10), ("median", 0.50), ("hard", 0.90)):
        err, m, f, t, e = frames[int(round(q * (len(frames) - 1)))]
        shape = accuracy.suite_sequence(motions.index(m), frames=1)[0]
        image = sorted((suite / m).glob("*.ppm"))[f]
        path = Path(out) / f"{label}-{m}-frame{f:05d}.png"
        picture.side_by_side(t, e, path, f"a {label} frame ({int(q * 100)}th percentile of the suite's errors): "
                             f"{m}, frame {f}, mean error {err:.1f} deg over the 20 joints", shape, camera=image)
        done.append((label, m, f, err, path))
    return done


def main(db, suite, hp_sim, out, pose=None):
    """Runs the suite and writes out/accuracy.md, accuracy.json, pictures/
    and plots/; returns the text to print."""
    out, suite = Path(out), Path(suite)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    table = accuracy.main_accuracy(db, str(suite), hp_sim, pose or {}, str(out / "accuracy.json"))
    (out / "accuracy.md").write_text(table + "\n")
    t_suite = time.time() - t0
    res = json.loads((out / "accuracy.json").read_text())
    p = dict(res["pooled"], frames=sum(r["frames"] for r in res["by_motion"].values()))
    lines = intro(p) + table.split("\n")[:-1] + [""] + goals(p) + [""]
    t1 = time.time()
    pics = pictures(suite, out / "pictures")
    lines.append(f"Pictures in {out / 'pictures'}/ (the camera's frame left; the true hand in green and the "
                 "estimate in orange, from the side and from above; the thumb blue, the fingers darker from "
                 "index to little; the black triangle is the camera on the back of the hand):")
    for label, m, f, err, path in pics:
        lines.append(f"  {label:6s} {path.name}: {m} frame {f}, mean error {err:.1f} deg")
    res = evaluate.score(suite / PLOT_MOTION / "truth.csv", suite / PLOT_MOTION / "est.csv")
    rep = evaluate.report(res, out / "plots", f"The {PLOT_MOTION} motion: estimates against the truth")
    lines.append(f"Plots of the {PLOT_MOTION} motion over time (the estimate against the truth, index PIP and "
                 f"thumb CMC flexion): {rep.parent}/index_pip_flex.png, thumb_cmc_flex.png ({rep})")
    lines.append(f"Measured here: the suite rendered and estimated in {t_suite:.0f} s, pictures and plots in "
                 f"{time.time() - t1:.0f} s.")
    return "\n".join(lines)
