"""Cameras as docs/hand-model.md describes them ("Other cameras"):
the files users already have - OpenCV FileStorage YAML (`%YAML:1.0`, or
`%YAML 1.2` from OpenCV 5) and ROS
camera_info YAML, both read with cv2.FileStorage as the spec says - and
the operator profile, the INI file the C programs read (app/profile.c).

    [camera]
    model = pinhole | fisheye
    width = 640
    height = 480
    fx = ...
    fy = ...
    cx = ...
    cy = ...
    k = k1, k2, p1, p2, k3        (fisheye: k1, k2, k3, k4)

Numbers are written with 17 significant digits, so that the C side reads
back the very doubles (`repr` round trip).
"""
import configparser
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import spec


class CameraFileError(ValueError):
    pass


@dataclass
class CameraModel:
    model: str = "pinhole"
    width: int = spec.WIDTH
    height: int = spec.HEIGHT
    fx: float = spec.FX
    fy: float = spec.FY
    cx: float = spec.CX
    cy: float = spec.CY
    k: list = field(default_factory=list)

    def coeffs(self):
        """The coefficients padded to the model's count (pinhole 5, fisheye 4)."""
        n = spec.PINHOLE_COEFFS if self.model == "pinhole" else spec.FISHEYE_COEFFS
        return [float(v) for v in self.k] + [0.0] * (n - len(self.k))

    def matrix(self):
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])

    def to_hp(self):
        """The library's hp_camera (checked by hp_camera_check)."""
        from . import libhandpose as hp
        return hp.camera(self.model, self.width, self.height, self.fx, self.fy, self.cx, self.cy, self.coeffs())

    def project(self, points):
        """(N, 3) camera-frame points (z > 0) -> (N, 2) pixels, the spec's
        equations in numpy (the renderer's; equal to hp_camera_project)."""
        p = np.atleast_2d(np.asarray(points, float))
        a, b = p[:, 0] / p[:, 2], p[:, 1] / p[:, 2]
        k = self.coeffs()
        if self.model == "pinhole":
            k1, k2, p1, p2, k3 = k
            r2 = a * a + b * b
            rad = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
            xd = a * rad + 2 * p1 * a * b + p2 * (r2 + 2 * a * a)
            yd = b * rad + p1 * (r2 + 2 * b * b) + 2 * p2 * a * b
        else:
            r = np.sqrt(a * a + b * b)
            th = np.arctan(r)
            t2 = th * th
            thd = th * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))))
            s = np.where(r > 1e-12, thd / np.maximum(r, 1e-12), 1.0)
            xd, yd = s * a, s * b
        return np.stack([self.fx * xd + self.cx, self.fy * yd + self.cy], axis=1)

    def unproject(self, pixels):
        """(N, 2) pixels -> (N, 3) unit rays, the library's inverse in numpy
        (Newton's method as lib/camera.c does it, vectorized: a whole
        image's rays at once); NaN where the model has no inverse."""
        px = np.atleast_2d(np.asarray(pixels, float))
        xd, yd = (px[:, 0] - self.cx) / self.fx, (px[:, 1] - self.cy) / self.fy
        k = self.coeffs()
        if self.model == "pinhole":
            k1, k2, p1, p2, k3 = k
            x, y = xd.copy(), yd.copy()
            for it in range(50):
                r2 = x * x + y * y
                rad = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
                drad = k1 + r2 * (2 * k2 + 3 * k3 * r2)
                gx = x * rad + 2 * p1 * x * y + p2 * (r2 + 2 * x * x) - xd
                gy = y * rad + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y - yd
                j00 = rad + 2 * x * x * drad + 2 * p1 * y + 6 * p2 * x
                j01 = 2 * x * y * drad + 2 * p1 * x + 2 * p2 * y
                j11 = rad + 2 * y * y * drad + 6 * p1 * y + 2 * p2 * x
                det = j00 * j11 - j01 * j01
                with np.errstate(divide="ignore", invalid="ignore"):
                    x, y = x - (j11 * gx - j01 * gy) / det, y - (j00 * gy - j01 * gx) / det
                if it > 3 and np.nanmax(np.abs(np.concatenate([gx, gy]))) < 1e-15:
                    break  # every point has converged
            back = self.project(np.stack([x, y, np.ones_like(x)], 1))
            ok = (np.abs(back - px).max(axis=1) < 1e-6) & (det > 1e-9)
            ray = np.stack([x, y, np.ones_like(x)], 1)
        else:
            rd = np.sqrt(xd * xd + yd * yd)
            th = np.minimum(rd, 1.5)
            for _ in range(50):
                t2 = th * th
                f = th * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])))) - rd
                d = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])))
                with np.errstate(divide="ignore", invalid="ignore"):
                    th = np.clip(th - f / d, 0, 1.5707963)
            with np.errstate(divide="ignore", invalid="ignore"):
                s = np.where(rd > 1e-12, np.sin(th) / np.maximum(rd, 1e-12), 0.0)
            ray = np.stack([s * xd, s * yd, np.cos(th)], 1)
            back = self.project(np.where(ray[:, 2:] > 0, ray, 1.0))
            ok = (np.abs(back - px).max(axis=1) < 1e-6) & (th < 1.5707963)
        ray = ray / np.linalg.norm(ray, axis=1, keepdims=True)
        ray[~ok] = np.nan
        return ray


