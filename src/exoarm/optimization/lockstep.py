"""Several optimizer runs in lockstep, their evaluations pooled into one batch.

An optimizer asks for a batch of points at a time (BCMO: one trial point, then NP - 1
motions; CMA-ES: its population of 10); alone, each such batch is too small to keep the
cores and their SIMD lanes busy. :func:`run_together` runs each job (one seed of one
method, say) in its own thread with a stand-in for the batch objective; whenever every
unfinished job is waiting on its stand-in, their points go to the real objective as one
batch, and each job gets its own values back.

A job's result depends only on the values of the points it asked for, and the objective
is a deterministic function of a point, so the results are those of running the jobs
one after another (tested).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from typing import TypeVar

import numpy as np

Batch = Callable[[np.ndarray], np.ndarray]
R = TypeVar("R")


class _Request:
    def __init__(self, pts: np.ndarray) -> None:
        self.pts = pts
        self.values: np.ndarray | None = None
        self.error: BaseException | None = None


class _Pool:
    def __init__(self, evaluate: Batch, jobs: int,
                 on_batch: Callable[[int], None] | None) -> None:
        self.evaluate, self.active, self.on_batch = evaluate, jobs, on_batch
        self.cond = threading.Condition()
        self.waiting: list[_Request] = []
        self.batches = 0
        self.cancelled = False
        self.report_error: BaseException | None = None  # of on_batch, raised at the end

    def _flush_locked(self) -> None:
        """Called with the lock held when every active job waits: evaluate their points
        (the lock released meanwhile: nobody else can ask) and wake them."""
        reqs, self.waiting = self.waiting, []
        sizes = [len(r.pts) for r in reqs]
        self.cond.release()
        try:
            try:
                if self.cancelled:
                    raise KeyboardInterrupt
                values = np.asarray(self.evaluate(np.vstack([r.pts for r in reqs])),
                                    dtype=float).reshape(-1)
                error = None
                if values.shape[0] != sum(sizes):
                    raise ValueError(f"the objective returned {values.shape[0]} values "
                                     f"for {sum(sizes)} points")
            except BaseException as exc:  # handed to every waiting job
                values, error = None, exc
        finally:
            self.cond.acquire()
        start = 0
        for r, n in zip(reqs, sizes, strict=True):
            if error is None:
                r.values = values[start:start + n]
            r.error = error
            start += n
        self.batches += 1
        self.cond.notify_all()
        if self.on_batch is not None and error is None:
            try:
                self.on_batch(sum(sizes))
            except Exception as exc:  # a report that fails (a closed stderr) stops no job
                self.report_error = self.report_error or exc

    def ask(self, pts: np.ndarray) -> np.ndarray:
        req = _Request(np.atleast_2d(np.asarray(pts, dtype=float)))
        with self.cond:
            self.waiting.append(req)
            if len(self.waiting) == self.active:
                self._flush_locked()
            while req.values is None and req.error is None:
                self.cond.wait()
        if req.error is not None:
            raise req.error
        return req.values

    def leave(self) -> None:
        with self.cond:
            self.active -= 1
            if self.waiting and len(self.waiting) == self.active:
                self._flush_locked()


def run_together(jobs: Sequence[Callable[[Batch], R]], evaluate: Batch, *,
                 on_batch: Callable[[int], None] | None = None) -> list[R]:
    """Run ``job(objective)`` for every job, each in a thread, pooling their batches.

    Parameters
    ----------
    jobs : sequence of callables
        Each takes a batch objective ((k, d) points -> (k,) values) and returns a result.
    evaluate : callable
        The real batch objective; called from one thread at a time.
    on_batch : callable, optional
        Called with the number of points of each pooled batch once it is evaluated.

    Returns
    -------
    list
        The jobs' results, in order. Once all jobs have ended, the exception of the
        first job (by index) that raised one is raised, else one of ``on_batch``.
    """
    pool = _Pool(evaluate, len(jobs), on_batch)
    results: list[R | None] = [None] * len(jobs)
    errors: list[BaseException | None] = [None] * len(jobs)

    def work(i: int) -> None:
        try:
            results[i] = jobs[i](pool.ask)
        except BaseException as exc:
            errors[i] = exc
        finally:
            pool.leave()

    threads = [threading.Thread(target=work, args=(i,), daemon=True) for i in range(len(jobs))]
    for t in threads:
        t.start()
    try:
        for t in threads:
            t.join()
    except KeyboardInterrupt:  # no new batch starts; the one running ends, then all jobs
        pool.cancelled = True
        for t in threads:
            t.join(timeout=60.0)
        raise
    for e in errors:
        if e is not None:
            raise e
    if pool.report_error is not None:
        raise pool.report_error
    return results  # type: ignore[return-value]
