"""Poses for the database and for test sequences (degrees, spec joint order).

Database poses: a quarter from the paper's design (the four fingers flex
and spread together on a grid while the thumb moves on its own grid), half
from a generic synergy prior (a shared grasp level, per-finger deviations,
coupled joints), a quarter natural poses of every kind (grasp and pinch
synergies, single-finger motions, thumb opposition, free poses); each
finger's DIP about 2/3 of its PIP. Poses whose fingers intersect are
rejected.
"""
import numpy as np

from . import hand_model as hm

F = {name: 4 + 4 * i for i, name in enumerate(hm.FINGERS)}  # first joint index of each finger
SPREAD = {"index": 1.0, "middle": 0.15, "ring": -0.6, "little": -1.0}  # share of the spread per finger


def finger(pose, name, mcp, pip, abd=0.0, dip=None):
    j = F[name]
    pose[j], pose[j + 1], pose[j + 2] = mcp, abd, pip
    pose[j + 3] = (2.0 / 3.0) * pip if dip is None else dip


def grid_poses(n_flex=8, n_spread=4, thumb_grid=(4, 3, 3)):
    """The paper's grid: fingers flex (MCP and PIP together) x spread, thumb
    CMC flexion x CMC abduction x MCP/IP flexion."""
    out = []
    for fl in np.linspace(0, 1, n_flex):
        for sp in np.linspace(-10, 18, n_spread):
            for tf in np.linspace(-10, 60, thumb_grid[0]):
                for ta in np.linspace(0, 60, thumb_grid[1]):
                    for tb in np.linspace(0, 1, thumb_grid[2]):
                        p = np.zeros(20)
                        for name in hm.FINGERS:
                            finger(p, name, 85 * fl, 100 * fl, SPREAD[name] * sp * (1 - 0.6 * fl))
                        p[0], p[1], p[2], p[3] = tf, ta, 55 * tb, 70 * tb
                        out.append(p)
    return out


def natural_pose(rng, kind=None):
    """One natural pose: 'grasp', 'pinch', 'single', 'thumb', 'free'."""
    kind = kind or rng.choice(["grasp", "pinch", "single", "thumb", "free"])
    p = np.zeros(20)
    sp = rng.uniform(-10, 18)
    if kind == "grasp":
        g = rng.uniform(0, 1)
        for name in hm.FINGERS:
            finger(p, name, 85 * g + rng.normal(0, 4), 100 * g + rng.normal(0, 5), SPREAD[name] * sp * (1 - g))
        p[0:4] = [20 + 35 * g, 20 + 30 * g, 40 * g, 50 * g]
    elif kind == "pinch":
        g = rng.uniform(0, 1)
        finger(p, "index", 45 * g, 60 * g)
        for name in ("middle", "ring", "little"):
            finger(p, name, rng.uniform(0, 60), rng.uniform(0, 80), SPREAD[name] * sp * 0.5)
        p[0:4] = [30 + 25 * g, 30 + 20 * g, 25 * g, 30 * g]
    elif kind == "single":
        for name in hm.FINGERS:
            finger(p, name, 0, 0, SPREAD[name] * sp)
        name = rng.choice(hm.FINGERS)
        finger(p, name, rng.uniform(-10, 90), rng.uniform(0, 110), SPREAD[name] * sp)
        p[0:4] = [rng.uniform(-10, 20), rng.uniform(0, 20), 0, 0]
    elif kind == "thumb":
        for name in hm.FINGERS:
            finger(p, name, 0, 0, SPREAD[name] * sp)
        p[0:4] = [rng.uniform(*FREE_THUMB[k]) for k in range(4)]
    else:
        for name in hm.FINGERS:
            finger(p, name, rng.uniform(*FREE_MCP), rng.uniform(*FREE_PIP), SPREAD[name] * sp + rng.normal(0, 3),
                   dip=None)
        p[0:4] = [rng.uniform(*FREE_THUMB[k]) for k in range(4)]
    return hm.clamp_pose(p)