def spec_camera():
    """The spec's camera: the default database's."""
    return CameraModel()


def _matrix(node):
    """A 3x3 matrix from an !!opencv-matrix node or a ROS {rows, cols, data} node."""
    if node.isNone():
        return None
    if node.isMap() and node.getNode("dt").isNone():  # ROS: rows, cols, data (no element type)
        data = node.getNode("data")
        if data.isNone() or not data.isSeq():
            return None
        return np.array([data.at(i).real() for i in range(data.size())])
    m = node.mat()
    return None if m is None else np.asarray(m, float)


def load(path):
    """A CameraModel from an OpenCV FileStorage YAML (calibrateCamera's
    output, `%YAML:1.0`) or a ROS camera_info YAML. Raises CameraFileError
    with one sentence naming what is missing or wrong."""
    try:
        import cv2
    except ImportError as e:  # the camera extra: pip install 'libhandpose-db-tools[camera]'
        raise CameraFileError("reading camera files needs OpenCV (pip install opencv-python-headless)") from e
    path = Path(path)
    if not path.is_file():
        raise CameraFileError(f"{path}: no such file")
    try:
        fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    except (cv2.error, SystemError) as e:  # a parse error comes as either, by OpenCV version
        raise CameraFileError(f"{path}: not an OpenCV or ROS YAML file") from e
    if not fs.isOpened():
        raise CameraFileError(f"{path}: not an OpenCV or ROS YAML file")
    try:
        wn, hn = fs.getNode("image_width"), fs.getNode("image_height")
        if wn.isNone() or hn.isNone():
            raise CameraFileError(f"{path}: no image_width and image_height")
        w, h = int(wn.real()), int(hn.real())
        K = _matrix(fs.getNode("camera_matrix"))
        if K is None or K.size != 9:
            raise CameraFileError(f"{path}: no 3x3 camera_matrix")
        K = K.reshape(3, 3)
        D = _matrix(fs.getNode("distortion_coefficients"))
        D = [] if D is None else [float(v) for v in np.ravel(D)]
        model_node, fish_node = fs.getNode("distortion_model"), fs.getNode("fisheye_model")
        if not model_node.isNone():  # ROS
            name = model_node.string()
            if name not in ("plumb_bob", "equidistant"):
                raise CameraFileError(f"{path}: distortion_model {name!r} is neither plumb_bob nor equidistant")
            model = "fisheye" if name == "equidistant" else "pinhole"
        else:  # OpenCV: fisheye when it says so, or with exactly four coefficients
            said = not fish_node.isNone() and int(fish_node.real()) == 1
            model = "fisheye" if said or len(D) == spec.FISHEYE_COEFFS else "pinhole"
    finally:
        fs.release()
    if model == "fisheye" and len(D) != spec.FISHEYE_COEFFS:
        raise CameraFileError(f"{path}: a fisheye camera has {spec.FISHEYE_COEFFS} distortion coefficients, "
                              f"not {len(D)}")
    if model == "pinhole":
        if len(D) > spec.PINHOLE_COEFFS and any(D[spec.PINHOLE_COEFFS:]):
            raise CameraFileError(f"{path}: {len(D)} distortion coefficients: only k1, k2, p1, p2, k3 are supported")
        D = D[:5]
    cam = CameraModel(model, w, h, float(K[0, 0]), float(K[1, 1]), float(K[0, 2]),
                      float(K[1, 2]), D)
    if K[0, 1] != 0 or K[1, 0] != 0 or K[2, 0] != 0 or K[2, 1] != 0 or K[2, 2] != 1:
        raise CameraFileError(f"{path}: camera_matrix is not [fx 0 cx; 0 fy cy; 0 0 1]")
    return cam


