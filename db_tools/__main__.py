"""db_tools (or python -m db_tools): libhandpose's host tools - build and
check databases, render hands with known joint angles, run and score the
library on them, the demo, camera profiles, robot retargeting and the
viewer (docs/db-tools.md). `db_tools COMMAND --help` says more of each."""
import argparse
import configparser
import csv
import json
import sys
from pathlib import Path

import numpy as np

from . import paths, spec
from .options import add_pose_options, pose_settings, suite_dir, suite_options


def cmd_build(a):
    from . import build
    rect = tuple(int(v) for v in a.rect.split(",")) if a.rect else (0, 0, 0, 0)
    if len(rect) != 4:
        sys.exit("db_tools build: --rect wants x,y,width,height")
    if a.profile and a.norm != "fixed":
        sys.exit("db_tools build: --profile makes a database of the fixed normalization (the one a profile reads)")
    try:
        r = build.build(a.out, a.entries, a.shapes, a.mounts, a.seed, a.jobs, quiet=a.quiet, norm=a.norm, rect=rect,
                        profile=a.profile, scheduler=a.scheduler, family=a.family)
    except ValueError as e:
        sys.exit(f"db_tools build: {e}")
    except RuntimeError as e:  # cluster.ClusterError: the scheduler
        sys.exit(f"db_tools build: {e}")
    print(f"{r['path']}: {r['entries']} entries from {r['rendered']} rendered poses (identical views merged, "
          f"at most {r['largest_merge']} into one) in {r['seconds']:.1f} s ({r['no_hand']} without a hand)")


def cmd_info(a):
    from . import hpdb
    h, sec = hpdb.read(a.db, verify=not a.no_verify)
    print(f"{a.db}: format {h.version}, {h.entry_count} entries, {h.file_size} bytes")
    cam = h.camera_or_spec()
    print(f"camera {cam[0]} fx {cam[1]:.2f} fy {cam[2]:.2f} cx {cam[3]:.2f} cy {cam[4]:.2f} k "
          f"{', '.join(f'{v:g}' for v in cam[5])}{'' if h.camera else ' (format 2: the spec camera)'}; mount "
          f"yaw {h.mount[0]:+.2f} pitch {h.mount[1]:+.2f} roll {h.mount[2]:+.2f} deg")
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
    parts = ("thumb", "index", "middle", "ring", "little")
    for r in sec["robots"]:
        print(f"robot {r.name}: {len(r.joint_names)} joints, {r.description}")
        for k, name in enumerate(r.joint_names):
            v = r.values[:, k].astype(float) / 100 if h.entry_count else np.zeros(1)
            part = parts[r.parts[k]] if r.parts[k] < 5 else "whole hand"
            print(f"  {name:18s} {v.min():7.2f} .. {v.max():7.2f} deg of {r.lower_cdeg[k] / 100:.2f} .. "
                  f"{r.upper_cdeg[k] / 100:.2f} ({part})")


def cmd_check(a):
    from . import hpdb
    try:
        rec = hpdb.check_record(a.db)
    except hpdb.DatabaseError as e:
        sys.exit(f"db_tools check: {a.db}: {e}")
    if a.record:
        tmp = Path(a.record + ".tmp")
        tmp.write_text(rec)
        tmp.replace(a.record)
    print(f"{a.db}: checksums and derived sections good; {rec.strip()}")


def cmd_retarget(a):
    from . import retarget
    try:
        retarget.add_robots(a.db, a.robot, out=a.out, jobs=a.jobs)
    except (retarget.RetargetError, OSError) as e:
        sys.exit(f"db_tools retarget: {e}")


def cmd_report(a):
    from . import report, session_log
    try:
        page = report.report(a.log, a.out)
    except (session_log.SessionLogError, OSError) as e:
        sys.exit(f"db_tools report: {e}")
    print(f"db_tools report: {page}", file=sys.stderr)


def cmd_pinch_figures(a):
    from . import pinch, retarget
    try:
        pinch.figures(a.robot, n=a.poses, seed=a.seed)
    except (retarget.RetargetError, OSError) as e:
        sys.exit(f"db_tools pinch-figures: {e}")


