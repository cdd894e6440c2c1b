"""python -m db_tools build|render|estimate|eval|info - see --help of each."""
import argparse
import configparser
import csv
import json
import sys
from pathlib import Path

import numpy as np


def cmd_build(a):
    from . import build
    rect = tuple(int(v) for v in a.rect.split(",")) if a.rect else (0, 0, 0, 0)
    if len(rect) != 4:
        sys.exit("db_tools build: --rect wants x,y,width,height")
    r = build.build(a.out, a.entries, a.shapes, a.mounts, a.seed, a.jobs, quiet=a.quiet, norm=a.norm, rect=rect)
    print(f"{r['path']}: {r['entries']} entries from {r['rendered']} rendered poses (identical views merged, "
          f"at most {r['largest_merge']} into one) in {r['seconds']:.1f} s ({r['no_hand']} without a hand)")


def cmd_info(a):
    from . import hpdb
    h, sec = hpdb.read(a.db, verify=not a.no_verify)
    print(f"{a.db}: format {hpdb.VERSION}, {h.entry_count} entries, {h.file_size} bytes")
    print(f"normalization {['stretch', 'square', 'fixed'][h.norm_mode]} rect {h.fixed_rect}, frame "
          f"{h.frame_width}x{h.frame_height}")
    print(f"C {h.c_q16 / 65536:g}  C1 {h.c1_q24 / 2 ** 24:.6f}  C2 {h.c2_q24 / 2 ** 24:.6f}  "
          f"C3 {h.c3_q8 / 256:g}  C4 {h.c4_q8 / 256:g}")
    print(f"build id {h.build_id.hex()}")
    print(f"description: {h.description}")
    if h.entry_count:
        a_ = sec["area"].astype(float)
        print(f"ridge area: mean {a_.mean():.1f}, min {a_.min():.0f}, max {a_.max():.0f}; "
              f"empty entries {int((a_ == 0).sum())}")
        j = sec["joints"].astype(float) / 100
        for k, name in enumerate(hpdb.JOINTS):
            print(f"  {name:18s} {j[:, k].min():7.2f} .. {j[:, k].max():7.2f} deg")


