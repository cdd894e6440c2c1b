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
import configparser
import json
import subprocess
from pathlib import Path

import numpy as np

from . import accuracy, evaluate, hand_model as hm

# what config.c gives a channel key that is not set
CHANNEL_DEFAULTS = {"gain": 1.0, "offset": 0.0, "min": 0.0, "max": 90.0}


def channels(config):
    """The [channel NAME] sections of an hp_wrist configuration: a list of
    (name, [(joint index, weight)], gain, offset, min, max) in file order."""
    cp = configparser.ConfigParser(inline_comment_prefixes=(";", "#"), interpolation=None, strict=False)
    cp.optionxform = str
    cp.read_string(Path(config).read_text())
    out = []
    for sec in cp.sections():
        if not sec.startswith("channel "):
            continue
        c = cp[sec]
        terms = []
        for tok in c["joints"].replace("+", ",").split(","):
            name, _, w = tok.strip().partition("*")
            if name.strip() not in hm.JOINTS:
                raise ValueError(f"{config}: [{sec}]: '{name.strip()}' is not one of the spec's joints")
            terms.append((hm.JOINTS.index(name.strip()), float(w) if w else 1.0))
        v = {k: float(c.get(k, d)) for k, d in CHANNEL_DEFAULTS.items()}
        out.append((sec[len("channel "):].strip(), terms, v["gain"], v["offset"], v["min"], v["max"]))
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


def run_wrist(config, db, seq_dir, hp_wrist="build/hp_wrist", chans=None):
    """hp_wrist over one sequence directory: (pose, commands) per frame,
    the pose NaN where there was none (chans: channels(config), if the
    caller has it)."""
    p = subprocess.run([hp_wrist, "--config", str(config), "--db", str(db), "--source", f"file:{seq_dir}",
                        "--no-gpio", "--json", "-"], capture_output=True, text=True)
    if p.returncode:
        raise RuntimeError(f"{hp_wrist} on {seq_dir} failed: {(p.stderr.strip().splitlines() or ['no message'])[-1]}")
    rows = [json.loads(line) for line in p.stdout.splitlines()]
    names = [n for n, *_ in (chans or channels(config))]
    cmd = np.array([[r["channels"][n] for n in names] for r in rows])
    pose = np.array([r.get("pose", [np.nan] * 20) for r in rows])
    return pose, cmd


def score(config, db, suite_dirs, hp_wrist="build/hp_wrist", skip=15):
    """Per motion, pooled over the suites: the mean absolute error of the
    pose through the channel map and of the commands (degrees, over every
    channel and frame from frame `skip` on, after the start ramp), how far
    each moves over the sequence against the truth (the sum of |step|),
    and the share of steps that differ from the truth's step by more than
    3 deg (jumps and lag). Returns the markdown table and the pooled
    figures {"pose_mae", "cmd_mae", "pose_moves", "cmd_moves",
    "pose_off", "cmd_off"}."""
    chans = channels(config)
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
            "pose_moves": total["move_pose"] / total["move_truth"], "cmd_moves": total["move_cmd"] / total["move_truth"],
            "pose_off": total["off_pose"] / total["steps"], "cmd_off": total["off_cmd"] / total["steps"]}
    return "\n".join(lines), figs


def _row(label, a):
    return (f"| {label} | {a['err_pose'] / a['n']:.2f} | {a['err_cmd'] / a['n']:.2f} | "
            f"{a['move_pose'] / max(a['move_truth'], 1e-9):.2f} | {a['move_cmd'] / max(a['move_truth'], 1e-9):.2f} | "
            f"{100 * a['off_pose'] / a['steps']:.1f} % | {100 * a['off_cmd'] / a['steps']:.1f} % |")
