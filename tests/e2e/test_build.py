"""The build on a machine that lacks something: make names the make deps-...
target that installs it, before any compiler error."""
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def make(tmp_path, *args):
    return subprocess.run(["make", "--no-print-directory", f"BUILD={tmp_path}/b", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_a_missing_library_names_its_deps_target(tmp_path):
    no_pc = "PKG_CONFIG=PKG_CONFIG_LIBDIR=/nonexistent pkg-config"
    r = make(tmp_path, no_pc, f"{tmp_path}/b/hp_sim")
    assert r.returncode != 0
    assert "needs the inih library" in r.stderr and "run 'make deps-demo'" in r.stderr, r.stderr
    assert "error:" not in r.stderr  # no compiler error came first
    r = make(tmp_path, no_pc, f"{tmp_path}/b/hp_wrist")
    assert r.returncode != 0 and "run 'make deps-host'" in r.stderr, r.stderr


def test_a_missing_compiler_names_deps_demo(tmp_path):
    r = make(tmp_path, "CC=/nonexistent/gcc", f"{tmp_path}/b/libhandpose.a")
    assert r.returncode != 0
    assert "cannot compile a C program here" in r.stderr and "make deps-demo" in r.stderr, r.stderr
