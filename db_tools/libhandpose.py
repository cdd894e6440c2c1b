"""ctypes binding of libhandpose (build/libhandpose.so), numpy in and out.

The library is found at $HP_LIB or $HP_LIBHANDPOSE, else in the build
directory (db_tools.paths: $HP_BUILD, or the source tree's build/), else
where make install put it (pkg-config's libdir). Images are numpy
arrays: uint8 frames (H x W grey, H x W x 3 RGB, H x W x 2 YUYV bytes) and
bool masks; 64x64 bitmaps are (64, 64) bool.
Every call checks the status and raises HandposeError on a negative one.
"""
import ctypes as C

import numpy as np

HP_OK, HP_NO_HAND = 0, 1
FORMAT = {"grey": 1, "rgb24": 2, "yuyv": 3}
BINARIZE = {"auto": 0, "skin": 1, "otsu": 2, "fixed": 3, "learned": 4}
NORM = {"stretch": 0, "square": 1, "fixed": 2}


class HandposeError(RuntimeError):
    def __init__(self, status, what):
        self.status = status
        super().__init__(f"{what}: {_lib().hp_strerror(status).decode()} ({status})")


class Frame(C.Structure):
    _fields_ = [("data", C.c_void_p), ("size", C.c_size_t), ("width", C.c_int),
                ("height", C.c_int), ("stride", C.c_int), ("format", C.c_int)]


class Mask(C.Structure):
    _fields_ = [("words", C.c_void_p), ("width", C.c_int), ("height", C.c_int),
                ("stride_words", C.c_int)]


class Region(C.Structure):
    _fields_ = [(n, C.c_int) for n in ("x", "y", "width", "height", "area", "first_x", "first_y")]


class Rect(C.Structure):
    _fields_ = [(n, C.c_int) for n in ("x", "y", "width", "height")]


class Bitmap64(C.Structure):
    _fields_ = [("row", C.c_uint64 * 64)]


class SkinRange(C.Structure):
    _fields_ = [(n, C.c_uint8) for n in ("y_min", "y_max", "cb_min", "cb_max", "cr_min", "cr_max")]


class BinarizeParams(C.Structure):
    _fields_ = [("method", C.c_int), ("threshold", C.c_int), ("invert", C.c_int), ("skin", SkinRange),
                ("lut", C.c_void_p)]


class Params(C.Structure):
    _fields_ = [("binarize", BinarizeParams), ("norm", C.c_int), ("fixed_rect", Rect),
                ("min_area", C.c_int), ("edge_min_area", C.c_int), ("sampler", C.c_void_p), ("majority", C.c_int)]


class Features(C.Structure):
    _fields_ = [("silhouette", Bitmap64), ("contour", Bitmap64), ("ridge", Bitmap64),
                ("ridge_area", C.c_int), ("hlac", C.c_uint8 * 1600), ("hand", Region),
                ("source", Rect), ("threshold", C.c_int)]


class Camera(C.Structure):
    _fields_ = [("model", C.c_int), ("width", C.c_int), ("height", C.c_int), ("fx", C.c_double),
                ("fy", C.c_double), ("cx", C.c_double), ("cy", C.c_double), ("k", C.c_double * 5)]


CAMERA_MODELS = {"pinhole": 0, "fisheye": 1}


class MountCorrection(C.Structure):
    _fields_ = [("yaw", C.c_double), ("pitch", C.c_double), ("roll", C.c_double)]


class DbHeader(C.Structure):
    _fields_ = [("version", C.c_uint32), ("entry_count", C.c_uint32), ("joint_count", C.c_uint32),
                ("norm_mode", C.c_uint32), ("fixed_rect", Rect), ("edge_min_area", C.c_uint32),
                ("frame_width", C.c_uint32),
                ("frame_height", C.c_uint32), ("c_q16", C.c_uint32), ("c1_q24", C.c_uint32),
                ("c2_q24", C.c_uint32), ("c3_q8", C.c_uint32), ("c4_q8", C.c_uint32),
                ("build_id", C.c_uint8 * 16), ("flags", C.c_uint32), ("part_blocks", C.c_uint64 * 5),
                ("joint_names", (C.c_char * 24) * 20),
                ("description", C.c_char * 1024), ("camera", Camera), ("mount", MountCorrection),
                ("data_crc32", C.c_uint32), ("file_size", C.c_uint64), ("robot_count", C.c_uint32),
                ("robots_offset", C.c_uint64), ("robots_size", C.c_uint64)]


