"""Every shell example of README.md and docs/*.md that is marked runnable
runs as written, from the repository's root, and exits 0.

A runnable example is a fenced block whose info string is `sh runnable`
(GitHub shows it as an ordinary `sh` block). It runs with bash -e, so its
first failing line fails it; it may use what make builds (build/hp_sim,
build/hp_wrist, build/hp_calibrate, build/venv) and the default database
build/hand.hpdb (make db; `make demo` builds it): where that database is
missing the examples are skipped, saying so. Examples write under
build/examples/. Also checked here: docs/hand-model.md, the conventions as
the docs tell them to users, agrees with db_tools' model of them.
"""
import os
import re
import subprocess
from pathlib import Path

import pytest

from db_tools import hand_model as hm

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
FENCE = re.compile(r"^```sh runnable\n(.*?)^```", re.M | re.S)


def examples():
    out = []
    for doc in DOCS:
        for k, m in enumerate(FENCE.finditer(doc.read_text())):
            line = doc.read_text()[:m.start()].count("\n") + 1
            out.append(pytest.param(doc, line, m.group(1), id=f"{doc.name}:{line}"))
    return out


def test_the_docs_have_runnable_examples():
    assert len(examples()) >= 4


@pytest.mark.parametrize("doc, line, script", examples())
def test_runnable_example(doc, line, script):
    build = ROOT / os.environ.get("HP_BUILD", "build")
    if not (build / "hand.hpdb").exists():
        pytest.skip(f"{build / 'hand.hpdb'} not built (make db): the examples use the default database")
    (ROOT / "build" / "examples").mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items() if k not in ("HP_BUILD", "HP_LIB")}
    r = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", script], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=600, stdin=subprocess.DEVNULL)
    assert r.returncode == 0, f"{doc.name}:{line} exited {r.returncode}:\n{script}\n{r.stderr[-3000:]}"


def md_table(text, heading):
    """The rows (lists of cells) of the first table after a heading."""
    part = text.split(heading, 1)[1]
    rows = []
    for ln in part.splitlines()[1:]:
        if ln.startswith("|"):
            cells = [c.strip() for c in ln.strip("|").split("|")]
            if not set(cells[0]) <= set("-: "):
                rows.append(cells)
        elif rows:
            break
    return rows[1:]  # without the header


def test_hand_model_page_agrees_with_the_model():
    text = (ROOT / "docs" / "hand-model.md").read_text()
    joints = md_table(text, "## The 20 joints, in this order")
    named = {}
    for cells in joints:
        names = [n for n in re.findall(r"`([a-z_.]+)`", cells[1]) if not n.endswith("...")]
        idx = [int(v) for v in re.findall(r"\d+", cells[0])]
        if len(idx) == 1 and names:
            named[idx[0]] = names[0]
        elif len(idx) == 2 and names and names[0] != "..":
            for k, n in zip(range(idx[0], idx[1] + 1), names):
                named[k] = n
    for k, n in named.items():
        assert hm.JOINTS[k] == n, (k, n)
    assert len(named) >= 12
    ranges = {r[0]: tuple(float(v) for v in r[1].split(" .. ")) for r in md_table(text, "range the database covers")}
    assert ranges["MCP flexion"] == hm.joint_range("index_mcp_flex")
    assert ranges["MCP abduction"] == hm.joint_range("index_mcp_abd")
    assert ranges["PIP flexion"] == hm.joint_range("index_pip_flex")
    assert ranges["DIP flexion"] == hm.joint_range("index_dip_flex")
    for j in ("thumb_cmc_flex", "thumb_cmc_abd", "thumb_mcp_flex", "thumb_ip_flex"):
        assert ranges[j.replace("thumb_", "thumb ").replace("_flex", " flexion").replace("_abd", " abduction")
                      .replace("cmc", "CMC").replace("mcp", "MCP").replace("ip ", "IP ")] == hm.joint_range(j)
    fingers = md_table(text, "## Forward kinematics")
    assert [c[0] for c in fingers] == hm.FINGERS
    for cells in fingers:
        base, fan, lengths, r0, r1 = hm.FINGER_TABLE[cells[0]]
        assert tuple(float(v) for v in cells[1].strip("()").split(",")) == base
        assert float(cells[2]) == fan
        assert tuple(float(c) for c in cells[3:6]) == lengths
        assert [float(v) for v in cells[6].split(" to ")] == [r0, r1]
    assert f"({', '.join(f'{v:g}' for v in hm.THUMB_CMC)})" in text
    assert "pronated) 50 degrees" in text and hm.THUMB_PRONATION == 50.0
