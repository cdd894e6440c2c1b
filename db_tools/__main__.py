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


def pose_settings(a):
    """The pose dict (accuracy.sim_flags, libhandpose.pose_params) of the
    answer options; {} is the product's."""
    pose = {}
    if a.paper:
        pose["paper"] = True
    if a.blend is not None:
        pose["k"] = a.blend
    if a.parts is not None:
        pose["parts"] = a.parts
    if a.parts_mix is not None:
        pose["parts_mix"] = a.parts_mix
    if a.blend_mean:
        pose["mean"] = True
    return pose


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


def suite_dir(a):
    return a.suite or str(paths.build_dir() / ("accuracy-val" if a.validation else "accuracy"))


def cmd_accuracy(a):
    from . import accuracy
    print(accuracy.main_accuracy(a.db, suite_dir(a), a.hp_sim, pose_settings(a), a.json, a.validation, a.via))


def cmd_confidence(a):
    from . import accuracy
    print(accuracy.confidence(a.db, suite_dir(a), a.hp_sim, pose_settings(a)))


def cmd_pinned(a):
    from . import accuracy
    print(accuracy.pinned(a.db, suite_dir(a), a.hp_sim, pose_settings(a), jobs=a.jobs)[0])


def cmd_headroom(a):
    from . import accuracy
    print(accuracy.headroom(a.db, suite_dir(a), tuple(int(v) for v in a.ks.split(",")))[0])


def cmd_ambiguity(a):
    from . import accuracy
    d = suite_dir(a)
    dirs = accuracy.validation_dirs(d) if a.validation else [accuracy.render_suite(d)]
    print(accuracy.ambiguity(a.db, dirs)[0])


def named(a, what, known):
    """--names as a list (None without it), every one of known, else exit naming the unknown."""
    names = a.names.split(",") if a.names else None
    unknown = set(names or ()) - set(known)
    if unknown:
        sys.exit(f"db_tools accuracy {what}: unknown names {sorted(unknown)}; there are {list(known)}")
    return names


def cmd_offspec(a):
    from . import accuracy
    names = named(a, "offspec", accuracy.OFFSPEC)
    out = a.suite or str(paths.build_dir() / "accuracy-offspec")
    print(accuracy.offspec(a.db, out, names, a.hp_sim)[0])


def cmd_families(a):
    from . import accuracy
    fams = named(a, "families", accuracy.FAMILIES) or list(accuracy.FAMILIES)
    dbs = []
    for item in (a.dbs.split(",") if a.dbs else [f"default={a.db}"]):
        name, sep, path = item.partition("=")
        if not sep or not name or not Path(path).is_file():
            sys.exit(f"db_tools accuracy families: --dbs wants name=path,... of existing files, not {item!r}")
        dbs.append((name, path))
    out = a.suite or str(paths.build_dir() / ("accuracy-families-val" if a.validation else "accuracy-families"))
    seeds = accuracy.VALIDATION[0] if a.validation else accuracy.REPORTED
    text, figs = accuracy.families(dbs, out, fams, a.hp_sim, **seeds)
    if a.json:
        Path(a.json).write_text(json.dumps(figs, indent=2))
    print(text)


def cmd_personal(a):
    from . import accuracy
    names = named(a, "personal", accuracy.OFFSPEC)
    out = a.suite or str(paths.build_dir() / "accuracy-offspec")
    try:
        print(accuracy.personal(a.db, out, names, a.hp_sim, a.entries)[0])
    except FileNotFoundError as e:
        sys.exit(f"db_tools accuracy personal: {e}")


def cmd_personal_families(a):
    from . import accuracy
    fams = named(a, "personal-families", accuracy.FAMILIES) or list(accuracy.FAMILIES)
    out = a.suite or str(paths.build_dir() / ("accuracy-families-val" if a.validation else "accuracy-families"))
    try:
        text, figs = accuracy.personal_families(a.db, out, fams, a.name, a.hp_sim, a.entries)
    except (FileNotFoundError, ValueError) as e:
        sys.exit(f"db_tools accuracy personal-families: {e}")
    if a.json:
        Path(a.json).write_text(json.dumps(figs, indent=2))
    print(text)


