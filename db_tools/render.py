"""The back-of-hand camera of docs/hand-model.md and a renderer of
hand silhouettes and test frames.

Camera: pinhole, 720 x 480, 90 deg horizontal field of view, principal
point at the centre; default mount at (-55, 0, 60) in H looking along
f = (cos 40, 0, -sin 40); image right is -y, image down is f x right. A
Mount shifts and tilts that, as a device worn a little off would.

Silhouettes: every capsule is drawn as spheres spaced at most half their
radius apart along its axis, each sphere as the disc of its projected
outline (radius f r / sqrt(z^2 - r^2)); the palm is a grid of spheres.
Numpy, one bounding box per disc.
"""
import math
from dataclasses import dataclass

import numpy as np

from . import ellipsoid_hand, mesh_hand, spec
from . import hand_model as hm
from .inputs import read_ppm  # noqa: F401  (render.read_ppm: frames are read where they are written)

WIDTH, HEIGHT, HFOV = spec.WIDTH, spec.HEIGHT, spec.HFOV_DEG


@dataclass
class Mount:
    """Offset of the camera from its nominal mount: mm in H, and degrees of
    pitch (about the camera's right axis, positive looks further down), yaw
    (about H's z) and roll (about the optical axis)."""
    name: str = "nominal"
    dx: float = 0.0
    dy: float = 0.0
    dz: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    roll: float = 0.0

    def describe(self):
        return (f"{self.name}: ({self.dx:+.0f}, {self.dy:+.0f}, {self.dz:+.0f}) mm, pitch {self.pitch:+.0f}, "
                f"yaw {self.yaw:+.0f}, roll {self.roll:+.0f} deg")


class Camera:
    """The back-of-hand camera at a mount. model (a camera.CameraModel):
    another camera than the spec's pinhole (its own size, matrix and
    distortion, OpenCV's conventions), rendered through its model."""

    def __init__(self, mount=None, width=WIDTH, height=HEIGHT, hfov=HFOV, model=None):
        m = mount or Mount()
        self.model = model
        if model is not None:
            width, height = model.width, model.height
        self.width, self.height = width, height
        self.f = (width / 2) / np.tan(np.radians(hfov / 2))
        self.cx, self.cy = width / 2, height / 2
        if model is not None and model.model == "pinhole" and model.fx == model.fy and not any(model.coeffs()):
            # a pinhole without distortion is the direct projection (pixel
            # centres at +0.5 here, at integers in OpenCV's convention)
            self.model, self.f, self.cx, self.cy = None, model.fx, model.cx + 0.5, model.cy + 0.5
        self.centre = np.array([-55.0 + m.dx, 0.0 + m.dy, 60.0 + m.dz])
        fwd = np.array([np.cos(np.radians(40)), 0.0, -np.sin(np.radians(40))])
        right = np.array([0.0, -1.0, 0.0])
        yaw = hm.rot(np.array([0.0, 0.0, 1.0]), m.yaw)
        fwd, right = yaw @ fwd, yaw @ right
        pitch = hm.rot(right, -m.pitch)  # looking further down turns f towards -z
        fwd = pitch @ fwd
        roll = hm.rot(fwd, m.roll)
        right = roll @ right
        self.fwd, self.right = fwd, right
        self.down = np.cross(fwd, right)

    def project(self, points):
        """(N, 3) points in H -> (N, 2) pixel coordinates and (N,) depths."""
        rel = np.atleast_2d(points) - self.centre
        z = rel @ self.fwd
        with np.errstate(divide="ignore", invalid="ignore"):
            u = self.cx + self.f * (rel @ self.right) / z
            v = self.cy + self.f * (rel @ self.down) / z
        return np.stack([u, v], axis=1), z


PARTS = ["thumb"] + hm.FINGERS  # the library's parts, in its order (HP_PARTS)


def family(shape):
    """A hand shape's family: 'capsule' (hand_model.HandShape, and None:
    the default hand), 'mesh' (mesh_hand.MeshShape), 'webxr'
    (mesh_hand.WebXRShape) or 'ellipsoid' (ellipsoid_hand.EllipsoidShape)."""
    return getattr(shape, "family", "capsule")


def surface(pose, shape):
    """A surface family's posed triangles: (vertices, triangles, part of each)."""
    return (ellipsoid_hand if family(shape) == "ellipsoid" else mesh_hand).surface(pose, shape)


