"""Users' camera files (OpenCV FileStorage YAML, ROS camera_info YAML) read
by db_tools, written into the operator profile, and read back by the C
programs' reader (app/profile.c) as the very same doubles; the renderer's
numpy projection equals the library's."""
import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest

from db_tools import __main__ as cli, camera, libhandpose as hp

ROOT = Path(__file__).resolve().parents[2]
UVC = camera.CameraModel("pinhole", 640, 480, 330.5, 331.2, 322.1, 236.7, [-0.21, 0.032, 0.0008, -0.0011, -0.0011])
FISH = camera.CameraModel("fisheye", 1280, 720, 560.0, 559.2, 641.3, 358.9, [0.031, -0.012, 0.004, -0.0009])


def ros_yaml(path, cam, model):
    path.write_text(f"""image_width: {cam.width}
image_height: {cam.height}
camera_name: wrist
camera_matrix:
  rows: 3
  cols: 3
  data: [{cam.fx}, 0, {cam.cx}, 0, {cam.fy}, {cam.cy}, 0, 0, 1]
distortion_model: {model}
distortion_coefficients:
  rows: 1
  cols: {len(cam.k)}
  data: [{", ".join(repr(v) for v in cam.k)}]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
""")
    return path


def test_opencv_and_ros_files_read_alike(tmp_path):
    for cam, ros_model in ((UVC, "plumb_bob"), (FISH, "equidistant")):
        camera.write_opencv_yaml(tmp_path / "cv.yaml", cam)
        assert (tmp_path / "cv.yaml").read_text().startswith("%YAML")  # 1.0 before OpenCV 5, 1.2 since
        for f in (tmp_path / "cv.yaml", ros_yaml(tmp_path / "ros.yaml", cam, ros_model)):
            got = camera.load(f)
            assert got.model == cam.model and (got.width, got.height) == (cam.width, cam.height)
            assert (got.fx, got.fy, got.cx, got.cy) == (cam.fx, cam.fy, cam.cx, cam.cy)
            assert got.coeffs() == cam.coeffs()
    # OpenCV: four coefficients mean fisheye; ROS: no distortion_model means plumb_bob
    p = tmp_path / "four.yaml"
    fs = cv2.FileStorage(str(p), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", FISH.matrix())
    fs.write("distortion_coefficients", np.array(FISH.k).reshape(-1, 1))
    fs.release()
    assert camera.load(p).model == "fisheye"
    text = ros_yaml(tmp_path / "r.yaml", UVC, "plumb_bob").read_text().replace("distortion_model: plumb_bob\n", "")
    (tmp_path / "r.yaml").write_text(text)
    assert camera.load(tmp_path / "r.yaml").model == "pinhole"


def test_bad_camera_files_are_refused_with_one_sentence(tmp_path):
    (tmp_path / "junk.yaml").write_text("this: [is, not\n")
    (tmp_path / "nosize.yaml").write_text(ros_yaml(tmp_path / "x.yaml", UVC, "plumb_bob").read_text()
                                          .replace("image_width: 640\n", ""))
    (tmp_path / "model.yaml").write_text(ros_yaml(tmp_path / "x.yaml", UVC, "rational_polynomial").read_text())
    (tmp_path / "fish5.yaml").write_text(ros_yaml(tmp_path / "x.yaml", UVC, "equidistant").read_text())
    for name, says in (("junk.yaml", "not an OpenCV or ROS YAML"), ("nosize.yaml", "no image_width"),
                       ("model.yaml", "neither plumb_bob nor equidistant"), ("fish5.yaml", "4 distortion coefficients"),
                       ("missing.yaml", "no such file")):
        with pytest.raises(camera.CameraFileError, match=says):
            camera.load(tmp_path / name)
    with pytest.raises(SystemExit, match="db_tools camera-profile: .*no such file"):
        cli.main(["camera-profile", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "p.ini")])
    assert not (tmp_path / "p.ini").exists()


def test_numpy_projection_equals_the_library():
    for cam in (UVC, FISH, camera.spec_camera()):
        rng = np.random.default_rng(2)
        pts = np.stack([rng.uniform(-1, 1, 2000), rng.uniform(-0.7, 0.7, 2000), rng.uniform(0.6, 3, 2000)], 1)
        assert np.abs(cam.project(pts) - hp.camera_project(cam.to_hp(), pts)).max() < 1e-9


