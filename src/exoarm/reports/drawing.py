"""Drawing a report's figure sets on every core.

Matplotlib draws in Python and holds the interpreter while it does, so a report's
figures (a few seconds each set) keep one core busy and leave the others idle. The
sets are independent files: :func:`draw_all` draws them here and in worker processes,
one per further core, at once. The figures are the same files either way.
"""

from __future__ import annotations

import multiprocessing
import queue
import signal
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from exoarm.resources import cores

Job = tuple[Callable[..., Any], tuple]
"""A drawing job: a module-level function and its arguments; it writes its own files."""


def _ignore_interrupts() -> None:
    """A worker's initializer: Ctrl-C is this process's to handle (it cancels what is
    left); the workers finish the job in hand and are shut down."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


MAX_PROCESSES = 4
"""At most this many processes draw (each worker costs about a second to start)."""


def draw_all(jobs: Sequence[Job], advance: Callable[[], None] = lambda: None,
             workers: int | None = None) -> list[Any]:
    """Run every job, ``advance()`` after each one finishes; returns what each returned.

    The workers are spawned processes: a script that calls this (or
    ``exoarm.reports.reproduce.reproduce``) must keep its own work under
    ``if __name__ == "__main__":``, as for any ``multiprocessing`` code, or pass
    ``workers=1``.

    Parameters
    ----------
    jobs : sequence of (function, args)
        Module-level functions (they are sent to other processes by name) and
        arguments that pickle; a :class:`~exoarm.simulation.result.SimulationResult`
        should have its signals computed already (``result.e_F``), so that a worker
        needs no compiled kernel.
    advance : callable
        Called once per finished job (a progress phase's ``advance``).
    workers : int, optional
        Processes to draw in, this one included; default one per core available to this
        process, at most :data:`MAX_PROCESSES`. With one, or one job, everything is
        drawn here.

    Returns
    -------
    list
        The jobs' return values, in the order of ``jobs``.

    Raises
    ------
    Exception
        A job's failure, as raised in its process: this process's own as it happens, a
        worker's once the job this process is drawing then is done. No job starts after
        a failure; the workers finish the one in hand.
    """
    out: list[Any] = [None] * len(jobs)
    n = min(workers or min(cores(), MAX_PROCESSES), len(jobs))
    if n <= 1:
        for i, (func, args) in enumerate(jobs):
            out[i] = func(*args)
            advance()
        return out
    # spawned, not forked: a fork would copy the locks that other threads (a progress
    # bar's) hold at that moment
    pool = ProcessPoolExecutor(n - 1, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_ignore_interrupts)
    share = _Share(len(jobs))
    done: queue.SimpleQueue[int] = queue.SimpleQueue()  # jobs the workers finished

    def feed() -> None:
        # one job at a time per worker, from the end: a job a worker has not begun is
        # never promised to it (the pool would queue a few at once, beyond this
        # process's reach)
        while (i := share.claim(back=True)) is not None:
            try:
                out[i] = pool.submit(jobs[i][0], *jobs[i][1]).result()
            except BaseException as exc:  # noqa: BLE001 - raised in this process below
                share.fail(exc)
                return
            done.put(i)

    feeders = [threading.Thread(target=feed, daemon=True) for _ in range(n - 1)]
    try:
        for t in feeders:
            t.start()
        while (i := share.claim(back=False)) is not None:
            out[i] = jobs[i][0](*jobs[i][1])
            advance()
            while not done.empty():
                done.get()
                advance()
        while any(t.is_alive() for t in feeders) or not done.empty():
            try:  # the workers' last jobs, as they finish
                done.get(timeout=0.1)
            except queue.Empty:
                continue
            advance()
    except BaseException as exc:
        share.fail(exc)
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    if share.error is not None:
        raise share.error
    return out


class _Share:
    """The jobs not yet begun, ``lo`` to ``hi``: this process takes them from the front,
    the workers from the back; after a failure nobody takes any."""

    def __init__(self, n: int) -> None:
        self.lo, self.hi = 0, n - 1
        self.error: BaseException | None = None
        self._lock = threading.Lock()

    def claim(self, back: bool) -> int | None:
        with self._lock:
            if self.error is not None or self.lo > self.hi:
                return None
            if back:
                self.hi -= 1
                return self.hi + 1
            self.lo += 1
            return self.lo - 1

    def fail(self, exc: BaseException) -> None:
        with self._lock:
            if self.error is None:
                self.error = exc
