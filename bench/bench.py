#!/usr/bin/env python3
"""make bench: libhandpose's stages against the same work done with OpenCV,
numpy and scikit-image, on the same 720x480 frames, in one run.

Runs build/hp_bench (C, medians per stage), then times the Python pipeline
on the frames hp_bench wrote, prints both with their ratio, and counts the
instructions of one whole-chain call with callgrind. Results also go to
build/bench.json.
"""
import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
from skimage.morphology import thin as sk_thin

W, H = 720, 480
SKIN_LO, SKIN_HI = (40, 77, 133), (250, 127, 173)  # Y, Cb, Cr: the library's defaults
CROSS = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
MASKS = ["000010000", "000011000", "001010000", "010010000", "100010000", "000111000", "001010100",
         "010010010", "100010001", "001110000", "010010100", "100010010", "000110001", "000011100",
         "001010010", "010010001", "100011000", "010110000", "100010100", "000110010", "000010101",
         "000011010", "001010001", "010011000", "101010000"]
STAGES = ["binarize", "label", "downscale", "contour", "hlac", "thin", "chain"]
TARGETS_US = {"chain": 1000.0, "hlac": 10.0, "thin": 30.0}
MIN_RATIO = 20.0


def py_binarize(frame, fmt):
    if fmt == "rgb24":
        ycrcb = cv2.cvtColor(frame, cv2.COLOR_RGB2YCrCb)  # channels Y, Cr, Cb
        return cv2.inRange(ycrcb, (SKIN_LO[0], SKIN_LO[2], SKIN_LO[1]), (SKIN_HI[0], SKIN_HI[2], SKIN_HI[1]))
    y = frame[:, :, 0]
    u = np.repeat(frame[:, 0::2, 1], 2, axis=1)
    v = np.repeat(frame[:, 1::2, 1], 2, axis=1)
    return cv2.inRange(cv2.merge([y, u, v]), SKIN_LO, SKIN_HI)


def py_label(mask):
    _, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return (labels == best).astype(np.uint8)


def py_downscale(comp):
    return cv2.resize(comp, (64, 64), interpolation=cv2.INTER_NEAREST)  # fixed mode: the whole frame


def py_contour(sil):
    return sil & ~cv2.erode(sil, CROSS, borderType=cv2.BORDER_CONSTANT, borderValue=0)


def py_hlac(c):
    p = np.pad(c, 1)
    out = np.empty((8, 8, 25), dtype=np.int64)
    for k, m in enumerate(MASKS):
        prod = p[1:65, 1:65].copy()
        for i, ch in enumerate(m):
            if ch == "1" and i != 4:
                prod &= p[1 + i // 3 - 1:65 + i // 3 - 1, 1 + i % 3 - 1:65 + i % 3 - 1]
        out[:, :, k] = prod.reshape(8, 8, 8, 8).sum(axis=(1, 3))
    return out.reshape(-1)


def py_thin(sil):
    return sk_thin(sil.astype(bool))


def py_chain(frame, fmt):
    sil = py_downscale(py_label(py_binarize(frame, fmt)))
    return py_hlac(py_contour(sil)), py_thin(sil)


def median_us(fn, runs):
    t = []
    for _ in range(runs):
        t0 = time.perf_counter_ns()
        fn()
        t.append(time.perf_counter_ns() - t0)
    return float(np.median(t)) / 1e3


def python_medians(frame, fmt, runs):
    mask = py_binarize(frame, fmt)
    comp = py_label(mask)
    sil = py_downscale(comp)
    cont = py_contour(sil)
    return {
        "binarize": median_us(lambda: py_binarize(frame, fmt), runs),
        "label": median_us(lambda: py_label(mask), runs),
        "downscale": median_us(lambda: py_downscale(comp), runs),
        "contour": median_us(lambda: py_contour(sil), runs),
        "hlac": median_us(lambda: py_hlac(cont), runs),
        "thin": median_us(lambda: py_thin(sil), runs),
        "chain": median_us(lambda: py_chain(frame, fmt), runs),
    }


def c_medians(hp_bench, runs, frames_dir):
    out = subprocess.run([hp_bench, "--runs", str(runs), "--write-frames", frames_dir],
                         check=True, capture_output=True, text=True).stdout
    res = {}
    for line in out.splitlines():
        fmt, stage, us, _ = line.split()
        res.setdefault(fmt, {})[stage] = float(us)
    return res


def callgrind_instructions(hp_bench, fmt):
    if not shutil.which("valgrind"):
        return None
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "cg.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                        "--toggle-collect=hp_features_extract", hp_bench, "--once", fmt],
                       check=True, capture_output=True)
        m = re.search(r"^(?:summary|totals):\s+(\d+)", out.read_text(), re.M)
        return int(m.group(1)) if m else None


