"""Batches on a Dask distributed cluster: the same runs, in chunks, on other machines.

:func:`exoarm.simulate_batch` with ``client=`` (a ``dask.distributed.Client``) splits
its rows into chunks of at least :data:`CHUNK` runs, and each Dask task runs
:func:`exoarm.simulate_batch` on its chunk on a worker: the same packed rows through
the same compiled loop, so every number is bit for bit the local run's. A worker that
dies takes its chunks with it and the scheduler runs them again elsewhere, so a study
still finishes with the same results. Dask is optional: ``pip install -e
".[cluster]"`` in exoarm's folder (``make test`` installs it, pinned).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Sequence
from typing import Any

from exoarm.errors import ExoarmError

CHUNK = 64          # runs per task, at least
ENV = "EXOARM_SCHEDULER"
CONNECT_TIMEOUT = "10s"
DEADLINE = 20.0     # s, for the whole handshake


def connect(address: str | None = None) -> Any:
    """A ``dask.distributed.Client`` for ``address`` (default ``$EXOARM_SCHEDULER``), or
    None when neither is set; one-line errors for a missing Dask or no scheduler."""
    option = "--scheduler" if address else f"${ENV}"  # where the address came from
    address = address or os.environ.get(ENV) or None
    if address is None:
        return None
    try:
        from dask.distributed import Client
    except ImportError:
        raise ExoarmError(f"{option} {address}: Dask is not installed (in exoarm's "
                          "folder: .venv/bin/pip install -e \".[cluster]\")") from None
    # in a thread with a deadline: a service that is not Dask's may take the connection
    # and never answer (an HTTP server), or answer bytes Dask reads as a frame length
    got: dict[str, Any] = {}
    lock = threading.Lock()

    def attempt() -> None:
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT)
        except BaseException as exc:  # noqa: BLE001 (reported below, as one line)
            with lock:
                got["error"] = exc
            return
        with lock:
            late = got.get("late", False)
            if not late:
                got["client"] = client
        if late:  # the command has given up on it
            client.close()

    thread = threading.Thread(target=attempt, daemon=True)
    thread.start()
    thread.join(DEADLINE)
    with lock:
        if "client" in got:
            return got["client"]
        got["late"] = True
        exc = got.get("error")
    why = (f"no answer in {DEADLINE:.0f} s" if exc is None
           else f"{type(exc).__name__}, {CONNECT_TIMEOUT} timeout"
           if isinstance(exc, OSError | TimeoutError | ValueError)
           else f"what answers does not speak Dask's protocol: {type(exc).__name__}")
    raise ExoarmError(f"{option} {address}: no Dask scheduler answers there ({why})")


def _chunk(model: Any, rows: list[dict[str, Any]], metrics: str) -> Any:
    """One task: the rows through :func:`simulate_batch` on this worker's threads."""
    from exoarm.model.load import load_plugins
    from exoarm.simulation.simulate import simulate_batch

    load_plugins(list(model.plugins), model.name)  # a user's components, on this worker
    threads = None
    try:
        from dask.distributed import get_worker

        threads = get_worker().state.nthreads
    except (ImportError, ValueError, AttributeError):
        pass
    return simulate_batch(model, rows, workers=threads, metrics=metrics)


def split(rows: list[Any], workers: int) -> list[list[Any]]:
    """The rows in about two chunks per worker, in order, each of at least
    :data:`CHUNK` rows (all in one where there are fewer), their sizes within one."""
    n = len(rows)
    k = max(1, min(n // CHUNK, 2 * workers))
    return [rows[i * n // k:(i + 1) * n // k] for i in range(k)]


def run_batch(client: Any, model: Any, rows: Sequence[dict[str, Any]], metrics: str,
              progress: Callable[[int], None] | None = None) -> Any:
    """:func:`simulate_batch` of ``rows`` on the cluster; a BatchResult in row order."""
    from dask.distributed import as_completed

    from exoarm.simulation.result import BatchResult

    workers = max(1, len(client.scheduler_info().get("workers", {})))
    chunks = split(list(rows), workers)
    # the model goes with each task (a few kB): nothing a dying worker could take along
    futures = [client.submit(_chunk, model, c, metrics, pure=False) for c in chunks]
    index = {f.key: k for k, f in enumerate(futures)}
    parts: list[Any] = [None] * len(chunks)
    done = 0
    for fut in as_completed(futures):
        try:
            parts[index[fut.key]] = fut.result()
        except ExoarmError as exc:
            raise ExoarmError(f"on a Dask worker: {exc}") from None
        except Exception as exc:  # noqa: BLE001 (a worker's failure, as one line)
            raise ExoarmError(f"--scheduler: chunk {index[fut.key] + 1} of {len(chunks)} "
                              f"failed on the cluster: {type(exc).__name__}: {exc}") from None
        done += len(chunks[index[fut.key]])
        if progress is not None:
            progress(done)
    return BatchResult.concat(parts)
