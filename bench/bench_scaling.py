#!/usr/bin/env python3
"""docs/scaling.md's figures: db_tools build with the local pool and on
dask.distributed LocalClusters, on this machine, in one run.

For each way: entries a second (the rendering part: the build's time less
its part-table step, which runs in the client whatever the scheduler is),
the client's peak resident memory (a child process per build, so each
starts clean), and, for Dask, the overhead of a task: a chunk of no-op
tasks timed through the same ordered map.

    build/venv/bin/python bench/bench_scaling.py [--entries 4000]
"""
import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, resource, sys, time
from db_tools import build
t0 = time.time()
r = build.build(sys.argv[1], entries=int(sys.argv[2]), jobs=2, quiet=True,
                scheduler=None if sys.argv[3] == "pool" else sys.argv[3])
print(json.dumps({"seconds": time.time() - t0, "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""

OVERHEAD = r"""
import json, sys, time
from db_tools import cluster
client = cluster.connect(sys.argv[1])
n = 4000
list(cluster.ordered_map(client, abs, list(range(256)), chunk=1))  # warm
t0 = time.perf_counter()
list(cluster.ordered_map(client, abs, list(range(n)), chunk=1))
print(json.dumps({"task_overhead_ms": (time.perf_counter() - t0) / n * 1e3}))
client.close()
"""


def child(code, *args):
    out = subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True, check=True,
                         cwd=ROOT).stdout
    return json.loads(out.strip().splitlines()[-1])


def part_table_seconds(entries):
    """The client-side step every build has (the part table from 600 poses), timed alone."""
    from db_tools import build
    import numpy as np
    from db_tools import poses as ps
    rng = np.random.default_rng(1)
    p = ps.candidates(entries, rng)
    t0 = time.time()
    build.part_regions(p, build.shapes(3), build.mounts(3))
    return time.time() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--entries", type=int, default=4000)
    ap.add_argument("--json", default="build/bench-scaling.json")
    a = ap.parse_args()
    tmp = ROOT / "build" / "bench"
    tmp.mkdir(parents=True, exist_ok=True)
    fixed = part_table_seconds(a.entries)
    res, ref = {"entries": a.entries, "part_table_s": fixed}, None
    for way in ("pool", "local:1", "local:2"):
        out = tmp / f"scaling-{way.replace(':', '')}.hpdb"
        r = child(CHILD, out, a.entries, way)
        r["entries_per_s"] = a.entries / max(r["seconds"] - fixed, 1e-9)
        data = out.read_bytes()
        r["same_bytes"] = ref is None or data == ref
        ref = ref or data
        out.unlink()
        res[way] = r
        print(f"{way:8s} {r['seconds']:6.1f} s, {r['entries_per_s']:6.1f} entries/s (rendering), client peak "
              f"{r['peak_rss_mib']:.0f} MiB, same bytes {r['same_bytes']}", flush=True)
    res["local:2"].update(child(OVERHEAD, "local:2"))
    print(f"task overhead (local:2, one task a chunk): {res['local:2']['task_overhead_ms']:.2f} ms")
    Path(a.json).write_text(json.dumps(res, indent=1) + "\n")
    return 0 if all(res[w]["same_bytes"] for w in ("pool", "local:1", "local:2")) else 1


if __name__ == "__main__":
    sys.exit(main())
