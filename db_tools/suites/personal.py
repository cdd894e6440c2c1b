"""db_tools accuracy personal: Personal databases (db_tools build --profile)
against the default one with the same correction, on off-spec and family
suites already calibrated (builds)."""
import subprocess
from pathlib import Path

import numpy as np

from .. import build, camera, evaluate, hpdb
from ..accuracy import SUITE, FAMILIES, pooled
import json
import sys

from .. import spec
from ..accuracy import OFFSPEC, hp_sim_path
from ..options import named, suite_dir, suite_options


def personal(db, out_dir, names, hp_sim=None, entries=spec.DB_ENTRIES, jobs=None):
    """Personal databases against the correction alone, on off-spec suites
    already calibrated by offspec(): for each sequence, a database built
    (db_tools build --profile) from its hand's calibrated profile, kept as
    personal.hpdb in the sequence's directory. Both it and the default
    database are then read through the profile its header records (the
    camera and mount it was built for: the same correction for both, the
    skin box for both), the personal database so up to rounding as the
    identity. Returns the markdown table and {name: {"calibrated": MAE,
    "personal": MAE}}."""
    rows, figs = [], {}
    hp_sim = hp_sim_path(hp_sim)
    for name in names:
        d = Path(out_dir) / name
        missing = [m for m, *_ in SUITE if not (d / m / "calibrated-profile.ini").exists()]
        if missing:
            raise FileNotFoundError(f"{d}: no calibrated profile for {missing}: run accuracy offspec --names {name}")
        res_p, res_c = {}, {}
        for motion, *_ in SUITE:
            seq = d / motion
            pdb = seq / "personal.hpdb"
            if not pdb.exists():
                build.build(pdb, entries, jobs=jobs, quiet=True, profile=seq / "calibrated-profile.ini")
            h = hpdb.read_header(np.memmap(pdb, dtype=np.uint8, mode="r"))
            model, fx, fy, cx, cy, k = h.camera_or_spec()
            prof = camera.write_profile(seq / "personal-profile.ini",
                                        camera.CameraModel(model, h.frame_width, h.frame_height, fx, fy, cx, cy,
                                                           list(k)[:4 if model == "fisheye" else 5]),
                                        {"mount": dict(zip(("yaw", "pitch", "roll"), map(float, h.mount)))})
            for tag, use, res in (("est-personal", pdb, res_p), ("est-correction", db, res_c)):
                est = seq / f"{tag}.csv"
                subprocess.run([hp_sim, "--db", str(use), "--profile", str(prof), "--csv", str(est), str(seq)],
                               check=True, capture_output=True)
                res[motion] = evaluate.score(seq / "truth.csv", est)
        p, c = pooled(res_p), pooled(res_c)
        figs[name] = {"calibrated": c["mae"], "personal": p["mae"],
                      "calibrated_index_pip": (c["index_pip_bias"], c["index_pip_sd"]),
                      "personal_index_pip": (p["index_pip_bias"], p["index_pip_sd"])}
        rows.append(f"| {name} | {c['mae']:.2f} | {p['mae']:.2f} | {c['index_pip_bias']:+.2f} +- "
                    f"{c['index_pip_sd']:.2f} | {p['index_pip_bias']:+.2f} +- {p['index_pip_sd']:.2f} |")
    head = ["| held-out suite (540 frames, each hand calibrated from its recording) | MAE, default database + "
            "correction | MAE, personal database | index PIP, correction | index PIP, personal |",
            "|---|---:|---:|---:|---:|"]
    return "\n".join(head + rows), figs


