"""docs/pictures/hand-model.png: the hand frame, the joints in their order
and the camera's place, drawn from db_tools' forward kinematics (the
conventions of docs/hand-model.md), for users reading that page.

    build/venv/bin/python tools/hand_model_picture.py docs/pictures/hand-model.png
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from db_tools import hand_model as hm  # noqa: E402

CAMERA = np.array([-55.0, 0.0, 60.0])
LOOK = np.array([np.cos(np.radians(40)), 0.0, -np.sin(np.radians(40))])


def chain(ax, pts, i, j, **kw):
    p = np.array(pts)
    ax.plot(p[:, i], p[:, j], "-o", ms=4, **kw)


def draw(path):
    flat = np.zeros(20)
    flat[1] = 15.0  # the calibration's flat hand: thumb_cmc_abd 15
    bent = flat.copy()
    bent[4:8] = [40, 0, 60, 30]  # index: MCP, abduction, PIP, DIP flexed
    fig, (top, side) = plt.subplots(1, 2, figsize=(12, 5.6))
    fk = hm.forward_kinematics(flat)
    for name, pts in fk.items():
        chain(top, pts, 0, 1, color="tab:blue" if name != "thumb" else "tab:orange")
    labels = {"thumb": (0, 2, 3), "index": (4, 6, 7), "middle": (8, 10, 11), "ring": (12, 14, 15),
              "little": (16, 18, 19)}
    for name, (a, b, c) in labels.items():
        pts = fk[name]
        for k, p in zip((a, b, c), pts[:3]):
            top.annotate(f"{k}" + (f",{k + 1}" if (k == a and name != "thumb") or (name == "thumb" and k == 0)
                                   else ""), p[:2], textcoords="offset points", xytext=(4, 5), fontsize=8)
    top.add_patch(plt.Rectangle((-65, -42), 65, 70, color="0.85", zorder=0))
    top.text(-62, -39, "palm", fontsize=8)
    x0, y0 = 45, -62
    top.annotate("", (x0 + 25, y0), (x0, y0), arrowprops=dict(arrowstyle="->"))
    top.annotate("", (x0, y0 + 25), (x0, y0), arrowprops=dict(arrowstyle="->"))
    top.text(x0 + 27, y0 - 2, "+x", fontsize=9)
    top.text(x0 + 2, y0 + 27, "+y", fontsize=9)
    top.text(-62, 95, "+x distal (to the fingertips), +y radial (to the thumb), +z dorsal", fontsize=8)
    top.plot([CAMERA[0]], [CAMERA[1]], "k^", ms=10)
    top.text(CAMERA[0] + 3, CAMERA[1] - 7, "camera (above)", fontsize=9)
    top.plot([0], [0], "r+", ms=14)
    top.text(2, -6, "origin: middle MCP", fontsize=8, color="r")
    top.set_title("right hand seen from the back (+z towards you), flat:\n"
                  "joint numbers as in the joint table (MCP carries flex and abduction)")
    top.set_xlabel("x (mm)")
    top.set_ylabel("y (mm)")
    top.set_aspect("equal")
    top.set_xlim(-70, 100)
    top.set_ylim(-70, 100)
    for pose, col, lab in ((flat, "tab:blue", "index straight (0)"), (bent, "tab:green",
                                                                        "index flexed: MCP 40, PIP 60, DIP 30")):
        chain(side, hm.forward_kinematics(pose)["index"], 0, 2, color=col, label=lab)
    side.plot([CAMERA[0]], [CAMERA[2]], "k^", ms=10)
    end = CAMERA + 45 * LOOK
    side.annotate("", end[[0, 2]], CAMERA[[0, 2]], arrowprops=dict(arrowstyle="->", color="k"))
    side.text(CAMERA[0] + 3, CAMERA[2] + 4, "camera at (-55, 0, 60), looking 40 deg down", fontsize=9)
    side.add_patch(plt.Rectangle((-65, -16), 65, 25, color="0.85", zorder=0))
    side.text(-62, -12, "palm (back of the hand on top, +z)", fontsize=8)
    side.set_title("side view from the thumb side: flexion is positive,\nthe tip moves towards the palm (-z)")
    side.set_xlabel("x (mm)")
    side.set_ylabel("z (mm)")
    side.set_aspect("equal")
    side.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


if __name__ == "__main__":
    draw(sys.argv[1] if len(sys.argv) > 1 else "docs/pictures/hand-model.png")
