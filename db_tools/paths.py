"""Where db_tools finds the library, the programs, the default database and
the suites it renders.

The build: $HP_BUILD when set; else the build/ directory of the source tree
db_tools sits in (a checkout, or an editable install of it); else ./build.
What the build does not have is looked for where `make install` put it:
the library through $HP_LIB or $HP_LIBHANDPOSE, else pkg-config's libdir
of libhandpose (PKG_CONFIG_PATH, PKG_CONFIG_SYSROOT_DIR as pkg-config takes
them), else the system's loader; the programs on PATH; the database under
pkg-config's prefix, share/handpose/hand.hpdb. Every path can also be given
on the command line; none depends on the working directory unless nothing
else says."""
import ctypes.util
import functools
import os
import shutil
import subprocess
from pathlib import Path
from typing import Optional


def build_dir():
    env = os.environ.get("HP_BUILD")
    if env:
        return Path(env)
    tree = Path(__file__).resolve().parent.parent
    if (tree / "lib" / "handpose.h").exists():
        return tree / "build"
    return Path("build")


@functools.lru_cache(maxsize=None)
def pkg_config(variable: str) -> Optional[str]:
    """libhandpose.pc's variable (libdir, prefix), or None without
    pkg-config or an installed libhandpose; asked once a process (the
    command line's defaults ask for each subcommand)."""
    exe = shutil.which("pkg-config") or shutil.which("pkgconf")
    if not exe:
        return None
    r = subprocess.run([exe, f"--variable={variable}", "libhandpose"], capture_output=True, text=True, check=False)
    return (r.stdout.strip() or None) if r.returncode == 0 else None


def library():
    """libhandpose.so: $HP_LIB or $HP_LIBHANDPOSE; the build's; the installed
    one (pkg-config's libdir, then the loader's search: find_library)."""
    env = os.environ.get("HP_LIB") or os.environ.get("HP_LIBHANDPOSE")
    if env:
        return Path(env)
    built = build_dir() / "libhandpose.so"
    if built.exists():
        return built
    libdir = pkg_config("libdir")
    for name in ("libhandpose.so.0", "libhandpose.so"):
        if libdir and (Path(libdir) / name).exists():
            return Path(libdir) / name
    found = ctypes.util.find_library("handpose")
    return Path(found) if found else built


def program(name):
    """A program (hp_sim, hp_wrist, hp_calibrate): the build's, else the one
    on PATH (make install's bin), else the build's path (to say what is
    missing)."""
    built = build_dir() / name
    if built.exists():
        return built
    found = shutil.which(name)
    return Path(found) if found else built


def default_db():
    """The default database: the build's, else the installed one (pkg-config's
    prefix, share/handpose/hand.hpdb), else the build's path."""
    built = build_dir() / "hand.hpdb"
    if built.exists():
        return built
    prefix = pkg_config("prefix")
    if prefix and (Path(prefix) / "share" / "handpose" / "hand.hpdb").exists():
        return Path(prefix) / "share" / "handpose" / "hand.hpdb"
    return built