def cmd_view(a):
    from . import paths, view
    try:
        if a.udp:
            msgs = view.udp_lines(a.udp, a.frames, a.timeout)
        elif a.log:
            msgs = view.log_lines(a.log, a.hp_wrist or paths.program("hp_wrist"), a.config)
        else:
            msgs = view.json_lines(a.json)
        v = view.Viewer(a.robot, save=a.save, spawn=not a.save and a.web is None, web_port=a.web,
                        usage_data=a.usage_data)
        n = 0
        for m in msgs:
            v.frame(m)
            n += 1
            if a.frames and n >= a.frames:
                break
        v.close()
    except (view.ViewerError, OSError, ValueError) as e:
        sys.exit(f"db_tools view: {e}")
    if a.save and a.png:
        view.render_png(a.save, a.png)
    print(f"db_tools view: {n} frames" + (f" in {a.save}" if a.save else ""), file=sys.stderr)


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
    if a.turn:
        try:
            yaw, pitch, roll = (float(v) for v in a.turn.split(","))
        except ValueError:
            sys.exit("db_tools render: --turn wants yaw,pitch,roll in degrees")
        mount.yaw += yaw
        mount.pitch += pitch
        mount.roll += roll
    model = None
    if a.camera:
        from . import camera
        try:
            model = camera.read_profile(a.camera)
        except camera.CameraFileError as e:
            sys.exit(f"db_tools render: {e}")
    cam = render.Camera(mount, model=model)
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
    from .inputs import frame_files
    frames = frame_files(a.frames)
    evaluate.estimate(a.db, frames, a.out, **pose_settings(a))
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
    print(accuracy.main_accuracy(a.db, suite_dir(a), a.hp_sim, pose_settings(a), a.json, a.validation, a.via,
                                 scheduler=a.scheduler))


def cmd_picture(a):
    from . import accuracy, picture
    if a.calibration:
        if not a.profile:
            sys.exit("db_tools picture: --calibration wants --profile (the profile fitted from that recording)")
        true = None
        if a.held_out:
            fam, _, motion = a.held_out.partition(":")
            motions = [m for m, *_ in accuracy.SUITE]
            if fam not in accuracy.FAMILIES or motion not in motions:
                sys.exit(f"db_tools picture: --held-out {a.held_out}: FAMILY:MOTION, a family of "
                         f"{', '.join(accuracy.FAMILIES)} and a motion of {', '.join(motions)}")
            true = accuracy.held_out_hand(motions.index(motion), accuracy.REPORTED["shape_seed"], fam)
        before, after = picture.calibration_picture(a.db, a.calibration, a.profile, a.out, true_shape=true)
        print(f"{a.out}: the still flat hand against the database's: {100 * before:.0f} % of the pixels differ "
              f"without a correction, {100 * after:.0f} % with the fitted one")
        return
    suite = Path(a.suite or paths.build_dir() / "accuracy")
    motions = [m for m, *_ in accuracy.SUITE]
    if a.motion:
        pick = [a.motion]
    else:  # the hardest motion, by the accuracy table's MAE (its --json), else by the estimates themselves
        maes = {}
        if a.json and Path(a.json).exists():
            maes = {m: r["mae_all"] for m, r in json.loads(Path(a.json).read_text())["by_motion"].items()}
        for m in motions:
            if m not in maes and (suite / m / "est.csv").exists():
                maes[m] = evaluate_mae(suite / m)
        if not maes:
            sys.exit(f"db_tools picture: no estimates under {suite} (db_tools accuracy makes them)")
        pick = [max(maes, key=maes.get)]
    for m in pick:
        k = motions.index(m)
        shape = accuracy.suite_sequence(k, frames=1)[0]  # the sequence's own held-out hand
        for f, mae, path in picture.sequence_pictures(suite / m, a.out, shape=shape, count=a.count):
            print(f"{path}: {m} frame {f}, mean error {mae:.1f} deg (true hand left, estimate right; "
                  "from the side and from above)")


def cmd_demo(a):
    from . import demo
    print(demo.main(a.db, a.suite or str(paths.build_dir() / "accuracy"), a.hp_sim, a.out, pose_settings(a)))


def evaluate_mae(d):
    from . import evaluate
    return evaluate.score(d / "truth.csv", d / "est.csv")["mae_all"]


