#!/usr/bin/env python3
"""make bench (product part): the product's answer on held-out frames
against faiss IndexFlatL2 asked for the 256 nearest, in one run.

bench/hp_stages answers the reported accuracy suite's 540 frames (six
motions of a hand not in the database, each its own tracked sequence)
with hp_pose_estimate's defaults and times its stages; it writes the
frames' HLAC vectors, and faiss (1 thread, one query at a time, the same
1600-dim vectors as float32, k = 256: what the product's search returns)
searches the same vectors. faiss ranks by the HLAC distance alone, without
the paper's P1/P2 rules, so it is the cost of an exact 256-nearest search
by a well-kept library, not the same answer.
"""
import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from db_tools import accuracy, hpdb  # noqa: E402
from bench_search import faiss_median_us  # noqa: E402  the same faiss timing as the search benchmark

TARGET_FAISS = 20.0  # the product's search at least this many times faster than faiss's 256 nearest


def stages(out):
    r = {}
    for line in out.splitlines():
        t = line.split()
        if t and t[0] == "stage":
            r[t[1]] = float(t[3])
        elif t and t[0] == "reached":
            r["reached"] = [float(v) for v in t[1:6]]
            r["frames"] = int(t[t.index("frames") + 1])
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--db", default="build/hand.hpdb")
    ap.add_argument("--json", default="build/bench-product.json")
    a = ap.parse_args()
    build = Path(a.build)
    suite = accuracy.render_suite(build / "accuracy")
    dirs = [str(suite / m[0]) for m in accuracy.SUITE]
    qpath = build / "bench" / "product-queries.bin"
    qpath.parent.mkdir(parents=True, exist_ok=True)
    out = subprocess.run([str(build / "hp_stages"), "--db", a.db, "--write-queries", str(qpath)] + dirs,
                         check=True, capture_output=True, text=True).stdout
    r = stages(out)
    queries = np.fromfile(qpath, dtype=np.uint8).reshape(-1, hpdb.HLAC_SIZE)
    r["faiss_256_us"] = faiss_median_us(a.db, queries, len(queries), k=256)
    r["x_faiss_search"] = r["faiss_256_us"] / r["search"]
    r["x_faiss_estimate"] = r["faiss_256_us"] / r["estimate"]
    Path(a.json).write_text(json.dumps(r, indent=1) + "\n")
    print(f"product on {r['frames']} held-out frames (medians, us): features {r['features']:.0f}, search "
          f"{r['search']:.0f}, rank {r['rank']:.0f}, blend {r['blend']:.0f}, hp_pose_estimate {r['estimate']:.0f}; "
          f"faiss IndexFlatL2 256 nearest {r['faiss_256_us']:.0f}: search {r['x_faiss_search']:.1f}x, "
          f"whole answer {r['x_faiss_estimate']:.1f}x faiss")
    if r["x_faiss_search"] < TARGET_FAISS:
        print(f"bench: target missed: the product's search {r['x_faiss_search']:.1f}x faiss (< {TARGET_FAISS:.0f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
