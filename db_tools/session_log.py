"""hp_wrist's session log (docs/session-log.md), read: version 1 and 2
frame records and version 2's event records.

Every length is checked before it is used and the walk only moves
forwards, so a damaged or truncated file ends the reading (its offset and
what was read before it are kept), never a hang or an exception."""
import struct
import zlib
from dataclasses import dataclass, field

import numpy as np


MAGIC_FRAME, MAGIC_EVENT = 0x52534848, 0x45534848
HEADER = b"HPSESS1\n"
FIXED = 8 + 8 + 4 + 4 + 4 + 4 + 4 + 2 * 20
EXTRA = 2 + 2 * 20
STATUS = ["ok", "no_hand", "low_confidence", "camera_lost", "calibrating"]
CALIBRATION = ["none", "recording", "in_use", "refused", "advised"]
# the status frame's flags (docs/can-protocol.md)
FLAGS = {"enabled": 0x01, "tracking": 0x02, "no_hand": 0x04, "camera_lost": 0x08, "watchdog_hold": 0x10,
         "low_confidence": 0x20, "safe_pose": 0x40, "budget_cut": 0x80}


class SessionLogError(Exception):
    pass


@dataclass
class Session:
    version: int
    t_capture: np.ndarray            # s, per frame
    t_command: np.ndarray
    frame: np.ndarray
    status: np.ndarray
    flags: np.ndarray
    db_index: np.ndarray
    e: np.ndarray
    e_runner_up: np.ndarray
    pose: np.ndarray                 # (N, 20) degrees
    spread: np.ndarray               # (N, 20) degrees (version 1: NaN)
    calibration: np.ndarray          # per frame (version 1: 0)
    commands: np.ndarray             # (N, C) degrees
    events: list = field(default_factory=list)   # [(t_mono_s, index of the frame before it, text)]
    damaged_at: int = -1             # the byte offset of a damaged tail, -1 none
    size: int = 0


def read(path):
    """The whole log; SessionLogError when it is not one (or cannot be read)."""
    try:
        b = open(path, "rb").read()
    except OSError as e:
        raise SessionLogError(f"{path}: {e.strerror}")
    if len(b) < 16 or b[:8] != HEADER or b[12:16] != struct.pack("<I", 20):
        raise SessionLogError(f"{path}: not a session log (no HPSESS1 header)")
    version = struct.unpack_from("<I", b, 8)[0]
    if version not in (1, 2):
        raise SessionLogError(f"{path}: session log version {version}: this db_tools reads 1 and 2")
    rows, events, off, damaged = [], [], 16, -1
    while off < len(b):
        if off + 12 > len(b):
            damaged = off
            break
        magic, plen, _ = struct.unpack_from("<IHH", b, off)
        end = off + 8 + plen + 4
        if magic not in (MAGIC_FRAME, MAGIC_EVENT) or end > len(b):
            damaged = off
            break
        payload = b[off + 8:off + 8 + plen]
        if zlib.crc32(payload) != struct.unpack_from("<I", b, off + 8 + plen)[0]:
            damaged = off
            break
        if magic == MAGIC_EVENT:
            if plen < 8:
                damaged = off
                break
            t = struct.unpack_from("<q", payload)[0] / 1e9
            events.append((t, len(rows) - 1, payload[8:].decode("utf-8", "replace")))
        else:
            row = _frame(payload)
            if row is None:
                damaged = off
                break
            rows.append(row)
        off = end
    return _session(version, rows, events, damaged, len(b))


def _frame(p):
    if len(p) < FIXED:
        return None
    t_cap, t_cmd, frame, status, flags, joints, nch, db_index, e, e2 = struct.unpack_from("<qqIBBBBiII", p)
    if joints != 20 or nch > 32 or len(p) not in (FIXED + 2 * nch, FIXED + 2 * nch + EXTRA):
        return None
    pose = np.frombuffer(p, "<i2", 20, 36) / 100.0
    cmd = np.frombuffer(p, "<i2", nch, FIXED) / 100.0
    if len(p) == FIXED + 2 * nch + EXTRA:
        if p[FIXED + 2 * nch + 1]:  # written 0, as hp_wrist's own reader wants it
            return None
        cal = p[FIXED + 2 * nch]
        spread = np.frombuffer(p, "<u2", 20, FIXED + 2 * nch + 2) / 100.0
    else:
        cal, spread = 0, np.full(20, np.nan)
    return (t_cap / 1e9, t_cmd / 1e9, frame, status, flags, db_index, e, e2, pose, spread, cal, cmd)


def _session(version, rows, events, damaged, size):
    nch = max((len(r[11]) for r in rows), default=0)
    col = lambda k, dt: np.array([r[k] for r in rows], dt)  # noqa: E731
    cmds = np.full((len(rows), nch), np.nan)
    for i, r in enumerate(rows):
        cmds[i, :len(r[11])] = r[11]
    return Session(version, col(0, float), col(1, float), col(2, np.int64), col(3, np.int64), col(4, np.int64),
                   col(5, np.int64), col(6, np.int64), col(7, np.int64),
                   np.array([r[8] for r in rows]).reshape(-1, 20), np.array([r[9] for r in rows]).reshape(-1, 20),
                   col(10, np.int64), cmds, events, damaged, size)
