"""Read and write libhandpose databases (docs/db-format.md), with numpy.

write() produces the same bytes as the C library's hp_db_write() for the
same content; read() checks what hp_db_open() checks and returns numpy
views of the sections (memory-mapped when given a path). embed_asm() and
embed_c() turn a database file into something the firmware links.
"""
import zlib
from dataclasses import dataclass, field
from typing import Optional
from pathlib import Path

import numpy as np

from . import spec
from .hand_model import JOINTS  # the spec's order, as the C side's hp_joint_names

MAGIC = b"HPDB\r\n\x1a\n"
VERSION = 5  # 4 (no edge_min_area), 3 (no robots) and 2 (also rendered for the spec's camera) still read
EDGE_MIN_AREA_V4 = 1000  # the edge-region area formats 2-4's features were made with (HP_DB_EDGE_MIN_AREA_V4)
HEADER_SIZE = 2048
ALIGN = 64
NAME_LEN = 24
TEXT_LEN = 1024
MAX_ENTRIES = 1 << 24
PARTS = 5
FLAG_PARTS = 1  # the header holds a region (8x8-block mask) per part of the hand
FEATURE_LAYOUT = 1
HLAC_SIZE = 1600
NORM = {"stretch": 0, "square": 1, "fixed": 2}
MAX_ROBOTS = 16
ROBOT_MAX_JOINTS = 64
ROBOT_NAME_LEN = 32
ROBOT_TEXT_LEN = 256
ROBOT_VALUES = 320 + 40 * ROBOT_MAX_JOINTS  # the descriptor's size: the values start there
WHOLE_HAND = 255  # a robot joint no one finger moves: blended from the whole hand's list

# sections in file order: name, bytes per entry, numpy dtype, per-entry shape
SECTIONS = [
    ("area", 2, "<u2", ()),
    ("th2", 2, "<u2", ()),
    ("sil_blocks", 8, "<u8", ()),
    ("ridge_blocks", 8, "<u8", ()),
    ("sil_cells", 32, "<u8", (4,)),
    ("ridge_cells", 32, "<u8", (4,)),
    ("block_sums", 384, "<u2", (64, 3)),
    ("silhouettes", 512, "<u8", (64,)),
    ("ridges", 512, "<u8", (64,)),
    ("hlac", HLAC_SIZE, "u1", (HLAC_SIZE,)),
    ("joints", 40, "<i2", (20,)),
    ("weights", 2, "<u2", ()),
]

# header field offsets (format version 5)
OFF = dict(version=8, header_size=12, header_crc=16, data_crc=20, file_size=24, count=32,
           joints=36, flags=40, norm=44, rect=48, frame_w=64, frame_h=68, sil=72, blocks=76,
           patterns=80, layout=84, c=88, c1=92, c2=96, c3=100, c4=104, nsections=108,
           build_id=112, sections=128, parts=320, robots=360, names=384, text=864, camera=1888, cam_doubles=1896,
           mount=1968, edge=1992, end_v2=1888, end_v4=1992, end=1996)
CAMERA_MODELS = ("pinhole", "fisheye")


