"""The Dask backend: each chunk is one task on a dask.distributed cluster (never one task per design).

``scheduler="tcp://HOST:PORT"`` joins an existing cluster; ``workers=N`` starts a LocalCluster of N worker
processes. A task writes its chunk's Parquet file itself (atomically) and skips a chunk whose file already
exists, so a task retried after its worker died loses no design and writes none twice. Workers load the sweep
file themselves: on a cluster of several machines it must be readable at the same path on each.
"""

from __future__ import annotations

from ..core.errors import H2loopError
from .dataset import part_path, write_part
from .designs import design_key, sweep_fingerprint

__all__ = ["run_dask", "chunk_task", "check_scheduler"]


def check_scheduler(address: str, timeout: float = 5.0):
    """``address`` is ``tcp://HOST:PORT`` (or ``tls://``) and something listens there, else an error."""
    import socket
    from urllib.parse import urlsplit

    from ..core.errors import ParameterError

    valid = "an address tcp://HOST:PORT (or tls://HOST:PORT) of a running dask scheduler"
    try:
        u = urlsplit(str(address))
        host, port = u.hostname, u.port
    except ValueError:
        raise ParameterError("--scheduler", address, valid) from None
    if u.scheme not in ("tcp", "tls") or not host or port is None or u.path not in ("", "/"):
        raise ParameterError("--scheduler", address, valid)
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as e:
        reason = e.strerror or type(e).__name__.replace("Error", " error").strip()
        raise H2loopError(f"--scheduler {address!r}: cannot reach a scheduler there ({reason}); start one with "
                          "`dask scheduler` or use --workers N for a local cluster") from None


def chunk_task(sweep_path: str, overrides: dict | None, chunk: list[dict], out_dir: str) -> list[str]:
    """Worker side: simulate one chunk and write its file; return the statuses (read back if it existed)."""
    import pyarrow.parquet as pq

    import h2loop  # noqa: F401  (float64 on the worker)

    from .runner import run_chunk
    from .spec import load_sweep

    spec = load_sweep(sweep_path, overrides)
    path = part_path(out_dir, [design_key(spec.fingerprint, d) for d in chunk])
    if path.exists():
        return pq.read_table(path, columns=["status"]).column("status").to_pylist()
    rows = run_chunk(spec, chunk)
    write_part(out_dir, rows, sweep_fingerprint(spec))
    return [r["status"] for r in rows]


def run_dask(spec, out_dir, chunks, workers=None, scheduler=None, overrides=None):
    """Submit every chunk as a task; yield each chunk's statuses as its task completes."""
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise H2loopError("the dask backend needs dask.distributed: pip install 'h2loop[dask]'") from None
    if not chunks:
        return
    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as e:
            raise H2loopError(f"--scheduler {scheduler!r}: no dask scheduler answered ({e})") from None
    else:
        cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        def key(chunk):
            return "h2loop-chunk-" + part_path(out_dir, [design_key(spec.fingerprint, d) for d in chunk]).stem

        futures = [client.submit(chunk_task, str(spec.path), overrides, chunk, str(out_dir), pure=False,
                                 retries=3, key=key(chunk)) for chunk in chunks]
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
