"""Evaluating candidate points by simulation, over worker processes.

Each point is one simulation (metrics only). Points go out in chunks of up to
:data:`CHUNK`, each simulated as one batch (in SIMD lanes where the model
allows; a point's numbers do not depend on its chunk). Workers receive the model
itself (the frozen dataclasses, pickled), not its file.
With ``workers > 1`` chunks go to a pool of processes (spawned, so that no
compiled-thread state is forked); every result is handed to ``on_result`` as soon as its
chunk completes, so that a caller can store it before the rest of the batch is done.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import signal
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from exoarm.model.params import Model
from exoarm.optimization.objectives import Objective, Variable
from exoarm.resources import cores


@dataclass(frozen=True)
class Evaluation:
    """One simulated point: objective, metrics (None if the run failed), outcome."""

    x: tuple[float, ...]
    objective: float
    metrics: dict[str, Any] | None
    status: int
    message: str
    wall_time: float


_WORKER: dict[str, Any] = {}

CHUNK = 8
"""Most points per task: one or two vectors of a worker's lanes (8 or 4,
:data:`exoarm._jit.LANE_WIDTH`), small enough that the chunks of a generation keep every
process busy to the end."""


def _die_with_parent() -> None:
    """On Linux, have the kernel kill this worker when its parent dies (even by SIGKILL),
    so that a killed run leaves no orphan simulations behind."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL("libc.so.6", use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
            if os.getppid() == 1:  # the parent is already gone
                os._exit(1)
        except OSError:
            pass


def _init_worker(model: Model) -> None:
    import exoarm  # noqa: F401 (registers the built-in component types)
    from exoarm.model.load import load_plugins

    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and shuts down
    load_plugins(model.plugins, model.name)  # the model's own component types, if any
    _WORKER["model"] = model


Result = tuple[dict | None, int, str, float]


def _simulate(model: Model, rows: list[dict[str, Any]], metrics: str = "all") -> list[Result]:
    """(metrics or None, status, message, wall time) of each row's simulation; the wall
    time is the chunk's, shared equally. A row the model rejects gets status -1."""
    from exoarm.errors import ModelError
    from exoarm.simulation.simulate import simulate_batch

    t0 = time.perf_counter()
    try:
        b = simulate_batch(model, rows, workers=1, metrics=metrics)
    except ModelError as exc:  # e.g. a variable value the model rejects: find which
        if len(rows) == 1:
            return [(None, -1, str(exc), time.perf_counter() - t0)]
        return [res for row in rows for res in _simulate(model, [row], metrics)]
    return _results(b, (time.perf_counter() - t0) / len(rows))


def _results(b: Any, wall: float) -> list[Result]:
    """Each run of the BatchResult ``b`` as a :data:`Result`, with ``wall`` s each."""
    return [(b.metrics[i].to_dict() if b.status[i] == 0 else None, int(b.status[i]),
             b.messages[i], wall) for i in range(len(b.status))]


def _on_cluster(model: Model, rows: list[dict[str, Any]], metrics: str,
                client: Any) -> list[Result]:
    """:func:`_simulate` on ``client``'s Dask cluster, as one batch: the rows the model
    rejects are found here (status -1), the others all go."""
    from exoarm.errors import ModelError
    from exoarm.physics.pack import pack_batch
    from exoarm.simulation.simulate import simulate_batch

    t0 = time.perf_counter()
    rejected: dict[int, str] = {}
    try:
        pack_batch(model, rows)
    except ModelError:  # which: each alone
        for i, row in enumerate(rows):
            try:
                pack_batch(model, [row])
            except ModelError as exc:
                rejected[i] = str(exc)
    good = [row for i, row in enumerate(rows) if i not in rejected]
    b = simulate_batch(model, good, metrics=metrics, client=client) if good else None
    wall = (time.perf_counter() - t0) / max(1, len(rows))
    ran = iter(_results(b, wall) if b is not None else [])
    return [(None, -1, rejected[i], wall) if i in rejected else next(ran)
            for i in range(len(rows))]


def _worker_task(rows: list[dict[str, Any]], metrics: str) -> list[Result]:
    return _simulate(_WORKER["model"], rows, metrics)