def load_frames(d):
    data = (Path(d) / "frame.ppm").read_bytes()
    header_end = data.index(b"255\n") + 4
    rgb = np.frombuffer(data[header_end:], dtype=np.uint8).reshape(H, W, 3)
    yuyv = np.frombuffer((Path(d) / "frame.yuyv").read_bytes(), dtype=np.uint8).reshape(H, W, 2)
    return {"rgb24": rgb, "yuyv": yuyv}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hp-bench", default="build/hp_bench")
    ap.add_argument("--runs", type=int, default=2001, help="C runs per stage")
    ap.add_argument("--py-runs", type=int, default=201, help="Python runs per stage")
    ap.add_argument("--json", default="build/bench.json")
    args = ap.parse_args()
    cv2.setNumThreads(1)  # single thread on both sides

    with tempfile.TemporaryDirectory() as d:
        c = c_medians(args.hp_bench, args.runs, d)
        frames = load_frames(d)
        py = {fmt: python_medians(frames[fmt], fmt, args.py_runs) for fmt in ("rgb24", "yuyv")}
    ir = {fmt: callgrind_instructions(args.hp_bench, fmt) for fmt in ("rgb24", "yuyv")}

    print(f"libhandpose vs OpenCV {cv2.__version__} + numpy + scikit-image, 720x480 synthetic hand, "
          f"single thread, median us ({args.runs} C runs, {args.py_runs} Python runs)")
    print(f"{'stage':<10} | {'RGB24 C':>9} {'Python':>9} {'ratio':>7} | {'YUYV C':>9} {'Python':>9} {'ratio':>7}")
    for s in STAGES:
        row = f"{s:<10} |"
        for fmt in ("rgb24", "yuyv"):
            row += f" {c[fmt][s]:9.2f} {py[fmt][s]:9.1f} {py[fmt][s] / c[fmt][s]:6.1f}x |"
        print(row.rstrip("|"))
    for fmt in ("rgb24", "yuyv"):
        print(f"sampler, {fmt}: downscale {c[fmt]['downscale']:.2f} us, the identity table {c[fmt]['sample']:.2f} us "
              f"({c[fmt]['sample'] / c[fmt]['downscale']:.2f}x); whole chain {c[fmt]['chain']:.1f} us, through the "
              f"table {c[fmt]['chain_sampled']:.1f} us ({c[fmt]['chain_sampled'] / c[fmt]['chain']:.3f}x)")
    for fmt in ("rgb24", "yuyv"):
        if ir[fmt]:
            print(f"callgrind: one {fmt} frame, hp_features_extract: {ir[fmt]:,} instructions")

    misses = []
    for fmt in ("rgb24", "yuyv"):
        for s, lim in TARGETS_US.items():
            if c[fmt][s] > lim:
                misses.append(f"{fmt} {s} {c[fmt][s]:.1f} us > {lim:.0f} us")
        ratio = py[fmt]["chain"] / c[fmt]["chain"]
        if ratio < MIN_RATIO:
            misses.append(f"{fmt} chain only {ratio:.1f}x faster than the Python pipeline")
    print("targets: " + ("all met" if not misses else "MISSED: " + "; ".join(misses)))
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps({"c_us": c, "python_us": py, "callgrind_ir": ir,
                                           "opencv": cv2.__version__, "misses": misses}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
