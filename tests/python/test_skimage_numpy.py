"""libhandpose's 64x64 stages against independent Python: HLAC against a
plain numpy count, the contour against SciPy's erosion, and Hilditch
thinning checked by properties against skimage.morphology.thin."""
import numpy as np
import pytest
from scipy import ndimage
from skimage.morphology import thin as sk_thin

from db_tools import libhandpose as hp

RNG = np.random.default_rng(64)
MASKS = ["000010000", "000011000", "001010000", "010010000", "100010000", "000111000", "001010100",
         "010010010", "100010001", "001110000", "010010100", "100010010", "000110001", "000011100",
         "001010010", "010010001", "100011000", "010110000", "100010100", "000110010", "000010101",
         "000011010", "001010001", "010011000", "101010000"]


def blobs(n_discs, noise=0.0):
    yy, xx = np.mgrid[0:64, 0:64]
    img = np.zeros((64, 64), dtype=bool)
    for _ in range(n_discs):
        cx, cy, r = RNG.integers(-4, 68), RNG.integers(-4, 68), RNG.integers(1, 15)
        if RNG.random() < 0.5:
            img |= (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r
        else:  # a finger-like bar
            ang = RNG.random() * np.pi
            d = np.abs((xx - cx) * np.sin(ang) - (yy - cy) * np.cos(ang))
            t = (xx - cx) * np.cos(ang) + (yy - cy) * np.sin(ang)
            img |= (d <= r / 3 + 1) & (np.abs(t) <= 3 * r)
    if noise:
        img ^= RNG.random((64, 64)) < noise
    return img


def images(n):
    for i in range(n):
        yield blobs(int(RNG.integers(1, 8)), noise=0.02 if i % 4 == 0 else 0.0)


def numpy_hlac(img):
    p = np.pad(img.astype(np.uint8), 1)
    out = np.zeros((8, 8, 25), dtype=np.int64)
    for k, m in enumerate(MASKS):
        prod = np.ones((64, 64), dtype=np.uint8)
        for i, c in enumerate(m):
            if c == "1":
                dy, dx = i // 3 - 1, i % 3 - 1
                prod &= p[1 + dy:65 + dy, 1 + dx:65 + dx]
        out[:, :, k] = prod.reshape(8, 8, 8, 8).sum(axis=(1, 3))
    return out.reshape(-1)


def test_hlac_equals_numpy():
    for img in images(200):
        c = hp.contour(img)
        assert np.array_equal(hp.hlac(c), numpy_hlac(c))
        assert np.array_equal(hp.hlac(img), numpy_hlac(img))


def test_contour_equals_image_minus_cross_erosion():
    for img in images(200):
        inner = ndimage.binary_erosion(img, structure=ndimage.generate_binary_structure(2, 1),
                                       border_value=0)
        assert np.array_equal(hp.contour(img), img & ~inner)


def n_components(img):
    return ndimage.label(img, structure=np.ones((3, 3)))[1]


def n_holes(img):
    """4-connected background regions not reaching the border (8-connected foreground)."""
    bg = np.pad(~img, 1, constant_values=True)
    return ndimage.label(bg, structure=ndimage.generate_binary_structure(2, 1))[1] - 1


def hilditch_would_delete(img, x, y):
    """Hilditch's rule with no pixel marked: is (x, y) still deletable?"""
    def px(dx, dy):
        u, v = x + dx, y + dy
        return int(0 <= u < 64 and 0 <= v < 64 and img[v, u])
    # x1..x8 = E, NE, N, NW, W, SW, S, SE (y down)
    b = [px(1, 0), px(1, -1), px(0, -1), px(-1, -1), px(-1, 0), px(-1, 1), px(0, 1), px(1, 1)]
    if all(b[i] for i in (0, 2, 4, 6)) or sum(b) < 2:
        return False
    c = [1 - v for v in b]
    yokoi = sum(c[k] - c[k] * c[(k + 1) % 8] * c[(k + 2) % 8] for k in (0, 2, 4, 6))
    return yokoi == 1


def test_thinning_properties_against_skimage():
    for img in images(150):
        ours, area, _ = hp.thin(img)
        theirs = sk_thin(img)
        assert area == ours.sum()
        assert n_components(ours) == n_components(theirs) == n_components(img)
        assert n_holes(ours) == n_holes(theirs) == n_holes(img)
        assert not (ours[:-1, :-1] & ours[1:, :-1] & ours[:-1, 1:] & ours[1:, 1:]).any()
        assert not (ours & ~img).any()
        ys, xs = np.nonzero(ours)
        assert not any(hilditch_would_delete(ours, x, y) for x, y in zip(xs, ys))


@pytest.mark.parametrize("shape", ["disc", "ring", "bar", "full", "empty", "pixel"])
def test_thinning_crafted_shapes(shape):
    yy, xx = np.mgrid[0:64, 0:64]
    d2 = (xx - 32) ** 2 + (yy - 32) ** 2
    img = {"disc": d2 <= 400, "ring": (d2 <= 900) & (d2 >= 225), "bar": (abs(yy - 30) <= 3) & (abs(xx - 32) < 25),
           "full": np.ones((64, 64), bool), "empty": np.zeros((64, 64), bool),
           "pixel": (xx == 5) & (yy == 60)}[shape]
    ours, _, _ = hp.thin(img)
    assert n_components(ours) == n_components(img)
    assert n_holes(ours) == n_holes(img)
    assert not (ours[:-1, :-1] & ours[1:, :-1] & ours[:-1, 1:] & ours[1:, 1:]).any()