class Db(C.Structure):
    _fields_ = [("header", DbHeader), ("count", C.c_uint32)] + [
        (n, C.c_void_p) for n in ("area", "th2", "sil_blocks", "ridge_blocks", "sil_cells", "ridge_cells",
                                  "block_sums", "silhouettes", "ridges", "hlac", "joints", "weights")] + [
        ("internal", C.c_void_p * 2)]


class DbSource(C.Structure):
    _fields_ = [("count", C.c_uint32), ("silhouettes", C.c_void_p), ("ridges", C.c_void_p),
                ("hlac", C.c_void_p), ("joints", C.c_void_p), ("weights", C.c_void_p)]


class Match(C.Structure):
    _fields_ = [("index", C.c_int32), ("e_q8", C.c_uint64), ("p1", C.c_uint32), ("p2", C.c_uint32),
                ("runner_up", C.c_int32), ("runner_up_e_q8", C.c_uint64), ("dropped_p1", C.c_uint32),
                ("dropped_p2", C.c_uint32), ("pruned", C.c_uint32), ("evaluated", C.c_uint32),
                ("reached", C.c_uint32 * 5), ("work", C.c_uint32), ("scanned", C.c_uint32), ("cut", C.c_int)]






class Sampler(C.Structure):
    _fields_ = [("width", C.c_int), ("height", C.c_int), ("x", C.c_int16 * 4096), ("y", C.c_int16 * 4096)]


class PoseParams(C.Structure):
    _fields_ = [("k", C.c_int), ("parts", C.c_int), ("candidates", C.c_int), ("parts_mix_q8", C.c_uint32),
                ("blend", C.c_int), ("track", C.c_int), ("paper", C.c_int), ("robot", C.c_int),
                ("budget", C.c_uint32)]


class Pose(C.Structure):
    _fields_ = [("joint_cdeg", C.c_int32 * 20), ("spread_cdeg", C.c_int32 * 20), ("entries", C.c_int),
                ("match", Match), ("robot_joints", C.c_int), ("robot_cdeg", C.c_int32 * 64),
                ("robot_spread_cdeg", C.c_int32 * 64)]


_LIB = None