@dataclass
class Robot:
    """A robot hand's joints for every entry (docs/retargeting.md): values
    (N, J) int16 in 0.01 degree, each within [lower, upper]; parts: per
    joint the part of the hand (0 thumb .. 4 little) whose blend it takes,
    or WHOLE_HAND."""
    name: str
    joint_names: list
    lower_cdeg: list
    upper_cdeg: list
    parts: list
    values: np.ndarray
    description: str = ""

    def check(self, count):
        j = len(self.joint_names)
        v = np.asarray(self.values)
        if not (0 < len(self.name.encode()) < ROBOT_NAME_LEN) or not 1 <= j <= ROBOT_MAX_JOINTS:
            raise ValueError(f"robot {self.name!r}: a name of 1..{ROBOT_NAME_LEN - 1} bytes, "
                             f"1..{ROBOT_MAX_JOINTS} joints")
        if len(set(self.joint_names)) != j or any(not 0 < len(n.encode()) < ROBOT_NAME_LEN for n in self.joint_names):
            raise ValueError(f"robot {self.name}: joint names unique, 1..{ROBOT_NAME_LEN - 1} bytes")
        if not (len(self.lower_cdeg) == len(self.upper_cdeg) == len(self.parts) == j):
            raise ValueError(f"robot {self.name}: limits and parts, one per joint")
        if any(not -32768 <= lo <= hi <= 32767 for lo, hi in zip(self.lower_cdeg, self.upper_cdeg)):
            raise ValueError(f"robot {self.name}: limits lower <= upper, within int16")
        if any(p not in (0, 1, 2, 3, 4, WHOLE_HAND) for p in self.parts):
            raise ValueError(f"robot {self.name}: parts 0..4 or WHOLE_HAND")
        if v.shape != (count, j) or (count and ((v < np.array(self.lower_cdeg)).any()
                                                 or (v > np.array(self.upper_cdeg)).any())):
            raise ValueError(f"robot {self.name}: values (entries, joints) within the limits")
        if len(self.description.encode()) >= ROBOT_TEXT_LEN:
            raise ValueError(f"robot {self.name}: a description under {ROBOT_TEXT_LEN} bytes")

    def to_bytes(self, count):
        self.check(count)
        j = len(self.joint_names)
        b = bytearray(robot_bytes(count, j))
        b[0:ROBOT_NAME_LEN] = _text(self.name, ROBOT_NAME_LEN)
        b[32:36] = j.to_bytes(4, "little")
        b[64:64 + ROBOT_TEXT_LEN] = _text(self.description, ROBOT_TEXT_LEN)
        for k in range(j):
            o = 320 + 40 * k
            b[o:o + ROBOT_NAME_LEN] = _text(self.joint_names[k], ROBOT_NAME_LEN)
            b[o + 32:o + 36] = np.array([self.lower_cdeg[k], self.upper_cdeg[k]], "<i2").tobytes()
            b[o + 36] = self.parts[k]
        v = np.ascontiguousarray(self.values, dtype="<i2").tobytes()
        b[ROBOT_VALUES:ROBOT_VALUES + len(v)] = v
        return bytes(b)


def robot_bytes(count, joints):
    """Bytes of a robot section of `joints` joints over `count` entries."""
    return ROBOT_VALUES + _align(2 * count * joints)


def _robots_bytes(robots, count):
    names = [r.name for r in robots]
    if len(robots) > MAX_ROBOTS or len(set(names)) != len(names):
        raise ValueError(f"at most {MAX_ROBOTS} robots, each name once")
    return b"".join(r.to_bytes(count) for r in robots)


class DatabaseError(ValueError):
    """A file that is not a valid libhandpose database; .code names the C status."""

    def __init__(self, code, msg):
        self.code = code
        super().__init__(f"{code}: {msg}")


@dataclass
class Header:
    entry_count: int = 0
    norm_mode: int = NORM["fixed"]
    fixed_rect: tuple = (0, 0, 0, 0)
    edge_min_area: int = EDGE_MIN_AREA_V4  # hp_params.edge_min_area the features were made with
    frame_width: int = spec.WIDTH
    frame_height: int = spec.HEIGHT
    c_q16: int = spec.C_Q16
    c1_q24: int = spec.C1_Q24
    c2_q24: int = spec.C2_Q24
    c3_q8: int = spec.C3_Q8
    c4_q8: int = spec.C4_Q8
    build_id: bytes = bytes(16)
    part_blocks: tuple = ()  # HP_PARTS block masks (thumb, index, middle, ring, little) or () for none
    description: str = ""
    data_crc32: int = 0
    file_size: int = 0
    joint_names: list = field(default_factory=lambda: list(JOINTS))
    # the camera the entries were rendered through: (model, fx, fy, cx, cy,
    # (k1..k5)), OpenCV's conventions, its size the frame size; None: the
    # spec's pinhole at the frame size (spec_camera)
    camera: Optional[tuple] = None
    mount: tuple = (0.0, 0.0, 0.0)  # yaw, pitch, roll deg against the spec's nominal mount
    robot_count: int = 0     # what read_header found (write() takes the robots themselves)
    robots_offset: int = 0
    robots_size: int = 0
    version: int = VERSION  # what read_header found; write() always writes VERSION

    def camera_or_spec(self):
        return self.camera if self.camera is not None else spec_camera(self.frame_width, self.frame_height)


def spec_camera(width, height):
    """The spec's pinhole (90 deg across the width, centred, no
    distortion) at width x height, as hp_db_spec_camera gives it."""
    return ("pinhole", width / 2.0, width / 2.0, (width - 1) / 2.0, (height - 1) / 2.0, (0.0,) * 5)


def _align(v):
    return (v + ALIGN - 1) & ~(ALIGN - 1)


def layout(count):
    """[(offset, size)] per section and the file size."""
    pos, out = HEADER_SIZE, []
    for _, elem, _, _ in SECTIONS:
        out.append((pos, count * elem))
        pos = _align(pos + count * elem)
    return out, pos


