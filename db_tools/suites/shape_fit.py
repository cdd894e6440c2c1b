"""db_tools accuracy shape-fit: The fitted hand's segments (mm) and mount (deg)
against the true ones, on the family suites already calibrated."""
import configparser
from pathlib import Path

import numpy as np

from .. import build, camera, ellipsoid_hand, mesh_hand, poses, render, spec
from .. import hand_model as hm
from ..accuracy import SUITE, REPORTED, FAMILIES, held_out_hand
import json

from ..accuracy import VALIDATION
from ..options import named, suite_dir, suite_options


def joints_at_rest(shape):
    """The flat hand's joint positions in H (mm), any family: {'thumb':
    [CMC, MCP, IP, tip], 'index': [MCP, PIP, DIP, tip], ...}."""
    fam = render.family(shape)
    if fam == "capsule":
        return hm.forward_kinematics(poses.FLAT_HAND, shape)
    if fam in ("mesh", "webxr"):
        return mesh_hand.forward_kinematics(poses.FLAT_HAND, shape)
    mcp, lengths, cmc = ellipsoid_hand.skeleton(shape)
    return mesh_hand.chain_kinematics(poses.FLAT_HAND, mcp, lengths, cmc, shape.scale)[0]


def hand_measures(shape):
    """(15 segment lengths, mm: each finger's three phalanges then the
    thumb's metacarpal and two phalanges, joint to joint; the middle
    finger's length, MCP to tip; knuckle breadth, index MCP to little
    MCP), of the flat hand."""
    j = joints_at_rest(shape)
    seg = [np.linalg.norm(np.subtract(j[c][i + 1], j[c][i])) for c in hm.FINGERS + ["thumb"] for i in range(3)]
    return (np.array(seg), float(np.linalg.norm(j["middle"][3])),
            float(np.linalg.norm(np.subtract(j["index"][0], j["little"][0]))))


def shape_fit(out_dir, name="default", suite_families=FAMILIES, seed=REPORTED["seed"],
              shape_seed=REPORTED["shape_seed"]):
    """The fitted hand against the true one on the family suites families()
    calibrated under out_dir (database `name`, the default database's
    calibration hands): per family, the mean absolute error of the 15
    segments (mm), its largest, and the errors of the middle finger's
    length and the knuckle breadth (fitted - true, mm, mean and largest magnitude); the fitted
    mount's error per axis (deg, fitted - the sequence's true rotation).
    Returns the markdown table and {family: {...}}."""
    hands = build.calibration_hands(spec.DB_SHAPES, "mix")
    rows, figs = [], {}
    for fam in suite_families:
        seg, length, breadth, mount, fams = [], [], [], [], []
        for k, (motion, *_) in enumerate(SUITE):
            seq = Path(out_dir) / fam / motion
            cp = configparser.ConfigParser()
            cp.read(seq / f"cal-{name}-profile.ini")
            if "fit" not in cp or int(cp["fit"].get("hand_entry", -1)) < 0:
                continue  # refused, or no hand matched
            got = hands[int(cp["fit"]["hand_entry"])]
            true = held_out_hand(k, shape_seed, fam)
            (sg, lg, bg), (st, lt, bt) = hand_measures(got), hand_measures(true)
            seg.append(sg - st)
            length.append(lg - lt)
            breadth.append(bg - bt)
            fams.append(render.family(got))
            mount.append(np.subtract(camera.read_mount(seq / f"cal-{name}-profile.ini"),
                                     camera.read_mount(seq / "truth-profile.ini")))
        if not seg:
            continue
        seg, mount = np.abs(np.array(seg)), np.abs(np.array(mount))
        f = {"hands": len(length), "segment_mae_mm": float(seg.mean()), "segment_max_mm": float(seg.max()),
             "length_mean_mm": float(np.mean(length)), "length_max_mm": float(np.max(np.abs(length))),
             "breadth_mean_mm": float(np.mean(breadth)), "breadth_max_mm": float(np.max(np.abs(breadth))),
             "mount_mae_deg": mount.mean(axis=0).tolist(), "mount_max_deg": mount.max(axis=0).tolist(),
             "matched_families": fams}
        figs[fam] = f
        rows.append(f"| {fam} | {f['hands']} | {f['segment_mae_mm']:.1f} ({f['segment_max_mm']:.1f}) | "
                    f"{f['length_mean_mm']:+.1f} ({f['length_max_mm']:.1f}) | "
                    f"{f['breadth_mean_mm']:+.1f} ({f['breadth_max_mm']:.1f}) | " +
                    " / ".join(f"{a:.1f} ({b:.1f})" for a, b in zip(f["mount_mae_deg"], f["mount_max_deg"])) +
                    f" | {', '.join(sorted(set(fams)))} |")
    head = ["| held-out hands | calibrated | 15 segments: mean abs error, mm (largest) | middle finger: mean error, mm "
            "(largest) | knuckle breadth: mean error, mm (largest) | mount: mean abs error yaw / pitch / roll, deg "
            "(largest) | atlas family matched |", "|---|---:|---:|---:|---:|---|---|"]
    return "\n".join(head + rows), figs


def add(what):
    s = what.add_parser("shape-fit", help="family suites already calibrated (families): the fitted hand's "
                                          "segments (mm) and mount (deg) against the true ones")
    suite_options(s, answer=False)
    s.add_argument("--name", default="default", help="the --dbs name families calibrated with (default: default)")
    s.add_argument("--names", help="comma-separated families of accuracy.FAMILIES (default: all)")
    s.add_argument("--validation", action="store_true", help="the first validation suite's seeds")
    s.add_argument("--json")
    s.set_defaults(fn=cmd)


def cmd(a):
    fams = named(a, "shape-fit", FAMILIES) or list(FAMILIES)
    seeds = VALIDATION[0] if a.validation else REPORTED
    text, figs = shape_fit(suite_dir(a, "accuracy-families"), a.name, fams, **seeds)
    if a.json:
        Path(a.json).write_text(json.dumps(figs, indent=2))
    print(text)