def _lib():
    global _LIB
    if _LIB is None:
        from .paths import library
        lib = C.CDLL(str(library()))
        P = C.POINTER
        sig = {
            "hp_strerror": (C.c_char_p, [C.c_int]),
            "hp_frame_init": (C.c_int, [P(Frame), C.c_int, C.c_void_p, C.c_size_t, C.c_int, C.c_int, C.c_int]),
            "hp_mask_size": (C.c_size_t, [C.c_int, C.c_int]),
            "hp_binarize_params_default": (None, [P(BinarizeParams)]),
            "hp_binarize": (C.c_int, [P(Frame), P(BinarizeParams), P(Mask), P(C.c_int)]),
            "hp_skin_lut_compile": (C.c_int, [C.c_void_p, C.c_void_p]),
            "hp_frame_luma": (C.c_int, [P(Frame), C.c_void_p, C.c_size_t]),
            "hp_otsu_threshold": (C.c_int, [P(C.c_uint32), P(C.c_int)]),
            "hp_label_workspace_size": (C.c_size_t, [C.c_int, C.c_int]),
            "hp_label_largest": (C.c_int, [P(Mask), P(Mask), C.c_void_p, C.c_size_t, P(Region), P(C.c_int)]),
            "hp_label_hand": (C.c_int, [P(Mask), P(Mask), C.c_void_p, C.c_size_t, C.c_int, P(Region),
                                        P(C.c_int)]),
            "hp_downscale": (C.c_int, [P(Mask), P(Rect), P(Bitmap64)]),
            "hp_contour": (C.c_int, [P(Bitmap64), P(Bitmap64)]),
            "hp_hlac": (C.c_int, [P(Bitmap64), C.c_void_p]),
            "hp_thin": (C.c_int, [P(Bitmap64), P(Bitmap64), P(C.c_int), P(C.c_int)]),
            "hp_params_default": (None, [P(Params)]),
            "hp_params_for_db": (C.c_int, [P(Params), P(DbHeader)]),
            "hp_params_check_db": (C.c_int, [P(Params), P(DbHeader), C.c_char_p, C.c_size_t]),
            "hp_features_workspace_size": (C.c_size_t, [C.c_int, C.c_int]),
            "hp_features_extract": (C.c_int, [P(Frame), P(Params), C.c_void_p, C.c_size_t, P(Features)]),
            "hp_crc32": (C.c_uint32, [C.c_uint32, C.c_void_p, C.c_size_t]),
            "hp_db_header_default": (None, [P(DbHeader), C.c_uint32]),
            "hp_db_size": (C.c_size_t, [C.c_uint32]),
            "hp_db_write": (C.c_int, [C.c_void_p, C.c_size_t, P(DbHeader), P(DbSource)]),
            "hp_db_open": (C.c_int, [P(Db), C.c_void_p, C.c_size_t, C.c_uint]),
            "hp_db_read_header": (C.c_int, [C.c_void_p, C.c_size_t, P(DbHeader)]),
            "hp_search": (C.c_int, [P(Db), P(Features), C.c_int32, P(Match)]),
            "hp_search_exhaustive": (C.c_int, [P(Db), P(Features), P(Match)]),
            "hp_search_k": (C.c_int, [P(Db), P(Features), C.c_int32, C.c_int, P(Match), P(C.c_int32),
                                      P(C.c_uint64)]),
            "hp_parts_rank": (C.c_int, [P(Db), P(Features), P(C.c_int32), C.c_int, C.c_int, C.c_uint32,
                                        P(C.c_int32), P(C.c_uint64)]),
            "hp_camera_default": (None, [P(Camera)]),
            "hp_camera_check": (C.c_int, [P(Camera)]),
            "hp_camera_project": (C.c_int, [P(Camera), P(C.c_double), P(C.c_double)]),
            "hp_camera_unproject": (C.c_int, [P(Camera), P(C.c_double), P(C.c_double)]),
            "hp_mount_rotation": (C.c_int, [P(MountCorrection), P(C.c_double)]),
            "hp_sampler_identity": (C.c_int, [P(Sampler), P(Rect), C.c_int, C.c_int]),
            "hp_sampler_make": (C.c_int, [P(Sampler), P(Camera), P(Rect), P(Camera), P(MountCorrection)]),
            "hp_pose_params_default": (None, [P(PoseParams)]),
            "hp_pose_params_check": (C.c_int, [P(PoseParams), P(Db), P(C.c_int)]),
            "hp_pose_params_reason": (C.c_char_p, [P(PoseParams), P(Db)]),
            "hp_pose_workspace_size": (C.c_size_t, []),
            "hp_pose_workspace_init": (C.c_int, [C.c_void_p, C.c_size_t]),
            "hp_pose_estimate": (C.c_int, [P(Db), P(PoseParams), P(Features), C.c_void_p, C.c_size_t, P(Pose)]),
            "hp_db_find_robot": (C.c_int, [P(Db), C.c_char_p]),
        }
        for name, (res, args) in sig.items():
            fn = getattr(lib, name)
            fn.restype, fn.argtypes = res, args
        _LIB = lib
    return _LIB


def _check(status, what):
    if status < 0:
        raise HandposeError(status, what)
    return status


# ---- conversions -------------------------------------------------------------

