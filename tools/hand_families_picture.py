"""docs/pictures/hand-families.png: the four hand families (capsule and
skinned mesh, which the default database holds, and the validation-only
ellipsoid and WebXR hands), each as the back-of-hand camera sees it - flat hand and
half-closed hand - and from the thumb's side.

    python tools/hand_families_picture.py [OUT.png]
"""
import sys

import cv2
import numpy as np

from db_tools import ellipsoid_hand, hand_model as hm, mesh_hand, poses, render


class SideCamera:
    """A pinhole on the thumb's side of the hand, looking at it along -y:
    fingers to the left, the back of the hand up."""

    def __init__(self, width=480, height=320):
        self.width, self.height, self.model = width, height, None
        self.f = 1.1 * width
        self.cx, self.cy = width / 2, height / 2
        self.centre = np.array([-25.0, 230.0, -10.0])
        self.fwd = np.array([0.0, -1.0, 0.0])
        self.right = np.array([-1.0, 0.0, 0.0])
        self.down = np.cross(self.fwd, self.right)

    project = render.Camera.project


def label(img, text):
    cv2.putText(img, text, (12, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (255, 255, 255), 2, cv2.LINE_AA)
    return img


def main(out="docs/pictures/hand-families.png"):
    half = np.array([20, 25, 20, 20] + [45, 0, 50, 25] * 4, dtype=float)
    rows = []
    for name, shape in (("capsule", hm.HandShape()), ("skinned mesh (MakeHuman)", mesh_hand.MeshShape()),
                        ("ellipsoid (validation only)", ellipsoid_hand.EllipsoidShape()),
                        ("WebXR mesh (validation only)", mesh_hand.WebXRShape())):
        cells = []
        for pose, what in ((poses.FLAT_HAND, "flat"), (half, "half closed")):
            rgb, _ = render.render_frame(pose, shape, render.Camera(), "medium", "lab", 0.0)
            cells.append(label(cv2.resize(rgb, (480, 320), interpolation=cv2.INTER_AREA), f"{name}: {what}"))
        side, _ = render.render_frame(half, shape, SideCamera(), "medium", "lab", 0.0)
        cells.append(label(side, "from the thumb's side"))
        rows.append(np.concatenate(cells, axis=1))
    cv2.imwrite(out, cv2.cvtColor(np.concatenate(rows, axis=0), cv2.COLOR_RGB2BGR))
    print(out)


if __name__ == "__main__":
    main(*sys.argv[1:])
