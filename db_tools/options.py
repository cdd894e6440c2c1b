"""The command line's shared options and their readers: the answer's
settings (as hp_sim takes them), where a suite is rendered, a list of
names out of a known set."""
import sys

from . import paths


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


def suite_options(p, answer=True, hp_sim=False):
    """What every accuracy measurement takes: the database, the scheduler,
    where the suite is; answer: hp_sim and the answer's settings; hp_sim:
    hp_sim alone."""
    p.add_argument("--db", default=str(paths.default_db()))
    p.add_argument("--scheduler", help="render the sequences on a dask.distributed cluster (tcp://host:8786 or "
                                       "local:N): the same frames; docs/scaling.md")
    p.add_argument("--suite", help="where the held-out sequences are rendered (once; default BUILD/accuracy, "
                                   "with --validation BUILD/accuracy-val)")
    if answer or hp_sim:
        p.add_argument("--hp-sim", default=str(paths.program("hp_sim")))
    if answer:
        add_pose_options(p)


def suite_dir(a, name="accuracy"):
    """--suite, else BUILD/<name> (BUILD/<name>-val with --validation)."""
    return a.suite or str(paths.build_dir() / (f"{name}-val" if getattr(a, "validation", False) else name))


def named(a, what, known):
    """--names as a list (None without it), every one of known, else exit naming the unknown."""
    names = a.names.split(",") if a.names else None
    unknown = set(names or ()) - set(known)
    if unknown:
        sys.exit(f"db_tools accuracy {what}: unknown names {sorted(unknown)}; there are {list(known)}")
    return names
