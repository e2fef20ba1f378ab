"""Drawing a report's figure sets on every core.

Matplotlib draws in Python and holds the interpreter while it does, so a report's
figures (a few seconds each set) keep one core busy and leave the others idle. The
sets are independent files: :func:`draw_all` draws them here and in worker processes,
one per further core, at once. The figures are the same files either way.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

Job = tuple[Callable[..., Any], tuple]
"""A drawing job: a module-level function and its arguments; it writes its own files."""


def draw_all(jobs: Sequence[Job], advance: Callable[[], None] = lambda: None,
             workers: int | None = None) -> list[Any]:
    """Run every job, ``advance()`` after each one finishes; returns what each returned.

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
        Processes to draw in, this one included; default one per core. With one, or one
        job, everything is drawn here.

    Returns
    -------
    list
        The jobs' return values, in the order of ``jobs``.

    Raises
    ------
    Exception
        The first failure of a job, as it was raised in its process.
    """
    out: list[Any] = [None] * len(jobs)
    n = min(workers or os.cpu_count() or 1, len(jobs))
    if n <= 1:
        for i, (func, args) in enumerate(jobs):
            out[i] = func(*args)
            advance()
        return out
    # spawned, not forked: a fork would copy the locks that other threads (a progress
    # bar's) hold at that moment
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(n - 1, mp_context=context) as pool:
        # the workers take jobs from the end, this process from the start; a job still
        # waiting for a worker when this process reaches it is drawn here
        futures = {i: pool.submit(jobs[i][0], *jobs[i][1]) for i in reversed(range(len(jobs)))}
        try:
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
            for f in futures.values():
                f.cancel()
            raise
    return out