READER = r"""
#include <stdio.h>
#include "profile.h"
int main(int argc, char **argv) {
    profile p;
    int k;
    if (argc < 2 || profile_load(&p, argv[1])) { fprintf(stderr, "%s\n", p.err); return 1; }
    printf("%d %d %d %.17g %.17g %.17g %.17g", (int)p.camera.model, p.camera.width, p.camera.height,
           p.camera.fx, p.camera.fy, p.camera.cx, p.camera.cy);
    for (k = 0; k < HP_CAMERA_COEFFS; k++) printf(" %.17g", p.camera.k[k]);
    printf("\n");
    return 0;
}
"""


def test_profile_reads_back_in_c_as_the_same_doubles(tmp_path):
    src = tmp_path / "reader.c"
    src.write_text(READER)
    exe = tmp_path / "reader"
    build = ROOT / "build"
    subprocess.run(["gcc", "-std=c99", "-I", str(ROOT / "lib"), "-I", str(ROOT / "app"), str(src),
                    str(ROOT / "app" / "profile.c"), str(ROOT / "app" / "ini_file.c"), str(build / "libhandpose.a"),
                    "-linih", "-lm", "-o", str(exe)],
                   check=True)
    for cam in (UVC, FISH):
        camera.write_opencv_yaml(tmp_path / "cam.yaml", cam)
        cli.main(["camera-profile", str(tmp_path / "cam.yaml"), "--out", str(tmp_path / "op.ini")])
        assert camera.read_profile(tmp_path / "op.ini") == camera.CameraModel(cam.model, cam.width, cam.height, cam.fx,
                                                                               cam.fy, cam.cx, cam.cy, cam.coeffs())
        out = subprocess.run([str(exe), str(tmp_path / "op.ini")], capture_output=True, text=True, check=True)
        v = out.stdout.split()
        assert int(v[0]) == hp.CAMERA_MODELS[cam.model] and (int(v[1]), int(v[2])) == (cam.width, cam.height)
        assert [float(x) for x in v[3:7]] == [cam.fx, cam.fy, cam.cx, cam.cy]
        assert [float(x) for x in v[7:7 + len(cam.coeffs())]] == cam.coeffs()


def test_mount_rotation_equals_the_renderers_mount():
    # the library's mount correction turns the camera as db_tools' renderer
    # turns it for a Mount of the same yaw, pitch and roll (the spec's order)
    from db_tools import render
    nominal = render.Camera()
    axes = lambda c: np.array([c.right, c.down, c.fwd])  # noqa: E731
    rng = np.random.default_rng(6)
    for yaw, pitch, roll in [(0, 6, 0), (7, 0, 0), (0, 0, 5), (-6, -6, 0)] + [tuple(rng.uniform(-9, 9, 3)) for _ in range(20)]:
        worn = render.Camera(render.Mount("t", 0, 0, 0, pitch, yaw, roll))
        want = axes(worn) @ axes(nominal).T
        assert np.abs(hp.mount_rotation(yaw, pitch, roll) - want).max() < 1e-12, (yaw, pitch, roll)


def test_numpy_inverse_equals_the_library():
    for cam in (UVC, FISH, camera.spec_camera()):
        u, v = np.meshgrid(np.arange(0, cam.width, 13) + 0.4, np.arange(0, cam.height, 11) + 0.2)
        px = np.stack([u.ravel(), v.ravel()], 1)
        got, want = cam.unproject(px), hp.camera_unproject(cam.to_hp(), px)
        assert not np.isnan(want).any()
        assert np.abs(got - want).max() < 1e-9


def test_the_spec_camera_through_its_model_renders_the_same_pixels():
    from db_tools import poses, render
    rng = np.random.default_rng(3)
    for p in poses.motion("random", 6, rng):
        a = render.render_silhouette(p)
        b = render.render_silhouette(p, camera=render.Camera(model=camera.spec_camera()))
        assert (a == b).all()


def _silhouette(ext, sil):
    rgb = np.where(sil[..., None], np.array([200, 140, 110], np.uint8), np.array([40, 90, 140], np.uint8))
    st, f = ext(rgb.astype(np.uint8), "rgb24")
    assert st == hp.HP_OK
    return hp.from_bitmap(f.silhouette)


