"""The accuracy suite's measurements beyond its table (db_tools.accuracy),
one module each: each adds its own subcommand of `db_tools accuracy`
(add(subparsers)) and runs it (cmd(args))."""
from . import ambiguity, bound_per_frame, confidence, families, headroom, lighting, offspec, personal, pinned, shape_fit

MODULES = (confidence, pinned, headroom, ambiguity, bound_per_frame, offspec, families, personal, shape_fit, lighting)


def add_all(what):
    """Every measurement's subcommand, in the order `db_tools accuracy --help` lists them."""
    for m in MODULES:
        m.add(what)
