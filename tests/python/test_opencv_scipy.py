"""libhandpose against OpenCV and SciPy where they compute the same thing:
luma, Otsu's threshold, labeling, nearest-neighbour downscale."""
import cv2
import numpy as np
import pytest
from scipy import ndimage

from db_tools import libhandpose as hp

RNG = np.random.default_rng(20261212)


def random_grey(h, w, kind):
    if kind == "uniform":
        return RNG.integers(0, 256, (h, w), dtype=np.uint8)
    if kind == "bimodal":
        a = RNG.normal(70, 20, (h, w))
        b = RNG.normal(180, 25, (h, w))
        return np.clip(np.where(RNG.random((h, w)) < 0.4, a, b), 0, 255).astype(np.uint8)
    if kind == "sparse":  # few levels: many empty bins and exact ties
        levels = RNG.integers(0, 256, RNG.integers(1, 6))
        return levels[RNG.integers(0, len(levels), (h, w))].astype(np.uint8)
    raise ValueError(kind)


def test_luma_equals_cvtcolor_rgb2gray():
    for _ in range(20):
        img = RNG.integers(0, 256, (RNG.integers(1, 50), RNG.integers(1, 90), 3), dtype=np.uint8)
        assert np.array_equal(hp.luma(img), cv2.cvtColor(img, cv2.COLOR_RGB2GRAY))


@pytest.mark.parametrize("kind", ["uniform", "bimodal", "sparse"])
def test_otsu_equals_opencv(kind):
    for _ in range(300):
        img = random_grey(int(RNG.integers(1, 120)), int(RNG.integers(1, 160)), kind)
        t_cv, bin_cv = cv2.threshold(img, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
        mask, t = hp.binarize(img, method="otsu")
        assert t == int(t_cv)
        assert np.array_equal(mask, bin_cv > 0)
        hist = np.bincount(img.ravel(), minlength=256)
        assert hp.otsu_threshold(hist) == int(t_cv)


def test_otsu_on_rgb_equals_opencv_on_its_grey():
    for _ in range(50):
        img = RNG.integers(0, 256, (60, 80, 3), dtype=np.uint8)
        img[10:40, 20:60] //= 3
        t_cv, _ = cv2.threshold(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY), 0, 255,
                                cv2.THRESH_BINARY + cv2.THRESH_OTSU)
        assert hp.binarize(img, method="otsu")[1] == int(t_cv)


def largest_reference(mask):
    """OpenCV's SAUF labels, largest area, ties to the lowest label."""
    n, labels, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
        mask.astype(np.uint8), 8, cv2.CV_32S, cv2.CCL_SAUF)
    if n == 1:
        return None, labels, stats, 0
    areas = stats[1:, cv2.CC_STAT_AREA]
    best = 1 + int(np.flatnonzero(areas == areas.max())[0])
    return best, labels, stats, n - 1


@pytest.mark.parametrize("density", [0.05, 0.3, 0.5, 0.7, 0.95])
def test_label_equals_opencv_sauf_and_scipy(density):
    for _ in range(60):
        h, w = int(RNG.integers(1, 90)), int(RNG.integers(1, 300))
        mask = RNG.random((h, w)) < density
        kept, region, count = hp.label_largest(mask)
        best, labels, stats, n = largest_reference(mask)
        sp_labels, sp_n = ndimage.label(mask, structure=np.ones((3, 3)))
        assert count == n == sp_n
        if best is None:
            assert region["area"] == 0 and not kept.any()
            continue
        # the tie-break on first raster pixel: the lowest OpenCV label is it
        ys, xs = np.nonzero(labels == best)
        first = np.lexsort((xs, ys))[0]
        assert (region["first_x"], region["first_y"]) == (xs[first], ys[first])
        assert np.array_equal(kept, labels == best)
        assert region["area"] == stats[best, cv2.CC_STAT_AREA]
        assert (region["x"], region["y"], region["width"], region["height"]) == tuple(
            stats[best, [cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP, cv2.CC_STAT_WIDTH, cv2.CC_STAT_HEIGHT]])
        sizes = np.bincount(sp_labels.ravel())[1:]
        assert region["area"] == sizes.max()


@pytest.mark.parametrize("density", [0.05, 0.3, 0.6])
def test_label_hand_equals_opencv_components_at_the_edges(density):
    # hp_label_hand: the largest, and every component of >= A pixels touching
    # the left, right or bottom edge, from OpenCV's component statistics
    for _ in range(60):
        h, w = int(RNG.integers(1, 90)), int(RNG.integers(1, 300))
        mask = RNG.random((h, w)) < density
        a = int(RNG.integers(1, 40))
        kept, region, _ = hp.label_largest(mask, edge_min_area=a)
        best, labels, stats, n = largest_reference(mask)
        if best is None:
            assert not kept.any()
            continue
        left, top = stats[:, cv2.CC_STAT_LEFT], stats[:, cv2.CC_STAT_TOP]
        edge = (left == 0) | (left + stats[:, cv2.CC_STAT_WIDTH] == w) | (top + stats[:, cv2.CC_STAT_HEIGHT] == h)
        keep = (edge & (stats[:, cv2.CC_STAT_AREA] >= a))
        keep[0], keep[best] = False, True
        assert np.array_equal(kept, keep[labels])
        assert region["area"] == stats[best, cv2.CC_STAT_AREA]