def hand_spheres(pose, shape=None, part=None, caps=None):
    """Centres (N, 3) and radii (N,) of the spheres that make up the hand,
    or only those of one part (a name of PARTS: its three bones, no palm).
    caps: hm.capsules(pose, shape)'s (capsules, palm), when the caller has them."""
    caps, palm = caps if caps is not None else hm.capsules(pose, shape)
    if part is not None:
        k = (hm.FINGERS + ["thumb"]).index(part)  # capsules() lists the fingers, then the thumb
        caps, palm = caps[3 * k:3 * k + 3], []
    cs, rs = [], []
    for a, b, ra, rb in caps:
        n = max(2, int(np.ceil(np.linalg.norm(b - a) / (0.5 * min(ra, rb)))) + 1)
        t = np.linspace(0, 1, n)[:, None]
        cs.append(a + t * (b - a))
        rs.append(ra + t[:, 0] * (rb - ra))
    if palm:
        cs.append(np.array([c for c, _ in palm]))
        rs.append(np.array([r for _, r in palm]))
    return np.concatenate(cs), np.concatenate(rs)


class _Pinhole:
    """A distortion-free pinhole at a camera's place and orientation, of any
    focal length and size: what a modelled camera is rendered through."""

    def __init__(self, cam, f, width, height):
        self.centre, self.fwd, self.right, self.down = cam.centre, cam.fwd, cam.right, cam.down
        self.f, self.width, self.height = f, width, height
        self.cx, self.cy = width / 2, height / 2
        self.model = None

    project = Camera.project


def _model_rays(cam):
    """The unit ray of every pixel of a modelled camera, (height, width, 3),
    NaN where its model has none; computed once per model."""
    m = cam.model
    key = (m.model, m.width, m.height, m.fx, m.fy, m.cx, m.cy, tuple(m.coeffs()))
    if key not in _RAYS:  # the rays are in the camera's axes: one set per model, whatever the mount
        v, u = np.mgrid[0:cam.height, 0:cam.width]
        _RAYS[key] = m.unproject(np.stack([u.ravel(), v.ravel()], 1).astype(float)).reshape(cam.height, cam.width, 3)
    return _RAYS[key]


_RAYS: dict = {}


MAX_OFF_AXIS_TAN = np.tan(np.radians(75))  # rays further off the axis render as background


def _render_through_model(pose, shape, cam, part):
    """A modelled camera's silhouette: each pixel's ray (the model's
    inverse) looked up in a pinhole rendering at the same place, as fine as
    the model's focal length and as wide as its rays, up to 75 deg off the
    optical axis (a fisheye's corners beyond that render as background;
    the spec camera's view reaches 51 deg at its corners)."""
    rays = _model_rays(cam)
    with np.errstate(invalid="ignore", divide="ignore"):
        a, b = rays[..., 0] / rays[..., 2], rays[..., 1] / rays[..., 2]
        ok = (rays[..., 2] > 0) & (np.hypot(a, b) <= MAX_OFF_AXIS_TAN)
    f = max(cam.model.fx, cam.model.fy)
    half_w = int(np.ceil(f * np.nanmax(np.abs(np.where(ok, a, 0))))) + 2
    half_h = int(np.ceil(f * np.nanmax(np.abs(np.where(ok, b, 0))))) + 2
    pin = _Pinhole(cam, f, 2 * half_w, 2 * half_h)
    big = render_silhouette(pose, shape, pin, part)
    img = np.zeros((cam.height, cam.width), dtype=bool)
    u = np.floor(pin.cx + f * np.where(ok, a, 0)).astype(int)
    v = np.floor(pin.cy + f * np.where(ok, b, 0)).astype(int)
    inside = ok & (u >= 0) & (u < pin.width) & (v >= 0) & (v < pin.height)
    img[inside] = big[v[inside], u[inside]]
    return img


def render_silhouette(pose, shape=None, camera=None, part=None, caps=None):
    """Bool (height, width) image of the hand as the camera sees it (or of
    one part alone, unoccluded: where that part can be in the image).
    caps: hm.capsules(pose, shape)'s, when the caller has them."""
    cam = camera or Camera()
    if cam.model is not None:
        return _render_through_model(pose, shape, cam, part)
    if family(shape) != "capsule":
        verts, tris, tri_part = surface(pose, shape)
        keep = None if part is None else tri_part == PARTS.index(part)
        return mesh_hand.rasterize_silhouette(verts, tris, cam, shape.left, keep)
    centres, radii = hand_spheres(pose, shape, part, caps)
    uv, z = cam.project(centres)
    img = np.zeros((cam.height, cam.width), dtype=bool)
    ok = z > radii + 1.0  # in front of the lens (the camera sits above the hand)
    rho = np.zeros_like(z)
    rho[ok] = cam.f * radii[ok] / np.sqrt(z[ok] ** 2 - radii[ok] ** 2)
    xc = np.arange(cam.width) + 0.5  # pixel centres, made once per frame
    yc = (np.arange(cam.height) + 0.5)[:, None]
    for (u, v), r in zip(uv[ok].tolist(), rho[ok].tolist()):
        x0, x1 = max(math.floor(u - r), 0), min(math.ceil(u + r) + 1, cam.width)
        y0, y1 = max(math.floor(v - r), 0), min(math.ceil(v + r) + 1, cam.height)
        if x0 >= x1 or y0 >= y1:
            continue
        xs = xc[x0:x1] - u
        ys = yc[y0:y1] - v
        img[y0:y1, x0:x1] |= xs * xs + ys * ys <= r * r
    return img


