#!/usr/bin/env python3
"""The robot hands' figures (docs/retargeting.md), on the five validation
suites' 2,700 held-out frames (db_tools accuracy's, rendered once under
SUITE_DIR/1..5):

- retargeting: the fingertip-vector error |r(q*) - s v| of the joints the
  database would store for each true pose (q*: retargeted from rest,
  stored in 0.01 degree) against its human keypoint vectors v (scaled by
  the config's s) - what dex-retargeting minimises, per vector, mm;
- the board's blend: |r(q_blend) - r(q*)|, the robot's vectors at the
  joints hp_pose_estimate blends from the database's robot section (hp_sim
  --robot, the product's settings) against those at q*, per vector, mm;
  and the joints' mean absolute difference, degrees;
- for comparison, retargeting the board's human answer each frame instead
  (what the blend saves the board): |r(retarget(human answer)) - r(q*)|.

Keypoints from the spec's hand shape for every pose (the database stores
angles, not shapes). Needs the retarget extra and a database with the
robots (python -m db_tools retarget). Writes bench/retarget.json.

    python bench/bench_retarget.py --db build/hand-robots.hpdb [--suite-dir build/accuracy]
"""
import argparse
import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from db_tools import accuracy, hpdb, retarget  # noqa: E402
from db_tools import keypoints as kpts  # noqa: E402

CONFIGS = {"allegro_hand_right": "allegro_hand_right.yml", "leap_hand_right": "leap_hand_right.yml",
           "shadow_hand_right": "shadow_hand_right.yml"}
KEYPOINT_NAMES = {2: "thumb MCP", 4: "thumb tip", 6: "index PIP", 8: "index tip", 10: "middle PIP", 12: "middle tip",
                  14: "ring PIP", 16: "ring tip", 18: "little PIP", 20: "little tip"}


def read_csv(path, names):
    """{frame: row of the named columns} of a CSV (rows with a value in each)."""
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            if all(row.get(n) not in (None, "") for n in names):
                out[int(row["frame"])] = np.array([float(row[n]) for n in names])
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--db", default="build/hand-robots.hpdb")
    ap.add_argument("--suite-dir", default="build/accuracy")
    ap.add_argument("--hp-sim", default="build/hp_sim")
    ap.add_argument("--json", default="bench/retarget.json")
    ap.add_argument("--jobs", type=int)
    a = ap.parse_args()
    _, sec = hpdb.read(a.db, verify=False)
    robots = {r.name: r for r in sec["robots"]}
    dirs = [d / m for d in accuracy.validation_dirs(a.suite_dir) for m, *_ in accuracy.SUITE]
    results = {}
    for name, cfg_file in CONFIGS.items():
        if name not in robots:
            print(f"bench_retarget: {a.db} has no {name}; skipped", file=sys.stderr)
            continue
        cfg = retarget.load_config(retarget.ROBOTS / cfg_file)
        rt = retarget.VectorRetargeting(cfg)
        true, blend, human = [], [], []
        for d in dirs:
            est = d / f"robot-{name}.csv"
            subprocess.run([a.hp_sim, "--db", a.db, "--robot", name, "--csv", str(est), str(d)], check=True,
                           capture_output=True)
            t = read_csv(d / "truth.csv", hpdb.JOINTS)
            b = read_csv(est, robots[name].joint_names)
            h = read_csv(est, hpdb.JOINTS)
            for f in sorted(set(t) & set(b)):
                true.append(t[f])
                blend.append(b[f])
                human.append(h[f])
        true, blend, human = (np.array(x) for x in (true, blend, human))
        # q*: the true poses retargeted as the database's entries are (0.01 degree), and the human answers
        q_true = retarget.retarget_poses(cfg, np.round(true * 100).astype(np.int16), a.jobs) / 100.0
        q_human = retarget.retarget_poses(cfg, np.round(human * 100).astype(np.int16), a.jobs) / 100.0

        def vectors(q_urdf_deg):  # robot vectors at joints in the URDF's order, degrees
            q = np.zeros(len(rt.pin_names))
            q[rt.order] = np.radians(q_urdf_deg)
            return rt.robot_vectors(q)

        res, bl, hu = [], [], []
        for p, qt, qb, qh in zip(true, q_true, blend, q_human):
            kp = kpts.keypoints(p)
            rv = vectors(qt)
            res.append(1000 * np.linalg.norm(rv - cfg.scaling * rt.human_vectors(kp), axis=1))
            bl.append(1000 * np.linalg.norm(vectors(qb) - rv, axis=1))
            hu.append(1000 * np.linalg.norm(vectors(qh) - rv, axis=1))
        labels = [f"{cfg.task_links[i]} ({KEYPOINT_NAMES.get(k, k)})" for i, k in enumerate(cfg.human_task)]
        results[name] = {
            "frames": int(len(true)),
            "vectors": labels,
            "retargeting residual mm": dict(zip(labels, np.mean(res, axis=0).round(2).tolist())),
            "blend vs retargeted truth mm": dict(zip(labels, np.mean(bl, axis=0).round(2).tolist())),
            "retargeted human answer vs retargeted truth mm": dict(zip(labels, np.mean(hu, axis=0).round(2).tolist())),
            "blend joints MAE deg": round(float(np.abs(blend - q_true).mean()), 2),
            "retargeted human answer joints MAE deg": round(float(np.abs(q_human - q_true).mean()), 2),
            "section bytes": hpdb.robot_bytes(len(sec["joints"]), len(robots[name].joint_names)),
        }
        r = results[name]
        print(f"\n{name}: {r['frames']} frames; joints MAE, blend {r['blend joints MAE deg']:.2f} deg, "
              f"human answer retargeted {r['retargeted human answer joints MAE deg']:.2f} deg")
        print("| vector | retargeting residual | board's blend vs truth | human answer retargeted vs truth |")
        print("|---|---:|---:|---:|")
        for lab in labels:
            print(f"| {lab} | {r['retargeting residual mm'][lab]:.1f} | {r['blend vs retargeted truth mm'][lab]:.1f} | "
                  f"{r['retargeted human answer vs retargeted truth mm'][lab]:.1f} |")
    Path(ROOT / a.json).write_text(json.dumps(results, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