def pack_mask(mask):
    """bool (H, W) -> (uint64 words (H, ceil(W/64)), Mask view on them)."""
    mask = np.asarray(mask, dtype=bool)
    h, w = mask.shape
    nw = (w + 63) // 64
    padded = np.zeros((h, nw * 64), dtype=bool)
    padded[:, :w] = mask
    words = np.packbits(padded, axis=1, bitorder="little").view("<u8").astype(np.uint64)
    words = np.ascontiguousarray(words)
    return words, Mask(words.ctypes.data, w, h, nw)


def unpack_mask(words, width):
    bits = np.unpackbits(np.ascontiguousarray(words).view(np.uint8), axis=1, bitorder="little")
    return bits[:, :width].astype(bool)


def to_bitmap(img):
    img = np.asarray(img, dtype=bool)
    assert img.shape == (64, 64)
    b = Bitmap64()
    words = np.packbits(img, axis=1, bitorder="little").view("<u8").ravel()
    for y in range(64):
        b.row[y] = int(words[y])
    return b


def from_bitmap(b):
    words = np.array(list(b.row), dtype="<u8").reshape(64, 1)
    return unpack_mask(words, 64)


def make_frame(pixels, fmt=None):
    """A Frame view on a uint8 array; keep the array alive while it is used."""
    pixels = np.ascontiguousarray(pixels, dtype=np.uint8)
    if fmt is None:
        fmt = "grey" if pixels.ndim == 2 else "rgb24" if pixels.shape[2] == 3 else "yuyv"
    h, w = pixels.shape[:2]
    bpp = {"grey": 1, "rgb24": 3, "yuyv": 2}[fmt]
    f = Frame()
    _check(_lib().hp_frame_init(C.byref(f), FORMAT[fmt], pixels.ctypes.data, pixels.nbytes, w, h, w * bpp),
           "hp_frame_init")
    return f, pixels


# ---- stages --------------------------------------------------------------------

SKIN_BANDS = ("dark", "lit", "clipped")  # the profile's [skin] rows, HP_SKIN_BANDS


class SkinLut(C.Structure):
    _fields_ = [("rgb", C.c_uint32 * 1024), ("yuv", C.c_uint32 * 1024), ("rgb_any", C.c_uint8 * 128),
                ("yuv_any", C.c_uint8 * 128)]