SKIN_TONES = {  # RGB, light to dark
    "light": (228, 185, 160), "fair": (214, 160, 125), "medium": (190, 130, 95),
    "olive": (165, 115, 80), "brown": (130, 85, 58), "dark": (95, 62, 45),
}


def background(rng, kind, width=WIDTH, height=HEIGHT):
    """Textured, non-skin backgrounds: 'stripes', 'checks', 'noise', 'lab' (grey-blue bench)."""
    yy, xx = np.mgrid[0:height, 0:width]
    if kind == "stripes":
        t = ((xx + 2 * yy) // 24) % 2
        base = np.where(t[..., None], (40, 90, 140), (60, 120, 90))
    elif kind == "checks":
        t = ((xx // 40) + (yy // 40)) % 2
        base = np.where(t[..., None], (30, 60, 110), (150, 160, 170))
    elif kind == "noise":
        base = np.stack([rng.integers(20, 80, (height, width)), rng.integers(60, 140, (height, width)),
                         rng.integers(90, 200, (height, width))], axis=2)
    else:  # lab
        base = np.broadcast_to(np.array([95, 110, 125]), (height, width, 3)) + \
            (10 * np.sin(xx / 37.0) * np.cos(yy / 23.0))[..., None]
    return np.asarray(base, dtype=float)


def render_frame(pose, shape=None, camera=None, tone="medium", bg="stripes", noise=4.0, rng=None):
    """An RGB24 frame: the hand, shaded, in a skin tone, before a textured
    background, with sensor noise and a slight blur. Returns (rgb, silhouette)."""
    rng = rng or np.random.default_rng(0)
    cam = camera or Camera()
    img = background(rng, bg, cam.width, cam.height)
    if family(shape) != "capsule" and cam.model is None:  # a surface: Lambert-shaded, in depth order
        verts, tris, _ = surface(pose, shape)
        sil, lambert = mesh_hand.rasterize_shaded(verts, tris, cam, shape.left)
        shade = 0.2 + 0.8 * lambert
    else:
        sil = render_silhouette(pose, shape, cam)
        yy, xx = np.mgrid[0:cam.height, 0:cam.width]
        shade = 0.85 + 0.25 * (1 - yy / cam.height) * 0.5 + 0.1 * np.cos(xx / 90.0)  # light from above
    skin = np.array(SKIN_TONES[tone], dtype=float)
    img = np.where(sil[..., None], skin * shade[..., None], img)
    blurred = img.copy()  # 3x3 box blur: the lens is not perfect
    blurred[1:-1, 1:-1] = sum(img[1 + dy:img.shape[0] - 1 + dy, 1 + dx:img.shape[1] - 1 + dx]
                              for dy in (-1, 0, 1) for dx in (-1, 0, 1)) / 9.0
    out = blurred + rng.normal(0, noise, blurred.shape)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8), sil


def write_ppm(path, rgb):
    h, w = rgb.shape[:2]
    with open(path, "wb") as f:
        f.write(f"P6\n{w} {h}\n255\n".encode())
        f.write(np.ascontiguousarray(rgb, dtype=np.uint8).tobytes())


def rgb_to_ycbcr(rgb):
    """BT.601 full range (JFIF), rounded: (Y, Cb, Cr) planes, uint8."""
    r, g, b = [rgb[..., k].astype(float) for k in range(3)]
    y = 0.299 * r + 0.587 * g + 0.114 * b
    cb = 128 + (b - y) * 0.5 / 0.886
    cr = 128 + (r - y) * 0.5 / 0.701
    return [np.clip(np.rint(v), 0, 255).astype(np.uint8) for v in (y, cb, cr)]


def write_pgm(path, rgb):
    """The frame's luma as a binary PGM (P5)."""
    y = rgb_to_ycbcr(rgb)[0]
    with open(path, "wb") as f:
        f.write(f"P5\n{y.shape[1]} {y.shape[0]}\n255\n".encode())
        f.write(y.tobytes())


class Y4MWriter:
    """Frames into one YUV4MPEG2 file, 4:2:0 (JPEG siting), 30 fps."""

    def __init__(self, path, width, height):
        self.f = open(path, "wb")
        self.f.write(f"YUV4MPEG2 W{width} H{height} F30:1 Ip A1:1 C420jpeg\n".encode())

    def write(self, rgb):
        y, cb, cr = rgb_to_ycbcr(rgb)
        h, w = y.shape
        sub = [np.clip(np.rint(p[:h - h % 2, :w - w % 2].reshape(h // 2, 2, w // 2, 2).astype(float).mean(axis=(1, 3))),
                       0, 255).astype(np.uint8) for p in (cb, cr)]
        self.f.write(b"FRAME\n" + y.tobytes() + sub[0].tobytes() + sub[1].tobytes())

    def close(self):
        self.f.close()