def block_masks(rows):
    """(N, 64) uint64 rows -> (N,) uint64: bit by*8+bx set if that 8x8 block has a pixel."""
    rows = np.asarray(rows, dtype=np.uint64).reshape(-1, 8, 8)
    anyrow = np.bitwise_or.reduce(rows, axis=2)                 # (N, 8 block rows)
    bytes_ = anyrow.astype("<u8").view(np.uint8).reshape(-1, 8, 8)  # byte bx of block row by
    bits = (bytes_ != 0).reshape(-1, 64)
    return np.packbits(bits, axis=1, bitorder="little").view("<u8").reshape(-1)


def cell_masks(rows):
    """(N, 64) uint64 rows -> (N, 4) uint64: bit cy*16+cx set if that 4x4 cell has a pixel."""
    rows = np.asarray(rows, dtype=np.uint64).reshape(-1, 16, 4)
    anyrow = np.bitwise_or.reduce(rows, axis=2)                     # (N, 16 cell rows)
    nib = np.unpackbits(anyrow.astype("<u8").view(np.uint8).reshape(-1, 16, 8), axis=2, bitorder="little")
    cells = nib.reshape(-1, 16, 16, 4).any(axis=3).reshape(-1, 256)  # cell cx of cell row cy
    return np.packbits(cells, axis=1, bitorder="little").view("<u8").reshape(-1, 4)


def th2_of(area, c1_q24, c2_q24):
    a = np.asarray(area, dtype=np.uint64)
    v = (np.uint64(c1_q24) * a * a + np.uint64(c2_q24) * a) >> np.uint64(24)
    return np.minimum(v, 65535).astype("<u2")


def derived(silhouettes, ridges, hlac, header):
    area = np.bitwise_count(ridges).sum(axis=1).astype("<u2")
    return {
        "area": area,
        "th2": th2_of(area, header.c1_q24, header.c2_q24),
        "sil_blocks": block_masks(silhouettes),
        "ridge_blocks": block_masks(ridges),
        "sil_cells": cell_masks(silhouettes),
        "ridge_cells": cell_masks(ridges),
        "block_sums": np.stack([hlac.reshape(-1, 64, 25)[:, :, a:b].sum(axis=2, dtype=np.uint32)
                                for a, b in ((0, 1), (1, 5), (5, 25))], axis=2).astype("<u2"),
    }


def _text(s, n):
    b = s.encode() if isinstance(s, str) else bytes(s)
    b = b[:n - 1]
    return b + bytes(n - len(b))


def _header_crc(hdr):
    h = bytearray(hdr)
    h[16:20] = bytes(4)
    return zlib.crc32(bytes(h))


def write(path, header, silhouettes, ridges, hlac, joints, weights=None, robots=()):
    """Write a database. silhouettes, ridges: (N, 64) uint64 rows (bit x of
    row y = pixel x, y); hlac: (N, 1600) uint8 <= 64; joints: (N, 20) int16
    in 0.01 degree; weights: (N,) poses behind each entry, 1..65535 (None:
    all 1); robots: [Robot]. The file is written next to path and renamed, so an
    existing database is never left half written."""
    data = to_bytes(header, silhouettes, ridges, hlac, joints, weights, robots)
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data)
    tmp.replace(path)
    return len(data)


def _check_sections(sil, rid, hl, jt=None):
    n = sil.shape[0]
    if not (rid.shape[0] == hl.shape[0] == n) or (jt is not None and jt.shape[0] != n) or n > MAX_ENTRIES:
        raise ValueError("sections disagree on the entry count, or too many entries")
    if hl.size and hl.max() > 64:
        raise ValueError("HLAC counts are at most 64")


def _weights(weights, n):
    wt = np.ones(n, "<u2") if weights is None else np.asarray(weights)
    if wt.shape != (n,) or (n and (wt.min() < 1 or wt.max() > 65535)):
        raise ValueError("weights: one per entry, 1..65535")
    return wt.astype("<u2")