def cmd_shape_fit(a):
    from . import accuracy
    fams = named(a, "shape-fit", accuracy.FAMILIES) or list(accuracy.FAMILIES)
    out = a.suite or str(paths.build_dir() / ("accuracy-families-val" if a.validation else "accuracy-families"))
    seeds = accuracy.VALIDATION[0] if a.validation else accuracy.REPORTED
    text, figs = accuracy.shape_fit(out, a.name, fams, **seeds)
    if a.json:
        Path(a.json).write_text(json.dumps(figs, indent=2))
    print(text)


def cmd_lighting(a):
    from . import accuracy
    names = named(a, "lighting", accuracy.LIGHTS)
    out = a.suite or str(paths.build_dir() / "accuracy-light")
    print(accuracy.lighting(a.db, out, names, a.hp_sim, majority=a.majority)[0])


def cmd_bound(a):
    from . import accuracy
    suites = ([(v["seed"], v["shape_seed"]) for v in accuracy.VALIDATION] if a.validation
              else [(accuracy.REPORTED["seed"], accuracy.REPORTED["shape_seed"])])
    print(accuracy.bound_per_frame(suites, jobs=a.jobs, features_db=a.db if a.features else None)[0])


def cmd_picture(a):
    from . import accuracy, picture
    if a.calibration:
        if not a.profile:
            sys.exit("db_tools picture: --calibration wants --profile (the profile fitted from that recording)")
        before, after = picture.calibration_picture(a.db, a.calibration, a.profile, a.out)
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
            print(f"{path}: {m} frame {f}, mean error {mae:.1f} deg (true hand left, estimate right; from the side and from above)")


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


def add_pose_options(p):
    """The answer's settings, as hp_sim takes them; none given: the product's."""
    g = p.add_argument_group("the answer (default: the product's, hp_pose_estimate's defaults)")
    g.add_argument("--paper", action="store_true", help="the paper's rule: the best entry alone (hp_sim --paper)")
    g.add_argument("--blend", type=int, help="the pose from the K best entries (hp_sim --blend K)")
    g.add_argument("--blend-mean", action="store_true",
                   help="their weighted mean, not the kernel-weighted median (hp_sim --blend-mean)")
    g.add_argument("--parts", dest="parts", action="store_true", default=None,
                   help="per-part answers, refused without a part table (the default when the database has one)")
    g.add_argument("--no-parts", dest="parts", action="store_false", help="the whole hand's K best for every joint")
    g.add_argument("--parts-mix", type=int, help="hp_sim --parts-mix W (0..256)")