def cmd_camera_profile(a):
    from . import camera
    try:
        cam = camera.load(a.camera)
    except camera.CameraFileError as e:
        sys.exit(f"db_tools camera-profile: {e}")
    camera.write_profile(a.out, cam)
    print(f"{a.out}: {cam.model} camera, {cam.width}x{cam.height}, fx {cam.fx:.2f} fy {cam.fy:.2f}, "
          f"principal point ({cam.cx:.2f}, {cam.cy:.2f}), {len(cam.k)} distortion coefficients")


def cmd_camera_calibrate(a):
    from . import camera, checkerboard
    try:
        cols, rows = (int(v) for v in a.board.lower().split("x"))
    except ValueError:
        sys.exit("db_tools camera-calibrate: --board wants the inner corners as COLSxROWS, e.g. 9x6")
    try:
        cam, rms, used = checkerboard.calibrate(a.images, cols, rows, a.square, a.fisheye)
    except checkerboard.CalibrationError as e:
        sys.exit(f"db_tools camera-calibrate: {e}")
    camera.write_opencv_yaml(a.out, cam)
    if a.profile:
        camera.write_profile(a.profile, cam)
    print(f"{a.out}: {cam.model}, {cam.width}x{cam.height}, fx {cam.fx:.2f} fy {cam.fy:.2f}, principal point "
          f"({cam.cx:.2f}, {cam.cy:.2f}); reprojection error {rms:.3f} px RMS over {len(used)} of "
          f"{len(a.images)} photos" + (f"; profile {a.profile}" if a.profile else ""))


def cmd_commands(a):
    from . import accuracy, commands
    if a.validation:
        dirs = accuracy.validation_dirs(suite_dir(a))
    else:
        dirs = [accuracy.render_suite(suite_dir(a))]
    try:
        text, figs = commands.score(a.config, a.db, dirs, a.hp_wrist, a.skip)
    except (OSError, ValueError, KeyError, RuntimeError, configparser.Error) as e:
        sys.exit(f"db_tools commands: {e}")
    print(text)
    print(f"commands: MAE {figs['cmd_mae']:.2f} deg (the pose they follow: {figs['pose_mae']:.2f}), "
          f"moving {figs['cmd_moves']:.2f} x as much as the truth ({figs['pose_moves']:.2f})")


def add_accuracy(sub):
    """accuracy: the table by motion; its other measurements are subcommands
    of it, one module of db_tools.suites each, with the options it uses."""
    from . import suites
    c = sub.add_parser("accuracy", help="the held-out accuracy suite, table by motion (and its other measurements)")
    suite_options(c)
    c.add_argument("--json")
    c.add_argument("--validation", action="store_true",
                   help="the five validation suites, pooled (other hands, mounts and noise; where choices are tuned)")
    c.add_argument("--via", choices=["hp_sim", "library"], default="hp_sim",
                   help="the answer from hp_sim (the board's program, default) or from hp_pose_estimate through "
                        "ctypes (db_tools estimate): the same bytes")
    c.set_defaults(fn=cmd_accuracy, validation_ok=True)
    suites.add_all(c.add_subparsers(dest="what", metavar="MEASUREMENT"))


def add_build(sub):
    """build: a database."""
    b = sub.add_parser("build", help="build a database")
    b.add_argument("--out", default=str(paths.default_db()))
    b.add_argument("--entries", type=int, default=spec.DB_ENTRIES)
    b.add_argument("--shapes", type=int, default=spec.DB_SHAPES,
                   help=f"hand shapes of each family, small to large (default {spec.DB_SHAPES})")
    b.add_argument("--family", default="mix", choices=["capsule", "mesh", "mix"],
                   help="what the hands are built of: capsules, the skinned mesh hand, or both (--shapes of each; "
                        "the default, chosen by the family table of docs/accuracy.md, 'Hand families')")
    b.add_argument("--mounts", type=int, default=3, help="camera mounts: nominal and offsets")
    b.add_argument("--seed", type=int, default=1)
    b.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    b.add_argument("--scheduler", help="render on a dask.distributed cluster: a scheduler's address "
                                       "(tcp://host:8786) or local:N (a LocalCluster of N workers); docs/scaling.md")
    b.add_argument("--norm", default="fixed", choices=["stretch", "square", "fixed"],
                   help="how the hand's region becomes the 64x64 silhouette (recorded in the header)")
    b.add_argument("--rect", help="fixed normalization: x,y,width,height of the frame (default: all of it)")
    b.add_argument("--profile", help="an operator profile (hp_calibrate): a personal database, rendered through its "
                                      "camera at its mount correction")
    b.add_argument("--quiet", action="store_true")
    b.set_defaults(fn=cmd_build)