# the ranges a free pose draws uniformly, each joint on its own (DIP = 2/3
# PIP); a thumb pose draws its thumb from the same box
FREE_MCP, FREE_PIP = (-10, 90), (0, 110)
FREE_THUMB = ((-10, 60), (0, 60), (0, 60), (0, 80))


def synergy_pose(rng):
    """A pose from a generic synergy prior, the way hands move: a grasp
    level shared by the fingers with per-finger deviations, MCP and PIP
    coupled to it (DIP = 2/3 PIP), spread that closes as the hand closes,
    and a thumb that opposes with the grasp."""
    g = rng.uniform(0, 1)
    sp = rng.uniform(-10, 18) * (1 - 0.6 * g)
    p = np.zeros(20)
    for name in hm.FINGERS:
        lv = float(np.clip(g + rng.normal(0, 0.15), 0, 1))
        finger(p, name, -5 + 90 * lv + rng.normal(0, 5), 105 * lv + rng.normal(0, 8),
               SPREAD[name] * sp + rng.normal(0, 2))
    p[0:4] = [10 + 45 * g + rng.normal(0, 10), 15 + 35 * g + rng.normal(0, 10),
              50 * g + rng.normal(0, 8), 60 * g + rng.normal(0, 10)]
    return hm.clamp_pose(p)


def candidates(n, rng, grid_share=0.25, synergy_share=0.5):
    """n candidate poses, in a fixed order for a seed: grid_share from the
    paper's grid (cycled), synergy_share from the synergy prior, the rest
    natural poses of every kind. Intersecting ones are still among them."""
    grid = grid_poses()
    n_grid, n_syn = int(n * grid_share), int(n * synergy_share)
    out = [grid[k % len(grid)] for k in range(n_grid)]
    out += [synergy_pose(rng) for _ in range(n_syn)]
    out += [natural_pose(rng) for _ in range(n - n_grid - n_syn)]
    return out


def sample(n, rng, shape=None, grid_share=0.25, synergy_share=0.5):
    """n poses as candidates() draws them, without those whose fingers
    intersect (more candidates are drawn to replace them)."""
    out = []
    while len(out) < n:
        out += [p for p in candidates(n - len(out), rng, grid_share, synergy_share)
                if not hm.fingers_intersect(p, shape)]
    return out[:n]


# bumped whenever motion() changes, so rendered suites are rendered again
MOTION_VERSION = 2  # 2: "single" no longer jumps from one finger to the next in mid-flexion