def add_accuracy(sub):
    """accuracy: the table by motion; its other measurements are subcommands
    of it, each with the options it uses."""
    def suite_options(p, answer=True):
        p.add_argument("--db", default=str(paths.default_db()))
        p.add_argument("--scheduler", help="render the sequences on a dask.distributed cluster (tcp://host:8786 or "
                                           "local:N): the same frames; docs/scaling.md")
        p.add_argument("--suite", help="where the held-out sequences are rendered (once; default BUILD/accuracy, "
                                       "with --validation BUILD/accuracy-val)")
        if answer:
            p.add_argument("--hp-sim", default=str(paths.program("hp_sim")))
            add_pose_options(p)
    c = sub.add_parser("accuracy", help="the held-out accuracy suite, table by motion (and its other measurements)")
    suite_options(c)
    c.add_argument("--json")
    c.add_argument("--validation", action="store_true",
                   help="the five validation suites, pooled (other hands, mounts and noise; where choices are tuned)")
    c.add_argument("--via", choices=["hp_sim", "library"], default="hp_sim",
                   help="the answer from hp_sim (the board's program, default) or from hp_pose_estimate through "
                        "ctypes (db_tools estimate): the same bytes")
    c.set_defaults(fn=cmd_accuracy, validation_ok=True)
    what = c.add_subparsers(dest="what", metavar="MEASUREMENT")
    s = what.add_parser("confidence", help="how well the per-joint spread predicts the error (reported suite)")
    suite_options(s)
    s.set_defaults(fn=cmd_confidence, validation=False)
    s = what.add_parser("pinned", help="index PIP error on the frames whose view pins index PIP down, and on the "
                                       "rest (renders; reported suite)")
    suite_options(s)
    s.add_argument("--jobs", type=int, default=2, help="worker processes")
    s.set_defaults(fn=cmd_pinned, validation=False)
    s = what.add_parser("headroom", help="the best a chooser among the K best entries could do (oracle), per K")
    suite_options(s, answer=False)
    s.add_argument("ks", metavar="K,K,...")
    s.set_defaults(fn=cmd_headroom, validation=False)
    s = what.add_parser("ambiguity", help="frames whose features are bit-identical to another frame's, and the "
                                          "least error that forces on any frame-by-frame estimator")
    suite_options(s, answer=False)
    s.add_argument("--validation", action="store_true", help="the five validation suites, pooled")
    s.set_defaults(fn=cmd_ambiguity)
    s = what.add_parser("bound-per-frame", help="the least error the random motion's hidden joints force on any "
                                                "estimator that answers each frame from that frame (renders)")
    suite_options(s, answer=False)
    s.add_argument("--validation", action="store_true", help="the five validation suites")
    s.add_argument("--features", action="store_true",
                   help="views told apart by the database's features, not the silhouette")
    s.add_argument("--jobs", type=int, default=2, help="worker processes")
    s.set_defaults(fn=cmd_bound)
    s = what.add_parser("offspec", help="the suite through other cameras and turned mounts: as seen, and with "
                                        "hp_sim --profile of the camera and rotation (renders)")
    suite_options(s, answer=False)
    s.add_argument("--hp-sim", default=str(paths.program("hp_sim")))
    s.add_argument("--names", help="comma-separated suites of accuracy.OFFSPEC (default: all)")
    s.set_defaults(fn=cmd_offspec)
    s = what.add_parser("families", help="databases x held-out hand families (capsule, mesh, ellipsoid), "
                                          "uncalibrated and calibrated on each hand's own recording (renders)")
    suite_options(s, answer=False)
    s.add_argument("--hp-sim", default=str(paths.program("hp_sim")))
    s.add_argument("--dbs", help="name=path,... (default: default=--db)")
    s.add_argument("--names", help="comma-separated families of accuracy.FAMILIES (default: all)")
    s.add_argument("--validation", action="store_true", help="the first validation suite's seeds (where choices are "
                                                             "made) instead of the reported suite's")
    s.add_argument("--json")
    s.set_defaults(fn=cmd_families)
    s = what.add_parser("personal", help="off-spec suites already calibrated (offspec): each hand's personal "
                                         "database against the default one with the same correction (builds)")
    suite_options(s, answer=False)
    s.add_argument("--hp-sim", default=str(paths.program("hp_sim")))
    s.add_argument("--names", required=True, help="comma-separated suites of accuracy.OFFSPEC")
    s.add_argument("--entries", type=int, default=spec.DB_ENTRIES, help="entries of each personal database")
    s.set_defaults(fn=cmd_personal)
    s = what.add_parser("personal-families", help="family suites already calibrated (families): each hand's own "
                                                  "database (the fitted hand) against the default one (builds)")
    suite_options(s, answer=False)
    s.add_argument("--hp-sim", default=str(paths.program("hp_sim")))
    s.add_argument("--name", default="default", help="the --dbs name families calibrated with (default: default)")
    s.add_argument("--names", help="comma-separated families of accuracy.FAMILIES (default: all)")
    s.add_argument("--validation", action="store_true", help="the first validation suite's seeds")
    s.add_argument("--entries", type=int, default=spec.DB_ENTRIES, help="entries of each personal database")
    s.add_argument("--json")
    s.set_defaults(fn=cmd_personal_families)
    s = what.add_parser("shape-fit", help="family suites already calibrated (families): the fitted hand's "
                                          "segments (mm) and mount (deg) against the true ones")
    suite_options(s, answer=False)
    s.add_argument("--name", default="default", help="the --dbs name families calibrated with (default: default)")
    s.add_argument("--names", help="comma-separated families of accuracy.FAMILIES (default: all)")
    s.add_argument("--validation", action="store_true", help="the first validation suite's seeds")
    s.add_argument("--json")
    s.set_defaults(fn=cmd_shape_fit)
    s = what.add_parser("lighting", help="the suite and its calibration recordings under other exposure, light "
                                         "colour, contrast and noise: the skin box against the learned skin")
    suite_options(s, answer=False)
    s.add_argument("--hp-sim", default=str(paths.program("hp_sim")))
    s.add_argument("--names", help="comma-separated lights of accuracy.LIGHTS (default: all)")
    s.add_argument("--majority", action="store_true", help="the box with hp_sim --majority too")
    s.set_defaults(fn=cmd_lighting)