class Evaluator:
    """Simulates points of the variables' box and scores them.

    Parameters
    ----------
    model : Model
        Base model; each point overrides the variables' fields.
    variables : sequence of Variable
    objective : Objective
    workers : int, optional
        Processes; default all cores. 1 evaluates in this process.
    client : dask.distributed.Client, optional
        Simulate each call's points on that Dask cluster instead, as one batch
        (:func:`exoarm.simulate_batch`'s chunks of at least 64 runs); the same numbers.
    """

    def __init__(self, model: Model, variables: Sequence[Variable], objective: Objective,
                 workers: int | None = None, client: Any = None) -> None:
        from dataclasses import replace

        from exoarm.errors import ModelError
        from exoarm.model.uncertainty import sample_model

        self.samples: list[dict[str, float]] = []
        if objective.robust:  # one sample set for every candidate: common random numbers
            if not model.uncertainty:
                raise ModelError(f"--objective {objective.text}: the model has no "
                                 "[[uncertainty]] entries to take statistics over")
            self.samples = sample_model(model, objective.samples, objective.seed)
            model = replace(model, uncertainty=())
        self.model = model
        self.variables = tuple(variables)
        self.objective = objective
        self.workers = max(1, workers or cores())
        self.client = client
        self._pool: cf.ProcessPoolExecutor | None = None

    def __enter__(self) -> Evaluator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Shut the worker pool down."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def overrides(self, x: Sequence[float]) -> dict[str, Any]:
        """The model overrides of one point."""
        return {v.path: float(xi) for v, xi in zip(self.variables, x, strict=True)}

    def _rows(self, x: Sequence[float]) -> list[dict[str, Any]]:
        """The runs of one point: itself, or itself on each sample."""
        own = self.overrides(x)
        return [{**s, **own} for s in self.samples] if self.samples else [own]

    def _score(self, x: np.ndarray, results: list[Result]) -> Evaluation:
        if self.samples:
            value, parts = self.objective.over_samples([r[0] for r in results])
            failed = [r for r in results if r[1] != 0]
            return Evaluation(x=tuple(float(v) for v in x), objective=value,
                              metrics={**parts, "samples": len(results),
                                       "failed": len(failed)},
                              status=0 if np.isfinite(value) else (failed[0][1] if failed
                                                                   else 1),
                              message=failed[0][2] if failed and not np.isfinite(value)
                              else "",
                              wall_time=float(sum(r[3] for r in results)))
        metrics, status, message, wall = results[0]
        obj = self.objective.of_metrics(metrics, status) if metrics is not None else float("inf")
        return Evaluation(x=tuple(float(v) for v in x), objective=obj, metrics=metrics,
                          status=status, message=message, wall_time=wall)

    def evaluate(self, points: np.ndarray,
                 on_result: Callable[[int, Evaluation], None] | None = None) -> list[Evaluation]:
        """Evaluate (k, d) points; returns Evaluations in order, calling
        ``on_result(i, evaluation)`` as each completes."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        out: list[Evaluation | None] = [None] * len(points)
        size = max(1, min(CHUNK, -(-len(points) // (2 * self.workers))))
        chunks = [list(range(i, min(i + size, len(points))))
                  for i in range(0, len(points), size)]

        per = max(1, len(self.samples))

        def finish(chunk: list[int], results: list[Result]) -> None:
            for k, i in enumerate(chunk):
                out[i] = self._score(points[i], results[k * per:(k + 1) * per])
                if on_result:
                    on_result(i, out[i])

        def rows(chunk: list[int]) -> list[dict[str, Any]]:
            return [r for i in chunk for r in self._rows(points[i])]

        if self.client is not None:
            every = list(range(len(points)))
            finish(every, _on_cluster(self.model, rows(every), self.objective.metrics,
                                      self.client))
            return out  # type: ignore[return-value]
        if self.workers == 1:
            for chunk in chunks:
                finish(chunk, _simulate(self.model, rows(chunk), self.objective.metrics))
            return out  # type: ignore[return-value]
        if self._pool is None:
            from exoarm.simulation.simulate import prepare_batches

            prepare_batches(self.model)  # compiled once here, loaded by every worker
            self._pool = cf.ProcessPoolExecutor(
                max_workers=self.workers, mp_context=mp.get_context("spawn"),
                initializer=_init_worker, initargs=(self.model,))
        futures = {self._pool.submit(_worker_task, rows(chunk), self.objective.metrics): chunk
                   for chunk in chunks}
        for fut in cf.as_completed(futures):
            finish(futures[fut], fut.result())
        return out  # type: ignore[return-value]