def add_info(sub):
    """info: a database's header and statistics."""
    i = sub.add_parser("info", help="print a database's header and statistics")
    i.add_argument("db")
    i.add_argument("--no-verify", action="store_true", help="skip the checksum and derived-section checks")
    i.set_defaults(fn=cmd_info)


def add_check(sub):
    """check: a database in full, and its record."""
    k = sub.add_parser("check", help="check a database in full (checksums, every derived section) and, with "
                                     "--record, write the record that lets the programs skip the derived checks "
                                     "when it is on a read-only file system (an image's root)")
    k.add_argument("db")
    k.add_argument("--record", help="where the record goes (the programs look for DB.checked)")
    k.set_defaults(fn=cmd_check)


def add_retarget(sub):
    """retarget: robot sections."""
    rt = sub.add_parser("retarget", help="add robot sections: every entry's pose retargeted to a robot hand's "
                                         "joints (needs the retarget extra; docs/retargeting.md)")
    rt.add_argument("--robot", action="append", required=True, metavar="CONFIG.yml",
                    help="a dex-retargeting vector config (db_tools/robots/*.yml); repeat for several robots; "
                         "a robot of the same name is replaced, the others kept")
    rt.add_argument("--db", required=True, help="the database (rewritten in place unless --out)")
    rt.add_argument("--out", help="write the result here instead")
    rt.add_argument("--jobs", type=int, help="processes (default: every core)")
    rt.set_defaults(fn=cmd_retarget)


def add_report(sub):
    """report: a session log's review page."""
    rp = sub.add_parser("report", help="a session's review: one HTML page of hp_wrist's session log (joints, "
                                       "confidence, latency, holds, camera gaps, events; docs/session-log.md)")
    rp.add_argument("log", help="hp_wrist --record's file")
    rp.add_argument("--out", help="the page's directory (default LOG.report/)")
    rp.set_defaults(fn=cmd_report)


def add_pinch_figures(sub):
    """pinch-figures: the retargeting's pinch term."""
    pf = sub.add_parser("pinch-figures", help="the retargeting's pinch term on pinch poses: robot tip distance and "
                                              "residuals with it off and on (needs the retarget extra)")
    pf.add_argument("--robot", action="append", required=True, metavar="CONFIG.yml")
    pf.add_argument("--poses", type=int, default=40)
    pf.add_argument("--seed", type=int, default=606, help="606 reports; 505 is the set the settings were chosen on")
    pf.set_defaults(fn=cmd_pinch_figures)


def add_view(sub):
    """view: the live 3D viewer."""
    vw = sub.add_parser("view", help="a live 3D view of the estimated hand, its confidence, the robot hand and "
                                     "the silhouette in Rerun (needs the viewer extra; docs/viewer.md)")
    src = vw.add_mutually_exclusive_group(required=True)
    src.add_argument("--udp", metavar="[HOST]:PORT", help="hp_wrist's JSON lines as UDP datagrams ([json] target)")
    src.add_argument("--log", metavar="FILE", help="a session log (read with hp_wrist --replay)")
    src.add_argument("--json", metavar="FILE", help="a file of hp_wrist's JSON lines, or - for stdin")
    vw.add_argument("--robot", metavar="CONFIG.yml", help="the robot hand to draw (a db_tools retarget config)")
    vw.add_argument("--config", help="with --log: hp_wrist's configuration, for its channel names")
    vw.add_argument("--hp-wrist", help="with --log: the hp_wrist program (default: the build's or installed)")
    vw.add_argument("--save", metavar="FILE.rrd", help="write a Rerun recording instead of showing it (headless)")
    vw.add_argument("--png", help="with --save: also draw its last frame to this PNG")
    vw.add_argument("--web", type=int, metavar="PORT", help="serve a web viewer on this port instead")
    vw.add_argument("--frames", type=int, help="stop after this many frames")
    vw.add_argument("--timeout", type=float, help="with --udp: stop after this many seconds without a line")
    vw.add_argument("--usage-data", action="store_true",
                    help="let the Rerun viewer send its anonymous usage data (off by default)")
    vw.set_defaults(fn=cmd_view)


