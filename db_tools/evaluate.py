"""Estimating and scoring: run the library on rendered frames, and compare
estimates with the truth - per joint bias +- SD, MAE and RMSE, raw and
after the paper's per-joint linear calibration (fitted on the first half
of the frames, scored on the second); the share of frames with a pose; a
markdown report with plots.
"""
import csv
from pathlib import Path

import numpy as np

from . import hand_model as hm
from . import libhandpose as hp
from . import render as rd
from .inputs import InputError, read_pose_csv

HEADER = ["frame", "status", "db_index", "score"] + hm.JOINTS


def estimate(db_path, frame_paths, out_csv, **pose_kw):
    """The library's answer for each frame (PPM): its features, then
    hp_pose_estimate with the product's settings (pose_kw: those of
    libhandpose.pose_params, paper=True for the best entry alone), written
    as hp_sim writes its CSV. Returns the number of frames."""
    db = hp.Database.from_file(db_path)
    h = db.db.header
    pose = hp.PoseEstimator(db, **pose_kw)
    ext, n = None, 0
    with open(out_csv, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(HEADER)
        for i, path in enumerate(frame_paths):
            rgb = rd.read_ppm(path)
            if ext is None:
                ext = hp.Extractor.for_db(rgb.shape[1], rgb.shape[0], h)
            st, feats = ext(rgb, "rgb24")
            if st == hp.HP_OK:
                st, p = pose(feats)
            n += 1
            if st != hp.HP_OK:
                w.writerow([i, "no_hand", "", ""] + [""] * 20)
                continue
            w.writerow([i, "ok", p.match.index, f"{p.match.e_q8 / 256:.2f}"] +
                       [f"{v / 100:.2f}" for v in p.joint_cdeg])
    return n


def read_csv(path):
    """(frames, ok, angles) of a truth or estimate CSV (inputs.read_pose_csv)."""
    return read_pose_csv(path, hm.JOINTS)


def stats(err):
    return {"bias": float(np.mean(err)), "sd": float(np.std(err)), "mae": float(np.mean(np.abs(err))),
            "rmse": float(np.sqrt(np.mean(err ** 2)))}


def score(truth_csv, est_csv):
    tf, _, truth = read_csv(truth_csv)
    ef, ok, est = read_csv(est_csv)
    tmap = {f: i for i, f in enumerate(tf)}
    lost = [f for f in ef if f not in tmap]
    if lost:
        raise InputError(f"{est_csv}: frame {lost[0]} is not in {truth_csv} ({len(lost)} such frames): "
                         f"is it the truth of another sequence?")
    idx = np.array([tmap[f] for f in ef], dtype=int)
    t, e = truth[idx][ok], est[ok]
    half = len(t) // 2
    res = {"frames": int(len(ef)), "with_pose": float(ok.mean()) if len(ok) else 0.0, "joints": {}}
    for j, name in enumerate(hm.JOINTS):
        raw = stats(e[:, j] - t[:, j])
        cal = None
        if half >= 2 and np.ptp(e[:half, j]) > 0:
            a, b = np.polyfit(e[:half, j], t[:half, j], 1)
            cal = stats(a * e[half:, j] + b - t[half:, j])
        res["joints"][name] = {"raw": raw, "calibrated": cal}
    res["mae_all"] = float(np.mean([v["raw"]["mae"] for v in res["joints"].values()]))
    res["_series"] = (tf, truth, ef, est, ok)
    return res


def report(res, out_dir, title="Accuracy"):
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lines = [f"# {title}", "", f"Frames: {res['frames']}, with a pose: {100 * res['with_pose']:.1f} %; "
             f"mean absolute error over all 20 joints (raw): {res['mae_all']:.2f} deg", "",
             "| joint | bias +- SD (raw) | MAE | RMSE | bias +- SD (calibrated, 2nd half) |",
             "|---|---:|---:|---:|---:|"]
    for name, v in res["joints"].items():
        r, c = v["raw"], v["calibrated"]
        cs = f"{c['bias']:+.2f} +- {c['sd']:.2f}" if c else "n/a"
        lines.append(f"| {name} | {r['bias']:+.2f} +- {r['sd']:.2f} | {r['mae']:.2f} | {r['rmse']:.2f} | {cs} |")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        tf, truth, ef, est, ok = res["_series"]
        for j, name in ((6, "index_pip_flex"), (0, "thumb_cmc_flex")):
            fig, ax = plt.subplots(figsize=(8, 3))
            ax.plot(tf, truth[:, j], label="truth")
            ax.plot(ef[ok], est[ok, j], ".", ms=3, label="estimate")
            ax.set_xlabel("frame")
            ax.set_ylabel(f"{name} (deg)")
            ax.legend()
            fig.tight_layout()
            fig.savefig(out / f"{name}.png", dpi=100)
            plt.close(fig)
            lines += ["", f"![{name}]({name}.png)"]
        fig, ax = plt.subplots(figsize=(10, 3.5))
        names = list(res["joints"])
        ax.bar(range(20), [res["joints"][n]["raw"]["bias"] for n in names],
               yerr=[res["joints"][n]["raw"]["sd"] for n in names])
        ax.set_xticks(range(20))
        ax.set_xticklabels(names, rotation=70, fontsize=7)
        ax.set_ylabel("error (deg), bias +- SD")
        fig.tight_layout()
        fig.savefig(out / "joint_errors.png", dpi=100)
        plt.close(fig)
        lines += ["", "![per-joint errors](joint_errors.png)"]
    except ImportError:
        lines += ["", "(plots need matplotlib)"]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    return out / "report.md"
