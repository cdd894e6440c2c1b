"""The spec's constants (docs/hand-model.md), defined here once for
Python: the camera, the database's size and the paper's search constants.
lib/handpose.h defines them for C (HP_SPEC_*, HP_CAMERA_*_COEFFS);
tests/python/test_spec.py checks that the two agree."""

WIDTH, HEIGHT = 720, 480  # frames, pixels
HFOV_DEG = 90.0  # across the width
FX = FY = WIDTH / 2  # (width / 2) / tan(45 deg)
CX, CY = (WIDTH - 1) / 2, (HEIGHT - 1) / 2  # the image centre, pixel centres at integers
PINHOLE_COEFFS = 5  # k1, k2, p1, p2, k3 (OpenCV's order)
FISHEYE_COEFFS = 4  # k1, k2, k3, k4
DB_ENTRIES = 20448  # the paper's database size, the default database's
# the default database's hand shapes of each family (db_tools build
# --shapes), chosen by the family table (docs/accuracy.md, "Hand families")
DB_SHAPES = 12
# the paper's search constants, fixed point as the database stores them
C_Q16 = 16384  # C = 0.25
C1_Q24 = 33554  # C1 = 0.002
C2_Q24 = 503316  # C2 = 0.03
C3_Q8 = 204800  # C3 = 800
C4_Q8 = 204800  # C4 = 800