def _header_bytes(header, n, secs, total, data_crc, robots=(0, 0, 0)):
    """The header of a file of n entries laid out as secs (layout(n)), its
    data CRC and its robot sections (count, offset, size) given; the header
    CRC is computed here."""
    buf = bytearray(HEADER_SIZE)

    def put(name, fmt_dtype, value):
        o = OFF[name]
        b = np.array(value, dtype=fmt_dtype).tobytes()
        buf[o:o + len(b)] = b

    buf[0:8] = MAGIC
    put("version", "<u4", VERSION)
    put("header_size", "<u4", HEADER_SIZE)
    put("file_size", "<u8", total)
    put("count", "<u4", n)
    put("joints", "<u4", 20)
    put("norm", "<u4", header.norm_mode)
    put("rect", "<i4", list(header.fixed_rect))
    if not 0 <= header.edge_min_area <= 1 << 24:
        raise ValueError(f"edge_min_area {header.edge_min_area}: 0..2^24 pixels")
    put("edge", "<u4", header.edge_min_area)
    put("frame_w", "<u4", header.frame_width)
    put("frame_h", "<u4", header.frame_height)
    put("sil", "<u4", 64)
    put("blocks", "<u4", 8)
    put("patterns", "<u4", 25)
    put("layout", "<u4", FEATURE_LAYOUT)
    for k in ("c", "c1", "c2", "c3", "c4"):
        put(k, "<u4", getattr(header, {"c": "c_q16", "c1": "c1_q24", "c2": "c2_q24",
                                       "c3": "c3_q8", "c4": "c4_q8"}[k]))
    put("nsections", "<u4", len(SECTIONS))
    parts = tuple(int(v) for v in header.part_blocks)
    if parts and (len(parts) != PARTS or not all(0 < v < 1 << 64 for v in parts)):
        raise ValueError(f"part_blocks: {PARTS} non-zero 64-bit block masks, or none")
    if parts:
        put("flags", "<u4", FLAG_PARTS)
        put("parts", "<u8", list(parts))
    buf[OFF["build_id"]:OFF["build_id"] + 16] = bytes(header.build_id)[:16].ljust(16, b"\0")
    for i, (off, size) in enumerate(secs):
        o = OFF["sections"] + 16 * i
        buf[o:o + 16] = np.array([off, size], dtype="<u8").tobytes()
    for j, name in enumerate(JOINTS):
        o = OFF["names"] + NAME_LEN * j
        buf[o:o + NAME_LEN] = _text(name, NAME_LEN)
    buf[OFF["text"]:OFF["text"] + TEXT_LEN] = _text(header.description, TEXT_LEN)
    model, fx, fy, cx, cy, k = header.camera_or_spec()
    k = tuple(float(v) for v in k) + (0.0,) * (5 - len(k))
    if model not in CAMERA_MODELS or len(k) != 5 or len(header.mount) != 3:
        raise ValueError("camera: (pinhole | fisheye, fx, fy, cx, cy, up to 5 coefficients); mount: 3 angles")
    put("camera", "<u4", CAMERA_MODELS.index(model))
    put("cam_doubles", "<f8", [fx, fy, cx, cy, *k])
    put("mount", "<f8", [float(v) for v in header.mount])
    if robots[0]:
        put("robots", "<u8", [robots[1], robots[2]])
        buf[OFF["robots"] + 16:OFF["robots"] + 20] = int(robots[0]).to_bytes(4, "little")
    put("data_crc", "<u4", data_crc)
    put("header_crc", "<u4", _header_crc(buf))
    return bytes(buf)


def to_bytes(header, silhouettes, ridges, hlac, joints, weights=None, robots=()):
    sil = np.ascontiguousarray(silhouettes, dtype=np.uint64).reshape(-1, 64)
    rid = np.ascontiguousarray(ridges, dtype=np.uint64).reshape(-1, 64)
    hl = np.ascontiguousarray(hlac, dtype=np.uint8).reshape(-1, HLAC_SIZE)
    jt = np.ascontiguousarray(joints, dtype=np.int16).reshape(-1, 20)
    _check_sections(sil, rid, hl, jt)
    n = sil.shape[0]
    wt = _weights(weights, n)
    secs, entries_end = layout(n)
    rb = _robots_bytes(robots, n)
    total = entries_end + len(rb)
    buf = bytearray(total)
    d = derived(sil, rid, hl, header)
    d.update(silhouettes=sil, ridges=rid, hlac=hl, joints=jt, weights=wt)
    for (name, _, dtype, _), (off, size) in zip(SECTIONS, secs):
        buf[off:off + size] = np.ascontiguousarray(d[name], dtype=dtype).tobytes()
    buf[entries_end:] = rb
    buf[:HEADER_SIZE] = _header_bytes(header, n, secs, total, zlib.crc32(memoryview(buf)[HEADER_SIZE:]),
                                      (len(robots), entries_end if robots else 0, len(rb)))
    return bytes(buf)


