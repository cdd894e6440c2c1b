"""The hand families (docs/accuracy.md, "Hand families"): each skinned mesh
hand (MakeHuman's, WebXR's) follows the spec's kinematics on its own
skeleton, its skin follows its bones, its licence travels with it, and
every family renders every part."""
from pathlib import Path

import numpy as np
import pytest

from db_tools import build, ellipsoid_hand, hand_model as hm, mesh_hand, poses, render

MESH_DIR = Path(mesh_hand.MESH).parent
MESHES = ["mesh", "webxr"]


def shape_of(family, **kw):
    return (mesh_hand.WebXRShape if family == "webxr" else mesh_hand.MeshShape)(**kw)
FIST = np.array([35, 15, 35, 40] + [80, 0, 95, 60] * 4, dtype=float)


def random_poses(n, seed=5):
    rng = np.random.default_rng(seed)
    return [rng.uniform(hm.LOW, hm.HIGH) for _ in range(n)]


def reference_joints(pose, mcp, lengths, cmc, spread=0.0, pronation=0.0, scale=1.0):
    """docs/hand-model.md's kinematics written out with rotation matrices
    (hand_model.rot), on a given skeleton: the obviously correct reference."""
    p = hm.clamp_pose(pose)
    out = {}
    a, b = np.radians(p[1]), np.radians(45.0 + spread - p[0])
    d = np.array([np.cos(a) * np.cos(b), np.cos(a) * np.sin(b), -np.sin(a)])
    s = np.cross([0.0, 0.0, 1.0], d)
    s /= np.linalg.norm(s)
    n = np.cross(s, d)
    n /= np.linalg.norm(n)
    q = np.cos(np.radians(50 + pronation)) * n - np.sin(np.radians(50 + pronation)) * s
    k = np.cross(d, q)
    j1 = cmc + lengths[4, 0] * d
    j2 = j1 + lengths[4, 1] * (hm.rot(k, p[2]) @ d)
    out["thumb"] = [cmc, j1, j2, j2 + lengths[4, 2] * (hm.rot(k, p[2] + p[3]) @ d)]
    for f, name in enumerate(hm.FINGERS):
        flex, abd, pip, dip = p[4 + 4 * f:8 + 4 * f]
        turn = hm.rot(np.array([0.0, 0.0, 1.0]), hm.FINGER_TABLE[name][1] + abd)
        d0, lat = turn @ [1.0, 0.0, 0.0], turn @ [0.0, 1.0, 0.0]
        pts = [mcp[f]]
        for i, t in enumerate((flex, flex + pip, flex + pip + dip)):
            pts.append(pts[-1] + lengths[f, i] * (hm.rot(lat, t) @ d0))
        out[name] = pts
    return {name: [scale * x for x in v] for name, v in out.items()}


def test_the_mesh_and_its_licence_are_vendored_together():
    licence = (MESH_DIR / "LICENSE.md").read_text()
    assert "CC0 1.0 Universal" in licence
    readme = (MESH_DIR / "README.md").read_text()
    assert "makehumancommunity/makehuman" in readme and "a8bc2d54ff0ac92e78ff71431b1023eda42bf482" in readme
    v, t, w, j, part = mesh_hand.mesh()
    assert v.shape[1] == 3 and t.max() < len(v) and np.allclose(w.sum(axis=1), 1, atol=1e-5)
    assert j.shape == (5, 4, 3) and set(part) == {-1, 0, 1, 2, 3, 4}


def test_the_webxr_hand_and_its_licence_are_vendored_together():
    d = Path(mesh_hand.MESHES) / mesh_hand.MESH_DIRS["webxr"]
    licence = (d / "LICENSE.md").read_text()
    assert "MIT License" in licence and "Copyright (c) 2019 Amazon" in licence
    readme = (d / "README.md").read_text()
    assert "immersive-web/webxr-input-profiles" in readme and "64682b21" in readme
    v, t, w, j, part = mesh_hand.mesh("webxr")
    assert v.shape[1] == 3 and t.max() < len(v) and np.allclose(w.sum(axis=1), 1, atol=1e-5)
    assert j.shape == (5, 4, 3) and set(part) == {-1, 0, 1, 2, 3, 4}
    # in H: the middle knuckle at the origin, the fingers along +x, the index towards +y, the thumb palmar
    assert np.allclose(j[2, 0], 0, atol=1e-4) and np.all(j[1:, 3, 0] > 40)
    assert j[1, 0, 1] > 15 > -15 > j[4, 0, 1] and j[0, 3, 2] < -20


def test_chain_kinematics_on_the_capsule_skeleton_is_hand_model_forward_kinematics():
    mcp = np.array([hm.FINGER_TABLE[f][0] for f in hm.FINGERS])
    lengths = np.array([hm.FINGER_TABLE[f][2] for f in hm.FINGERS] + [hm.THUMB_LENGTHS])
    for pose in random_poses(20):
        got, _ = mesh_hand.chain_kinematics(pose, mcp, lengths, np.array(hm.THUMB_CMC))
        want = hm.forward_kinematics(pose)
        for name in want:
            assert np.allclose(np.array(got[name]), np.array(want[name]), atol=1e-9), name


@pytest.mark.parametrize("family", MESHES)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mesh_skeleton_follows_the_spec_kinematics_for_its_own_bones(seed, family):
    shape = mesh_hand.sample(np.random.default_rng(seed), family=family)
    assert shape.family == family
    mcp, lengths, cmc = mesh_hand.skeleton(shape)
    for pose in random_poses(10, seed):
        got = mesh_hand.forward_kinematics(pose, shape)
        want = reference_joints(pose, mcp, lengths, cmc, shape.thumb_spread, shape.thumb_pronation, shape.scale)
        for name in want:  # within 1e-9 mm: the same kinematics, not a look-alike
            assert np.allclose(np.array(got[name]), np.array(want[name]), atol=1e-9), name
        # the shape's own bone lengths, whatever the pose
        for f, name in enumerate(hm.FINGERS + ["thumb"]):
            seg = np.linalg.norm(np.diff(np.array(got[name]), axis=0), axis=1)
            assert np.allclose(seg, shape.scale * lengths[f], atol=1e-9)