def add_render(sub):
    """render: a test sequence."""
    from . import render
    r = sub.add_parser("render", help="render a test sequence: PPM frames and truth.csv")
    r.add_argument("--out", required=True)
    r.add_argument("--shape", default="heldout", help="'heldout' (not in the database) or an index of build shapes")
    r.add_argument("--shapes", type=int, default=spec.DB_SHAPES, help="the database's shapes --shape indexes")
    r.add_argument("--scale", type=float, default=1.0, help="extra scale of the held-out hand")
    r.add_argument("--left", action="store_true")
    r.add_argument("--motion", default="random",
                   choices=["grasp", "spread", "single", "pinch", "thumb", "random", "calibration"])
    r.add_argument("--frames", type=int, default=90)
    r.add_argument("--tone", default="medium", choices=sorted(render.SKIN_TONES))
    r.add_argument("--background", default="stripes", choices=["stripes", "checks", "noise", "lab"])
    r.add_argument("--noise", type=float, default=4.0)
    r.add_argument("--mount", type=int, default=-1, help="index of build mounts, -1 a random offset")
    r.add_argument("--turn", help="yaw,pitch,roll degrees added to the mount (the spec's mount correction)")
    r.add_argument("--camera", help="an operator profile: render through its camera instead of the spec's")
    r.add_argument("--format", default="ppm", choices=["ppm", "pgm", "y4m"],
                   help="PPM (RGB) or PGM (luma) per frame, or one Y4M 4:2:0 file")
    r.add_argument("--seed", type=int, default=5)
    r.set_defaults(fn=cmd_render)


def add_estimate(sub):
    """estimate: the library on rendered frames."""
    e = sub.add_parser("estimate", help="run the library on rendered frames, write the estimate CSV")
    e.add_argument("--db", required=True)
    e.add_argument("--frames", required=True, help="directory of PPM frames")
    e.add_argument("--out", required=True)
    add_pose_options(e)
    e.set_defaults(fn=cmd_estimate)


def add_eval(sub):
    """eval: an estimate scored."""
    v = sub.add_parser("eval", help="score an estimate CSV against a truth CSV")
    v.add_argument("--truth", required=True)
    v.add_argument("--estimate", required=True)
    v.add_argument("--out", required=True, help="report directory")
    v.add_argument("--title", default="Accuracy")
    v.add_argument("--json")
    v.set_defaults(fn=cmd_eval)


def add_picture(sub):
    """picture: estimated and true hands side by side."""
    g = sub.add_parser("picture", help="the estimated hand beside the true one, from the side and from above, "
                                       "for a few frames of an estimated suite motion (PNG)")
    g.add_argument("--suite", help="an estimated accuracy suite (default BUILD/accuracy)")
    g.add_argument("--motion", help="which motion (default: the hardest, by --json or by its estimates)")
    g.add_argument("--json", help="db_tools accuracy --json output, to pick the hardest motion")
    g.add_argument("--count", type=int, default=3, help="frames: least, median and largest error (default 3)")
    g.add_argument("--out", required=True, help="the directory (a suite's pictures) or, with --calibration, the PNG")
    g.add_argument("--calibration", help="instead: a calibration recording (a directory of frames), its frames and "
                                         "the still flat hand over the database's before and after the fit")
    g.add_argument("--profile", help="with --calibration: the profile hp_calibrate fitted from it")
    g.add_argument("--db", default=str(paths.default_db()), help="with --calibration: the database fitted against")
    g.add_argument("--held-out", metavar="FAMILY:MOTION",
                   help="with --calibration of a reported suite's recording: draw that held-out hand's true shape "
                        "beside the fitted one (e.g. mesh:grasp)")
    g.set_defaults(fn=cmd_picture)