def set_robots(path, robots, out=None):
    """Rewrite the database at path (any version that reads) with exactly
    these robot sections after its entries, to out (default: path itself,
    through a temporary file and a rename, so the file is never left half
    written). The entries' bytes are kept as they are."""
    h, _ = read(path, verify=True)
    n = h.entry_count
    secs, entries_end = layout(n)
    data = np.memmap(path, dtype=np.uint8, mode="r")
    table = np.frombuffer(bytes(data[OFF["sections"]:OFF["sections"] + 16 * len(SECTIONS)]), "<u8")
    if table.tolist() != [v for sec_ in secs for v in sec_]:
        raise DatabaseError("HP_ERR_DB_CORRUPT", "sections not where the writer puts them")
    rb = _robots_bytes(robots, n)
    body = bytes(data[HEADER_SIZE:entries_end]) + rb
    total = entries_end + len(rb)
    hdr = _header_bytes(h, n, secs, total, zlib.crc32(body),
                        (len(robots), entries_end if robots else 0, len(rb)))
    out = Path(out or path)
    tmp = out.with_name(out.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(hdr)
        f.write(body)
    del data
    tmp.replace(out)
    return total


class StreamWriter:
    """A database of `count` entries written as its entries come, without
    holding them: put() the features of entries k0.. (in any order of
    ranges; each entry once), finish() with the header, the joints and the
    weights, which are known only at the end. Every section's place is
    known from count, so each range goes straight to its place in a
    temporary file next to path; finish() computes the data CRC reading the
    file back, writes the header and renames the file into place; the same
    bytes as write(). abort() removes the temporary file. c1_q24, c2_q24:
    the header's constants (th2 is written with the entries)."""

    def __init__(self, path, count, c1_q24, c2_q24):
        if count > MAX_ENTRIES:
            raise ValueError("too many entries")
        self.path = Path(path)
        self.tmp = self.path.with_name(self.path.name + ".tmp")
        self.count, self.c = count, (c1_q24, c2_q24)
        self.secs, self.total = layout(count)
        self.f = open(self.tmp, "w+b")
        self.f.truncate(self.total)

    def _section(self, name, k0, arr):
        i = [s[0] for s in SECTIONS].index(name)
        _, elem, dtype, _ = SECTIONS[i]
        b = np.ascontiguousarray(arr, dtype=dtype).tobytes()
        if k0 < 0 or k0 * elem + len(b) > self.secs[i][1]:
            raise ValueError(f"entries beyond the database's {self.count}")
        self.f.seek(self.secs[i][0] + k0 * elem)
        self.f.write(b)

    def put(self, k0, silhouettes, ridges, hlac):
        sil = np.ascontiguousarray(silhouettes, dtype=np.uint64).reshape(-1, 64)
        rid = np.ascontiguousarray(ridges, dtype=np.uint64).reshape(-1, 64)
        hl = np.ascontiguousarray(hlac, dtype=np.uint8).reshape(-1, HLAC_SIZE)
        _check_sections(sil, rid, hl)
        consts = Header(c1_q24=self.c[0], c2_q24=self.c[1])
        d = derived(sil, rid, hl, consts)
        d.update(silhouettes=sil, ridges=rid, hlac=hl)
        for name, arr in d.items():
            self._section(name, k0, arr)

    def finish(self, header, joints, weights=None):
        if (header.c1_q24, header.c2_q24) != self.c:
            raise ValueError("the header's C1, C2 are not the ones the entries were written with")
        jt = np.ascontiguousarray(joints, dtype=np.int16).reshape(-1, 20)
        if jt.shape[0] != self.count:
            raise ValueError("joints: one row per entry")
        self._section("joints", 0, jt)
        self._section("weights", 0, _weights(weights, self.count))
        self.f.flush()
        self.f.seek(HEADER_SIZE)
        crc, left = 0, self.total - HEADER_SIZE
        while left:
            b = self.f.read(min(left, 1 << 24))
            crc = zlib.crc32(b, crc)
            left -= len(b)
        self.f.seek(0)
        self.f.write(_header_bytes(header, self.count, self.secs, self.total, crc))
        self.f.close()
        self.tmp.replace(self.path)
        return self.total

    def abort(self):
        if not self.f.closed:
            self.f.close()
        self.tmp.unlink(missing_ok=True)


def _camera_ok(model, width, height, fxy, k, mount, max_size=2048):
    """What hp_camera_check and hp_mount_rotation accept (HP_CONFIG_MAX_WIDTH
    and _HEIGHT at their defaults)."""
    fx, fy, cx, cy = fxy
    return (model < len(CAMERA_MODELS) and 0 < width <= max_size and 0 < height <= max_size
            and 0 < fx < 1e6 and 0 < fy < 1e6 and abs(cx) <= 1e6 and abs(cy) <= 1e6
            and all(abs(v) <= 1e3 for v in k) and (model != 1 or k[4] == 0)
            and all(np.isfinite(mount)) and abs(mount[0]) <= 90 and abs(mount[1]) <= 90 and abs(mount[2]) <= 180)


def _u32(b, name, i=0):
    o = OFF[name] + 4 * i
    return int.from_bytes(b[o:o + 4], "little")


def _field_text(raw):
    """A NUL-terminated, NUL-padded field's text."""
    t = bytes(raw).split(b"\0", 1)
    if len(t) < 2 or any(t[1]):
        raise DatabaseError("HP_ERR_DB_CORRUPT", "text field not NUL-padded")
    return t[0].decode("utf-8", "replace")


def _read_robots(data, h, prev):
    """The robot sections as hp_db_open checks them before the CRC: [Robot]
    with values viewing data."""
    robots, pos = [], h.robots_offset
    if not h.robot_count:
        return robots
    end = pos + h.robots_size
    if pos % ALIGN or pos < prev or end > h.file_size:
        raise DatabaseError("HP_ERR_DB_CORRUPT", "robot sections")
    for _ in range(h.robot_count):
        if end - pos < ROBOT_VALUES:
            raise DatabaseError("HP_ERR_DB_CORRUPT", "robot section")
        d = bytes(data[pos:pos + ROBOT_VALUES])
        j = int.from_bytes(d[32:36], "little")
        if not 1 <= j <= ROBOT_MAX_JOINTS or robot_bytes(h.entry_count, j) > end - pos or any(d[36:64]) \
                or not d[0]:
            raise DatabaseError("HP_ERR_DB_CORRUPT", "robot section")
        names, lo, hi, parts = [], [], [], []
        for k in range(ROBOT_MAX_JOINTS):
            sl = d[320 + 40 * k:360 + 40 * k]
            if k >= j:
                if any(sl):
                    raise DatabaseError("HP_ERR_DB_CORRUPT", "robot joint slots")
                continue
            a, b_ = np.frombuffer(sl[32:36], "<i2").tolist()
            if not sl[0] or a > b_ or sl[36] not in (0, 1, 2, 3, 4, WHOLE_HAND) or any(sl[37:40]):
                raise DatabaseError("HP_ERR_DB_CORRUPT", "robot joint")
            names.append(_field_text(sl[:32]))
            lo.append(a)
            hi.append(b_)
            parts.append(sl[36])
        if len(set(names)) != j:
            raise DatabaseError("HP_ERR_DB_CORRUPT", "robot joint names repeat")
        values = data[pos + ROBOT_VALUES:pos + ROBOT_VALUES + 2 * h.entry_count * j].view("<i2") \
            .reshape(h.entry_count, j)
        r = Robot(_field_text(d[:32]), names, lo, hi, parts, values, _field_text(d[64:320]))
        if any(q.name == r.name for q in robots):
            raise DatabaseError("HP_ERR_DB_CORRUPT", "robot names repeat")
        robots.append(r)
        pos += robot_bytes(h.entry_count, j)
    if pos != end:
        raise DatabaseError("HP_ERR_DB_CORRUPT", "robot sections' size")
    return robots


def read_header(data):
    b = bytes(data[:HEADER_SIZE])
    if b[:8] != MAGIC[:len(b[:8])]:
        raise DatabaseError("HP_ERR_DB_MAGIC", "not a libhandpose database")
    if len(b) < 12:
        raise DatabaseError("HP_ERR_DB_TRUNCATED", "shorter than the header")
    version = _u32(b, "version")
    if not 2 <= version <= VERSION:
        raise DatabaseError("HP_ERR_DB_VERSION", f"format version {_u32(b, 'version')}")
    if len(b) < HEADER_SIZE:
        raise DatabaseError("HP_ERR_DB_TRUNCATED", "shorter than the header")
    if _u32(b, "header_size") != HEADER_SIZE or _u32(b, "header_crc") != _header_crc(b):
        raise DatabaseError("HP_ERR_DB_CORRUPT", "header checksum")
    h = Header(
        entry_count=_u32(b, "count"), norm_mode=_u32(b, "norm"),
        fixed_rect=tuple(int(v) for v in np.frombuffer(b[48:64], "<i4")),
        frame_width=_u32(b, "frame_w"), frame_height=_u32(b, "frame_h"),
        c_q16=_u32(b, "c"), c1_q24=_u32(b, "c1"), c2_q24=_u32(b, "c2"),
        c3_q8=_u32(b, "c3"), c4_q8=_u32(b, "c4"), build_id=b[112:128],
        data_crc32=_u32(b, "data_crc"), file_size=int.from_bytes(b[24:32], "little"))
    flags = _u32(b, "flags")
    parts = tuple(int(v) for v in np.frombuffer(b[OFF["parts"]:OFF["parts"] + 8 * PARTS], "<u8"))
    if flags & ~FLAG_PARTS or any((v != 0) != bool(flags & FLAG_PARTS) for v in parts):
        raise DatabaseError("HP_ERR_DB_CORRUPT", "flags or part table")
    h.part_blocks = parts if flags & FLAG_PARTS else ()
    h.version = version
    h.edge_min_area = _u32(b, "edge") if version >= 5 else EDGE_MIN_AREA_V4
    fixed = dict(joints=20, sil=64, blocks=8, patterns=25, layout=FEATURE_LAYOUT,
                 nsections=len(SECTIONS))
    if (any(_u32(b, k) != v for k, v in fixed.items()) or h.entry_count > MAX_ENTRIES or h.norm_mode > 2
            or h.fixed_rect[2] < 0 or h.fixed_rect[3] < 0 or h.c_q16 > 1 << 24 or h.c1_q24 > 1 << 28
            or h.c2_q24 > 1 << 28 or h.c3_q8 > 1 << 24 or h.c4_q8 > 1 << 24 or h.edge_min_area > 1 << 24
            or (version < 5 and any(b[OFF["end_v4"]:OFF["end"]]))):
        raise DatabaseError("HP_ERR_DB_CORRUPT", "header fields")
    ro = OFF["robots"]
    h.robots_offset, h.robots_size = (int(v) for v in np.frombuffer(b[ro:ro + 16], "<u8"))
    h.robot_count = int.from_bytes(b[ro + 16:ro + 20], "little")
    if (version < 4 and any(b[ro:ro + 24])) or any(b[ro + 20:ro + 24]) or h.robot_count > MAX_ROBOTS or \
            len({bool(h.robot_count), bool(h.robots_offset), bool(h.robots_size)}) != 1:
        raise DatabaseError("HP_ERR_DB_CORRUPT", "robot table")
    if (any(b[128 + 16 * len(SECTIONS):OFF["parts"]]) or any(b[OFF["parts"] + 8 * PARTS:ro])
            or any(b[ro + 24:OFF["names"]]) or any(b[OFF["end"]:HEADER_SIZE])):
        raise DatabaseError("HP_ERR_DB_CORRUPT", "reserved header bytes are not zero")
    if version == 2:  # before the camera was recorded: rendered for the spec's
        if any(b[OFF["end_v2"]:OFF["end_v4"]]) or not _camera_ok(0, h.frame_width, h.frame_height,
                                                              spec_camera(h.frame_width, h.frame_height)[1:5],
                                                              [0.0] * 5, [0.0] * 3):
            raise DatabaseError("HP_ERR_DB_CORRUPT", "reserved header bytes are not zero, or frame size")
    else:
        model = _u32(b, "camera")
        d = np.frombuffer(b[OFF["cam_doubles"]:OFF["mount"]], "<f8").tolist()
        m = np.frombuffer(b[OFF["mount"]:OFF["edge"]], "<f8").tolist()
        if _u32(b, "camera", 1) or not _camera_ok(model, h.frame_width, h.frame_height, d[:4], d[4:], m):
            raise DatabaseError("HP_ERR_DB_CORRUPT", "camera or mount")
        h.camera = (CAMERA_MODELS[model], *d[:4], tuple(d[4:]))
        h.mount = tuple(m)

    text = _field_text
    names = [text(b[OFF["names"] + NAME_LEN * j:OFF["names"] + NAME_LEN * (j + 1)]) for j in range(20)]
    if names != JOINTS:
        raise DatabaseError("HP_ERR_DB_CORRUPT", "joint names differ from the spec")
    h.joint_names = names
    h.description = text(b[OFF["text"]:OFF["text"] + TEXT_LEN])
    return h


def read(source, verify=True):
    """(Header, {section: numpy array, "robots": [Robot]}) of a database
    file path or bytes."""
    if isinstance(source, (str, Path)):
        if Path(source).is_file() and Path(source).stat().st_size == 0:
            raise DatabaseError("HP_ERR_DB_TRUNCATED", f"{source}: empty file")
        data = np.memmap(source, dtype=np.uint8, mode="r")
        try:
            return _read(data, verify)
        except DatabaseError as e:  # say which file
            raise DatabaseError(e.code, f"{source}: {str(e).split(': ', 1)[1]}") from None
    return _read(np.frombuffer(source, dtype=np.uint8), verify)


def _read(data, verify):
    h = read_header(data)
    if h.file_size > len(data):
        raise DatabaseError("HP_ERR_DB_TRUNCATED", f"{len(data)} bytes of {h.file_size}")
    b = bytes(data[:HEADER_SIZE])
    out, prev = {}, HEADER_SIZE
    for i, (name, elem, dtype, shape) in enumerate(SECTIONS):
        off, size = np.frombuffer(b[128 + 16 * i:144 + 16 * i], "<u8").tolist()
        if off % ALIGN or off < prev or size != h.entry_count * elem or off + size > h.file_size:
            raise DatabaseError("HP_ERR_DB_CORRUPT", f"section {name}")
        out[name] = data[off:off + size].view(dtype).reshape((h.entry_count,) + shape)
        prev = off + size
    out["robots"] = _read_robots(data, h, prev)
    if verify:
        if zlib.crc32(data[HEADER_SIZE:h.file_size]) != h.data_crc32:
            raise DatabaseError("HP_ERR_DB_CRC", "data checksum")
        d = derived(out["silhouettes"], out["ridges"], out["hlac"], h)
        if (any(not np.array_equal(d[k], out[k]) for k in d) or (out["hlac"].size and out["hlac"].max() > 64)
                or (out["weights"].size and out["weights"].min() == 0)):
            raise DatabaseError("HP_ERR_DB_CORRUPT", "derived sections disagree with the data")
        for r in out["robots"]:
            if h.entry_count and ((r.values < np.array(r.lower_cdeg)).any() or
                                  (r.values > np.array(r.upper_cdeg)).any()):
                raise DatabaseError("HP_ERR_DB_CORRUPT", f"robot {r.name}: joints outside their limits")
    return h, out


RECORD_PREFIX = "hpdb-checked"


def check_record(path):
    """The record of a full check (hp_db_check_record, docs/db-format.md, "A record of a full check"):
    one line naming the file's size, header CRC and data CRC, after
    read(verify=True) found the checksums and every derived section good
    (DatabaseError otherwise). hp_db_open_checked skips the derived checks
    for bytes that match it; the programs take it only from a read-only
    file system (the image's root)."""
    h, _ = read(path, verify=True)
    b = np.memmap(path, dtype=np.uint8, mode="r")[:HEADER_SIZE].tobytes()
    return (f"{RECORD_PREFIX} size={h.file_size} header_crc32={_u32(b, 'header_crc'):08x} "
            f"data_crc32={h.data_crc32:08x}\n")


def embed_asm(db_path, symbol="hp_embedded_db"):
    """GNU assembler source that links the file as a 64-byte aligned const
    array `symbol` with its end at `symbol`_end (any GCC or Clang target)."""
    p = str(Path(db_path).resolve()).replace("\\", "\\\\").replace('"', '\\"')
    return (f'/* generated by db_tools embed: {Path(db_path).name} */\n'
            f'    .section .rodata.{symbol},"a"\n    .balign 64\n'
            f'    .global {symbol}\n{symbol}:\n    .incbin "{p}"\n'
            f'    .global {symbol}_end\n{symbol}_end:\n'
            f'    .section .note.GNU-stack,"",%progbits\n')


def embed_header(symbol="hp_embedded_db"):
    return (f"/* generated by db_tools embed */\n#include <stdint.h>\n"
            f"extern const uint8_t {symbol}[], {symbol}_end[];\n"
            f"#define {symbol.upper()}_SIZE ((size_t)({symbol}_end - {symbol}))\n")


def embed_c(db_path, symbol="hp_embedded_db"):
    """A C99 source with the file as a const array (any compiler; large)."""
    data = Path(db_path).read_bytes()
    lines = [f"/* generated by db_tools embed: {Path(db_path).name} */", "#include <stddef.h>",
             "#include <stdint.h>", "",
             "/* a union with uint64_t: the 8-byte alignment hp_db_open() needs, portably */",
             f"static const union {{ uint8_t b[{len(data)}]; uint64_t align; }} {symbol}_u = {{{{"]
    for i in range(0, len(data), 24):
        lines.append("    " + ", ".join(str(v) for v in data[i:i + 24]) + ",")
    lines += ["}};", f"const uint8_t *const {symbol} = {symbol}_u.b;",
              f"const size_t {symbol}_size = {len(data)};", ""]
    return "\n".join(lines)
