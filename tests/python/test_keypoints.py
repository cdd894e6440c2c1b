"""db_tools.keypoints: the 21 retargeting keypoints from our joint angles
keep the hand's distances and angles, and sit in MANO's wrist frame."""
import numpy as np

from db_tools import hand_model as hm
from db_tools import keypoints as kpm

RNG = np.random.default_rng(21)


def random_pose():
    lo = np.array([-10, 0, 0, 0] + [-10, -20, 0, 0] * 4, float)
    hi = np.array([60, 60, 60, 80] + [90, 20, 110, 80] * 4, float)
    return RNG.uniform(lo, hi)


def angle(a, b, c):
    """Degrees between a->b and b->c: the flexion at b."""
    u, v = b - a, c - b
    return np.degrees(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1)))


def test_distances_and_flexions_survive_the_conversion():
    for _ in range(200):
        pose = random_pose()
        shape = hm.HandShape.uniform("s", RNG.uniform(0.85, 1.15), left=bool(RNG.integers(2)))
        kp = kpm.keypoints(pose, shape)
        h = kpm.keypoints_h(pose, shape) / 1000.0
        d_kp = np.linalg.norm(kp[:, None] - kp[None], axis=2)
        d_h = np.linalg.norm(h[:, None] - h[None], axis=2)
        np.testing.assert_allclose(d_kp, d_h, atol=1e-12)  # a rigid turn, in metres
        p = hm.clamp_pose(pose)
        # PIP and DIP flexion of each finger, IP of the thumb: the angle between its bones
        for f in range(4):
            mcp, pip, dip, tip = kp[5 + 4 * f: 9 + 4 * f]
            assert abs(angle(mcp, pip, dip) - p[6 + 4 * f]) < 1e-6
            assert abs(angle(pip, dip, tip) - p[7 + 4 * f]) < 1e-6
        assert abs(angle(kp[2], kp[3], kp[4]) - p[3]) < 1e-6
        # the fingertips' distances from the wrist, as the kinematics gives them
        fk = hm.forward_kinematics(pose, shape)
        wrist = kpm.keypoints_h(pose, shape)[0]
        for i, name in zip((4, 8, 12, 16, 20), ("thumb", "index", "middle", "ring", "little")):
            assert abs(np.linalg.norm(kp[i]) * 1000 - np.linalg.norm(fk[name][3] - wrist)) < 1e-9


def test_the_frame_is_manos():
    flat = np.zeros(20)
    kp = kpm.keypoints(flat)
    assert np.allclose(kp[0], 0)
    assert kp[12][2] > 0.1                        # the middle fingertip lies distal (+z), 15 cm out
    assert abs(kp[12][0]) < 1e-9 and abs(kp[12][1]) < 1e-9  # straight along the middle metacarpal
    assert kp[5][1] > 0 > kp[17][1]               # the index MCP radial (+y), the little MCP ulnar
    curled = np.zeros(20)
    curled[[4, 6, 7]] = 90, 90, 45                # the index curled: its tip goes palmar (+x)
    assert kpm.keypoints(curled)[8][0] > 0.02
    left = kpm.keypoints(flat, hm.HandShape.uniform("l", 1.0, left=True))
    assert left[5][1] < 0 < left[17][1]           # mirrored: the frame follows dex-retargeting's left matrix
    # the fitted frame of the spec's hand: x proximal (-x_H), the normal dorsal (+z_H), z radial (+y_H)
    np.testing.assert_allclose(kpm.wrist_frame(kpm.keypoints_h(flat) - kpm.keypoints_h(flat)[0]),
                               np.array([[-1, 0, 0], [0, 0, 1], [0, 1, 0]]).T, atol=1e-12)