def cv_nearest(mask, rect):
    """cv2.resize INTER_NEAREST of the rectangle, background outside the mask."""
    x, y, w, h = rect
    pad = max(w, h) + 20
    big = np.zeros((mask.shape[0] + 2 * pad, mask.shape[1] + 2 * pad), dtype=np.uint8)
    big[pad:pad + mask.shape[0], pad:pad + mask.shape[1]] = mask
    crop = big[y + pad:y + pad + h, x + pad:x + pad + w]
    return cv2.resize(crop, (64, 64), interpolation=cv2.INTER_NEAREST) > 0


def test_downscale_equals_cv2_resize_nearest_every_width():
    mask = RNG.random((480, 720)) < 0.5
    for w in range(1, 721):  # every source width of a 720-wide frame, and its height
        rect = (0, 0, w, min(w, 480))
        assert np.array_equal(hp.downscale(mask, rect), cv_nearest(mask, rect)), w


def test_downscale_equals_cv2_resize_nearest_random_rects():
    for _ in range(300):
        h, w = int(RNG.integers(1, 300)), int(RNG.integers(1, 400))
        mask = RNG.random((h, w)) < RNG.random()
        rw, rh = int(RNG.integers(1, w + 30)), int(RNG.integers(1, h + 30))
        rect = (int(RNG.integers(-15, w)), int(RNG.integers(-15, h)), rw, rh)
        assert np.array_equal(hp.downscale(mask, rect), cv_nearest(mask, rect)), rect


# ---- camera models: hp_camera_project against OpenCV's -------------------------

UVC = dict(model="pinhole", width=640, height=480, fx=330.5, fy=331.2, cx=322.1, cy=236.7,
           k=(-0.21, 0.032, 0.0008, -0.0011, -0.0011))
FISHEYE = dict(model="fisheye", width=1280, height=720, fx=560.0, fy=559.2, cx=641.3, cy=358.9,
               k=(0.031, -0.012, 0.004, -0.0009))


def _rays_over_the_image(cam, step=9):
    """Unit rays of a grid of pixels over the whole image (through the
    library's inverse), and random points along them."""
    u, v = np.meshgrid(np.arange(0, cam.width, step) + 0.3, np.arange(0, cam.height, step) + 0.6)
    px = np.stack([u.ravel(), v.ravel()], 1)
    rays = hp.camera_unproject(cam, px)
    assert not np.isnan(rays).any()
    depth = np.random.default_rng(4).uniform(0.05, 3.0, len(rays))[:, None]
    return px, rays * depth


@pytest.mark.parametrize("spec", [UVC, dict(UVC, k=(-0.21, 0.032, 0.0008, -0.0011)), dict(model="pinhole")])
def test_pinhole_projection_equals_cv2_projectpoints(spec):
    cam = hp.camera(**spec)
    px, pts = _rays_over_the_image(cam)
    K = np.array([[cam.fx, 0, cam.cx], [0, cam.fy, cam.cy], [0, 0, 1]])
    dist = np.array(list(cam.k))
    ref, _ = cv2.projectPoints(pts.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, dist)
    got = hp.camera_project(cam, pts)
    assert np.abs(got - ref.reshape(-1, 2)).max() < 0.01
    # and the inverse of each is the pixel it came from
    assert np.abs(got - px).max() < 1e-6


def test_fisheye_projection_equals_cv2_fisheye_projectpoints():
    cam = hp.camera(**FISHEYE)
    px, pts = _rays_over_the_image(cam)
    K = np.array([[cam.fx, 0, cam.cx], [0, cam.fy, cam.cy], [0, 0, 1]])
    D = np.array(list(cam.k)[:4])
    ref, _ = cv2.fisheye.projectPoints(pts.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, D)
    got = hp.camera_project(cam, pts)
    assert np.abs(got - ref.reshape(-1, 2)).max() < 0.01
    assert np.abs(got - px).max() < 1e-6


def test_unproject_equals_cv2_undistortpoints():
    # OpenCV's undistortion of the same pixels: the same rays (its iteration
    # converges to the same inverse where the model is invertible)
    for spec, undistort in ((UVC, cv2.undistortPoints), (FISHEYE, cv2.fisheye.undistortPoints)):
        cam = hp.camera(**spec)
        u, v = np.meshgrid(np.linspace(0, cam.width - 1, 25), np.linspace(0, cam.height - 1, 17))
        px = np.stack([u.ravel(), v.ravel()], 1)
        K = np.array([[cam.fx, 0, cam.cx], [0, cam.fy, cam.cy], [0, 0, 1]])
        D = np.array(list(cam.k)[:5 if spec is UVC else 4])
        crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
        ref = undistort(px.reshape(-1, 1, 2), K, D, criteria=crit).reshape(-1, 2)
        rays = hp.camera_unproject(cam, px)
        assert np.abs(rays[:, :2] / rays[:, 2:] - ref).max() < 1e-5