def motion(kind, n_frames, rng):
    """A test motion of n_frames poses at 30 fps: 'grasp', 'spread',
    'single', 'pinch', 'thumb', 'random' (smooth between random key poses),
    or 'calibration' (the spec's calibration recording)."""
    if kind == "calibration":
        return calibration_recording(n_frames)
    t = np.linspace(0, 1, n_frames)
    wave = 0.5 - 0.5 * np.cos(2 * np.pi * t * max(1, n_frames // 60))
    out = []
    keys = [natural_pose(rng, "free") for _ in range(n_frames // 30 + 2)]
    for i, w in enumerate(wave):
        p = np.zeros(20)
        if kind == "grasp":
            for name in hm.FINGERS:
                finger(p, name, 85 * w, 100 * w, SPREAD[name] * 8 * (1 - w))
            p[0:4] = [20 + 35 * w, 20 + 30 * w, 40 * w, 50 * w]
        elif kind == "spread":
            for name in hm.FINGERS:
                finger(p, name, 5, 5, SPREAD[name] * (-10 + 28 * w))
            p[0:4] = [10 * w, 10, 0, 0]
        elif kind == "single":
            # each finger in turn, its own flex-and-extend cycles (a finger
            # hands over to the next at rest, never in mid-flexion)
            k, f = divmod(i * len(hm.FINGERS) / n_frames, 1.0)
            name = hm.FINGERS[int(k)]
            wf = 0.5 - 0.5 * np.cos(2 * np.pi * f * max(1, n_frames // 240))
            for other in hm.FINGERS:
                finger(p, other, 0, 0, SPREAD[other] * 5)
            finger(p, name, 80 * wf, 95 * wf, SPREAD[name] * 5)
        elif kind == "pinch":
            finger(p, "index", 45 * w, 60 * w)
            for name in ("middle", "ring", "little"):
                finger(p, name, 20 * w, 30 * w, SPREAD[name] * 5)
            p[0:4] = [30 + 25 * w, 30 + 20 * w, 25 * w, 30 * w]
        elif kind == "thumb":
            for name in hm.FINGERS:
                finger(p, name, 0, 0, SPREAD[name] * 5)
            p[0:4] = [-10 + 70 * w, 10 + 40 * w, 50 * w, 60 * w]
        else:  # random smooth
            a, b = keys[i // 30], keys[i // 30 + 1]
            s = random_motion_blend(i)
            p = a + s * (b - a)
        out.append(hm.clamp_pose(p))
    return out


FLAT_HAND = np.zeros(20)
FLAT_HAND[1] = 15.0  # the spec's calibration flat hand: every joint 0 but thumb_cmc_abd 15
FIST_SPREAD = {"index": 18.0, "middle": 4.0, "ring": -11.0, "little": -18.0}  # the spec's full spread, MCP abduction


def calibration_recording(n_frames=90, hold=None):
    """The spec's calibration recording at 30 fps: the flat hand held still
    (hold frames, default 40% of them: at least 1 s of 90), a fist closed
    and opened again, the fingers spread and closed again (the rest split
    between the two). Exactly the spec's poses: MCP 80, PIP 95, DIP 60 and
    thumb CMC flexion 35, MCP 35, IP 40 at the fist; index +18, middle +4,
    ring -11, little -18 MCP abduction at full spread."""
    hold = int(round(0.4 * n_frames)) if hold is None else hold
    rest = n_frames - hold
    n_fist = rest // 2
    out = [FLAT_HAND.copy() for _ in range(hold)]
    for i in range(n_fist):
        w = 0.5 - 0.5 * np.cos(2 * np.pi * (i + 1) / (n_fist + 1))
        p = FLAT_HAND.copy()
        for name in hm.FINGERS:
            finger(p, name, 80 * w, 95 * w, 0.0, 60 * w)
        p[0], p[2], p[3] = 35 * w, 35 * w, 40 * w
        out.append(p)
    for i in range(rest - n_fist):
        w = 0.5 - 0.5 * np.cos(2 * np.pi * (i + 1) / (rest - n_fist + 1))
        p = FLAT_HAND.copy()
        for name in hm.FINGERS:
            finger(p, name, 0, 0, FIST_SPREAD[name] * w)
        out.append(p)
    return [hm.clamp_pose(p) for p in out]


def random_motion_blend(i):
    """How far frame i of the random motion has gone from one key pose to
    the next (a new key every 30 frames, cosine eased)."""
    return 0.5 - 0.5 * np.cos(np.pi * (i % 30) / 30)


def random_motion_density(x, lo, hi, i):
    """The density at x of a joint that free poses draw uniformly from
    lo..hi, at frame i of the random motion, whatever the other joints do:
    (1 - s) a + s b for two independent key values a and b (a trapezoid)."""
    s = random_motion_blend(i)
    u, v = sorted([(1 - s) * (hi - lo), s * (hi - lo)])
    x = np.asarray(x, np.float64) - lo
    if u < 1e-9:  # at a key: the key's own uniform draw
        return np.where((x >= 0) & (x <= v), 1.0 / v, 0.0)
    return np.clip(np.minimum(np.minimum(x, u), u + v - x), 0, None) / (u * v)
