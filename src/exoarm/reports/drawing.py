"""Drawing a report's figure sets on every core.

Matplotlib draws in Python and holds the interpreter while it does, so a report's
figures (a few seconds each set) keep one core busy and leave the others idle. The
sets are independent files: :func:`draw_all` draws them here and in worker processes,
one per further core, at once. The figures are the same files either way.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from typing import Any

Job = tuple[Callable[..., Any], tuple]
"""A drawing job: a module-level function and its arguments; it writes its own files."""


def _ignore_interrupts() -> None:
    """A worker's initializer: Ctrl-C is this process's to handle (it cancels what is
    left); the workers finish the job in hand and are shut down."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        return os.cpu_count() or 1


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
        worker's once this process has drawn its share; the jobs not yet started are
        cancelled.
    """
    out: list[Any] = [None] * len(jobs)
    n = min(workers or min(_cores(), MAX_PROCESSES), len(jobs))
    if n <= 1:
        for i, (func, args) in enumerate(jobs):
            out[i] = func(*args)
            advance()
        return out
    # spawned, not forked: a fork would copy the locks that other threads (a progress
    # bar's) hold at that moment
    pool = ProcessPoolExecutor(n - 1, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_ignore_interrupts)
    futures: dict[int, Future] = {}
    try:
        # the workers take jobs from the end, this process from the start; a job still
        # waiting for a worker when this process reaches it is drawn here (the pool
        # hands a few jobs to its workers' queue at once: those stay theirs)
        for i in reversed(range(len(jobs))):
            futures[i] = pool.submit(jobs[i][0], *jobs[i][1])
        for i, (func, args) in enumerate(jobs):
            if futures[i].cancel():
                del futures[i]
                out[i] = func(*args)
                advance()
        index = {f: i for i, f in futures.items()}
        for done in as_completed(index):
            out[index[done]] = done.result()
            advance()
    except BaseException:
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return out