def test_a_turned_or_other_camera_read_through_its_sampler_sees_the_databases_view():
    # the same poses rendered by the spec camera at the nominal mount and by
    # (1) the spec camera pitched 6 deg further down and yawed 4, (2) a
    # 640x480 100-deg pinhole, (3) a 110-deg fisheye: through the sampler of
    # the true camera and correction, the 64x64 silhouette is the nominal
    # one within a few pixels' rounding where the worn camera sees it;
    # uncorrected it is far from it. Where the worn camera does not see the
    # database's view (a turned camera loses an edge, a 90-deg fisheye of
    # 720x480 the bottom: 30 deg below the axis against 33.7), the sampler
    # reads the border's nearest pixel
    from db_tools import accuracy, poses, render
    from db_tools.suites.offspec import covered_points
    rng = np.random.default_rng(8)
    seq = poses.motion("grasp", 8, rng)
    nominal = hp.Extractor(720, 480, norm="fixed")
    wide, fish = accuracy.OFFSPEC["pinhole-640-100deg"][0], accuracy.OFFSPEC["fisheye-110deg"][0]
    fish90 = accuracy.OFFSPEC["fisheye-90deg"][0]
    cases = [("turned", render.Camera(render.Mount("t", 0, 0, 0, 6, 4, 0)), camera.spec_camera(), (4.0, 6.0, 0.0)),
             ("wide", render.Camera(model=wide), wide, (0.0, 0.0, 0.0)),
             ("fisheye", render.Camera(model=fish), fish, (0.0, 0.0, 0.0)),
             ("fisheye90", render.Camera(model=fish90), fish90, (0.0, 0.0, 0.0))]
    for name, cam, model, mount in cases:
        smp = hp.sampler(model.to_hp(), mount)
        covered = covered_points(model, mount)
        x, y = np.array(list(smp.x)), np.array(list(smp.y))
        # a turned camera loses an edge of the view, the 90-deg fisheye the bottom; the others see all of it
        assert {"turned": 0.8 < covered.mean() < 0.95, "fisheye90": 0.9 < covered.mean() < 0.97}.get(
            name, covered.mean() == 1.0), (name, covered.mean())
        border = (x == 0) | (x == model.width - 1) | (y == 0) | (y == model.height - 1)
        assert border[~covered].all() and (x >= 0).all() and (y >= 0).all(), name
        covered = covered.reshape(64, 64)
        corrected = hp.Extractor(model.width, model.height, sampler=smp)
        plain = hp.Extractor(model.width, model.height, norm="fixed")
        for p in seq:
            want = _silhouette(nominal, render.render_silhouette(p)) & covered
            frame = render.render_silhouette(p, camera=cam)
            got, raw = _silhouette(corrected, frame), _silhouette(plain, frame)
            diff, raw_diff = ((got != want) & covered).sum(), (raw != want).sum()
            assert diff <= 0.03 * want.sum() + 20, (name, diff, want.sum())
            assert raw_diff > 2 * diff + 20, (name, raw_diff, diff)


@pytest.mark.parametrize("cam", [UVC, camera.CameraModel("fisheye", 640, 480, 280.0, 279.4, 321.3, 238.9,
                                                         [0.031, -0.012, 0.004, -0.0009])], ids=["pinhole", "fisheye"])
def test_camera_calibrate_recovers_rendered_intrinsics(cam, tmp_path):
    # OpenCV's calibration through db_tools camera-calibrate, on photos of a
    # 9x6 board rendered through a known camera: focal length within 1 %,
    # principal point within 1 px; a profile comes out that the C side reads
    from db_tools import checkerboard
    paths = checkerboard.write_boards(tmp_path / "b", cam, 9, 6, 25.0, 12, seed=3)
    fish = ["--fisheye"] if cam.model == "fisheye" else []
    cli.main(["camera-calibrate", "--board", "9x6", "--square", "25", *fish, "--out", str(tmp_path / "cam.yaml"),
              "--profile", str(tmp_path / "p.ini"), *map(str, paths)])
    got = camera.load(tmp_path / "cam.yaml")
    assert got.model == cam.model and (got.width, got.height) == (cam.width, cam.height)
    assert abs(got.fx / cam.fx - 1) < 0.01 and abs(got.fy / cam.fy - 1) < 0.01, (got.fx, got.fy)
    assert abs(got.cx - cam.cx) < 1 and abs(got.cy - cam.cy) < 1, (got.cx, got.cy)
    assert camera.read_profile(tmp_path / "p.ini") == got
    # too few boards found: one sentence, nothing written
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((cam.height, cam.width), 128, np.uint8))
    with pytest.raises(SystemExit, match="found in 3 of 5 photos; 5 are needed"):
        cli.main(["camera-calibrate", "--board", "9x6", "--square", "25", *fish, "--out", str(tmp_path / "no.yaml"),
                  *map(str, paths[:3]), str(blank), str(blank)])
    assert not (tmp_path / "no.yaml").exists()
