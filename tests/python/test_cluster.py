"""db_tools build on dask.distributed (db_tools/cluster.py): the same bytes
as the local pool, whatever the workers do, and a clear refusal when no
scheduler answers."""
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("dask.distributed")

from db_tools import build  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
ENTRIES = 2000


@pytest.fixture(scope="module")
def local_build(tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "local.hpdb"
    build.build(out, entries=ENTRIES, jobs=2, quiet=True)
    return out.read_bytes()


def test_local_cluster_gives_the_local_pools_bytes(local_build, tmp_path):
    out = tmp_path / "dask.hpdb"
    build.build(out, entries=ENTRIES, quiet=True, scheduler="local:2")
    assert out.read_bytes() == local_build
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dask.hpdb"]  # nothing else left


def test_a_worker_killed_in_the_middle_changes_nothing(local_build, tmp_path):
    from dask.distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                           silence_logs=50)
    client = Client(cluster)
    killed, done = [], threading.Event()

    def kill_one():
        # once the build is well under way (the workers have taken chunks), one of them dies
        deadline = time.time() + 120
        while time.time() < deadline and not done.is_set():
            tasks = client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks))
            if tasks >= 4:
                time.sleep(3)
                if done.is_set():
                    return
                pids = client.run(os.getpid)
                victim = sorted(pids.values())[0]
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)
                return
            time.sleep(0.2)

    t = threading.Thread(target=kill_one)
    t.start()
    try:
        out = tmp_path / "dask.hpdb"
        build.build(out, entries=ENTRIES, quiet=True, scheduler=client)
    finally:
        done.set()
        t.join()
        client.close()
        cluster.close()
    assert killed, "the build ended before a worker could be killed"
    assert out.read_bytes() == local_build


def test_suites_render_the_same_frames_on_a_cluster(tmp_path):
    from db_tools import accuracy
    accuracy.render_suite(tmp_path / "here", frames=3, seed=7, shape_seed=8)
    accuracy.render_suite(tmp_path / "there", frames=3, seed=7, shape_seed=8, scheduler="local:2")
    here = sorted(p.relative_to(tmp_path / "here") for p in (tmp_path / "here").rglob("*") if p.is_file())
    there = sorted(p.relative_to(tmp_path / "there") for p in (tmp_path / "there").rglob("*") if p.is_file())
    assert here == there and len(here) == len(accuracy.SUITE) * (3 + 2)
    for f in here:
        assert (tmp_path / "here" / f).read_bytes() == (tmp_path / "there" / f).read_bytes(), f


def test_suites_score_the_same_on_a_cluster(local_build, tmp_path):
    from db_tools import accuracy
    db = tmp_path / "db.hpdb"
    db.write_bytes(local_build)
    suite = accuracy.render_suite(tmp_path / "suite", frames=3, seed=7, shape_seed=8)
    hp_sim = str(ROOT / os.environ.get("HP_BUILD", "build") / "hp_sim")
    here = accuracy.run(db, suite, hp_sim, tag="here")
    there = accuracy.run(db, suite, hp_sim, tag="there", scheduler="local:2")
    assert here.keys() == there.keys()
    for motion, *_ in accuracy.SUITE:
        assert (suite / motion / "here.csv").read_bytes() == (suite / motion / "there.csv").read_bytes()


def test_a_scheduler_that_does_not_answer_is_one_clear_error(tmp_path):
    out = tmp_path / "x.hpdb"
    p = subprocess.run([sys.executable, "-m", "db_tools", "build", "--entries", "50", "--out", str(out),
                        "--scheduler", "tcp://127.0.0.1:9"], capture_output=True, text=True, cwd=ROOT,
                       timeout=120)
    assert p.returncode != 0
    err = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(err) == 1 and "no scheduler answers there" in err[0], p.stderr
    assert list(tmp_path.iterdir()) == []  # no file, no partial file
