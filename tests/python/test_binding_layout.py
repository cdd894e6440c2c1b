"""The ctypes structures of db_tools/libhandpose.py match the C layout
(a mismatch would let the library write past a Python-owned struct)."""
import ctypes as C
import subprocess
from pathlib import Path

from db_tools import libhandpose as hp

ROOT = Path(__file__).resolve().parents[2]
STRUCTS = {"hp_frame": hp.Frame, "hp_mask": hp.Mask, "hp_region": hp.Region, "hp_rect": hp.Rect,
           "hp_bitmap64": hp.Bitmap64, "hp_binarize_params": hp.BinarizeParams, "hp_params": hp.Params,
           "hp_features": hp.Features, "hp_db_header": hp.DbHeader, "hp_db": hp.Db,
           "hp_db_source": hp.DbSource, "hp_match": hp.Match,
           "hp_pose_params": hp.PoseParams, "hp_pose": hp.Pose,
           "hp_camera": hp.Camera, "hp_sampler": hp.Sampler, "hp_mount_correction": hp.MountCorrection}


def test_ctypes_structures_match_c(tmp_path):
    lines = ['#include <stdio.h>', '#include <stddef.h>', '#include "handpose.h"', "int main(void) {"]
    for name, cls in STRUCTS.items():
        lines.append(f'printf("{name} .sizeof %zu\\n", sizeof({name}));')
        for field, _ in cls._fields_:
            lines.append(f'printf("{name} {field} %zu\\n", offsetof({name}, {field}));')
    lines.append("return 0; }")
    src = tmp_path / "layout.c"
    src.write_text("\n".join(lines))
    exe = tmp_path / "layout"
    subprocess.run(["gcc", "-std=c99", "-I", str(ROOT / "lib"), str(src), "-o", str(exe)], check=True)
    c = {}
    for line in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.splitlines():
        name, field, value = line.split()
        c[(name, field)] = int(value)
    for name, cls in STRUCTS.items():
        assert C.sizeof(cls) == c[(name, ".sizeof")], name
        for field, _ in cls._fields_:
            assert getattr(cls, field).offset == c[(name, field)], (name, field)
