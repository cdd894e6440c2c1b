"""hp_wrist's channel commands against the truth.

The held-out suite (db_tools.accuracy) goes through build/hp_wrist with a
configuration, as frames from files on hp_wrist's virtual clock (30 fps);
each channel's command is scored against the same channel computed from
the true pose (the configuration's joint weights, gain, offset and
clamps), and the frame-by-frame answer hp_wrist filters (its JSON "pose")
is scored through the same map beside it. So what the filters and speed
limits do to the robot's error, and to how much it moves, is measured and
not guessed.
"""
import json
import subprocess
from pathlib import Path

import numpy as np

from . import accuracy, evaluate, paths

def effective_config(config, hp_wrist=None, db=None):
    """hp_wrist's effective configuration (hp_wrist --print-config: the
    file's values and every default), as a dict; db resolves a [robot]'s
    joints."""
    exe = str(hp_wrist or paths.program("hp_wrist"))
    cmd = [exe, "--config", str(config), "--print-config"] + (["--db", str(db)] if db else [])
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode:
        raise ValueError((p.stderr.strip().splitlines() or [f"{exe} --print-config failed"])[-1])
    return json.loads(p.stdout)


def channels(config, hp_wrist=None):
    """The [channel NAME] sections of an hp_wrist configuration of the
    spec's joints: a list of (name, [(joint index, weight)], gain, offset,
    min, max) in file order, as hp_wrist reads them."""
    out = [(c["name"], [(t["index"], t["weight"]) for t in c["joints"]], c["gain"], c["offset"], c["min"], c["max"])
           for c in effective_config(config, hp_wrist)["channels"]]
    if not out:
        raise ValueError(f"{config}: no [channel] section")
    return out


def channel_values(chans, poses):
    """Each channel's value for each pose (frames, 20) -> (frames, channels)."""
    poses = np.asarray(poses, np.float64)
    cols = []
    for _, terms, gain, offset, lo, hi in chans:
        raw = sum(w * poses[:, j] for j, w in terms)
        cols.append(np.clip(gain * raw + offset, lo, hi))
    return np.stack(cols, axis=1)


def run_wrist(config, db, seq_dir, hp_wrist=None, chans=None):
    """hp_wrist over one sequence directory: (pose, commands) per frame,
    the pose NaN where there was none (chans: channels(config), if the
    caller has it)."""
    hp_wrist = str(hp_wrist or paths.program("hp_wrist"))
    p = subprocess.run([hp_wrist, "--config", str(config), "--db", str(db), "--source", f"file:{seq_dir}",
                        "--no-gpio", "--json", "-"], capture_output=True, text=True)
    if p.returncode:
        raise RuntimeError(f"{hp_wrist} on {seq_dir} failed: {(p.stderr.strip().splitlines() or ['no message'])[-1]}")
    rows = [json.loads(line) for line in p.stdout.splitlines()]
    names = [n for n, *_ in (chans or channels(config, hp_wrist))]
    cmd = np.array([[r["channels"][n] for n in names] for r in rows])
    pose = np.array([r.get("pose", [np.nan] * 20) for r in rows])
    return pose, cmd


def score(config, db, suite_dirs, hp_wrist=None, skip=15):
    """Per motion, pooled over the suites: the mean absolute error of the
    pose through the channel map and of the commands (degrees, over every
    channel and frame from frame `skip` on, after the start ramp), how far
    each moves over the sequence against the truth (the sum of |step|),
    and the share of steps that differ from the truth's step by more than
    3 deg (jumps and lag). Returns the markdown table and the pooled
    figures {"pose_mae", "cmd_mae", "pose_moves", "cmd_moves",
    "pose_off", "cmd_off"}."""
    chans = channels(config, hp_wrist)
    lines = ["| motion | pose MAE | commands MAE | pose moves, x truth | commands move, x truth | "
             "steps off by > 3 deg: pose | commands |", "|---|---:|---:|---:|---:|---:|---:|"]
    keys = ("err_pose", "err_cmd", "n", "move_pose", "move_cmd", "move_truth", "off_pose", "off_cmd", "steps")
    total = dict.fromkeys(keys, 0.0)
    for motion, *_ in accuracy.SUITE:
        acc = dict.fromkeys(keys, 0.0)
        for sd in suite_dirs:
            d = Path(sd) / motion
            _, _, truth = evaluate.read_csv(d / "truth.csv")
            pose, cmd = run_wrist(config, db, d, hp_wrist, chans)
            t = channel_values(chans, truth)[skip:]
            x = channel_values(chans, np.nan_to_num(pose))[skip:]
            c = cmd[skip:]
            dt, dx, dc = (np.diff(v, axis=0) for v in (t, x, c))
            for k, v in (("err_pose", np.abs(x - t).sum()), ("err_cmd", np.abs(c - t).sum()), ("n", t.size),
                         ("move_pose", np.abs(dx).sum()), ("move_cmd", np.abs(dc).sum()),
                         ("move_truth", np.abs(dt).sum()), ("off_pose", (np.abs(dx - dt) > 3).sum()),
                         ("off_cmd", (np.abs(dc - dt) > 3).sum()), ("steps", dt.size)):
                acc[k] += float(v)
                total[k] += float(v)
        lines.append(_row(motion, acc))
    lines.append(_row("**all**", total))
    figs = {"pose_mae": total["err_pose"] / total["n"], "cmd_mae": total["err_cmd"] / total["n"],
            "pose_moves": total["move_pose"] / total["move_truth"],
            "cmd_moves": total["move_cmd"] / total["move_truth"],
            "pose_off": total["off_pose"] / total["steps"], "cmd_off": total["off_cmd"] / total["steps"]}
    return "\n".join(lines), figs


def _row(label, a):
    return (f"| {label} | {a['err_pose'] / a['n']:.2f} | {a['err_cmd'] / a['n']:.2f} | "
            f"{a['move_pose'] / max(a['move_truth'], 1e-9):.2f} | {a['move_cmd'] / max(a['move_truth'], 1e-9):.2f} | "
            f"{100 * a['off_pose'] / a['steps']:.1f} % | {100 * a['off_cmd'] / a['steps']:.1f} % |")