def skin_lut(profile_path):
    """The learned skin of a profile's [skin] (hp_calibrate's rows of '#'
    and '.'), compiled by hp_skin_lut_compile; None without one."""
    import configparser
    cp = configparser.ConfigParser()
    cp.read(profile_path)
    if "skin" not in cp:
        return None
    model = (C.c_uint64 * (len(SKIN_BANDS) * 16))()
    for b, band in enumerate(SKIN_BANDS):
        for row in range(32):
            for i, ch in enumerate(cp["skin"][f"{band}_{row:02d}"]):
                if ch == "#":
                    cell = row * 32 + i
                    model[b * 16 + cell // 64] |= 1 << (cell % 64)
    lut = SkinLut()
    _check(_lib().hp_skin_lut_compile(C.byref(lut), model), "hp_skin_lut_compile")
    return lut


def binarize_params(method="auto", threshold=128, invert=False, skin=None, lut=None):
    p = BinarizeParams()
    _lib().hp_binarize_params_default(C.byref(p))
    p.method = BINARIZE[method]
    p.threshold = threshold
    p.invert = int(bool(invert))
    if lut is not None:
        p.lut = C.cast(C.pointer(lut), C.c_void_p)
    if skin:
        for k, v in skin.items():
            setattr(p.skin, k, v)
    return p


def binarize(pixels, fmt=None, **kw):
    f, keep = make_frame(pixels, fmt)
    words = np.zeros((f.height, (f.width + 63) // 64), dtype=np.uint64)
    m = Mask(words.ctypes.data, f.width, f.height, words.shape[1])
    t = C.c_int()
    p = binarize_params(**kw)
    _check(_lib().hp_binarize(C.byref(f), C.byref(p), C.byref(m), C.byref(t)), "hp_binarize")
    del keep
    return unpack_mask(words, f.width), t.value


def luma(pixels, fmt=None):
    f, keep = make_frame(pixels, fmt)
    out = np.zeros((f.height, f.width), dtype=np.uint8)
    _check(_lib().hp_frame_luma(C.byref(f), out.ctypes.data, out.nbytes), "hp_frame_luma")
    del keep
    return out


def otsu_threshold(hist):
    h = (C.c_uint32 * 256)(*[int(v) for v in hist])
    t = C.c_int()
    _check(_lib().hp_otsu_threshold(h, C.byref(t)), "hp_otsu_threshold")
    return t.value


def label_largest(mask, edge_min_area=None):
    """hp_label_largest, or hp_label_hand with edge_min_area."""
    words, m = pack_mask(mask)
    out = np.zeros_like(words)
    mo = Mask(out.ctypes.data, m.width, m.height, m.stride_words)
    n = _lib().hp_label_workspace_size(m.width, m.height)
    ws = np.zeros(n // 8 + 1, dtype=np.uint64)
    r, count = Region(), C.c_int()
    if edge_min_area is None:
        _check(_lib().hp_label_largest(C.byref(m), C.byref(mo), ws.ctypes.data, ws.nbytes, C.byref(r),
                                       C.byref(count)), "hp_label_largest")
    else:
        _check(_lib().hp_label_hand(C.byref(m), C.byref(mo), ws.ctypes.data, ws.nbytes, edge_min_area, C.byref(r),
                                    C.byref(count)), "hp_label_hand")
    region = {k: getattr(r, k) for k, _ in Region._fields_}
    return unpack_mask(out, m.width), region, count.value


def downscale(mask, rect):
    words, m = pack_mask(mask)
    out = Bitmap64()
    _check(_lib().hp_downscale(C.byref(m), C.byref(Rect(*rect)), C.byref(out)), "hp_downscale")
    return from_bitmap(out)


def contour(img):
    out = Bitmap64()
    _check(_lib().hp_contour(C.byref(to_bitmap(img)), C.byref(out)), "hp_contour")
    return from_bitmap(out)


def hlac(img):
    out = np.zeros(1600, dtype=np.uint8)
    _check(_lib().hp_hlac(C.byref(to_bitmap(img)), out.ctypes.data), "hp_hlac")
    return out


def thin(img):
    out, area, passes = Bitmap64(), C.c_int(), C.c_int()
    _check(_lib().hp_thin(C.byref(to_bitmap(img)), C.byref(out), C.byref(area), C.byref(passes)), "hp_thin")
    return from_bitmap(out), area.value, passes.value


def params(norm="fixed", fixed_rect=(0, 0, 0, 0), min_area=None, edge_min_area=None, **binarize_kw):
    p = Params()
    _lib().hp_params_default(C.byref(p))
    p.binarize = binarize_params(**binarize_kw)
    p.norm = NORM[norm]
    p.fixed_rect = Rect(*fixed_rect)
    if min_area is not None:
        p.min_area = min_area
    if edge_min_area is not None:
        p.edge_min_area = edge_min_area
    return p


class Extractor:
    """Feature extraction with a workspace reused across frames of one size."""

    def __init__(self, width, height, sampler=None, **params_kw):
        self.width, self.height = width, height
        n = _lib().hp_features_workspace_size(width, height)
        if n == 0:
            raise HandposeError(-2, "hp_features_workspace_size")
        self._ws = np.zeros(n // 8 + 1, dtype=np.uint64)
        self.params = params(**params_kw)
        self._sampler = sampler  # kept alive while the params point at it
        if sampler is not None:
            self.params.sampler = C.cast(C.pointer(sampler), C.c_void_p)

    @classmethod
    def for_db(cls, width, height, header, sampler=None, **params_kw):
        """An extractor making features as database header's were made
        (hp_params_for_db: its normalization, fixed rectangle and edge-region
        area). header: the ctypes hp_db_header (Database.db.header) or an
        hpdb.Header; params_kw: the other settings (binarization, ...)."""
        ext = cls(width, height, sampler=sampler, **params_kw)
        if not isinstance(header, DbHeader):
            h = DbHeader()
            h.norm_mode, h.fixed_rect, h.edge_min_area = header.norm_mode, Rect(*header.fixed_rect), \
                header.edge_min_area
            header = h
        _check(_lib().hp_params_for_db(C.byref(ext.params), C.byref(header)), "hp_params_for_db")
        return ext

    def check_db(self, header):
        """None when these settings make header's features, else the
        sentence hp_params_check_db gives."""
        why = C.create_string_buffer(160)
        st = _lib().hp_params_check_db(C.byref(self.params), C.byref(header), why, len(why))
        return None if st == HP_OK else why.value.decode()

    def __call__(self, pixels, fmt=None):
        f, keep = make_frame(pixels, fmt)
        out = Features()
        st = _check(_lib().hp_features_extract(C.byref(f), C.byref(self.params), self._ws.ctypes.data,
                                               self._ws.nbytes, C.byref(out)), "hp_features_extract")
        del keep
        return st, out


# ---- database and search ----------------------------------------------------------

def db_write_c(header_fields, silhouettes, ridges, hlac, joints, weights=None):
    """The C writer's bytes for this content (header_fields: attributes to set
    on hp_db_header_default())."""
    sil = np.ascontiguousarray(silhouettes, dtype=np.uint64)
    rid = np.ascontiguousarray(ridges, dtype=np.uint64)
    hl = np.ascontiguousarray(hlac, dtype=np.uint8)
    jt = np.ascontiguousarray(joints, dtype=np.int16)
    n = sil.shape[0]
    h = DbHeader()
    _lib().hp_db_header_default(C.byref(h), n)
    for k, v in header_fields.items():
        if k == "fixed_rect":
            h.fixed_rect = Rect(*v)
        elif k == "description":
            h.description = v.encode()
        elif k == "build_id":
            h.build_id = (C.c_uint8 * 16)(*v)
        elif k == "part_blocks":
            h.part_blocks = (C.c_uint64 * 5)(*v)
            h.flags = 1 if any(v) else 0
        elif k == "camera":  # hpdb.Header's (model, fx, fy, cx, cy, k)
            model, fx, fy, cx, cy, kk = v
            h.camera = Camera(CAMERA_MODELS[model], 0, 0, fx, fy, cx, cy, (C.c_double * 5)(*kk))
        elif k == "mount":
            h.mount = MountCorrection(*v)
        else:
            setattr(h, k, v)
    if "camera" not in header_fields:
        _lib().hp_db_spec_camera(C.byref(h.camera), h.frame_width, h.frame_height)
    h.camera.width, h.camera.height = h.frame_width, h.frame_height
    size = _lib().hp_db_size(n)
    out = np.zeros(size // 8 + 1, dtype=np.uint64)
    wt = None if weights is None else np.ascontiguousarray(weights, dtype=np.uint16)
    src = DbSource(n, sil.ctypes.data, rid.ctypes.data, hl.ctypes.data, jt.ctypes.data,
                   None if wt is None else wt.ctypes.data)
    _check(_lib().hp_db_write(out.ctypes.data, size, C.byref(h), C.byref(src)), "hp_db_write")
    return out.view(np.uint8)[:size].tobytes()


class Database:
    """A database opened in place by hp_db_open() (the bytes are kept alive)."""

    def __init__(self, data, trusted=False):
        self._buf = np.frombuffer(bytes(data), dtype=np.uint8).copy() if not isinstance(data, np.ndarray) else data
        if self._buf.ctypes.data % 8:
            raise ValueError("database buffer must be 8-byte aligned")
        self.db = Db()
        self.status = _lib().hp_db_open(C.byref(self.db), self._buf.ctypes.data, self._buf.nbytes,
                                        1 if trusted else 0)
        _check(self.status, "hp_db_open")

    @classmethod
    def from_file(cls, path, trusted=False):
        try:
            return cls(np.fromfile(path, dtype=np.uint8), trusted)
        except HandposeError as e:  # say which file
            raise HandposeError(e.status, f"{path}") from None

    def find_robot(self, name):
        """hp_db_find_robot: the index of the robot section named name."""
        return _check(_lib().hp_db_find_robot(C.byref(self.db), name.encode()), f"robot {name!r}")

    def search(self, features, seed=-1, exhaustive=False):
        m = Match()
        if exhaustive:
            st = _lib().hp_search_exhaustive(C.byref(self.db), C.byref(features), C.byref(m))
        else:
            st = _lib().hp_search(C.byref(self.db), C.byref(features), seed, C.byref(m))
        _check(st, "hp_search")
        return st, m


def search_k(database, features, k, seed=-1):
    """(status, Match, indices, E_q8) of the k best (exact)."""
    m = Match()
    idx = (C.c_int32 * k)()
    e = (C.c_uint64 * k)()
    st = _check(_lib().hp_search_k(C.byref(database.db), C.byref(features), seed, k, C.byref(m), idx, e),
                "hp_search_k")
    return st, m, list(idx), list(e)


def parts_rank(database, features, cand, k, others_q8, scores=False):
    """hp_parts_rank: (5, k) entry indices, per part the k best of cand
    (and, with scores, their (5, k) scores too)."""
    c = (C.c_int32 * max(len(cand), 1))(*cand)
    out = (C.c_int32 * (5 * k))()
    sc = (C.c_uint64 * (5 * k))()
    _check(_lib().hp_parts_rank(C.byref(database.db), C.byref(features), c, len(cand), k, others_q8, out, sc),
           "hp_parts_rank")
    best = np.array(list(out), dtype=np.int32).reshape(5, k)
    return (best, np.array(list(sc), dtype=np.uint64).reshape(5, k)) if scores else best


def camera(model="pinhole", width=None, height=None, fx=None, fy=None, cx=None, cy=None, k=()):
    """hp_camera: the spec's camera (hp_camera_default) but for what is given;
    k: the distortion coefficients in OpenCV's order (pinhole up to 5,
    fisheye 4)."""
    c = Camera()
    _lib().hp_camera_default(C.byref(c))
    c.model = CAMERA_MODELS[model]
    for name, v in (("width", width), ("height", height), ("fx", fx), ("fy", fy), ("cx", cx), ("cy", cy)):
        if v is not None:
            setattr(c, name, v)
    if len(k) > 5:
        raise ValueError("at most 5 distortion coefficients")
    for i in range(5):
        c.k[i] = float(k[i]) if i < len(k) else 0.0
    _check(_lib().hp_camera_check(C.byref(c)), "hp_camera_check")
    return c


def camera_project(cam, points):
    """(N, 3) camera-frame points -> (N, 2) pixels by hp_camera_project;
    NaN where the library refuses the point."""
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    out = np.full((len(pts), 2), np.nan)
    uv = (C.c_double * 2)()
    for i, p in enumerate(pts):
        if _lib().hp_camera_project(C.byref(cam), (C.c_double * 3)(*p), uv) == HP_OK:
            out[i] = uv[0], uv[1]
    return out


def camera_unproject(cam, pixels):
    """(N, 2) pixels -> (N, 3) unit rays by hp_camera_unproject; NaN where
    the model has no inverse."""
    px = np.ascontiguousarray(pixels, dtype=np.float64).reshape(-1, 2)
    out = np.full((len(px), 3), np.nan)
    ray = (C.c_double * 3)()
    for i, p in enumerate(px):
        if _lib().hp_camera_unproject(C.byref(cam), (C.c_double * 2)(*p), ray) == HP_OK:
            out[i] = ray[0], ray[1], ray[2]
    return out


def mount_rotation(yaw=0.0, pitch=0.0, roll=0.0):
    """hp_mount_rotation: 3x3, row a the worn camera's axis a in the nominal
    camera's coordinates (x right, y down, z optical)."""
    r = (C.c_double * 9)()
    _check(_lib().hp_mount_rotation(C.byref(MountCorrection(yaw, pitch, roll)), r), "hp_mount_rotation")
    return np.array(list(r)).reshape(3, 3)


def sampler(cam, mount=(0.0, 0.0, 0.0), db_cam=None, db_rect=None):
    """hp_sampler_make: the table that reads frames of camera cam (an
    hp_camera) worn turned by mount (yaw, pitch, roll) as the database
    camera db_cam (default the spec's) sees its rectangle db_rect (default
    its whole frame)."""
    dbc = db_cam or camera()
    rect = Rect(*(db_rect or (0, 0, dbc.width, dbc.height)))
    s = Sampler()
    _check(_lib().hp_sampler_make(C.byref(s), C.byref(dbc), C.byref(rect), C.byref(cam),
                                  C.byref(MountCorrection(*mount))), "hp_sampler_make")
    return s


def pose_params(paper=False, k=None, parts=None, candidates=None, parts_mix=None, mean=False, track=True,
                robot=-1):
    """hp_pose_params: the product's (hp_pose_params_default) but for what is
    given. parts: None (when the database has a part table), True or False;
    robot: the index of a robot section to answer in too."""
    p = PoseParams()
    _lib().hp_pose_params_default(C.byref(p))
    p.robot = robot
    p.paper = int(bool(paper))
    p.track = int(bool(track))
    p.blend = 1 if mean else 0
    if k is not None:
        p.k = k
    if parts is not None:
        p.parts = int(bool(parts))
    if candidates is not None:
        p.candidates = candidates
    if parts_mix is not None:
        p.parts_mix_q8 = parts_mix
    return p


class PoseEstimator:
    """hp_pose_estimate over one video stream: its workspace (the tracker)
    kept between frames. Calling it gives (status, Pose); HP_NO_MATCH
    (every entry dropped) is a status, errors raise."""

    def __init__(self, database, **params_kw):
        self.database = database
        self.params = pose_params(**params_kw)
        parts = C.c_int()
        st = _lib().hp_pose_params_check(C.byref(self.params), C.byref(database.db), C.byref(parts))
        if st < 0:
            why = _lib().hp_pose_params_reason(C.byref(self.params), C.byref(database.db))
            _check(st, f"hp_pose_params_check: {why.decode() if why else 'refused'}")
        self.parts = bool(parts.value)
        n = _lib().hp_pose_workspace_size()
        self._ws = np.zeros(n // 8 + 1, dtype=np.uint64)
        self.reset()

    def reset(self):
        """A new video: forget the previous frame."""
        _check(_lib().hp_pose_workspace_init(self._ws.ctypes.data, self._ws.nbytes), "hp_pose_workspace_init")

    def __call__(self, features):
        out = Pose()
        st = _check(_lib().hp_pose_estimate(C.byref(self.database.db), C.byref(self.params), C.byref(features),
                                            self._ws.ctypes.data, self._ws.nbytes, C.byref(out)),
                    "hp_pose_estimate")
        return st, out


def db_open_status(data, trusted=False):
    """hp_db_open()'s status on these bytes (no exception)."""
    data = bytes(data)
    buf = np.zeros(len(data) // 8 + 1, dtype=np.uint64)  # 8-byte aligned, never empty
    buf.view(np.uint8)[:len(data)] = np.frombuffer(data, dtype=np.uint8)
    return _lib().hp_db_open(C.byref(Db()), buf.ctypes.data, len(data), 1 if trusted else 0)


def features_of_silhouette(sil):
    """hp_features for a 64x64 bool silhouette (contour, HLAC, ridge by the library)."""
    f = Features()
    f.silhouette = to_bitmap(sil)
    _check(_lib().hp_contour(C.byref(f.silhouette), C.byref(f.contour)), "hp_contour")
    _check(_lib().hp_hlac(C.byref(f.contour), f.hlac), "hp_hlac")
    area, passes = C.c_int(), C.c_int()
    _check(_lib().hp_thin(C.byref(f.silhouette), C.byref(f.ridge), C.byref(area), C.byref(passes)), "hp_thin")
    f.ridge_area = area.value
    return f


def bitmap_words(b):
    return np.array(list(b.row), dtype=np.uint64)
