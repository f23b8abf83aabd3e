"""Shared Dask helpers: the optional ``cluster`` extra, imported lazily.

:func:`open_client` turns a ``--cluster`` spec (``local:N`` or ``tcp://HOST:PORT``) into a
``dask.distributed.Client`` (a context manager that closes what it started);
:func:`map_in_order` runs tasks on a client, updates a progress bar as they complete,
and returns their results in submission order (so merges are the single-process ones).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

__all__ = ["MISSING", "require_distributed", "open_client", "map_in_order", "is_client"]

MISSING = ("clusters need the optional 'cluster' extra: pip install 'qtraj[cluster]' "
           "(dask[distributed]>=2024.1)")


def require_distributed() -> Any:
    """The ``distributed`` module, or an ImportError naming the extra."""
    try:
        import distributed
    except ImportError:
        raise ImportError(MISSING) from None
    return distributed


def is_client(obj: object) -> bool:
    """Whether ``obj`` is a ``dask.distributed.Client`` (False, without importing dask, for None)."""
    if obj is None:
        return False
    distributed = require_distributed()
    return isinstance(obj, distributed.Client)


def max_local_workers() -> int:
    """The most worker processes ``local:N`` starts: 4 per core, at least 8 (each worker is a
    Python process with its own compiled kernels; more only queue for the same cores)."""
    return max(8, 4 * (os.cpu_count() or 1))


def parse_cluster_spec(spec: Any) -> tuple[str, int | str]:
    """``("local", N)`` for ``local:N`` (1 <= N <= :func:`max_local_workers`) or ``("tcp", ADDRESS)``
    for ``tcp://HOST:PORT`` (a port in 1..65535); anything else is a ``ValueError`` naming
    ``--cluster`` (checked before any work, and before Dask is imported)."""
    if not isinstance(spec, str):
        raise ValueError(f"--cluster: expected local:N or tcp://HOST:PORT, got {spec!r}")
    spec = spec.strip()
    if spec.startswith("local:"):
        text = spec[len("local:"):]
        n = int(text) if text.isdigit() else 0
        if not 1 <= n <= max_local_workers():
            raise ValueError(f"--cluster: expected local:N with 1 <= N <= {max_local_workers()} worker processes "
                             f"(4 per core), got {spec!r}")
        return "local", n
    if spec.startswith("tls://"):
        raise ValueError("--cluster: tls:// needs a TLS security configuration, which the command line does not take; "
                         "use tcp://HOST:PORT, or the API with a dask Client of your own")
    if spec.startswith("tcp://"):
        host, _, port = spec[len("tcp://"):].rpartition(":")
        if not host or not port.isdigit() or not 1 <= int(port) <= 65535:
            raise ValueError(f"--cluster: expected tcp://HOST:PORT with a port in 1..65535, got {spec!r}")
        return "tcp", spec
    raise ValueError(f"--cluster: expected local:N or tcp://HOST:PORT, got {spec!r}")


def _quiet_resource_tracker() -> None:
    """Start multiprocessing's resource tracker (it outlives an interrupted run by a moment)
    with its "leaked semaphore objects" warning turned off: it still removes the semaphores,
    but after ``qtraj: interrupted`` stderr stays at one line. The tracker takes its
    warning options from ``sys.warnoptions`` when it starts."""
    import sys

    flag = "ignore:resource_tracker:UserWarning"
    if flag not in sys.warnoptions:
        sys.warnoptions.append(flag)


@contextmanager
def open_client(spec: str) -> Iterator[Any]:
    """A Client for ``local:N`` (a LocalCluster of N worker processes, closed on exit) or ``tcp://HOST:PORT``
    (see :func:`parse_cluster_spec`). A scheduler that cannot be reached is an ``OSError``."""
    kind, arg = parse_cluster_spec(spec)
    distributed = require_distributed()
    if kind == "local":
        _quiet_resource_tracker()
        n = int(arg)
        # one Dask thread per worker; the compiled kernels share the cores among the workers
        threads = str(max(1, (os.cpu_count() or 1) // n))
        env = {"NUMBA_NUM_THREADS": threads, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
        cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address=":0", env=env, silence_logs=logging.ERROR)
        try:
            with distributed.Client(cluster) as client:
                yield client
        finally:
            cluster.close()
    else:
        try:
            client = distributed.Client(str(arg), timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise OSError(f"--cluster: cannot reach the scheduler at {arg} ({type(exc).__name__}: "
                          f"{str(exc).splitlines()[0] if str(exc) else 'no answer'})") from None
        with client:
            yield client


def map_in_order(client: Any, fn: Callable[..., Any], tasks: Sequence[tuple[Any, ...]], *,
                 shared: Sequence[Any] = (), on_done: Callable[[int], None] | None = None) -> list[Any]:
    """``[fn(*shared, *task) for task in tasks]`` on ``client``, in task order.

    ``shared`` objects (the problem, tables) are scattered once to every worker;
    ``on_done(i)`` is called as task ``i`` completes (progress). Dask reruns the tasks of a
    worker that dies on another one, so a lost worker costs only its tasks.
    """
    distributed = require_distributed()
    handles = [client.scatter(s, broadcast=True, hash=False) for s in shared]
    futures = [client.submit(fn, *handles, *t, pure=False) for t in tasks]
    pos = {f.key: i for i, f in enumerate(futures)}
    out: list[Any] = [None] * len(futures)
    try:
        for fut in distributed.as_completed(futures):
            i = pos[fut.key]
            out[i] = fut.result()
            fut.release()
            if on_done is not None:
                on_done(i)
    finally:
        for f in futures:
            f.cancel()
    return out
