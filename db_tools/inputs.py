"""Reading what users hand the tools: frames (binary PPM and PGM, YUV4MPEG2),
a folder of frames, truth and estimate CSVs. Every reader either returns
what the file holds or raises InputError with one sentence naming the file
and what is wrong with it; none loops on a malformed, empty or truncated
file, and none reads past what the header promises. The command line turns
an InputError into that sentence and exit status 1.

Limits: a frame is at most MAX_SIDE pixels on a side (the library's own
limit is far below), 8-bit (maxval 255).
"""
import csv
from pathlib import Path

import numpy as np

MAX_SIDE = 8192


class InputError(ValueError):
    """A file or folder a user gave that the tools cannot use; str() is the
    sentence to print."""


def _name(path):
    return str(path) if path is not None else "<data>"


def _token(data, pos, name):
    """The next header token of a PNM at pos (whitespace and # comments
    skipped): (token, position after it)."""
    n = len(data)
    while True:
        while pos < n and data[pos:pos + 1].isspace():
            pos += 1
        if pos < n and data[pos:pos + 1] == b"#":
            end = data.find(b"\n", pos)
            if end < 0:
                raise InputError(f"{name}: the header ends inside a comment")
            pos = end + 1
            continue
        break
    end = pos
    while end < n and not data[end:end + 1].isspace() and end - pos < 16:
        end += 1
    if end == pos:
        raise InputError(f"{name}: the header is cut short")
    return data[pos:end], end


def parse_pnm(data, path=None):
    """An 8-bit binary PPM (P6: height x width x 3) or PGM (P5: height x
    width) from bytes."""
    name = _name(path)
    if len(data) == 0:
        raise InputError(f"{name}: empty file")
    if data[:2] not in (b"P5", b"P6"):
        raise InputError(f"{name}: not a binary PPM or PGM (it starts {bytes(data[:8])!r})")
    pos, vals = 2, []
    for what in ("width", "height", "maxval"):
        tok, pos = _token(data, pos, name)
        if not tok.isdigit():
            raise InputError(f"{name}: the {what} is {tok[:16]!r}, not a number")
        vals.append(int(tok))
    w, h, maxval = vals
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise InputError(f"{name}: {w} x {h} pixels (1..{MAX_SIDE} a side)")
    if maxval != 255:
        raise InputError(f"{name}: maxval {maxval}: only 8-bit images (255) are read")
    if pos >= len(data) or not data[pos:pos + 1].isspace():
        raise InputError(f"{name}: no whitespace after the header")
    pos += 1
    ch = 3 if data[:2] == b"P6" else 1
    size = w * h * ch
    if len(data) - pos < size:
        raise InputError(f"{name}: truncated: {len(data) - pos} bytes of pixels, {w} x {h} needs {size}")
    img = np.frombuffer(data, dtype=np.uint8, count=size, offset=pos)
    return img.reshape(h, w, 3) if ch == 3 else img.reshape(h, w)


def _read_bytes(path):
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{p}: a folder, not a file")
    try:
        return p.read_bytes()
    except OSError as e:
        raise InputError(f"{p}: {e.strerror or e}") from e


def read_pnm(path):
    return parse_pnm(_read_bytes(path), path)


def read_ppm(path):
    """An RGB frame (height x width x 3) from a binary PPM."""
    data = _read_bytes(path)
    if data[:2] == b"P5":
        raise InputError(f"{path}: a PGM (grey); an RGB PPM (P6) is needed here")
    return parse_pnm(data, path)


def parse_y4m(data, path=None, max_frames=None):
    """The luma planes of a YUV4MPEG2 file (4:2:0 or mono) from bytes: a
    list of height x width arrays."""
    name = _name(path)
    if len(data) == 0:
        raise InputError(f"{name}: empty file")
    nl = data.find(b"\n", 0, 1024)
    if not data.startswith(b"YUV4MPEG2") or nl < 0:
        raise InputError(f"{name}: not a YUV4MPEG2 file")
    w = h = None
    chroma = "420jpeg"
    for tok in bytes(data[10:nl]).split():
        key, val = tok[:1], tok[1:].decode("ascii", "replace")
        try:
            if key == b"W":
                w = int(val)
            elif key == b"H":
                h = int(val)
        except ValueError:
            raise InputError(f"{name}: the header's {tok[:16]!r} is not a number") from None
        if key == b"C":
            chroma = val
    if w is None or h is None or not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise InputError(f"{name}: the header has no valid W and H (1..{MAX_SIDE})")
    if chroma.startswith("420"):
        frame = w * h + 2 * ((w + 1) // 2) * ((h + 1) // 2)
    elif chroma.startswith("mono"):
        frame = w * h
    else:
        raise InputError(f"{name}: colour space C{chroma}: only 4:2:0 and mono are read")
    frames, pos = [], nl + 1
    while pos < len(data) and (max_frames is None or len(frames) < max_frames):
        end = data.find(b"\n", pos, pos + 1024)
        if not data.startswith(b"FRAME", pos) or end < 0:
            raise InputError(f"{name}: frame {len(frames)} has no FRAME header")
        pos = end + 1
        if len(data) - pos < frame:
            raise InputError(f"{name}: truncated: frame {len(frames)} has {len(data) - pos} of its {frame} bytes")
        frames.append(np.frombuffer(data, dtype=np.uint8, count=w * h, offset=pos).reshape(h, w))
        pos += frame
    if not frames:
        raise InputError(f"{name}: no frames")
    return frames


def read_y4m(path, max_frames=None):
    return parse_y4m(_read_bytes(path), path, max_frames)


def frame_files(folder, pattern="*.ppm", what="PPM frames"):
    """The sorted frames of a folder; an error when the folder is missing,
    is a file, or holds none."""
    p = Path(folder)
    if not p.exists():
        raise InputError(f"{p}: no such folder")
    if not p.is_dir():
        raise InputError(f"{p}: not a folder of {what}")
    files = sorted(f for f in p.glob(pattern) if f.is_file())
    if not files:
        raise InputError(f"{p}: no {what} ({pattern}) in this folder")
    return files


def read_pose_csv(path, joints):
    """(frames, ok, angles) of a truth or estimate CSV: a header with
    'frame' and every joint, an integer frame and a number (or empty, for
    a frame without a pose) per joint on each row."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file")
    try:
        with open(p, newline="") as f:
            rows = list(csv.DictReader(f))
            fields = rows[0].keys() if rows else None
    except (UnicodeDecodeError, csv.Error) as e:
        raise InputError(f"{p}: not a CSV file ({e})") from None
    if not rows:
        raise InputError(f"{p}: no rows (a header line and one row per frame are needed)")
    missing = [c for c in ["frame"] + list(joints) if c not in fields]
    if missing:
        raise InputError(f"{p}: not a pose CSV: no column {', '.join(missing[:3])}"
                         f"{' ...' if len(missing) > 3 else ''}")
    frames, ok, ang = [], [], []
    for line, r in enumerate(rows, start=2):
        try:
            frames.append(int(r["frame"]))
            ang.append([float(r[j]) if r[j] not in ("", None) else np.nan for j in joints])
        except (TypeError, ValueError):
            raise InputError(f"{p}: line {line}: a frame number and numbers for the joints are needed") from None
        ok.append(r.get("status", "ok") == "ok")
    return np.array(frames), np.array(ok, dtype=bool), np.array(ang, dtype=float).reshape(len(rows), len(joints))
