#!/usr/bin/env python3
"""make coverage's report: line and branch coverage per source file of lib/
and app/ from the .gcda files a --coverage build left (gcov's JSON), and
the totals. Writes build/coverage/coverage.md and prints it.

    python tests/coverage_report.py --build build/coverage
"""
import argparse
import gzip
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def gcov_json(gcda, tmp):
    """gcov's JSON for one object (the .gcno/.gcda pair beside it)."""
    subprocess.run(["gcov", "--json-format", "--branch-probabilities", "-o", str(gcda.parent), str(gcda)],
                   cwd=tmp, check=True, capture_output=True)
    out = []
    for f in Path(tmp).glob("*.gcov.json.gz"):
        out.append(json.loads(gzip.decompress(f.read_bytes())))
        f.unlink()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build/coverage")
    a = ap.parse_args()
    build = ROOT / a.build
    files = {}  # source -> {line: hit}, {(line, k): taken}
    with tempfile.TemporaryDirectory() as tmp:
        for gcda in sorted((build / "obj").rglob("*.gcda")):
            for doc in gcov_json(gcda, tmp):
                for f in doc["files"]:
                    src = Path(f["file"])
                    if src.is_absolute():
                        try:
                            src = src.resolve().relative_to(ROOT)
                        except ValueError:
                            continue  # a system header
                    if src.parts[0] not in ("lib", "app"):
                        continue
                    lines, branches = files.setdefault(str(src), ({}, {}))
                    for ln in f["lines"]:
                        n = ln["line_number"]
                        lines[n] = lines.get(n, 0) + ln["count"]
                        for k, b in enumerate(ln.get("branches", [])):
                            branches[(n, k)] = branches.get((n, k), 0) + b["count"]
    if not files:
        sys.exit("coverage: no .gcda files (run make coverage)")
    rows, tot = [], {}
    for src in sorted(files):
        lines, branches = files[src]
        lh, lt = sum(1 for v in lines.values() if v), len(lines)
        bh, bt = sum(1 for v in branches.values() if v), len(branches)
        rows.append((src, lh, lt, bh, bt))
        t = tot.setdefault(src.split("/")[0], [0, 0, 0, 0])
        for i, v in enumerate((lh, lt, bh, bt)):
            t[i] += v
    pct = lambda h, t: f"{100.0 * h / t:.1f} %" if t else "-"  # noqa: E731
    out = ["| file | lines | branches |", "|---|---:|---:|"]
    for src, lh, lt, bh, bt in rows:
        out.append(f"| {src} | {pct(lh, lt)} of {lt} | {pct(bh, bt)} of {bt} |")
    for d, (lh, lt, bh, bt) in sorted(tot.items()):
        out.append(f"| **{d}/ in all** | **{pct(lh, lt)}** of {lt} | **{pct(bh, bt)}** of {bt} |")
    text = "\n".join(out) + "\n"
    (build / "coverage.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
