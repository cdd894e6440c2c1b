"""Camera calibration from checkerboard photos (db_tools camera-calibrate):
OpenCV's own - cv2.findChessboardCorners, cv2.cornerSubPix, then
cv2.calibrateCamera or cv2.fisheye.calibrate - with the reprojection
error, and a clear refusal when too few boards are found. And the
rendered checkerboards it is tested on: a planar board seen by a camera
model at a pose, each pixel's ray intersected with the board's plane.
"""
from pathlib import Path

import numpy as np

from . import camera

MIN_BOARDS = 5  # fewer views leave the focal length and the distortion poorly fixed


class CalibrationError(ValueError):
    pass


def board_points(cols, rows, square):
    """The inner corners of a cols x rows board in its own plane (z = 0), mm."""
    g = np.zeros((rows * cols, 3), np.float32)
    g[:, :2] = np.mgrid[0:cols, 0:rows].T.reshape(-1, 2) * square
    return g


def calibrate(images, cols, rows, square, fisheye=False):
    """images: paths (or grey arrays) of photos of a board with cols x rows
    inner corners of square mm. Returns (CameraModel, RMS reprojection
    error in pixels, boards used). Raises CalibrationError when fewer than
    MIN_BOARDS boards are found or the photos differ in size."""
    import cv2
    size, found, obj, img = None, [], [], []
    crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
    for im in images:
        grey = cv2.imread(str(im), cv2.IMREAD_GRAYSCALE) if not isinstance(im, np.ndarray) else im
        if grey is None:
            raise CalibrationError(f"{im}: not an image")
        if size is None:
            size = grey.shape[::-1]
        elif grey.shape[::-1] != size:
            raise CalibrationError(f"{im}: {grey.shape[1]}x{grey.shape[0]}, the others are {size[0]}x{size[1]}")
        ok, corners = cv2.findChessboardCorners(grey, (cols, rows),
                                                cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
        if not ok:
            continue
        corners = cv2.cornerSubPix(grey, corners, (5, 5), (-1, -1), crit)
        found.append(im)
        obj.append(board_points(cols, rows, square))
        img.append(corners)
    if len(found) < MIN_BOARDS:
        raise CalibrationError(f"the {cols}x{rows} board was found in {len(found)} of {len(images)} photos; "
                               f"{MIN_BOARDS} are needed: photograph it whole, sharp, at several angles")
    if fisheye:
        K, D = np.zeros((3, 3)), np.zeros((4, 1))
        flags = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW
        rms, K, D, _, _ = cv2.fisheye.calibrate([o.reshape(-1, 1, 3).astype(np.float64) for o in obj],
                                                [c.reshape(-1, 1, 2).astype(np.float64) for c in img], size, K, D,
                                                flags=flags, criteria=crit)
        k = [float(v) for v in D.ravel()[:4]]
        model = "fisheye"
    else:
        rms, K, D, _, _ = cv2.calibrateCamera(obj, img, size, None, None)
        k = [float(v) for v in D.ravel()[:5]]
        model = "pinhole"
    cam = camera.CameraModel(model, int(size[0]), int(size[1]), float(K[0, 0]), float(K[1, 1]), float(K[0, 2]),
                             float(K[1, 2]), k)
    return cam, float(rms), found


SUPERSAMPLE = 3  # samples per pixel and axis


def sample_rays(cam):
    """The rays of SUPERSAMPLE x SUPERSAMPLE points in each pixel of cam."""
    ss = SUPERSAMPLE
    v, u = np.mgrid[0:cam.height * ss, 0:cam.width * ss]
    px = np.stack([(u.ravel() + 0.5) / ss - 0.5, (v.ravel() + 0.5) / ss - 0.5], 1)
    return cam.unproject(px)


def render_board(cam, cols, rows, square, rvec, tvec, blur=True, rays=None):
    """A grey photo (uint8) of a board with cols x rows inner corners of
    square mm, white margin one square wide, placed by rvec, tvec (board
    to camera, OpenCV's convention) before camera model cam: each pixel's
    ray (cam.unproject; rays: sample_rays(cam), to reuse) meets the
    board's plane."""
    import cv2
    R, _ = cv2.Rodrigues(np.asarray(rvec, float))
    t = np.asarray(tvec, float).ravel()
    n = R[:, 2]  # the board's normal in camera coordinates
    ss = SUPERSAMPLE
    rays = sample_rays(cam) if rays is None else rays
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = (n @ t) / (rays @ n)
        hit = rays * lam[:, None] - t
        bx, by = hit @ R[:, 0], hit @ R[:, 1]  # in the board's plane, mm, from the first inner corner
        cx, cy = np.floor(bx / square), np.floor(by / square)
        inside = (lam > 0) & (cx >= -2) & (cx <= cols) & (cy >= -2) & (cy <= rows)
        squares = (cx >= -1) & (cx < cols) & (cy >= -1) & (cy < rows)
        white = ((cx + cy) % 2 == 0) | ~squares
    val = np.where(inside, np.where(white, 230.0, 25.0), 110.0)  # grey beyond the board
    val[np.isnan(lam)] = 110.0
    img = val.reshape(cam.height, ss, cam.width, ss).mean(axis=(1, 3))
    if blur:
        img = cv2.GaussianBlur(img, (3, 3), 0.6)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def board_views(n, rng, distance=450.0):
    """n board poses a person would take: tilted up to 35 deg, off centre,
    at about distance mm (rvec, tvec) for a board centred on its middle."""
    out = []
    for _ in range(n):
        rvec = np.radians(rng.uniform(-35, 35, 3)) * np.array([1, 1, 0.4])
        tvec = np.array([rng.uniform(-60, 60), rng.uniform(-40, 40), distance * rng.uniform(0.85, 1.2)])
        out.append((rvec, tvec))
    return out


def write_boards(out_dir, cam, cols, rows, square, n, seed=1):
    """n rendered photos of a board before cam, as PNG: the test data of
    camera-calibrate (and a way to try it without a camera)."""
    import cv2
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    rays = sample_rays(cam)
    paths = []
    for i, (rvec, tvec) in enumerate(board_views(n, rng)):
        centre = np.array([(cols - 1) * square / 2, (rows - 1) * square / 2, 0])
        R, _ = cv2.Rodrigues(rvec)
        t = tvec - R @ centre  # the board's middle at tvec
        p = out / f"board{i:02d}.png"
        cv2.imwrite(str(p), render_board(cam, cols, rows, square, rvec, t, rays=rays))
        paths.append(p)
    return paths