@pytest.mark.parametrize("family", MESHES)
def test_flexion_is_positive_towards_the_palm_and_abduction_towards_the_thumb(family):
    shape = shape_of(family)
    zero = mesh_hand.forward_kinematics(np.zeros(20), shape)
    flexed = np.zeros(20)
    flexed[4] = 40  # index MCP flexion
    tip = mesh_hand.forward_kinematics(flexed, shape)["index"][3]
    assert tip[2] < zero["index"][3][2] - 20
    spread = np.zeros(20)
    spread[5] = 15  # index MCP abduction
    assert mesh_hand.forward_kinematics(spread, shape)["index"][3][1] > zero["index"][3][1] + 10


@pytest.mark.parametrize("family", MESHES)
def test_a_vertex_skinned_to_one_bone_moves_with_that_bone(family):
    """A vertex wholly weighted to a bone keeps its place in that bone's
    frame (head, direction, flexion axis), whatever the pose."""
    shape = shape_of(family)
    v, _, w, _, _ = mesh_hand.mesh(family)
    rest_frames = mesh_hand._rest(0.0, family)
    moved = 0
    for pose in random_poses(5):
        posed = mesh_hand.posed_vertices(pose, shape)
        _, frames = mesh_hand.kinematics(pose, shape)
        for c, part in enumerate(mesh_hand.CHAINS):
            for i in range(3):
                only = np.nonzero(w[:, 1 + 3 * c + i] > 0.9999)[0]
                if not len(only):
                    continue
                h0, R0, _ = rest_frames[3 * c + i]
                head, d, ax = frames[part][i]
                local_rest = (v[only] - h0) @ R0
                local_posed = (posed[only] - head) @ mesh_hand._frame(d, ax)
                assert np.allclose(local_rest, local_posed, atol=1e-6), (part, i)
                moved += len(only)
    assert moved > 100  # the mesh has vertices wholly on its bones to check


@pytest.mark.parametrize("family", MESHES)
def test_the_palm_is_fixed_in_the_hand_frame(family):
    shape = shape_of(family)
    v, _, w, _, _ = mesh_hand.mesh(family)
    palm = w[:, 0] > 0.9999
    assert palm.sum() > 50
    for pose in random_poses(3):
        assert np.allclose(mesh_hand.posed_vertices(pose, shape)[palm], v[palm], atol=1e-9)


@pytest.mark.parametrize("family", MESHES)
def test_a_larger_hand_is_larger_by_its_scale(family):
    small, large = shape_of(family, scale=0.9), shape_of(family, scale=1.1)
    a = mesh_hand.posed_vertices(FIST, small)
    b = mesh_hand.posed_vertices(FIST, large)
    assert np.allclose(b / 1.1, a / 0.9, atol=1e-9)


@pytest.mark.parametrize("shape", [hm.HandShape(), mesh_hand.MeshShape(), ellipsoid_hand.EllipsoidShape(),
                                   mesh_hand.WebXRShape()], ids=["capsule", "mesh", "ellipsoid", "webxr"])
def test_every_family_shows_every_part_of_the_flat_hand(shape):
    cam = render.Camera()
    whole = render.render_silhouette(poses.FLAT_HAND, shape, cam)
    assert 0.2 < whole.mean() < 0.7
    for part in render.PARTS:
        alone = render.render_silhouette(poses.FLAT_HAND, shape, cam, part)
        assert alone.sum() > 500, part
        assert (alone & ~whole).sum() == 0, part  # a part is inside the whole hand's silhouette


@pytest.mark.parametrize("family", ["mesh", "ellipsoid", "webxr"])
def test_a_left_hand_is_the_mirror_image(family):
    def draw():
        rng = np.random.default_rng(4)
        return ellipsoid_hand.sample(rng) if family == "ellipsoid" else mesh_hand.sample(rng, family=family)
    right, left = draw(), draw()
    left.left = True
    cam = render.Camera()  # on the hand's mid-plane: a mirrored hand is the mirrored image
    for pose in (poses.FLAT_HAND, FIST):
        r = render.render_silhouette(pose, right, cam)
        m = render.render_silhouette(pose, left, cam)[:, ::-1]
        assert (r ^ m).sum() < 0.01 * r.sum()


def test_shaded_frames_are_lit_from_above_the_back_of_the_hand():
    rgb, sil = render.render_frame(poses.FLAT_HAND, mesh_hand.MeshShape(), render.Camera(), "light", "lab", 0.0)
    hand = rgb[sil].astype(float).mean(axis=1)
    assert hand.std() > 3  # Lambert shading, not one flat colour
    assert sil.sum() == render.render_silhouette(poses.FLAT_HAND, mesh_hand.MeshShape(), render.Camera()).sum()


def test_database_shapes_per_family():
    assert [s.family for s in build.shapes(3, family="mesh")] == ["mesh"] * 3
    mix = build.shapes(3, family="mix")
    assert [s.family for s in mix] == ["capsule"] * 3 + ["mesh"] * 3
    sizes = [s.scale for s in build.shapes(3, family="mesh")]
    assert sizes == sorted(sizes) and sizes[0] < 0.9 < 1.1 < sizes[-1]
    with pytest.raises(ValueError, match="no hand family"):
        build.shapes(3, family="ellipsoid")  # validation only: never in a database
