"""db_tools accuracy offspec: The suite through other cameras and turned
mounts: as seen, and with hp_sim --profile of the camera and rotation
(renders)."""
from pathlib import Path

import numpy as np

from .. import camera
from ..accuracy import REPORTED, OFFSPEC, FAMILIES, render_suite, run, pooled, calibrate_sequences
from ..options import named, suite_dir, suite_options


def covered_points(cam, mount):
    """Which of the database view's 4,096 points (row-major; the spec
    camera's whole frame at the nominal mount) camera cam (a
    camera.CameraModel) worn turned by mount (yaw, pitch, roll) sees
    inside its frame: the others are read from its border's nearest pixel
    (lib/sampler.c), a guess no correction makes good. The points' pixels
    are the identity sampler's, their rays the spec camera's, turned as
    hp_sampler_make turns them."""
    from .. import libhandpose as hp
    db = camera.spec_camera()
    ident = hp.sampler(db.to_hp())
    px = np.stack([np.array(list(ident.x), float), np.array(list(ident.y), float)], axis=1)
    worn = db.unproject(px) @ hp.mount_rotation(*mount).T
    uv = cam.project(worn)
    return (worn[:, 2] > 0) & (uv[:, 0] >= -0.5) & (uv[:, 0] < cam.width - 0.5) & \
        (uv[:, 1] >= -0.5) & (uv[:, 1] < cam.height - 0.5)


def offspec(db, out_dir, names=None, hp_sim=None, frames=90, seed=REPORTED["seed"],
            shape_seed=REPORTED["shape_seed"], scheduler=None, family="capsule"):
    """The reported suite's hands and motions through each OFFSPEC camera
    or mount (rendered once under out_dir/<name>/), the product's answer
    three ways: as the frames are (hp_sim alone), with the profile of the
    suite's camera and its systematic rotation (what one calibration per
    camera and strap can know), and with each sequence's true camera and
    whole rotation, the hand's own +-3 deg jitter too (the most a mount
    correction can do with this database). Returns the markdown table and
    {name: {"seen": MAE, "nominal": MAE, "truth": MAE}}. family: the
    held-out hands' family (FAMILIES)."""
    names = names or list(OFFSPEC)
    rows, figs, notes = [], {}, []
    for name in names:
        d = Path(out_dir) / name
        render_suite(d, frames, seed, shape_seed, offspec=name, scheduler=scheduler, family=family)
        model, (pitch, yaw, roll) = OFFSPEC[name]
        nominal = camera.write_profile(d / "nominal-profile.ini", model or camera.spec_camera(),
                                       {"mount": {"yaw": float(yaw), "pitch": float(pitch), "roll": float(roll)}})
        f = {}
        fits, refused = calibrate_sequences(db, d, hp_sim)
        fits = np.array(list(fits.values())) if fits else np.full((1, 3), np.nan)
        f["fit_error"] = np.abs(fits).max(axis=0).tolist()  # largest error over the hands calibrated, yaw, pitch, roll
        f["refused"] = refused
        for how, prof in (("seen", None), ("nominal", nominal), ("truth", "truth"), ("calibrated", "calibrated")):
            res = run(db, d, hp_sim, tag=f"est-{how}", profile=prof, scheduler=scheduler)
            p = pooled(res)
            f[how] = p["mae"]
            f[how + "_index_pip"] = (p["index_pip_bias"], p["index_pip_sd"])
        seen = covered_points(model or camera.spec_camera(), (float(yaw), float(pitch), float(roll)))
        f["covered"] = float(seen.mean())
        figs[name] = f
        e = f["fit_error"]
        rows.append(f"| {name} | {100 * f['covered']:.1f} % | {f['seen']:.2f} | {f['calibrated']:.2f}"
                    f"{' (%d of 6 refused)' % len(refused) if refused else ''} | "
                    f"{e[0]:.2f} / {e[1]:.2f} / {e[2]:.2f} | {f['nominal']:.2f} | {f['truth']:.2f} | "
                    f"{f['calibrated_index_pip'][0]:+.2f} +- {f['calibrated_index_pip'][1]:.2f} |")
        notes += [f"{name}, {r}" for r in refused]
    head = ["| held-out suite (540 frames) | database view the camera covers | MAE as seen | "
            "calibrated (hp_calibrate, each hand's recording) | its largest error, yaw / pitch / roll deg | "
            "--profile: camera + systematic rotation | --profile: each sequence's true rotation | "
            "index PIP bias +- SD, calibrated |",
            "|---|---:|---:|---:|---:|---:|---:|---:|"]
    tail = ["", "Calibrations refused (the sequence then runs with its camera's profile alone):"] + \
        [f"- {n}" for n in notes] if notes else []
    return "\n".join(head + rows + tail), figs


def add(what):
    s = what.add_parser("offspec", help="the suite through other cameras and turned mounts: as seen, and with "
                                        "hp_sim --profile of the camera and rotation (renders)")
    suite_options(s, answer=False, hp_sim=True)
    s.add_argument("--names", help="comma-separated suites of accuracy.OFFSPEC (default: all)")
    s.add_argument("--family", choices=FAMILIES, default="capsule",
                   help="the held-out hands' family (default capsule; others under BUILD/accuracy-offspec-FAMILY)")
    s.set_defaults(fn=cmd)


def family_dir(name, family):
    """The suite directory's name for a family: the capsule's keeps the plain name."""
    return name if family == "capsule" else f"{name}-{family}"


def cmd(a):
    names = named(a, "offspec", OFFSPEC)
    print(offspec(a.db, suite_dir(a, family_dir("accuracy-offspec", a.family)), names, a.hp_sim,
                  scheduler=a.scheduler, family=a.family)[0])
