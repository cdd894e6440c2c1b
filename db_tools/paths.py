"""Where db_tools finds the build: the library, the programs, the default
database and the suites it renders. $HP_BUILD when set; else the build/
directory of the source tree db_tools sits in (a checkout, or an editable
install of it); else ./build. Every path can also be given on the command
line; none depends on the working directory unless nothing else says."""
import os
from pathlib import Path


def build_dir():
    env = os.environ.get("HP_BUILD")
    if env:
        return Path(env)
    tree = Path(__file__).resolve().parent.parent
    if (tree / "lib" / "handpose.h").exists():
        return tree / "build"
    return Path("build")


def library():
    """libhandpose.so: $HP_LIB, else build_dir()'s."""
    return Path(os.environ.get("HP_LIB") or build_dir() / "libhandpose.so")


def program(name):
    return build_dir() / name


def default_db():
    return build_dir() / "hand.hpdb"
