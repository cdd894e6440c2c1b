#!/usr/bin/env python3
"""The fuzz targets' seed corpora (tests/fuzz/corpus/TARGET/), small valid
inputs of every kind each target reads, from which libFuzzer mutates.
Committed; rerun only when a format changes:

    build/venv/bin/python tests/fuzz/make_seeds.py --build build --profile P.ini

--profile: an operator profile with a [skin] section (hp_calibrate's output
on a calibration recording). The rest is made here, from build/hp_dbgen
and build/hp_wrist, deterministically.
"""
import argparse
import shutil
import sys
import struct
import subprocess
import tempfile
import zlib
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def hand(w, h):
    """A bright hand-like blob (palm and three fingers) on a dark ground, luma."""
    y, x = np.mgrid[0:h, 0:w]
    m = ((x - w * 0.5) / (w * 0.25)) ** 2 + ((y - h * 0.65) / (h * 0.22)) ** 2 < 1
    for k in (-1, 0, 1):
        m |= (abs(x - w * (0.5 + 0.15 * k)) < w * 0.05) & (y > h * 0.1) & (y < h * 0.6)
    return np.where(m, 200, 30).astype(np.uint8)


def rgb(g):
    """Skin-coloured where g is bright."""
    out = np.zeros(g.shape + (3,), np.uint8)
    out[g > 100] = (205, 150, 125)
    out[g <= 100] = (30, 60, 40)
    return out


def yuyv(g):
    h, w = g.shape
    out = np.empty((h, w * 2), np.uint8)
    out[:, 0::2] = g
    out[:, 1::4] = np.where(g[:, 0::2] > 100, 110, 128)
    out[:, 3::4] = np.where(g[:, 0::2] > 100, 160, 128)
    return out


def write(target, name, data):
    d = HERE / "corpus" / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--profile", required=True)
    a = ap.parse_args()
    build = ROOT / a.build
    for t in ("db_open", "chain", "frame_read", "config", "profile", "session_log"):
        shutil.rmtree(HERE / "corpus" / t, ignore_errors=True)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        # db_open: byte 0 the mode (CRCs as they are / made right / trusted), then a 3-entry database
        subprocess.run([str(build / "hp_dbgen"), "--entries", "3", "--seed", "4", "--out", str(tmp / "db")],
                       check=True, capture_output=True)
        db = (tmp / "db").read_bytes()
        for mode in (0, 1, 3):
            write("db_open", f"db3-mode{mode}", bytes([mode]) + db)
        # and the same with two robot sections (a wrist joint, fingers' joints)
        sys.path.insert(0, str(ROOT))
        from db_tools import hpdb
        h, sec = hpdb.read(tmp / "db")
        j = np.array(sec["joints"])
        robots = [hpdb.Robot("r1", ["a", "b", "w"], [-9000] * 3, [12000] * 3, [1, 4, hpdb.WHOLE_HAND],
                             np.clip(j[:, [6, 18, 0]], -9000, 12000)),
                  hpdb.Robot("r2", ["c"], [-3000], [3000], [0], np.clip(j[:, [1]], -3000, 3000))]
        hpdb.set_robots(tmp / "db", robots, tmp / "dbr")
        for mode in (0, 1, 3):
            write("db_open", f"db3-robots-mode{mode}", bytes([mode]) + (tmp / "dbr").read_bytes())
        # chain: format, width, height, stride padding, flags; then the pixels
        g = hand(40, 30)
        for fmt, px, name in ((1, g.tobytes(), "grey"), (2, rgb(g).tobytes(), "rgb"), (3, yuyv(g).tobytes(), "yuyv")):
            for flags in (0, 2, 0x41):
                write("chain", f"{name}-{flags:02x}", bytes([fmt]) + struct.pack("<HH", 40, 30) + bytes([0, flags]) + px)
        # frame_read: PGM, PPM, Y4M (mono and 4:2:0), raw YUYV
        write("frame_read", "pgm", b"\0\0\0P5\n40 30\n255\n" + g.tobytes())
        write("frame_read", "ppm", b"\0\0\0P6\n# a comment\n40 30\n255\n" + rgb(g).tobytes())
        y4m = b"YUV4MPEG2 W40 H30 F30:1 Ip A1:1 C420jpeg\n"
        chroma = np.full(20 * 15, 128, np.uint8).tobytes()
        write("frame_read", "y4m-420", b"\0\0\0" + y4m + 2 * (b"FRAME\n" + g.tobytes() + chroma + chroma))
        write("frame_read", "y4m-mono", b"\0\0\0" + b"YUV4MPEG2 W40 H30 F30:1 Cmono\nFRAME\n" + g.tobytes())
        write("frame_read", "yuyv", bytes([1, 38, 28]) + yuyv(g).tobytes())
        # config: the board's configurations
        for ini in sorted((ROOT / "board").glob("*.ini")):
            write("config", ini.name, ini.read_bytes())
        # profile: a calibrated operator's, and one of a camera alone
        write("profile", "calibrated.ini", Path(a.profile).read_bytes())
        write("profile", "camera-only.ini", b"[camera]\nmodel = fisheye\nwidth = 720\nheight = 480\nfx = 250\n"
                                            b"fy = 250\ncx = 359.5\ncy = 239.5\nk = 0.1, -0.02, 0, 0, 0\n")
        # session_log: hp_wrist's record of six frames, and the same cut short
        frames = tmp / "frames"
        frames.mkdir()
        big = hand(720, 480)
        for i in range(6):
            (frames / f"f{i}.ppm").write_bytes(b"P6\n720 480\n255\n" + rgb(np.roll(big, 4 * i, axis=1)).tobytes())
        subprocess.run([str(build / "hp_wrist"), "--config", str(ROOT / "board" / "can-hand-16.ini"), "--db",
                        str(build / "hand.hpdb"), "--source", f"file:{frames}", "--no-gpio", "--can-log",
                        str(tmp / "can.log"), "--record", str(tmp / "s.hplog")], check=True, capture_output=True)
        log = (tmp / "s.hplog").read_bytes()
        write("session_log", "six-frames.hplog", log)
        write("session_log", "cut.hplog", log[:len(log) - 37])
        # and with an event record (a message) after the third frame
        head, off, recs = log[:16], 16, []
        while off < len(log):
            n = 8 + int.from_bytes(log[off + 4:off + 6], "little") + 4
            recs.append(log[off:off + n])
            off += n
        payload = (1234567890123).to_bytes(8, "little") + b"camera lost (no frames); reopening with backoff, outputs holding"
        event = ((0x45534848).to_bytes(4, "little") + len(payload).to_bytes(2, "little") + b"\0\0" + payload +
                 zlib.crc32(payload).to_bytes(4, "little"))
        write("session_log", "six-frames-v2-event.hplog", head + b"".join(recs[:3]) + event + b"".join(recs[3:]))


if __name__ == "__main__":
    main()
