"""Retargeting every database entry to a robot hand's joints, once, at
build time (docs/retargeting.md), so the board blends robot joints as it
blends human angles and pays nothing per frame for the optimisation.

The method is dex-retargeting's vector retargeting (dexsuite/dex-retargeting,
MIT), written here on the two libraries it itself uses for it, Pinocchio
(`pin`: the URDF's kinematics and Jacobians) and NLopt (SLSQP), without its
torch dependency (a 6 GB install for a gradient two lines of numpy give):
for human keypoint vectors v_i = kp[task_i] - kp[origin_i] (db_tools.keypoints)
and the robot's link vectors r_i(q) = p_task_i(q) - p_origin_i(q) in the
robot's root frame, minimise

    mean_i huber(|r_i(q) - s v_i|, delta)          (s: the config's scaling)

within the joint limits, from rest (the middle of every joint's range), with
dex-retargeting's small pull towards the start in the gradient
(2 norm_delta (q - q0)), no temporal filter: one retargeting per entry, as
its SeqRetargeting's first frame.

Configuration: dex-retargeting's own YAML (the `retargeting:` mapping:
type vector, urdf_path, target_origin_link_names, target_task_link_names,
target_link_human_indices, scaling_factor; low_pass_alpha is read and not
used), plus an optional `name`. urdf_path is looked up beside the config,
then in db_tools/robots/. Pinocchio, NLopt and PyYAML are the `retarget`
extra (pip install .[retarget]); nothing else in db_tools imports them.
"""
import os
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Optional
from multiprocessing import Pool
from pathlib import Path

import numpy as np

from . import hand_model as hm
from . import hpdb
from . import keypoints as kpts

ROBOTS = Path(__file__).resolve().parent / "robots"
HUBER_DELTA = 0.02  # m, dex-retargeting's VectorOptimizer defaults
NORM_DELTA = 4e-3
LIMIT_EPS = 1e-3    # rad, the bounds' slack dex-retargeting gives the optimiser
FTOL_ABS = 1e-6


class RetargetError(ValueError):
    pass


def require():
    """pin, nlopt and yaml, or a RetargetError that says how to get them."""
    try:
        import nlopt  # noqa: F401
        import pinocchio  # noqa: F401
        import yaml  # noqa: F401
    except ImportError as e:
        raise RetargetError(f"retargeting needs Pinocchio, NLopt and PyYAML ({e.name} is missing): "
                            "pip install 'libhandpose-db-tools[retarget]' (or pip install pin nlopt pyyaml)")


@dataclass
class Config:
    name: str
    urdf: Path
    origin_links: list
    task_links: list
    human_origin: list
    human_task: list
    scaling: float
    path: Optional[Path] = None
    left: bool = False               # a left robot hand: the human keypoints are a left hand's (the mirror image)
    pinch_below_mm: float = 0.0      # pinch term (DexPilot's idea): thumb-finger pairs closer than this; 0 off
    pinch_weight: float = 0.0


def load_config(path):
    """A dex-retargeting vector-retargeting YAML file -> Config."""
    require()
    import yaml
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as e:
        raise RetargetError(f"{path}: {e}")
    r = (doc or {}).get("retargeting") if isinstance(doc, dict) else None
    if not isinstance(r, dict):
        raise RetargetError(f"{path}: no 'retargeting:' mapping (dex-retargeting's config format)")
    if r.get("type", "").lower() != "vector":
        raise RetargetError(f"{path}: type {r.get('type')!r}: only vector retargeting is built (fingertip "
                            "vectors from the wrist); position and DexPilot need a temporal state")
    try:
        origin, task = list(r["target_origin_link_names"]), list(r["target_task_link_names"])
        hi = np.asarray(r["target_link_human_indices"], int)
        urdf_name = r["urdf_path"]
    except (KeyError, TypeError, ValueError) as e:
        raise RetargetError(f"{path}: missing or bad key {e}")
    if hi.shape != (2, len(task)) or len(origin) != len(task) or not len(task) or hi.min() < 0 or hi.max() > 20:
        raise RetargetError(f"{path}: target_link_human_indices must be 2 x {len(task)} keypoint indices 0..20")
    urdf = next((p for p in (path.parent / urdf_name, ROBOTS / urdf_name) if p.is_file()), None)
    if urdf is None:
        raise RetargetError(f"{path}: urdf_path {urdf_name} is neither beside the config nor in {ROBOTS}")
    name = str(doc.get("name") or Path(urdf_name).stem)
    hand = doc.get("hand", "right")
    if hand not in ("right", "left"):
        raise RetargetError(f"{path}: hand: {hand!r}: right or left")
    pinch = doc.get("pinch") or {}
    try:
        below, weight = float(pinch.get("below_mm", 0)), float(pinch.get("weight", 0))
    except (AttributeError, TypeError, ValueError):
        raise RetargetError(f"{path}: pinch: wants below_mm and weight, numbers")
    if below < 0 or weight < 0 or (below > 0) != (weight > 0):
        raise RetargetError(f"{path}: pinch: below_mm and weight both positive (or both 0: off)")
    return Config(name, urdf, origin, task, hi[0].tolist(), hi[1].tolist(), float(r.get("scaling_factor", 1.0)),
                  path, hand == "left", below, weight)


