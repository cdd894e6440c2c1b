"""The pinch term's figures (docs/retargeting.md, "Pinches"): does a human
thumb-finger pinch stay a pinch on the robot, and what does it cost the
other vectors?

Poses: natural poses (db_tools.poses) whose thumb and index finger are
drawn until the human thumb-index tip distance is under `under_mm` (the
suites' pinch motion never gets that close: its tips stay 50 mm apart),
from a seed of their own: one set to choose the term's settings on
(validation), another to report. Each pose is retargeted from rest with
the pinch term off and on; per robot: the robot's thumb-index tip distance
(mm) against the human's, the config's own vectors' residuals |r_i - s v_i|
(mm, what vector retargeting minimises), both as means over the poses; and
on poses without a pinch the answers must not change at all."""
import dataclasses

import numpy as np

from . import hand_model as hm
from . import keypoints as kpts
from . import poses as hp_poses
from . import retarget as rt

VALIDATION_SEED, REPORTED_SEED = 505, 606


def pinch_poses(n, seed, under_mm=15.0):
    """n poses, degrees, whose human thumb-index tip distance is under under_mm."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        p = np.asarray(hp_poses.natural_pose(rng, "free"), float)
        p[0:4] = rng.uniform([-10, 0, 0, 0], [60, 60, 60, 80])
        p[4:8] = rng.uniform([-10, -20, 0, 0], [90, 20, 110, 80])
        p = hm.clamp_pose(p)
        k = kpts.keypoints_h(p)
        if np.linalg.norm(k[4] - k[8]) < under_mm:
            out.append(p)
    return out


def tip_distance_mm(r, q, a, b):
    pos = r.link_positions(q)
    return 1000 * np.linalg.norm(pos[b] - pos[a])


def measure(config_path, pose_set, below_mm, weight):
    """Mean robot thumb-index tip distance, human's, and the config's vectors' residual (mm), pinch off and on."""
    cfg = rt.load_config(config_path)
    off = rt.VectorRetargeting(dataclass_with(cfg, 0.0, 0.0))
    on = rt.VectorRetargeting(dataclass_with(cfg, below_mm, weight))
    a, b = next((a, b) for a, b, t in off.pinch_pairs if t == 8)
    pair = np.isin(cfg.human_task, [4, 8])  # the pinching vectors: wrist to thumb tip and to index tip
    shape = hm.HandShape(left=cfg.left)
    rows = []
    for p in pose_set:
        k = kpts.keypoints(p, shape)
        human = 1000 * np.linalg.norm(k[8] - k[4])
        q0, q1 = off.solve(k), on.solve(k)
        e0, e1 = off.fingertip_error_mm(q0, k), off.fingertip_error_mm(q1, k)
        rows.append((human, tip_distance_mm(off, q0, a, b), tip_distance_mm(on, q1, a, b),
                     e0[pair].mean(), e1[pair].mean(), e0[~pair].mean(), e1[~pair].mean()))
    m = np.mean(rows, axis=0)
    return {"human_mm": m[0], "robot_mm_off": m[1], "robot_mm_on": m[2], "pair_residual_off": m[3],
            "pair_residual_on": m[4], "other_residual_off": m[5], "other_residual_on": m[6]}


def dataclass_with(cfg, below_mm, weight):
    return dataclasses.replace(cfg, pinch_below_mm=below_mm, pinch_weight=weight)


def unchanged_without_pinches(config_path, n=8, seed=707):
    """The pinch term on, poses whose pairs are all farther apart than its threshold: the same joints."""
    cfg = rt.load_config(config_path)
    on, off = rt.VectorRetargeting(dataclass_with(cfg, 20.0, 10.0)), rt.VectorRetargeting(dataclass_with(cfg, 0, 0))
    rng = np.random.default_rng(seed)
    same = 0
    tried = 0
    while tried < n:
        p = np.asarray(hp_poses.natural_pose(rng, "free"), float)
        k = kpts.keypoints(p, hm.HandShape(left=cfg.left))
        if on.pinch_targets(k):
            continue
        tried += 1
        same += np.array_equal(on.solve(k), off.solve(k))
    return same, tried


def figures(config_paths, n=40, seed=REPORTED_SEED, out=None):
    """The table, per robot, of the pinch term as each config sets it (its pinch: below_mm, weight)."""
    import sys
    out = out or sys.stdout
    pose_set = pinch_poses(n, seed)
    print(f"{n} poses (seed {seed}), human thumb-index tip distance under 15 mm; mm, means over the poses",
          file=out)
    print("robot | below_mm, weight | human | robot tips off -> on | pinching vectors' residual off -> on | "
          "other vectors' residual off -> on | poses without a pinch unchanged", file=out)
    rows = []
    for path in config_paths:
        cfg = rt.load_config(path)
        if not cfg.pinch_below_mm:
            print(f"{cfg.name} | off |", file=out)
            continue
        m = measure(path, pose_set, cfg.pinch_below_mm, cfg.pinch_weight)
        same, tried = unchanged_without_pinches(path)
        rows.append((cfg.name, m, same, tried))
        print(f"{cfg.name} | {cfg.pinch_below_mm:g}, {cfg.pinch_weight:g} | {m['human_mm']:.1f} | "
              f"{m['robot_mm_off']:.1f} -> {m['robot_mm_on']:.1f} | {m['pair_residual_off']:.2f} -> "
              f"{m['pair_residual_on']:.2f} | {m['other_residual_off']:.2f} -> {m['other_residual_on']:.2f} | "
              f"{same} of {tried}", file=out)
    return rows
