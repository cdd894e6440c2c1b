"""Work beyond one machine: db_tools build (and the accuracy suites'
rendering) on a dask.distributed cluster instead of the local process
pool (docs/scaling.md).

--scheduler ADDRESS is a running scheduler (tcp://host:8786: `dask
scheduler` on one machine, `dask worker tcp://host:8786` on each), or
local:N, a LocalCluster of N single-threaded worker processes on this
machine. The work is cut into deterministic chunks of tasks; results are
taken in chunk order whatever order the workers finish in, so the output
is the local pool's byte for byte. A worker lost in the middle has its
chunks run again elsewhere (Dask reschedules them; the chunks are pure).
"""
import contextlib
import sys


class ClusterError(RuntimeError):
    """The scheduler cannot be reached or used: one line for the user."""


def connect(address, timeout=10):
    """A dask.distributed Client for address ('local:N' or a scheduler's);
    ClusterError when Dask is missing or the scheduler does not answer."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as e:
        raise ClusterError(f"--scheduler needs dask.distributed (pip install 'dask[distributed]'): {e}") from e
    if address.startswith("local:"):
        try:
            n = int(address[len("local:"):])
        except ValueError:
            n = 0
        if n < 1:
            raise ClusterError(f"--scheduler {address}: local:N wants N >= 1 workers")
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=40)
        return Client(cluster)
    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as e:
        raise ClusterError(f"--scheduler {address}: no scheduler answers there ({type(e).__name__}: {e})") from e


@contextlib.contextmanager
def using(scheduler):
    """The Client for scheduler: an address is connected here and closed on
    leaving, with the LocalCluster it started; a Client is used as it is
    (its owner closes it)."""
    if not isinstance(scheduler, str):
        yield scheduler
        return
    client = connect(scheduler)
    try:
        yield client
    finally:
        local = client.cluster
        client.close()
        if local is not None:
            local.close()


def dashboard(client):
    """Where the cluster's dashboard is, for the progress line."""
    try:
        return client.dashboard_link
    except (AttributeError, KeyError):
        return "(no dashboard)"


_MALLOC_TUNED: list = []


def _tune_malloc():
    """Undo, in this worker process, what Dask's nanny does to glibc's
    malloc (MALLOC_TRIM_THRESHOLD_=65536 in the worker's environment, which
    also fixes the mmap threshold): the renderer's large temporary arrays
    were then mapped and unmapped on every call, and a worker rendered 2.3
    times slower than a plain process (measured: render_silhouette 0.67 s
    against 0.30 s for the same 62 poses). mallopt from here reaches remote
    workers too; elsewhere than glibc it does nothing."""
    if _MALLOC_TUNED:
        return
    _MALLOC_TUNED.append(True)
    try:
        import ctypes
        libc = ctypes.CDLL(None)
        libc.mallopt(-3, 64 << 20)   # M_MMAP_THRESHOLD: the heap for anything a frame allocates
        libc.mallopt(-1, 256 << 20)  # M_TRIM_THRESHOLD: keep freed memory for the next task
    except (OSError, AttributeError):
        pass


def _run_chunk(fn, chunk):
    """A worker's part: fn on each task of the chunk, in order."""
    _tune_malloc()
    return [fn(t) for t in chunk]


def ordered_map(client, fn, tasks, chunk=32, ahead=None):
    """fn over tasks on the cluster, results yielded in task order. At most
    `ahead` chunks are submitted before the oldest is taken (default: four
    per worker), so a consumer that stops early (the builder, once it has
    its entries) leaves little work behind, and the client holds only
    those chunks' results. Closing the generator cancels what is left."""
    if ahead is None:
        ahead = 4 * max(1, len(client.scheduler_info().get("workers", {})))
    chunks = [tasks[i:i + chunk] for i in range(0, len(tasks), chunk)]
    futures, nxt = [], 0
    try:
        for k in range(len(chunks)):
            while nxt < len(chunks) and nxt < k + ahead:
                futures.append(client.submit(_run_chunk, fn, chunks[nxt], pure=False, retries=3))
                nxt += 1
            f = futures[k]
            for r in f.result():
                yield r
            futures[k] = None  # released: its result is no longer held here
            f.release()
    finally:
        left = [f for f in futures if f is not None]
        if left and client.status == "running":
            client.cancel(left)


def note(client, what="build"):
    sys.stderr.write(f"{what}: on {client.scheduler.address} ({len(client.scheduler_info().get('workers', {}))} "
                     f"workers), dashboard {dashboard(client)}\n")
    sys.stderr.flush()