def urdf_joint_order(urdf):
    """The URDF's movable joints in the file's order, with their type."""
    root = ET.parse(urdf).getroot()
    return [(j.get("name"), j.get("type")) for j in root.iter("joint") if j.get("type") != "fixed"]


def finger_of(keypoint):
    """The part of the hand (0 thumb .. 4 little) of keypoint 1..20; None for the wrist."""
    return None if keypoint == 0 else (keypoint - 1) // 4


class VectorRetargeting:
    """One robot's retargeting: Pinocchio's model of the URDF, the links
    whose vectors are matched, the joints in Pinocchio's order (pin) and in
    the URDF's (order)."""

    def __init__(self, cfg):
        require()
        import pinocchio as pin
        self.pin, self.cfg = pin, cfg
        joints = urdf_joint_order(cfg.urdf)
        bad = [n for n, t in joints if t != "revolute"]
        if bad:
            raise RetargetError(f"{cfg.urdf}: joints {bad} are not revolute (the database stores angles)")
        self.model = pin.buildModelFromXML(Path(cfg.urdf).read_text())
        self.data = self.model.createData()
        self.pin_names = [self.model.names[i] for i in range(1, self.model.njoints)]
        if self.model.nq != len(self.pin_names) or sorted(self.pin_names) != sorted(n for n, _ in joints):
            raise RetargetError(f"{cfg.urdf}: Pinocchio's joints differ from the URDF's movable joints")
        self.names = [n for n, _ in joints]  # the URDF's order: what the database stores
        self.order = np.array([self.pin_names.index(n) for n in self.names])
        links = sorted(set(cfg.origin_links) | set(cfg.task_links))
        for ln in links:
            if not self.model.existFrame(ln):
                raise RetargetError(f"{cfg.urdf}: no link {ln!r}")
        self.links = links
        self.frames = [self.model.getFrameId(ln) for ln in links]
        self.origin_idx = np.array([links.index(n) for n in cfg.origin_links])
        self.task_idx = np.array([links.index(n) for n in cfg.task_links])
        # thumb-finger pairs the pinch term may join: the task links of the thumb tip and of each fingertip
        tips = {kp: ln for ln, kp in zip(cfg.task_links, cfg.human_task)}
        self.pinch_pairs = [(links.index(tips[4]), links.index(tips[t]), t) for t in (8, 12, 16, 20)
                            if 4 in tips and t in tips]
        self.lower = np.array(self.model.lowerPositionLimit, float)
        self.upper = np.array(self.model.upperPositionLimit, float)
        self.rest = ((self.lower + self.upper) / 2).astype(np.float32)

    def parts(self):
        """Per joint (URDF order) the part of the hand whose blend it takes:
        the one finger of every task link it moves, else the whole hand."""
        out = []
        for name in self.names:
            jid = self.model.getJointId(name)
            fingers = set()
            for ln, kp in zip(self.cfg.task_links, self.cfg.human_task):
                j = self.model.frames[self.model.getFrameId(ln)].parentJoint
                while j > 0 and j != jid:
                    j = self.model.parents[j]
                if j == jid:
                    fingers.add(finger_of(kp))
            out.append(fingers.pop() if len(fingers) == 1 and None not in fingers else hpdb.WHOLE_HAND)
        return out

    def link_positions(self, q):
        pin = self.pin
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return np.array([self.data.oMf[f].translation for f in self.frames])

    def human_vectors(self, kp):
        kp = np.asarray(kp)
        return kp[self.cfg.human_task] - kp[self.cfg.human_origin]

    def robot_vectors(self, q):
        p = self.link_positions(q)
        return p[self.task_idx] - p[self.origin_idx]

    def pinch_targets(self, kp):
        """The pinch term's pairs for keypoints kp: (thumb link, finger link, target vector) of every
        thumb-finger pair closer than pinch_below_mm in the human hand; the target is the human pair's
        vector as it is (not scaled: a pinch stays a pinch on a larger robot hand)."""
        if not self.cfg.pinch_below_mm:
            return []
        kp = np.asarray(kp)
        out = []
        for a, b, t in self.pinch_pairs:
            v = kp[t] - kp[4]
            if np.linalg.norm(v) * 1000 < self.cfg.pinch_below_mm:
                out.append((a, b, v))
        return out

    def _objective(self, target, q0, pinch=()):
        pin, n = self.pin, len(self.task_idx)
        # the vectors: the config's (weight 1 each), then the pinch pairs (pinch_weight each)
        origin = np.concatenate([self.origin_idx, [a for a, _, _ in pinch]]).astype(int)
        task = np.concatenate([self.task_idx, [b for _, b, _ in pinch]]).astype(int)
        goal = np.concatenate([target, np.array([v for _, _, v in pinch]).reshape(-1, 3)])
        weight = np.concatenate([np.ones(n), np.full(len(pinch), self.cfg.pinch_weight)])

        def f(x, grad):
            pos = self.link_positions(x)
            diff = pos[task] - pos[origin] - goal
            dist = np.linalg.norm(diff, axis=1)
            quad = dist < HUBER_DELTA
            loss = (weight * np.where(quad, 0.5 * dist ** 2 / HUBER_DELTA, dist - 0.5 * HUBER_DELTA)).sum() / n
            if grad.size:
                # d loss / d dist, then along each vector: the gradient of the (weighted) mean Huber loss
                g_d = weight * np.where(quad, dist / HUBER_DELTA, 1.0) / n
                unit = diff / np.maximum(dist, 1e-12)[:, None]
                g_pos = np.zeros_like(pos)
                np.add.at(g_pos, task, g_d[:, None] * unit)
                np.add.at(g_pos, origin, -g_d[:, None] * unit)
                g = np.zeros(len(x))
                for i, fr in enumerate(self.frames):
                    if g_pos[i].any():
                        jac = pin.computeFrameJacobian(self.model, self.data, x, fr, pin.LOCAL_WORLD_ALIGNED)[:3]
                        g += g_pos[i] @ jac
                grad[:] = g + 2 * NORM_DELTA * (x - q0)  # dex-retargeting's pull to the start, gradient only
            return float(loss)
        return f

    def solve(self, kp):
        """Joint angles (radians, Pinocchio's order) for keypoints kp (21, 3,
        metres, MANO wrist frame), from rest."""
        import nlopt
        target = (self.human_vectors(kp) * self.cfg.scaling).astype(np.float32).astype(float)
        q0 = self.rest.astype(float)
        opt = nlopt.opt(nlopt.LD_SLSQP, self.model.nq)
        opt.set_lower_bounds((self.lower - LIMIT_EPS).tolist())
        opt.set_upper_bounds((self.upper + LIMIT_EPS).tolist())
        opt.set_ftol_abs(FTOL_ABS)
        opt.set_min_objective(self._objective(target, q0, self.pinch_targets(kp)))
        try:
            q = np.array(opt.optimize(q0.tolist()))
        except RuntimeError:  # NLopt's roundoff stop: the start is kept, as dex-retargeting does
            q = q0
        return q.astype(np.float32).astype(float)

    def joints_urdf_order(self, q):
        return np.asarray(q)[self.order]

    def limits_cdeg(self):
        lo = np.floor(np.degrees(self.lower[self.order]) * 100).astype(int)
        hi = np.ceil(np.degrees(self.upper[self.order]) * 100).astype(int)
        return lo.tolist(), hi.tolist()

    def to_cdeg(self, q):
        lo, hi = self.limits_cdeg()
        q = np.clip(np.asarray(q)[self.order], self.lower[self.order], self.upper[self.order])
        return np.clip(np.round(np.degrees(q) * 100), lo, hi).astype(np.int16)

    def fingertip_error_mm(self, q, kp):
        """|r_i(q) - s v_i| per vector, mm: what the retargeting minimises."""
        return 1000 * np.linalg.norm(self.robot_vectors(q) - self.cfg.scaling * self.human_vectors(kp), axis=1)