def add_demo(sub):
    """demo: make demo's report."""
    dm = sub.add_parser("demo", help="make demo's report: the held-out suite in plain words, pictures of a good, a "
                                      "median and a hard frame, one motion's plots over time")
    dm.add_argument("--db", default=str(paths.default_db()))
    dm.add_argument("--suite", help="where the suite is rendered (default BUILD/accuracy)")
    dm.add_argument("--hp-sim", default=str(paths.program("hp_sim")))
    dm.add_argument("--out", default=str(paths.build_dir() / "demo"))
    add_pose_options(dm)
    dm.set_defaults(fn=cmd_demo)


def add_camera_profile(sub):
    """camera-profile: a camera file as a profile."""
    cp = sub.add_parser("camera-profile", help="an OpenCV or ROS camera YAML file -> the INI profile the C "
                                              "programs read (docs/calibration.md)")
    cp.add_argument("camera", help="OpenCV FileStorage YAML (calibrateCamera's) or ROS camera_info YAML")
    cp.add_argument("--out", required=True, help="the profile to write")
    cp.set_defaults(fn=cmd_camera_profile)


def add_camera_calibrate(sub):
    """camera-calibrate: checkerboard photos to a camera."""
    cc = sub.add_parser("camera-calibrate", help="checkerboard photos -> the camera's OpenCV YAML (and profile), "
                                                "by OpenCV's calibration")
    cc.add_argument("images", nargs="+", help="photos of the board, whole, sharp, at several angles")
    cc.add_argument("--board", required=True, help="inner corners, COLSxROWS (a 10x7-square board is 9x6)")
    cc.add_argument("--square", type=float, required=True, help="a square's side, mm")
    cc.add_argument("--fisheye", action="store_true", help="OpenCV's fisheye model (cv2.fisheye.calibrate)")
    cc.add_argument("--out", required=True, help="the OpenCV FileStorage YAML to write")
    cc.add_argument("--profile", help="also the operator profile of this camera")
    cc.set_defaults(fn=cmd_camera_calibrate)


def add_commands(sub):
    """commands: hp_wrist's channel commands scored."""
    m = sub.add_parser("commands", help="hp_wrist's channel commands on the held-out suite against the truth")
    m.add_argument("--config", default="board/joints-json.ini", help="an hp_wrist configuration ([channel] sections)")
    m.add_argument("--db", default=str(paths.default_db()))
    m.add_argument("--suite", help="as for accuracy (default BUILD/accuracy, with --validation BUILD/accuracy-val)")
    m.add_argument("--validation", action="store_true", help="the five validation suites, pooled")
    m.add_argument("--hp-wrist", default=str(paths.program("hp_wrist")))
    m.add_argument("--skip", type=int, default=15,
                   help="frames left out at the start of each sequence (the start ramp)")
    m.set_defaults(fn=cmd_commands)


COMMANDS = (add_build, add_info, add_check, add_retarget, add_report, add_pinch_figures, add_view, add_render,
            add_estimate, add_eval, add_accuracy, add_picture, add_demo, add_camera_profile, add_camera_calibrate,
            add_commands)


def parser():
    """The command line: one subcommand per adder of COMMANDS."""
    prog = "db_tools" if Path(sys.argv[0]).name in ("db_tools", "hp-db-tools") else "python -m db_tools"
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0].replace("\n", " "))
    sub = ap.add_subparsers(dest="cmd", required=True)
    for add in COMMANDS:
        add(sub)
    return ap


def main(argv=None):
    a = parser().parse_args(argv)
    try:
        a.fn(a)
    except Exception as e:  # what a user gave, said in one line; anything else is a bug and keeps its traceback
        msg = user_error(e)
        if msg is None:
            raise
        sys.exit(f"db_tools {a.cmd}: {msg}")
    return 0


def user_error(e):
    """The one-line message for an error in what the user gave (a file, a
    folder, a database, a scheduler), or None for anything else."""
    from .camera import CameraFileError
    from .cluster import ClusterError
    from .hpdb import DatabaseError
    from .inputs import InputError
    from .libhandpose import HandposeError
    if isinstance(e, (InputError, DatabaseError, CameraFileError, ClusterError, HandposeError)):
        return str(e)
    if isinstance(e, configparser.Error):
        return f"not an INI file: {str(e).splitlines()[0]}"
    if isinstance(e, OSError) and e.filename is not None:
        return f"{e.filename}: {e.strerror or e}"
    return None


if __name__ == "__main__":
    sys.exit(main())
