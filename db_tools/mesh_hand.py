"""A skinned human hand: the MakeHuman project's right hand (its base mesh,
skeleton and skin weights, CC0; db_tools/meshes/makehuman-hand), posed by
the 20 angles of docs/hand-model.md and shaped by a MeshShape; or, the
same way, the WebXR Input Profiles' generic right hand (MIT;
db_tools/meshes/webxr-hand) shaped by a WebXRShape, a family used only to
validate.

Kinematics: the spec's (hand_model.forward_kinematics), on the mesh's own
skeleton: its knuckles, its bone lengths and its thumb's CMC joint, each
changed by the shape. The fingers' rest fans and the thumb's 45 and 50
degrees are the spec's, so a pose means the same finger directions on
every hand family.

Skinning: linear blend (each vertex the weighted sum of its bones'
transforms, with the mesh's own weights). Dual-quaternion skinning keeps a
twisted joint's volume, but a finger's joints bend about one axis and the
thumb's twist is fixed, so linear blend's candy-wrapper loss does not
arise; what it does lose - the inner side of a knuckle bent far thins -
is where the back-of-hand camera's view is hidden by the finger itself. And
linear blend is one matrix product a frame, which keeps the database's
build within its time.

Each bone's transform maps its rest frame (head, direction, flexion axis)
to its posed frame, scaled along the bone by the shape's length and across
it by the shape's thickness; the palm (wrist and metacarpals) is fixed in
H and scaled by the palm's length, breadth and thickness.

Rendering: the mesh's triangles, rasterized by OpenCV (a silhouette: the
union of the triangles facing the camera; a frame: every facing triangle
in depth order, far to near, Lambert-shaded).
"""
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np

from . import hand_model as hm

MESHES = Path(__file__).resolve().parent / "meshes"
MESH = MESHES / "makehuman-hand" / "hand.npz"
# the meshes this module poses: a family's name -> its directory under
# meshes/ (each a hand.npz of one layout: tools/extract_hand_mesh.py)
MESH_DIRS = {"mesh": "makehuman-hand", "webxr": "webxr-hand"}
CHAINS = ["thumb"] + hm.FINGERS  # the mesh's joint rows, in the file's order
FANS = [hm.FINGER_TABLE[f][1] for f in hm.FINGERS]
SUB = 4  # sub-pixel bits of the rasterizer
LIGHT = np.array([0.3, 0.2, 1.0]) / np.linalg.norm([0.3, 0.2, 1.0])  # from above the back of the hand, in H