def write_opencv_yaml(path, cam):
    """cam as OpenCV FileStorage YAML (what calibrateCamera users keep)."""
    import cv2
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", cam.width)
    fs.write("image_height", cam.height)
    fs.write("camera_matrix", cam.matrix())
    fs.write("distortion_coefficients", np.array(cam.coeffs(), float).reshape(-1, 1))
    if cam.model == "fisheye":
        fs.write("fisheye_model", 1)
    fs.release()


def _num(v):
    return repr(float(v))


def profile_text(cam, sections=None):
    """The INI profile: [camera], then any further sections given as
    {name: {key: value}} (the calibration's mount correction and fit)."""
    lines = ["# libhandpose operator profile (docs/calibration.md)", "[camera]", f"model = {cam.model}",
             f"width = {cam.width}", f"height = {cam.height}", f"fx = {_num(cam.fx)}", f"fy = {_num(cam.fy)}",
             f"cx = {_num(cam.cx)}", f"cy = {_num(cam.cy)}", "k = " + ", ".join(_num(v) for v in cam.coeffs())]
    for name, keys in (sections or {}).items():
        lines += ["", f"[{name}]"] + [f"{k} = {_num(v) if isinstance(v, float) else v}" for k, v in keys.items()]
    return "\n".join(lines) + "\n"


def write_profile(path, cam, sections=None):
    """Write the profile next to its name and rename it into place, so an
    existing profile is never left half written."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(profile_text(cam, sections))
    tmp.replace(path)
    return path


def read_mount(path):
    """The [mount] correction of a profile: (yaw, pitch, roll) degrees, zeros when absent."""
    cp = configparser.ConfigParser()
    cp.read(path)
    m = cp["mount"] if "mount" in cp else {}
    return tuple(float(m.get(k, 0.0)) for k in ("yaw", "pitch", "roll"))


def read_profile(path):
    """The [camera] of a profile as a CameraModel (the Python twin of
    app/profile.c, for tools and tests)."""
    cp = configparser.ConfigParser()
    if not cp.read(path):
        raise CameraFileError(f"{path}: cannot read")
    if "camera" not in cp:
        raise CameraFileError(f"{path}: no [camera] section")
    c = cp["camera"]
    try:
        return CameraModel(c["model"], int(c["width"]), int(c["height"]), float(c["fx"]), float(c["fy"]),
                           float(c["cx"]), float(c["cy"]), [float(v) for v in c["k"].split(",")])
    except (KeyError, ValueError) as e:
        raise CameraFileError(f"{path}: [camera] {e}") from e