def main(argv=None):
    prog = "db_tools" if Path(sys.argv[0]).name in ("db_tools", "hp-db-tools") else "python -m db_tools"
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0].replace("\n", " "))
    sub = ap.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="build a database")
    b.add_argument("--out", default=str(paths.default_db()))
    b.add_argument("--entries", type=int, default=spec.DB_ENTRIES)
    b.add_argument("--shapes", type=int, default=3, help="hand shapes, small to large")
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
    i = sub.add_parser("info", help="print a database's header and statistics")
    i.add_argument("db")
    i.add_argument("--no-verify", action="store_true", help="skip the checksum and derived-section checks")
    i.set_defaults(fn=cmd_info)
    k = sub.add_parser("check", help="check a database in full (checksums, every derived section) and, with "
                                     "--record, write the record that lets the programs skip the derived checks "
                                     "when it is on a read-only file system (an image's root)")
    k.add_argument("db")
    k.add_argument("--record", help="where the record goes (the programs look for DB.checked)")
    k.set_defaults(fn=cmd_check)
    rt = sub.add_parser("retarget", help="add robot sections: every entry's pose retargeted to a robot hand's "
                                         "joints (needs the retarget extra; docs/retargeting.md)")
    rt.add_argument("--robot", action="append", required=True, metavar="CONFIG.yml",
                    help="a dex-retargeting vector config (db_tools/robots/*.yml); repeat for several robots; "
                         "a robot of the same name is replaced, the others kept")
    rt.add_argument("--db", required=True, help="the database (rewritten in place unless --out)")
    rt.add_argument("--out", help="write the result here instead")
    rt.add_argument("--jobs", type=int, help="processes (default: every core)")
    rt.set_defaults(fn=cmd_retarget)
    rp = sub.add_parser("report", help="a session's review: one HTML page of hp_wrist's session log (joints, "
                                       "confidence, latency, holds, camera gaps, events; docs/session-log.md)")
    rp.add_argument("log", help="hp_wrist --record's file")
    rp.add_argument("--out", help="the page's directory (default LOG.report/)")
    rp.set_defaults(fn=cmd_report)
    pf = sub.add_parser("pinch-figures", help="the retargeting's pinch term on pinch poses: robot tip distance and "
                                              "residuals with it off and on (needs the retarget extra)")
    pf.add_argument("--robot", action="append", required=True, metavar="CONFIG.yml")
    pf.add_argument("--poses", type=int, default=40)
    pf.add_argument("--seed", type=int, default=606, help="606 reports; 505 is the set the settings were chosen on")
    pf.set_defaults(fn=cmd_pinch_figures)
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
    r = sub.add_parser("render", help="render a test sequence: PPM frames and truth.csv")
    r.add_argument("--out", required=True)
    r.add_argument("--shape", default="heldout", help="'heldout' (not in the database) or an index of build shapes")
    r.add_argument("--shapes", type=int, default=3)
    r.add_argument("--scale", type=float, default=1.0, help="extra scale of the held-out hand")
    r.add_argument("--left", action="store_true")
    r.add_argument("--motion", default="random", choices=["grasp", "spread", "single", "pinch", "thumb", "random", "calibration"])
    r.add_argument("--frames", type=int, default=90)
    r.add_argument("--tone", default="medium", choices=sorted(__import__("db_tools.render").render.SKIN_TONES))
    r.add_argument("--background", default="stripes", choices=["stripes", "checks", "noise", "lab"])
    r.add_argument("--noise", type=float, default=4.0)
    r.add_argument("--mount", type=int, default=-1, help="index of build mounts, -1 a random offset")
    r.add_argument("--turn", help="yaw,pitch,roll degrees added to the mount (the spec's mount correction)")
    r.add_argument("--camera", help="an operator profile: render through its camera instead of the spec's")
    r.add_argument("--format", default="ppm", choices=["ppm", "pgm", "y4m"],
                   help="PPM (RGB) or PGM (luma) per frame, or one Y4M 4:2:0 file")
    r.add_argument("--seed", type=int, default=5)
    r.set_defaults(fn=cmd_render)
    e = sub.add_parser("estimate", help="run the library on rendered frames, write the estimate CSV")
    e.add_argument("--db", required=True)
    e.add_argument("--frames", required=True, help="directory of PPM frames")
    e.add_argument("--out", required=True)
    add_pose_options(e)
    e.set_defaults(fn=cmd_estimate)
    v = sub.add_parser("eval", help="score an estimate CSV against a truth CSV")
    v.add_argument("--truth", required=True)
    v.add_argument("--estimate", required=True)
    v.add_argument("--out", required=True, help="report directory")
    v.add_argument("--title", default="Accuracy")
    v.add_argument("--json")
    v.set_defaults(fn=cmd_eval)
    add_accuracy(sub)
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
    g.set_defaults(fn=cmd_picture)
    dm = sub.add_parser("demo", help="make demo's report: the held-out suite in plain words, pictures of a good, a "
                                      "median and a hard frame, one motion's plots over time")
    dm.add_argument("--db", default=str(paths.default_db()))
    dm.add_argument("--suite", help="where the suite is rendered (default BUILD/accuracy)")
    dm.add_argument("--hp-sim", default=str(paths.program("hp_sim")))
    dm.add_argument("--out", default=str(paths.build_dir() / "demo"))
    add_pose_options(dm)
    dm.set_defaults(fn=cmd_demo)
    cp = sub.add_parser("camera-profile", help="an OpenCV or ROS camera YAML file -> the INI profile the C "
                                              "programs read (docs/calibration.md)")
    cp.add_argument("camera", help="OpenCV FileStorage YAML (calibrateCamera's) or ROS camera_info YAML")
    cp.add_argument("--out", required=True, help="the profile to write")
    cp.set_defaults(fn=cmd_camera_profile)
    cc = sub.add_parser("camera-calibrate", help="checkerboard photos -> the camera's OpenCV YAML (and profile), "
                                                "by OpenCV's calibration")
    cc.add_argument("images", nargs="+", help="photos of the board, whole, sharp, at several angles")
    cc.add_argument("--board", required=True, help="inner corners, COLSxROWS (a 10x7-square board is 9x6)")
    cc.add_argument("--square", type=float, required=True, help="a square's side, mm")
    cc.add_argument("--fisheye", action="store_true", help="OpenCV's fisheye model (cv2.fisheye.calibrate)")
    cc.add_argument("--out", required=True, help="the OpenCV FileStorage YAML to write")
    cc.add_argument("--profile", help="also the operator profile of this camera")
    cc.set_defaults(fn=cmd_camera_calibrate)
    m = sub.add_parser("commands", help="hp_wrist's channel commands on the held-out suite against the truth")
    m.add_argument("--config", default="board/joints-json.ini", help="an hp_wrist configuration ([channel] sections)")
    m.add_argument("--db", default=str(paths.default_db()))
    m.add_argument("--suite", help="as for accuracy (default BUILD/accuracy, with --validation BUILD/accuracy-val)")
    m.add_argument("--validation", action="store_true", help="the five validation suites, pooled")
    m.add_argument("--hp-wrist", default=str(paths.program("hp_wrist")))
    m.add_argument("--skip", type=int, default=15, help="frames left out at the start of each sequence (the start ramp)")
    m.set_defaults(fn=cmd_commands)
    a = ap.parse_args(argv)
    if getattr(a, "scheduler", None) and a.cmd == "accuracy":
        from . import accuracy
        accuracy.SCHEDULER = a.scheduler  # where every suite of the command renders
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
    import configparser
    from .inputs import InputError
    from .hpdb import DatabaseError
    from .camera import CameraFileError
    name = type(e).__name__
    if isinstance(e, (InputError, DatabaseError, CameraFileError)) or name in ("ClusterError", "HandposeError"):
        return str(e)
    if isinstance(e, configparser.Error):
        return f"not an INI file: {str(e).splitlines()[0]}"
    if isinstance(e, OSError) and e.filename is not None:
        return f"{e.filename}: {e.strerror or e}"
    return None


if __name__ == "__main__":
    sys.exit(main())