_WORKER: dict = {}


def _init(cfg):
    _WORKER["rt"] = VectorRetargeting(cfg)


def _retarget_chunk(poses_cdeg):
    rt = _WORKER["rt"]
    shape = hm.HandShape(left=rt.cfg.left)  # a left robot follows the left hand of the same angles
    out = []
    for p in poses_cdeg:
        q = rt.solve(kpts.keypoints(np.asarray(p, float) / 100.0, shape))
        out.append(rt.to_cdeg(q))
    return np.array(out, np.int16).reshape(-1, len(rt.names))


def retarget_poses(cfg, poses_cdeg, jobs=None, chunk=64):
    """(N, J) int16 robot joints, 0.01 degree, URDF order, for (N, 20)
    human poses in 0.01 degree; in order, over `jobs` processes."""
    poses_cdeg = np.asarray(poses_cdeg)
    chunks = [poses_cdeg[i:i + chunk] for i in range(0, len(poses_cdeg), chunk)]
    jobs = jobs or os.cpu_count() or 1
    if jobs == 1 or len(chunks) <= 1:
        _init(cfg)
        parts = [_retarget_chunk(c) for c in chunks]
    else:
        with Pool(jobs, initializer=_init, initargs=(cfg,)) as pool:
            parts = list(pool.imap(_retarget_chunk, chunks))
    return np.concatenate(parts) if parts else np.zeros((0, len(urdf_joint_order(cfg.urdf))), np.int16)


