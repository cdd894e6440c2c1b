"""The spec's constants are defined once per language - lib/handpose.h for
C, db_tools/spec.py for Python - and agree; the defaults built from them
(hp_camera_default, hp_db_header_default; CameraModel, hpdb.Header) agree
too."""
import subprocess
from pathlib import Path

import pytest

from db_tools import camera, hpdb, spec
from db_tools import libhandpose as hp

ROOT = Path(__file__).resolve().parents[2]
C_NAMES = {"HP_SPEC_WIDTH": spec.WIDTH, "HP_SPEC_HEIGHT": spec.HEIGHT, "HP_SPEC_HFOV_DEG": spec.HFOV_DEG,
           "HP_SPEC_DB_ENTRIES": spec.DB_ENTRIES, "HP_CAMERA_PINHOLE_COEFFS": spec.PINHOLE_COEFFS,
           "HP_CAMERA_FISHEYE_COEFFS": spec.FISHEYE_COEFFS, "HP_SPEC_C_Q16": spec.C_Q16,
           "HP_SPEC_C1_Q24": spec.C1_Q24, "HP_SPEC_C2_Q24": spec.C2_Q24, "HP_SPEC_C3_Q8": spec.C3_Q8,
           "HP_SPEC_C4_Q8": spec.C4_Q8, "HP_DB_EDGE_MIN_AREA_V4": hpdb.EDGE_MIN_AREA_V4,
           "HP_DB_VERSION": hpdb.VERSION, "HP_CONFIG_EDGE_REGION_AREA": hpdb.Header().edge_min_area}


def c_values(tmp_path):
    src = tmp_path / "spec.c"
    src.write_text('#include <stdio.h>\n#include "handpose.h"\nint main(void) {\n' + "".join(
        f'printf("{n} %.17g\\n", (double)({n}));\n' for n in C_NAMES) + "return 0; }\n")
    exe = tmp_path / "spec"
    subprocess.run(["gcc", "-std=c99", "-I", str(ROOT / "lib"), str(src), "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    return {n: float(v) for n, v in (line.split() for line in out.splitlines())}


def test_c_and_python_constants_agree(tmp_path):
    c = c_values(tmp_path)
    assert c == {n: float(v) for n, v in C_NAMES.items()}


def test_the_defaults_built_from_them_agree():
    cam = hp.Camera()
    hp._lib().hp_camera_default(hp.C.byref(cam))
    py = camera.CameraModel()
    assert (cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy) == \
        (py.width, py.height, py.fx, py.fy, py.cx, py.cy) == \
        (spec.WIDTH, spec.HEIGHT, spec.FX, spec.FY, spec.CX, spec.CY)
    assert len(py.coeffs()) == spec.PINHOLE_COEFFS
    assert len(camera.CameraModel(model="fisheye").coeffs()) == spec.FISHEYE_COEFFS
    assert hpdb.spec_camera(spec.WIDTH, spec.HEIGHT)[1:5] == (spec.FX, spec.FY, spec.CX, spec.CY)
    h = hpdb.Header()
    assert (h.frame_width, h.frame_height, h.c_q16, h.c1_q24, h.c2_q24, h.c3_q8, h.c4_q8) == \
        (spec.WIDTH, spec.HEIGHT, spec.C_Q16, spec.C1_Q24, spec.C2_Q24, spec.C3_Q8, spec.C4_Q8)


@pytest.mark.parametrize("value,exact", [(spec.C_Q16, 0.25 * 2**16), (spec.C1_Q24, 0.002 * 2**24),
                                         (spec.C2_Q24, 0.03 * 2**24), (spec.C3_Q8, 800 * 2**8)])
def test_the_search_constants_are_the_papers(value, exact):
    assert value == int(exact)  # truncated, as the paper's values were first stored