def personal_families(db, out_dir, suite_families=FAMILIES, name="default", hp_sim=None, entries=spec.DB_ENTRIES,
                      jobs=None):
    """The operator's own database against the default one, on the family
    suites families() rendered and calibrated under out_dir (database
    `name`): for each held-out hand, the database db_tools build --profile
    makes from its calibrated profile (the hand the fit matched, at
    build.PERSONAL_SIZES, through its camera and mount; kept as
    personal-<name>.hpdb), read through that profile, against the default
    database through the same profile (the correction and the learned
    skin for both). Returns the markdown table and {family: {"calibrated",
    "personal", "by_motion": {motion: (calibrated, personal)}}}."""
    rows, figs = [], {}
    hp_sim = hp_sim_path(hp_sim)
    for fam in suite_families:
        d = Path(out_dir) / fam
        res_p, res_c = {}, {}
        for motion, *_ in SUITE:
            seq = d / motion
            prof = seq / f"cal-{name}-profile.ini"
            if not (seq / f"est-{name}-cal.csv").exists():
                raise FileNotFoundError(f"{seq}: not calibrated with {name}: run accuracy families first")
            pdb = seq / f"personal-{name}.hpdb"
            if not pdb.exists():
                build.build(pdb, entries, spec.DB_SHAPES, jobs=jobs, quiet=True, profile=prof, family="mix")
            est = seq / f"est-{name}-personal.csv"
            subprocess.run([hp_sim, "--db", str(pdb), "--profile", str(prof), "--csv", str(est), str(seq)],
                           check=True, capture_output=True)
            res_p[motion] = evaluate.score(seq / "truth.csv", est)
            res_c[motion] = evaluate.score(seq / "truth.csv", seq / f"est-{name}-cal.csv")
        p, c = pooled(res_p), pooled(res_c)
        by = {m: (res_c[m]["mae_all"], res_p[m]["mae_all"]) for m in res_p}
        figs[fam] = {"calibrated": c["mae"], "personal": p["mae"], "by_motion": by}
        rows.append(f"| {fam} | {c['mae']:.2f} | {p['mae']:.2f} | " +
                    " / ".join(f"{a:.1f} -> {b:.1f}" for a, b in by.values()) +
                    f" | {sum(b > a for a, b in by.values())} |")
    head = ["| held-out hands (6 x 90 frames, each calibrated from its recording) | default database, calibrated | "
            "operator's own database | by motion: " + " / ".join(m for m, *_ in SUITE) + " | hands worse |",
            "|---|---:|---:|---|---:|"]
    return "\n".join(head + rows), figs


def add(what):
    s = what.add_parser("personal", help="off-spec suites already calibrated (offspec): each hand's personal "
                                         "database against the default one with the same correction (builds)")
    suite_options(s, answer=False, hp_sim=True)
    s.add_argument("--names", required=True, help="comma-separated suites of accuracy.OFFSPEC")
    s.add_argument("--entries", type=int, default=spec.DB_ENTRIES, help="entries of each personal database")
    s.set_defaults(fn=cmd)
    s = what.add_parser("personal-families", help="family suites already calibrated (families): each hand's own "
                                                  "database (the fitted hand) against the default one (builds)")
    suite_options(s, answer=False, hp_sim=True)
    s.add_argument("--name", default="default", help="the --dbs name families calibrated with (default: default)")
    s.add_argument("--names", help="comma-separated families of accuracy.FAMILIES (default: all)")
    s.add_argument("--validation", action="store_true", help="the first validation suite's seeds")
    s.add_argument("--entries", type=int, default=spec.DB_ENTRIES, help="entries of each personal database")
    s.add_argument("--json")
    s.set_defaults(fn=cmd_families)


def cmd(a):
    names = named(a, "personal", OFFSPEC)
    try:
        print(personal(a.db, suite_dir(a, "accuracy-offspec"), names, a.hp_sim, a.entries)[0])
    except FileNotFoundError as e:
        sys.exit(f"db_tools accuracy personal: {e}")


def cmd_families(a):
    fams = named(a, "personal-families", FAMILIES) or list(FAMILIES)
    try:
        text, figs = personal_families(a.db, suite_dir(a, "accuracy-families"), fams, a.name, a.hp_sim, a.entries)
    except (FileNotFoundError, ValueError) as e:
        sys.exit(f"db_tools accuracy personal-families: {e}")
    if a.json:
        Path(a.json).write_text(json.dumps(figs, indent=2))
    print(text)