def robot_section(cfg, poses_cdeg, jobs=None):
    """The database's Robot for cfg over these entries' poses."""
    rt = VectorRetargeting(cfg)
    lo, hi = rt.limits_cdeg()
    values = retarget_poses(cfg, poses_cdeg, jobs)
    desc = (f"vector retargeting of {Path(cfg.urdf).name}: {len(cfg.task_links)} vectors, scaling "
            f"{cfg.scaling:g}, huber {HUBER_DELTA:g} m, from rest, no filter (db_tools retarget)")
    return hpdb.Robot(cfg.name, rt.names, lo, hi, rt.parts(), values, desc)


def add_robots(db_path, config_paths, out=None, jobs=None, quiet=False):
    """Retarget every entry of db_path to each config's robot and write the
    database with their sections (a robot of the same name replaced, the
    others kept), to out or in place. Returns [(name, seconds, bytes added)]."""
    cfgs = [load_config(p) for p in config_paths]
    h, sec = hpdb.read(db_path, verify=True)
    robots = {r.name: hpdb.Robot(r.name, r.joint_names, r.lower_cdeg, r.upper_cdeg, r.parts,
                                 np.array(r.values), r.description) for r in sec["robots"]}
    poses = np.array(sec["joints"])
    report = []
    for cfg in cfgs:
        t0 = time.time()
        robots[cfg.name] = robot_section(cfg, poses, jobs)
        dt = time.time() - t0
        report.append((cfg.name, dt, hpdb.robot_bytes(h.entry_count, len(robots[cfg.name].joint_names))))
        if not quiet:
            print(f"{cfg.name}: {len(robots[cfg.name].joint_names)} joints x {h.entry_count} entries in {dt:.1f} s "
                  f"({1000 * dt / max(h.entry_count, 1):.2f} ms an entry), +{report[-1][2] / 1e6:.2f} MB",
                  file=sys.stderr)
    del sec
    hpdb.set_robots(db_path, list(robots.values()), out)
    return report

