"""db_tools accuracy families: The family table: databases x held-out hand
families, uncalibrated and calibrated on each hand's own recording
(renders)."""
from pathlib import Path


from ..accuracy import SUITE, REPORTED, FAMILIES, render_suite, run, pooled, calibrate_sequences
import json
import sys

from ..accuracy import VALIDATION
from ..options import named, suite_dir, suite_options


def families(dbs, out_dir, suite_families=FAMILIES, hp_sim=None, frames=90, seed=REPORTED["seed"],
             shape_seed=REPORTED["shape_seed"], scheduler=None, truth=False):
    """The family table: each database (dbs: [(name, path)]) on the
    held-out suite of each hand family (rendered once under
    out_dir/<family>/, the spec camera, each hand with its calibration
    recording), uncalibrated and calibrated (hp_calibrate on each hand's
    own recording); with truth, also through each hand's true camera and
    mount (its truth-profile.ini, the box's skin): what a perfect mount
    correction would give, the fit's ceiling. Returns the markdown table
    and {db: {family: {"mae", "by_motion", "calibrated",
    "calibrated_by_motion", "refused", "fit_error"[, "true_mount",
    "true_mount_by_motion"]}}}."""
    rows, figs = [], {}
    for fam in suite_families:
        d = Path(out_dir) / fam
        render_suite(d, frames, seed, shape_seed, offspec="on-spec", family=fam, scheduler=scheduler)
    for name, db in dbs:
        figs[name] = {}
        for fam in suite_families:
            d = Path(out_dir) / fam
            res = run(db, d, hp_sim, tag=f"est-{name}", scheduler=scheduler)
            fits, refused = calibrate_sequences(db, d, hp_sim, f"cal-{name}")
            cal = run(db, d, hp_sim, tag=f"est-{name}-cal", profile=f"cal-{name}", scheduler=scheduler)
            f = {"mae": pooled(res)["mae"], "by_motion": {m: r["mae_all"] for m, r in res.items()},
                 "calibrated": pooled(cal)["mae"], "calibrated_by_motion": {m: r["mae_all"] for m, r in cal.items()},
                 "refused": refused, "fit_error": {m: v.tolist() for m, v in fits.items()}}
            if truth:
                tr = run(db, d, hp_sim, tag=f"est-{name}-truth", profile="truth", scheduler=scheduler)
                f["true_mount"] = pooled(tr)["mae"]
                f["true_mount_by_motion"] = {m: r["mae_all"] for m, r in tr.items()}
            figs[name][fam] = f
            worse = sum(f["calibrated_by_motion"][m] > f["by_motion"][m] for m in f["by_motion"])
            rows.append(f"| {name} | {fam} | {f['mae']:.2f} | "
                        + " / ".join(f"{f['by_motion'][m]:.1f}" for m, *_ in SUITE)
                        + f" | {f['calibrated']:.2f} | {len(refused)} of {len(SUITE)} | {worse} |"
                        + (f" {f['true_mount']:.2f} |" if truth else ""))
    head = ["| database | held-out hands (6 x 90 frames) | MAE | by motion: " + " / ".join(m for m, *_ in SUITE) +
            " | calibrated MAE | calibrations refused | hands worse calibrated |"
            + (" MAE, true mount |" if truth else ""),
            "|---|---|---:|---|---:|---:|---:|" + ("---:|" if truth else "")]
    return "\n".join(head + rows), figs


def add(what):
    s = what.add_parser("families", help="databases x held-out hand families (capsule, mesh, ellipsoid, webxr), "
                                          "uncalibrated and calibrated on each hand's own recording (renders)")
    suite_options(s, answer=False, hp_sim=True)
    s.add_argument("--dbs", help="name=path,... (default: default=--db)")
    s.add_argument("--names", help="comma-separated families of accuracy.FAMILIES (default: all)")
    s.add_argument("--validation", action="store_true", help="the first validation suite's seeds (where choices are "
                                                             "made) instead of the reported suite's")
    s.add_argument("--truth", action="store_true", help="also each hand through its true camera and mount (the "
                                                         "ceiling of a perfect mount correction)")
    s.add_argument("--json")
    s.set_defaults(fn=cmd)


def cmd(a):
    fams = named(a, "families", FAMILIES) or list(FAMILIES)
    dbs = []
    for item in (a.dbs.split(",") if a.dbs else [f"default={a.db}"]):
        name, sep, path = item.partition("=")
        if not sep or not name or not Path(path).is_file():
            sys.exit(f"db_tools accuracy families: --dbs wants name=path,... of existing files, not {item!r}")
        dbs.append((name, path))
    seeds = VALIDATION[0] if a.validation else REPORTED
    text, figs = families(dbs, suite_dir(a, "accuracy-families"), fams, a.hp_sim, scheduler=a.scheduler,
                           truth=a.truth, **seeds)
    if a.json:
        Path(a.json).write_text(json.dumps(figs, indent=2))
    print(text)
