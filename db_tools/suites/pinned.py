"""db_tools accuracy pinned: Index PIP error on the frames whose view pins
index PIP down, and on the rest (renders)."""

import numpy as np

from .. import hand_model as hm
from ..accuracy import SUITE, REPORTED, render_suite, run, suite_sequence
from ..options import pose_settings, suite_dir, suite_options
from .bound_per_frame import same_view_values


def _view_span(task):
    seed, shape_seed, k, i, frames = task
    shape, cam, _, seq = suite_sequence(k, frames, seed, shape_seed)
    v = same_view_values(seq[i], "index_pip_flex", shape, cam)
    return float(v.max() - v.min()) if len(v) else 0.0  # none on the grid: pinned finer than it


def pinned(db, suite_dir, hp_sim=None, pose=None, tol=4.0, jobs=2,
           seed=REPORTED["seed"], shape_seed=REPORTED["shape_seed"], frames=90, scheduler=None):
    """The product's index PIP error split by what the camera shows of it:
    frames whose full-resolution view pins index PIP down (every value
    that renders the same silhouette, same_view_values, within tol deg)
    and the rest, per motion of the suite (rendered with these seeds).
    Returns the markdown table and the pooled {"pinned": (frames, bias,
    SD), "rest": (...)}."""
    import multiprocessing as mp
    render_suite(suite_dir, frames, seed, shape_seed, scheduler=scheduler)
    res = run(db, suite_dir, hp_sim, pose, scheduler=scheduler)
    tasks = [(seed, shape_seed, k, i, frames) for k in range(len(SUITE)) for i in range(frames)]
    with mp.get_context("fork").Pool(jobs) as pool:
        span = np.array(pool.map(_view_span, tasks, chunksize=6)).reshape(len(SUITE), frames)
    ip = hm.JOINTS.index("index_pip_flex")
    lines = [f"| motion | frames whose view pins index PIP to {tol:g} deg | index PIP bias +- SD there | "
             "frames it does not | index PIP bias +- SD there |", "|---|---:|---:|---:|---:|"]
    every = {"pinned": [], "rest": []}

    def cell(e):
        return f"{e.mean():+.2f} +- {e.std():.2f}" if len(e) else "-"
    for k, (motion, *_) in enumerate(SUITE):
        tf, truth, ef, est, okm = res[motion]["_series"]
        row = {f: r for f, r in zip(tf, truth)}
        err = np.full(frames, np.nan)
        for f, r, ok in zip(ef, est, okm):
            if ok and f in row and 0 <= f < frames:
                err[f] = r[ip] - row[f][ip]
        have = ~np.isnan(err)
        pin = have & (span[k] <= tol)
        rest = have & ~pin
        every["pinned"].append(err[pin])
        every["rest"].append(err[rest])
        lines.append(f"| {motion} | {pin.sum()} | {cell(err[pin])} | {rest.sum()} | {cell(err[rest])} |")
    p, r = (np.concatenate(every[n]) for n in ("pinned", "rest"))
    lines.append(f"| **all** | {len(p)} | **{cell(p)}** | {len(r)} | {cell(r)} |")
    return "\n".join(lines), {n: (len(e), float(e.mean()), float(e.std())) if len(e) else (0, 0.0, 0.0)
                              for n, e in (("pinned", p), ("rest", r))}


def add(what):
    s = what.add_parser("pinned", help="index PIP error on the frames whose view pins index PIP down, and on the "
                                       "rest (renders; reported suite)")
    suite_options(s)
    s.add_argument("--jobs", type=int, default=2, help="worker processes")
    s.set_defaults(fn=cmd, validation=False)


def cmd(a):
    print(pinned(a.db, suite_dir(a), a.hp_sim, pose_settings(a), jobs=a.jobs, scheduler=a.scheduler)[0])
