"""The 21 hand keypoints robot-hand retargeting takes (MediaPipe's and
MANO's order), from our joint angles: the spec's forward kinematics
(db_tools.hand_model) of any pose and hand shape, in metres, in the wrist
frame dex-retargeting computes from such points.

Order: 0 wrist; 1-4 thumb CMC, MCP, IP, tip; 5-8 index MCP, PIP, DIP, tip;
9-12 middle; 13-16 ring; 17-20 little. Our kinematics has every one of
them but the wrist; the wrist is put on the middle metacarpal's line at the
palm's proximal edge, (-65 mm x palm length, 0, 0) in H - the base of the
third metacarpal.

The frame: dex-retargeting (its vector-retargeting example) takes the
keypoints relative to the wrist, fits the plane of the wrist, the index
MCP and the middle MCP, takes x from the middle MCP to the wrist within
that plane, z across it towards the index MCP and y the plane's normal,
and then turns that frame by a fixed matrix per hand into MANO's
convention. `wrist_frame` does the same on our points; for the spec's hand
the three points lie in H's z = 0 plane with the wrist on the x axis, so
the result is exact and simple: MANO x = palmar (-z_H), y = radial (+y_H),
z = distal (+x_H) for a right hand.
"""
import numpy as np

from . import hand_model as hm

WRIST_X = -65.0  # mm, the palm's proximal edge (spec: the palm slab from x = -65 to 0)

# dex-retargeting's fixed turns from the fitted wrist frame to MANO's, per hand
TO_MANO = {"right": np.array([[0, 0, -1], [-1, 0, 0], [0, 1, 0]], float),
           "left": np.array([[0, 0, -1], [1, 0, 0], [0, -1, 0]], float)}


def keypoints_h(pose, shape=None):
    """(21, 3) keypoints in H, mm, in MediaPipe's order."""
    shape = shape or hm.HandShape()
    fk = hm.forward_kinematics(pose, shape)
    wrist = np.array([WRIST_X * shape.palm_length, 0.0, 0.0])
    if shape.left:
        wrist = wrist * [1, -1, 1]
    pts = [wrist] + list(fk["thumb"])
    for name in ("index", "middle", "ring", "little"):
        pts += list(fk[name])
    return np.array(pts)


def wrist_frame(kp):
    """The wrist's orientation from keypoints relative to the wrist (21, 3):
    columns x (middle MCP to wrist, in the plane of wrist, index MCP and
    middle MCP), the plane's normal, and z (across, towards the index MCP),
    as dex-retargeting estimates it."""
    p = kp[[0, 5, 9]]
    toward_wrist = p[0] - p[2]
    centred = p - p.mean(axis=0)
    normal = np.linalg.svd(centred)[2][2]
    x = toward_wrist - (toward_wrist @ normal) * normal
    x /= np.linalg.norm(x)
    z = np.cross(x, normal)
    if z @ (p[1] - p[2]) < 0:  # z points from the middle towards the index finger
        normal, z = -normal, -z
    return np.stack([x, normal, z], axis=1)


def keypoints(pose, shape=None):
    """(21, 3) keypoints in metres in the MANO wrist frame, as
    dex-retargeting's retargeting expects them."""
    shape = shape or hm.HandShape()
    kp = keypoints_h(pose, shape) / 1000.0
    kp = kp - kp[0]
    return kp @ wrist_frame(kp) @ TO_MANO["left" if shape.left else "right"]
