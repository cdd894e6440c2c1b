#!/usr/bin/env python3
"""make bench (search part): hp_search on synthetic databases of 20,448,
200,000 and 1,000,000 entries, against our exhaustive reference and faiss
IndexFlatL2 (1 thread, one query at a time, the same 1600-dim HLAC vectors),
in one run. Databases are generated once into build/bench/ by hp_dbgen.
"""
import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from db_tools import hpdb

TARGET_FAISS, TARGET_EXHAUSTIVE, TARGET_1M_US = 40.0, 10.0, 33000.0


def parse(out):
    res = {}
    for line in out.splitlines():
        t = line.split()
        if t[0] == "simd":
            res["simd"] = t[1]
            continue
        d = {"median_us": float(t[2]), "reached": [float(v) for v in t[4:9]], "evaluated": float(t[10])}
        res[t[0]] = d
    return res


def faiss_median_us(db_path, queries, runs, k=1):
    """faiss IndexFlatL2 (1 thread) over the database's HLAC vectors as
    float32, one query at a time for the k nearest: the median in us."""
    import faiss
    faiss.omp_set_num_threads(1)
    _, sec = hpdb.read(db_path, verify=False)
    index = faiss.IndexFlatL2(hpdb.HLAC_SIZE)
    hl = sec["hlac"]
    for s in range(0, len(hl), 100000):  # add in slices: float32 copy of the whole is large
        index.add(np.ascontiguousarray(hl[s:s + 100000], dtype=np.float32))
    q = queries.astype(np.float32)
    t = []
    for i in range(min(runs, len(q))):
        t0 = time.perf_counter_ns()
        index.search(q[i:i + 1], k)
        t.append(time.perf_counter_ns() - t0)
    return float(np.median(t)) / 1e3


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--sizes", default="20448,200000,1000000")
    ap.add_argument("--faiss-max", type=int, default=200000, help="largest database timed with faiss")
    ap.add_argument("--queries", type=int, default=200)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--json", default="build/bench-search.json")
    args = ap.parse_args()
    build = Path(args.build)
    (build / "bench").mkdir(parents=True, exist_ok=True)
    rows, misses = [], []
    for n in [int(v) for v in args.sizes.split(",")]:
        db = build / "bench" / f"synth-{n}.hpdb"
        if not db.exists():
            print(f"generating {db} ({n} entries) ...", flush=True)
            subprocess.run([str(build / "hp_dbgen"), "--entries", str(n), "--out", str(db)], check=True)
        qfile = build / "bench" / f"queries-{n}.bin"
        nex = 20 if n <= 200000 else 5
        out = subprocess.run([str(build / "hp_search_bench"), "--db", str(db), "--queries", str(args.queries),
                              "--exhaustive", str(nex), "--frames", str(args.frames), "--write-queries",
                              str(qfile)], check=True, capture_output=True, text=True).stdout
        r = parse(out)
        raw = np.fromfile(qfile, dtype=np.uint8).reshape(-1, hpdb.HLAC_SIZE + 4)
        r["faiss_us"] = faiss_median_us(db, raw[:, :hpdb.HLAC_SIZE], 50) if n <= args.faiss_max else None
        r["entries"] = n
        rows.append(r)

    print("hp_search on synthetic hand-like databases, single thread, median us per query "
          f"({args.queries} independent queries, {args.frames}-frame smooth sequence; "
          f"search SIMD: {rows[0]['simd']})")
    print(f"{'entries':>9} | {'independent':>11} {'sequence':>9} | {'exhaustive':>10} {'faiss':>9} | "
          f"{'x faiss ind/seq':>15} | {'x exhaust.':>10} | entries reaching: blocks, cells, sums, P1/P2, D (independent)")
    for r in rows:
        ind, seq, ex = r["independent"]["median_us"], r["sequence"]["median_us"], r["exhaustive"]["median_us"]
        fx = f"{r['faiss_us'] / ind:6.1f} /{r['faiss_us'] / seq:6.1f}" if r["faiss_us"] else f"{'n/a':>15}"
        fs = f"{r['faiss_us']:9.0f}" if r["faiss_us"] else f"{'n/a':>9}"
        reach = " ".join(f"{100 * v:5.2f}%" for v in r["independent"]["reached"])
        print(f"{r['entries']:>9} | {ind:11.1f} {seq:9.1f} | {ex:10.0f} {fs} | {fx:>15} | {ex / ind:9.1f}x | {reach}")
        if r["entries"] == 20448:
            if r["faiss_us"] and r["faiss_us"] / ind < TARGET_FAISS:
                misses.append(f"20,448: independent queries {r['faiss_us'] / ind:.1f}x faiss (< {TARGET_FAISS:.0f}x)")
            if r["faiss_us"] and r["faiss_us"] / seq < TARGET_FAISS:
                misses.append(f"20,448: sequence {r['faiss_us'] / seq:.1f}x faiss (< {TARGET_FAISS:.0f}x)")
            if ex / ind < TARGET_EXHAUSTIVE:
                misses.append(f"20,448: {ex / ind:.1f}x the exhaustive reference (< {TARGET_EXHAUSTIVE:.0f}x)")
        if r["entries"] == 1000000 and seq > TARGET_1M_US:
            misses.append(f"1,000,000: sequence {seq / 1000:.1f} ms (> 33 ms)")
    for r in rows:
        if "parts" in r:
            pt, seq = r["parts"]["median_us"], r["sequence"]["median_us"]
            print(f"the product's answer at {r['entries']:,} entries (hp_pose_estimate: tracked search of the 256 best, "
                  f"hp_parts_rank of them per part, the blend; same frames): median {pt:.1f} us, "
                  f"{pt / seq:.1f}x the tracked search of the best")
    print("search targets: " + ("all met" if not misses else "MISSED: " + "; ".join(misses)))
    Path(args.json).write_text(json.dumps({"rows": rows, "misses": misses}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