@lru_cache(maxsize=4)
def mesh(family="mesh"):
    """A vendored hand (MESH_DIRS: the MakeHuman hand, or the WebXR generic
    hand of family 'webxr'): vertices (V, 3) in H (mm), triangles (T, 3),
    weights (V, 16) over bones (palm, thumb1-3, index1-3, ... little1-3),
    joints (5, 4, 3): thumb CMC, MCP, IP, tip; each finger MCP, PIP, DIP, tip."""
    d = np.load(MESHES / MESH_DIRS[family] / "hand.npz")
    v, t, w, j = (d[k].astype(float) if k != "triangles" else d[k] for k in ("vertices", "triangles", "weights",
                                                                              "joints"))
    # which part each triangle belongs to: its corners' heaviest bone (0 palm)
    bone = np.argmax(w, axis=1)
    part = np.where(bone == 0, -1, (bone - 1) // 3)[t]
    tri_part = np.array([np.bincount(p + 1, minlength=6).argmax() - 1 for p in part])
    return v, t, w, j, tri_part


@dataclass
class MeshShape:
    """The mesh hand's shape. scale: overall (1 is the mesh's own hand,
    about 185 mm long); length: per bone, fingers index..little then the
    thumb (rows), proximal to distal; thickness: per finger in the same
    order; palm: length, breadth and thickness; knuckle_back: the fingers'
    MCP pivots this many mm proximal of the mesh's (which sit at the finger
    web), the proximal phalanges that much longer; thumb_cmc: the thumb's
    CMC joint moved by (dx, dy, dz) mm; thumb_spread and thumb_pronation:
    degrees added to the spec's 45 and 50."""
    name: str = "mesh"
    scale: float = 1.0
    length: np.ndarray = field(default_factory=lambda: np.ones((5, 3)))
    thickness: np.ndarray = field(default_factory=lambda: np.ones(5))
    palm_length: float = 1.0
    palm_breadth: float = 1.0
    palm_thickness: float = 1.0
    knuckle_back: float = 0.0
    thumb_cmc: tuple = (0.0, 0.0, 0.0)
    thumb_spread: float = 0.0
    thumb_pronation: float = 0.0
    left: bool = False
    family = "mesh"

    def describe(self):
        return (f"{self.name}: mesh x{self.scale:.3f}, lengths x{self.length.mean():.3f} (min "
                f"{self.length.min():.3f}, max {self.length.max():.3f}), thickness x{self.thickness.mean():.3f}, "
                f"palm {self.palm_length:.3f} x {self.palm_breadth:.3f} x {self.palm_thickness:.3f}, knuckles "
                f"-{self.knuckle_back:.1f} mm, thumb CMC {tuple(round(float(c), 1) for c in self.thumb_cmc)} mm "
                f"{self.thumb_spread:+.1f}/{self.thumb_pronation:+.1f} deg{', left' if self.left else ''}")


@dataclass
class WebXRShape(MeshShape):
    """The same shape space on the WebXR generic hand (MESH_DIRS['webxr']:
    its own mesh, skeleton and weights, about 189 mm from the wrist to the
    middle fingertip): a family of its own, for validation only."""
    name: str = "webxr"
    family = "webxr"


def _palm_scale(shape):
    return np.array([shape.palm_length, shape.palm_breadth, shape.palm_thickness])


@lru_cache(maxsize=64)
def _rest(knuckle_back=0.0, family="mesh"):
    """Each moving bone's rest frame on the mesh's skeleton (the mesh's own
    coordinates), thumb then index..little, proximal first: (head, R0,
    length), R0's columns the bone's direction, its flexion axis and their
    cross product. knuckle_back: the fingers' MCP pivots that many mm
    proximal of the mesh's; family: which mesh (MESH_DIRS)."""
    _, _, _, j, _ = mesh(family)
    j = j.copy()
    j[1:, 0, 0] -= knuckle_back
    out = []
    d_thumb = (j[0, 1] - j[0, 0]) / np.linalg.norm(j[0, 1] - j[0, 0])
    _, k_thumb = _thumb_axes(d_thumb, 50.0)
    for c in range(5):
        for i in range(3):
            d = j[c, i + 1] - j[c, i]
            length = float(np.linalg.norm(d))
            d = d / length
            out.append((j[c, i], _frame(d, k_thumb if c == 0 else np.cross([0.0, 0.0, 1.0], d)), length))
    return out


def _frame(d, ax):
    """Columns d, ax made orthogonal to d and unit, and d x ax."""
    ax = ax - (ax @ d) * d
    ax = ax / np.linalg.norm(ax)
    return np.stack([d, ax, np.cross(d, ax)], axis=1)


def skeleton(shape):
    """The shape's skeleton at rest, before the overall scale: finger MCPs
    (4, 3), bone lengths (5, 3) (fingers index..little, then the thumb),
    the thumb's CMC (3,)."""
    rest = _rest(float(shape.knuckle_back), shape.family)
    ps = _palm_scale(shape)
    mcp = np.array([rest[3 * c][0] * ps for c in range(1, 5)])
    lengths = np.array([[rest[3 * c + i][2] for i in range(3)] for c in (1, 2, 3, 4, 0)]) * shape.length
    cmc = rest[0][0] * ps + np.asarray(shape.thumb_cmc, dtype=float)
    return mcp, lengths, cmc


def _thumb_axes(d, pronation):
    """The spec's thumb: its flexion direction q and axis k for a metacarpal along d."""
    s = np.cross([0.0, 0.0, 1.0], d)
    s /= np.linalg.norm(s)
    n = np.cross(s, d)
    n /= np.linalg.norm(n)
    q = np.cos(np.radians(pronation)) * n - np.sin(np.radians(pronation)) * s
    return q, np.cross(d, q)


def kinematics(pose, shape=None):
    """Joint positions in H (mm), right hand, as hand_model.forward_kinematics
    computes them, on this shape's skeleton; and each moving bone's posed
    frame: {part: [(head, direction, flexion axis), x3]}."""
    shape = shape or MeshShape()
    mcp, lengths, cmc = skeleton(shape)
    return chain_kinematics(pose, mcp, lengths, cmc, shape.scale, shape.thumb_spread, shape.thumb_pronation)


def chain_kinematics(pose, mcp, lengths, cmc, s=1.0, thumb_spread=0.0, thumb_pronation=0.0):
    """The spec's kinematics on any skeleton: finger MCPs (4, 3), bone
    lengths (5, 3) (fingers, then the thumb), the thumb's CMC; everything
    scaled by s about the origin. A turn of d by t about an axis at right
    angles to it is d cos t + (axis x d) sin t: a finger's axis x d is -z,
    the thumb's is q."""
    p = np.radians(hm.clamp_pose(pose))
    out, frames = {}, {}
    a, b = p[1], np.radians(45.0 + thumb_spread) - p[0]
    d = np.array([np.cos(a) * np.cos(b), np.cos(a) * np.sin(b), -np.sin(a)])
    q, k = _thumb_axes(d, 50.0 + thumb_pronation)
    t1, t2 = p[2], p[2] + p[3]
    dirs = [d, d * np.cos(t1) + q * np.sin(t1), d * np.cos(t2) + q * np.sin(t2)]
    pts = [s * cmc]
    for i in range(3):
        pts.append(pts[-1] + s * lengths[4, i] * dirs[i])
    out["thumb"], frames["thumb"] = pts, [(pts[i], dirs[i], k) for i in range(3)]
    down = np.array([0.0, 0.0, -1.0])
    for f, name in enumerate(hm.FINGERS):
        mcp_flex, abd, pip, dip = p[4 + 4 * f: 8 + 4 * f]
        fan = np.radians(FANS[f]) + abd
        d0 = np.array([np.cos(fan), np.sin(fan), 0.0])
        lat = np.array([-np.sin(fan), np.cos(fan), 0.0])
        dirs = [d0 * np.cos(t) + down * np.sin(t) for t in (mcp_flex, mcp_flex + pip, mcp_flex + pip + dip)]
        pts = [s * mcp[f]]
        for i in range(3):
            pts.append(pts[-1] + s * lengths[f, i] * dirs[i])
        out[name], frames[name] = pts, [(pts[i], dirs[i], lat) for i in range(3)]
    return out, frames


def forward_kinematics(pose, shape=None):
    """Joint positions in H (mm), as hand_model.forward_kinematics's (a
    left hand's with y negated)."""
    out, _ = kinematics(pose, shape)
    if shape is not None and shape.left:
        out = {k: [v * [1, -1, 1] for v in pts] for k, pts in out.items()}
    return out


def bone_transforms(pose, shape):
    """Each bone's affine map, rest mesh to posed hand: A (16, 3, 3), t (16, 3)."""
    _, frames = kinematics(pose, shape)
    _, lengths, _ = skeleton(shape)
    s = shape.scale
    A = np.zeros((16, 3, 3))
    t = np.zeros((16, 3))
    A[0] = s * np.diag(_palm_scale(shape))  # the palm is fixed in H
    rest = _rest(float(shape.knuckle_back), shape.family)
    for c, part in enumerate(CHAINS):
        row = 4 if c == 0 else c - 1  # lengths and thickness: fingers first, then the thumb
        for i in range(3):
            h0, R0, l0 = rest[3 * c + i]
            head, d, ax = frames[part][i]
            S = np.diag([s * lengths[row, i] / l0, s * shape.thickness[row], s * shape.thickness[row]])
            A[1 + 3 * c + i] = _frame(d, ax) @ S @ R0.T
            t[1 + 3 * c + i] = head - A[1 + 3 * c + i] @ h0
    return A, t


def posed_vertices(pose, shape=None):
    """The mesh's vertices (V, 3) in H (mm), posed and shaped by linear
    blend skinning (a left hand: the mirror image, y negated)."""
    shape = shape or MeshShape()
    v, _, w, _, _ = mesh(shape.family)
    A, t = bone_transforms(pose, shape)
    out = ((w @ A.reshape(16, 9)).reshape(-1, 3, 3) @ v[:, :, None])[:, :, 0] + w @ t
    if shape.left:
        out = out * [1, -1, 1]
    return out


def _facing(uv, tris, left):
    """Triangles whose projection turns clockwise in the image (y down):
    the mesh's outward side towards the camera; a mirrored hand's turn the
    other way."""
    a, b, c = uv[tris[:, 0]], uv[tris[:, 1]], uv[tris[:, 2]]
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    return cross < 0 if not left else cross > 0


def rasterize_silhouette(verts, tris, cam, left=False, keep=None):
    """Bool (height, width): the union of the triangles (T, 3) of the
    vertices (V, 3) in H that face the pinhole Camera cam (render's), and
    lie in front of it; keep: (T,) which triangles may be drawn."""
    uv, z = cam.project(verts)
    with np.errstate(invalid="ignore"):  # behind the camera: not drawn
        ok = np.all(z[tris] > 1.0, axis=1) & _facing(uv, tris, left)
    if keep is not None:
        ok &= keep
    img = np.zeros((cam.height, cam.width), dtype=np.uint8)
    # pixel centres at +0.5 (render's convention), fixed point for OpenCV
    pts = np.rint((uv[tris[ok]] - 0.5) * (1 << SUB)).astype(np.int32)
    for tri in pts:
        cv2.fillConvexPoly(img, tri, 1, lineType=cv2.LINE_8, shift=SUB)
    return img.astype(bool)


def rasterize_shaded(verts, tris, cam, left=False):
    """(silhouette, shade): the facing triangles drawn far to near, each
    with its Lambert brightness (0.35 ambient + 0.65 of the cosine to a
    light above the back of the hand)."""
    uv, z = cam.project(verts)
    with np.errstate(invalid="ignore"):  # behind the camera: not drawn
        ok = np.all(z[tris] > 1.0, axis=1) & _facing(uv, tris, left)
    tk = tris[ok]
    n = np.cross(verts[tk[:, 1]] - verts[tk[:, 0]], verts[tk[:, 2]] - verts[tk[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-9)
    if left:  # a mirrored mesh's triangles turn the other way: their normals too
        n = -n
    bright = 0.35 + 0.65 * np.clip(n @ (LIGHT * [1, -1, 1] if left else LIGHT), 0, 1)
    pts = np.rint((uv[tk] - 0.5) * (1 << SUB)).astype(np.int32)
    shade = np.zeros((cam.height, cam.width), dtype=np.float32)
    mask = np.zeros((cam.height, cam.width), dtype=np.uint8)
    for i in np.argsort(-z[tk].mean(axis=1)):
        cv2.fillConvexPoly(shade, pts[i], float(bright[i]), lineType=cv2.LINE_8, shift=SUB)
        cv2.fillConvexPoly(mask, pts[i], 1, lineType=cv2.LINE_8, shift=SUB)
    return mask.astype(bool), shade


def surface(pose, shape):
    """(vertices, triangles, each triangle's part: -1 palm, else an index of
    render.PARTS) of this hand posed."""
    _, tris, _, _, tri_part = mesh(shape.family)
    return posed_vertices(pose, shape), tris, tri_part


# The draws' spreads (docs/accuracy.md, "Hand families"): adult hand
# breadth varies by about 6 % (SD 5 mm on 85), each bone a few per cent
# about the hand's proportion, as the capsule hands' do.
def sample(rng, name="mesh", size=None, family="mesh"):
    """A plausible adult hand of a mesh family ('mesh', 'webxr'): overall
    size (default drawn: x0.88..1.12 of the mesh's own), then its own
    proportions."""
    scale = float(size if size is not None else rng.uniform(0.88, 1.12))
    cls = WebXRShape if family == "webxr" else MeshShape
    return cls(name, scale, 1 + rng.normal(0, 0.04, (5, 3)), 1 + rng.normal(0, 0.07, 5),
               1 + rng.normal(0, 0.03), 1 + rng.normal(0, 0.04), 1 + rng.normal(0, 0.08),
               float(rng.uniform(0, 8)), tuple(rng.normal(0, 4, 3)), float(rng.normal(0, 4)),
               float(rng.normal(0, 5)))
