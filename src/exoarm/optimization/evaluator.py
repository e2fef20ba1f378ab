"""Evaluating candidate points by simulation, over worker processes.

Each point is one simulation (metrics only). With ``workers > 1`` points go to a pool of
processes (spawned, so that no compiled-thread state is forked) and every result is
handed to ``on_result`` as soon as it completes, so that a caller can store it before the
rest of the batch is done.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import signal
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from exoarm.model.params import Model
from exoarm.optimization.objectives import Objective, Variable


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


def _init_worker(source: Mapping[str, Any], name: str) -> None:
    from exoarm.model.schema import build_model

    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and shuts down
    _WORKER["model"] = build_model(source, origin=name)


def _simulate(model: Model, overrides: dict[str, Any]) -> tuple[dict | None, int, str, float]:
    from exoarm.errors import ModelError
    from exoarm.simulation.simulate import simulate_batch

    t0 = time.perf_counter()
    try:
        b = simulate_batch(model, [overrides], workers=1)
    except ModelError as exc:  # e.g. a variable value the model rejects
        return None, -1, str(exc), time.perf_counter() - t0
    status = int(b.status[0])
    metrics = b.metrics[0].to_dict() if status == 0 else None
    return metrics, status, b.messages[0], time.perf_counter() - t0


def _worker_task(overrides: dict[str, Any]) -> tuple[dict | None, int, str, float]:
    return _simulate(_WORKER["model"], overrides)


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
    """

    def __init__(self, model: Model, variables: Sequence[Variable], objective: Objective,
                 workers: int | None = None) -> None:
        self.model = model
        self.variables = tuple(variables)
        self.objective = objective
        self.workers = max(1, workers or os.cpu_count() or 1)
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

    def _score(self, x: np.ndarray, res: tuple[dict | None, int, str, float]) -> Evaluation:
        metrics, status, message, wall = res
        obj = self.objective.of_metrics(metrics, status) if metrics is not None else float("inf")
        return Evaluation(x=tuple(float(v) for v in x), objective=obj, metrics=metrics,
                          status=status, message=message, wall_time=wall)

    def evaluate(self, points: np.ndarray,
                 on_result: Callable[[int, Evaluation], None] | None = None) -> list[Evaluation]:
        """Evaluate (k, d) points; returns Evaluations in order, calling
        ``on_result(i, evaluation)`` as each completes."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        out: list[Evaluation | None] = [None] * len(points)
        if self.workers == 1:
            for i, x in enumerate(points):
                out[i] = self._score(x, _simulate(self.model, self.overrides(x)))
                if on_result:
                    on_result(i, out[i])
            return out  # type: ignore[return-value]
        if self._pool is None:
            self._pool = cf.ProcessPoolExecutor(
                max_workers=self.workers, mp_context=mp.get_context("spawn"),
                initializer=_init_worker, initargs=(dict(self.model.source), self.model.name))
        futures = {self._pool.submit(_worker_task, self.overrides(x)): i
                   for i, x in enumerate(points)}
        for fut in cf.as_completed(futures):
            i = futures[fut]
            out[i] = self._score(points[i], fut.result())
            if on_result:
                on_result(i, out[i])
        return out  # type: ignore[return-value]
