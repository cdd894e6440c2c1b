"""db_tools accuracy lighting: The suite and its calibration recordings under
other exposure, light colour, contrast and noise: the skin box against the
learned skin."""
import configparser
import subprocess
from pathlib import Path

import numpy as np

from .. import camera, render
from ..accuracy import SUITE, FAMILIES, render_suite, run, pooled
from ..accuracy import hp_sim_path
from ..options import named, suite_dir, suite_options
from .offspec import family_dir


# Lighting suites: the reported suite's frames and calibration recordings
# (the on-spec off-spec suite's, rendered once) under ordinary camera and
# light changes: name -> (gains per R, G, B; contrast factor about 128;
# noise sigma). The recording is taken under the same light.
LIGHTS = {
    "as rendered": ((1.0, 1.0, 1.0), 1.0, 0.0),
    "exposure x0.5": ((0.5, 0.5, 0.5), 1.0, 0.0),
    "exposure x1.5": ((1.5, 1.5, 1.5), 1.0, 0.0),
    "cool light": ((0.8, 1.0, 1.25), 1.0, 0.0),
    "warm light": ((1.2, 1.0, 0.75), 1.0, 0.0),
    "contrast halved": ((1.0, 1.0, 1.0), 0.5, 0.0),
    "noise sigma 20": ((1.0, 1.0, 1.0), 1.0, 20.0),
}


def relit(rgb, light, rng):
    gains, contrast, sigma = LIGHTS[light]
    v = rgb.astype(float) * np.array(gains)
    if contrast != 1.0:
        v = 128 + (v - 128) * contrast
    if sigma:
        v = v + rng.normal(0, sigma, v.shape)
    return np.clip(np.rint(v), 0, 255).astype(np.uint8)


def _relight_dir(src, dst, light, seed):
    dst.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    for f in sorted(src.glob("frame*.ppm")):
        render.write_ppm(dst / f.name, relit(render.read_ppm(f), light, rng))


def lighting(db, out_dir, names=None, hp_sim=None, source=None, majority=False, scheduler=None, family="capsule"):
    """Each light of LIGHTS over the reported suite and its calibration
    recordings: the product's answer with the fixed skin box (no profile),
    and with the profile hp_calibrate learns from the recording under the
    same light (its mount and skin). Frames with a hand and MAE, pooled and
    for the two lightest hands. majority: hp_sim --majority for the box too
    (with a learned skin it is on anyway; files named so). family: the
    held-out hands' family (the source is that family's on-spec off-spec
    suite). Returns the markdown table and {light: figures}."""
    sfx, extra = ("-majority", ["--majority"]) if majority else ("", [])
    source = Path(source or Path(out_dir).parent / family_dir("accuracy-offspec", family) / "on-spec")
    render_suite(source, offspec="on-spec", scheduler=scheduler, family=family)
    hp_sim = hp_sim_path(hp_sim)
    names = names or list(LIGHTS)
    calibrate = str(Path(hp_sim).with_name("hp_calibrate"))
    lightest = [m for m, tone, *_ in SUITE if tone in ("light", "fair")]
    rows, figs, notes = [], {}, []
    for light in names:
        d = Path(out_dir) / light.replace(" ", "-")
        f = {}
        seed = 500 + 10 * list(LIGHTS).index(light)  # the light's own noise, whichever lights are run
        for motion, *_ in SUITE:
            seq, src = d / motion, source / motion
            stamp = f"{light} {LIGHTS[light]} seed {seed} from {(src / 'rendered').read_text()}"
            if not ((seq / "relit").exists() and (seq / "relit").read_text() == stamp):
                _relight_dir(src, seq, light, seed)
                _relight_dir(src / "calibration", seq / "calibration", light, seed + 1)
                (seq / "truth.csv").write_text((src / "truth.csv").read_text())
                (seq / "camera.ini").write_text((src / "camera.ini").read_text())
                (seq / "relit").write_text(stamp)
            r = subprocess.run([calibrate, "--db", str(db), "--camera", str(seq / "camera.ini"), "--out",
                                str(seq / f"calibrated{sfx}-profile.ini"), str(seq / "calibration")],
                               capture_output=True, text=True)
            if r.returncode:
                notes.append(f"{light}, {motion}: {r.stderr.strip().split(': ', 2)[-1]}")
                (seq / f"calibrated{sfx}-profile.ini").write_text((seq / "camera.ini").read_text())
        for motion, *_ in SUITE:  # the learned skin alone: the profile without its mount correction
            cal = d / motion / f"calibrated{sfx}-profile.ini"
            cp = configparser.ConfigParser()
            cp.read(cal)
            camera.write_profile(d / motion / f"skin{sfx}-profile.ini", camera.read_profile(cal),
                                 {"skin": dict(cp["skin"])} if "skin" in cp else None)
        for how, prof in (("box", None), ("skin", f"skin{sfx}"), ("learned", f"calibrated{sfx}")):
            res = run(db, d, hp_sim, tag=f"est-{how}{sfx}", profile=prof, extra=extra, scheduler=scheduler)
            p = pooled(res)
            light_pose = np.mean([res[m]["with_pose"] for m in lightest])
            f[how] = {"mae": p["mae"], "with_pose": p["with_pose"], "lightest_with_pose": float(light_pose)}
        figs[light] = f
        b, k_, lm = f["box"], f["skin"], f["learned"]
        rows.append(f"| {light} | {100 * b['with_pose']:.1f} % ({100 * b['lightest_with_pose']:.0f} %) | "
                    f"{b['mae']:.2f} | {100 * k_['with_pose']:.1f} % ({100 * k_['lightest_with_pose']:.0f} %) | "
                    f"{k_['mae']:.2f} | {100 * lm['with_pose']:.1f} % | {lm['mae']:.2f} |")
    head = ["| same frames (540, six held-out hands), changed | with a hand, fixed box (two lightest hands) | "
            "MAE, box | with a hand, learned skin (two lightest) | MAE, learned skin | with a hand, skin and "
            "mount correction | MAE, skin and mount |",
            "|---|---:|---:|---:|---:|---:|---:|"]
    tail = ["", "Calibrations refused (that sequence then runs with the box):"] + [f"- {n}" for n in notes] \
        if notes else []
    return "\n".join(head + rows + tail), figs


def add(what):
    s = what.add_parser("lighting", help="the suite and its calibration recordings under other exposure, light "
                                         "colour, contrast and noise: the skin box against the learned skin")
    suite_options(s, answer=False, hp_sim=True)
    s.add_argument("--names", help="comma-separated lights of LIGHTS (default: all)")
    s.add_argument("--majority", action="store_true", help="the box with hp_sim --majority too")
    s.add_argument("--family", choices=FAMILIES, default="capsule",
                   help="the held-out hands' family (default capsule; others under BUILD/accuracy-light-FAMILY)")
    s.set_defaults(fn=cmd)


def cmd(a):
    names = named(a, "lighting", LIGHTS)
    print(lighting(a.db, suite_dir(a, family_dir("accuracy-light", a.family)), names, a.hp_sim,
                   majority=a.majority, scheduler=a.scheduler, family=a.family)[0])