def cmd_render(a):
    from . import build, poses, render
    rng = np.random.default_rng(a.seed)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if a.shape == "heldout":  # a hand not among build.shapes(): its own scale and per-bone draw
        shape = build.shapes(1, seed=991)[0]
        shape.name = "heldout"
        shape.length *= a.scale
        shape.radius *= a.scale
    else:
        shape = build.shapes(a.shapes, seed=11)[int(a.shape)]
    shape.left = a.left
    mount = build.mounts(max(a.mount + 1, 1))[a.mount] if a.mount >= 0 else render.Mount(
        "random", *rng.uniform(-3, 3, 3), *rng.uniform(-3, 3, 3))
    cam = render.Camera(mount)
    seq = poses.motion(a.motion, a.frames, rng)
    y4m = render.Y4MWriter(out / "frames.y4m", cam.width, cam.height) if a.format == "y4m" else None
    with open(out / "truth.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["frame"] + poses.hm.JOINTS)
        for i, p in enumerate(seq):
            rgb, _ = render.render_frame(p, shape, cam, a.tone, a.background, a.noise, rng)
            if y4m:
                y4m.write(rgb)
            elif a.format == "pgm":
                render.write_pgm(out / f"frame{i:05d}.pgm", rgb)
            else:
                render.write_ppm(out / f"frame{i:05d}.ppm", rgb)
            w.writerow([i] + [f"{v:.2f}" for v in p])
    if y4m:
        y4m.close()
    (out / "sequence.json").write_text(json.dumps({"shape": shape.describe(), "mount": mount.describe(),
                                                   "motion": a.motion, "tone": a.tone, "background": a.background,
                                                   "noise": a.noise, "frames": a.frames}, indent=2))
    print(f"{out}: {a.frames} frames, truth.csv")


def cmd_estimate(a):
    from . import evaluate
    frames = sorted(Path(a.frames).glob("*.ppm"))
    evaluate.estimate(a.db, frames, a.out)
    print(f"{a.out}: {len(frames)} frames")


def cmd_eval(a):
    from . import evaluate
    res = evaluate.score(a.truth, a.estimate)
    path = evaluate.report(res, a.out, a.title)
    print(f"{path}: MAE {res['mae_all']:.2f} deg over 20 joints, pose on {100 * res['with_pose']:.1f} % of frames")
    if a.json:
        r = {k: v for k, v in res.items() if k != "_series"}
        Path(a.json).write_text(json.dumps(r, indent=2))


def cmd_accuracy(a):
    from . import accuracy
    a.suite = a.suite or ("build/accuracy-val" if a.validation else "build/accuracy")
    extra = ((["--parts"] if a.parts else ["--no-parts"]) + (["--parts-mix", str(a.parts_mix)] if a.parts_mix is not None else [])
             + (["--blend-mean"] if a.blend_mean else []))
    if a.ambiguity:
        dirs = accuracy.validation_dirs(a.suite) if a.validation else [a.suite]
        if not a.validation:
            accuracy.render_suite(a.suite)
        print(accuracy.ambiguity(a.db, dirs)[0])
        return
    if a.bound_per_frame:
        suites = ([(v["seed"], v["shape_seed"]) for v in accuracy.VALIDATION] if a.validation
                  else [(accuracy.REPORTED["seed"], accuracy.REPORTED["shape_seed"])])
        print(accuracy.bound_per_frame(suites, jobs=a.jobs, features_db=a.db if a.features else None)[0])
        return
    if (a.confidence or a.headroom or a.pinned) and a.validation:
        sys.exit("db_tools accuracy: --confidence, --headroom and --pinned run on the reported suite, "
                 "not with --validation")
    if a.pinned:
        print(accuracy.pinned(a.db, a.suite, a.hp_sim, max(a.blend, 1), extra, jobs=a.jobs)[0])
        return
    if a.confidence:
        print(accuracy.confidence(a.db, a.suite, a.hp_sim, max(a.blend, 2), extra))
        return
    if a.headroom:
        print(accuracy.headroom(a.db, a.suite, tuple(int(v) for v in a.headroom.split(",")))[0])
        return
    print(accuracy.main_accuracy(a.db, a.suite, a.hp_sim, a.blend, a.json, a.validation, extra))


def cmd_commands(a):
    from . import accuracy, commands
    if a.validation:
        dirs = accuracy.validation_dirs(a.suite or "build/accuracy-val")
    else:
        dirs = [accuracy.render_suite(a.suite or "build/accuracy")]
    try:
        text, figs = commands.score(a.config, a.db, dirs, a.hp_wrist, a.skip)
    except (OSError, ValueError, KeyError, RuntimeError, configparser.Error) as e:
        sys.exit(f"db_tools commands: {e}")
    print(text)
    print(f"commands: MAE {figs['cmd_mae']:.2f} deg (the pose they follow: {figs['pose_mae']:.2f}), "
          f"moving {figs['cmd_moves']:.2f} x as much as the truth ({figs['pose_moves']:.2f})")


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m db_tools", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="build a database")
    b.add_argument("--out", default="build/hand.hpdb")
    b.add_argument("--entries", type=int, default=20448)
    b.add_argument("--shapes", type=int, default=3, help="hand shapes, small to large")
    b.add_argument("--mounts", type=int, default=3, help="camera mounts: nominal and offsets")
    b.add_argument("--seed", type=int, default=1)
    b.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    b.add_argument("--norm", default="fixed", choices=["stretch", "square", "fixed"],
                   help="how the hand's region becomes the 64x64 silhouette (recorded in the header)")
    b.add_argument("--rect", help="fixed normalization: x,y,width,height of the frame (default: all of it)")
    b.add_argument("--quiet", action="store_true")
    b.set_defaults(fn=cmd_build)
    i = sub.add_parser("info", help="print a database's header and statistics")
    i.add_argument("db")
    i.add_argument("--no-verify", action="store_true", help="skip the checksum and derived-section checks")
    i.set_defaults(fn=cmd_info)
    r = sub.add_parser("render", help="render a test sequence: PPM frames and truth.csv")
    r.add_argument("--out", required=True)
    r.add_argument("--shape", default="heldout", help="'heldout' (not in the database) or an index of build shapes")
    r.add_argument("--shapes", type=int, default=3)
    r.add_argument("--scale", type=float, default=1.0, help="extra scale of the held-out hand")
    r.add_argument("--left", action="store_true")
    r.add_argument("--motion", default="random", choices=["grasp", "spread", "single", "pinch", "thumb", "random"])
    r.add_argument("--frames", type=int, default=90)
    r.add_argument("--tone", default="medium", choices=sorted(__import__("db_tools.render").render.SKIN_TONES))
    r.add_argument("--background", default="stripes", choices=["stripes", "checks", "noise", "lab"])
    r.add_argument("--noise", type=float, default=4.0)
    r.add_argument("--mount", type=int, default=-1, help="index of build mounts, -1 a random offset")
    r.add_argument("--format", default="ppm", choices=["ppm", "pgm", "y4m"],
                   help="PPM (RGB) or PGM (luma) per frame, or one Y4M 4:2:0 file")
    r.add_argument("--seed", type=int, default=5)
    r.set_defaults(fn=cmd_render)
    e = sub.add_parser("estimate", help="run the library on rendered frames, write the estimate CSV")
    e.add_argument("--db", required=True)
    e.add_argument("--frames", required=True, help="directory of PPM frames")
    e.add_argument("--out", required=True)
    e.set_defaults(fn=cmd_estimate)
    v = sub.add_parser("eval", help="score an estimate CSV against a truth CSV")
    v.add_argument("--truth", required=True)
    v.add_argument("--estimate", required=True)
    v.add_argument("--out", required=True, help="report directory")
    v.add_argument("--title", default="Accuracy")
    v.add_argument("--json")
    v.set_defaults(fn=cmd_eval)
    c = sub.add_parser("accuracy", help="the held-out accuracy suite through hp_sim, table by motion")
    c.add_argument("--db", default="build/hand.hpdb")
    c.add_argument("--suite", help="where the held-out sequences are rendered (once; default build/accuracy, "
                                   "with --validation build/accuracy-val)")
    c.add_argument("--hp-sim", default="build/hp_sim")
    c.add_argument("--blend", type=int, default=1, help="the pose from the K best matches (hp_sim --blend K)")
    c.add_argument("--blend-mean", action="store_true", help="their weighted mean, not the median (hp_sim --blend-mean)")
    c.add_argument("--json")
    c.add_argument("--parts", action="store_true", help="per-part answers (hp_sim --parts)")
    c.add_argument("--parts-mix", type=int, help="hp_sim --parts-mix W (0..256)")
    c.add_argument("--validation", action="store_true",
                   help="the five validation suites, pooled (other hands, mounts and noise; where choices are tuned)")
    c.add_argument("--confidence", action="store_true",
                   help="instead: how well hp_sim's per-joint spread (with --blend K and the options given) predicts the error")
    c.add_argument("--headroom", metavar="K,K,...",
                   help="instead: the best a chooser among the K best entries could do (oracle), per K")
    c.add_argument("--ambiguity", action="store_true",
                   help="instead: frames whose features are bit-identical to another frame's, and the least error "
                        "that forces on any frame-by-frame estimator (with --validation: the five suites pooled)")
    c.add_argument("--bound-per-frame", action="store_true",
                   help="instead: the least error the random motion's hidden joints force on any estimator that "
                        "answers each frame from that frame (renders; with --validation: the five suites)")
    c.add_argument("--features", action="store_true",
                   help="with --bound-per-frame: views told apart by the database's features, not the silhouette")
    c.add_argument("--pinned", action="store_true",
                   help="instead: hp_sim's index PIP error (with --blend K and the options given) on the frames whose "
                        "view pins index PIP down and on the rest (renders)")
    c.add_argument("--jobs", type=int, default=2, help="worker processes for --bound-per-frame and --pinned")
    c.set_defaults(fn=cmd_accuracy)
    m = sub.add_parser("commands", help="hp_wrist's channel commands on the held-out suite against the truth")
    m.add_argument("--config", default="board/joints-json.ini", help="an hp_wrist configuration ([channel] sections)")
    m.add_argument("--db", default="build/hand.hpdb")
    m.add_argument("--suite", help="as for accuracy (default build/accuracy, with --validation build/accuracy-val)")
    m.add_argument("--validation", action="store_true", help="the five validation suites, pooled")
    m.add_argument("--hp-wrist", default="build/hp_wrist")
    m.add_argument("--skip", type=int, default=15, help="frames left out at the start of each sequence (the start ramp)")
    m.set_defaults(fn=cmd_commands)
    a = ap.parse_args(argv)
    a.fn(a)
    return 0


if __name__ == "__main__":
    sys.exit(main())
