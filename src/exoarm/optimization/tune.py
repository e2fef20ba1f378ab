"""The tuning driver behind ``exoarm optimize``: BCMO over model fields, by simulation,
with every evaluation stored and a run resumable after any interruption."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from exoarm.model.params import Model
from exoarm.optimization.bcmo import BCMO
from exoarm.optimization.evaluator import Evaluation, Evaluator
from exoarm.optimization.objectives import Objective, Variable
from exoarm.optimization.store import Store
from exoarm.progress import QUIET, Progress, discounted


@dataclass(frozen=True)
class TuneResult:
    """Outcome of :func:`tune`.

    Attributes
    ----------
    best : dict
        Variable path -> value at the best point.
    best_objective : float
    evaluations : int
        Evaluations in the run (NP (MaxGen + 1)), stored or simulated now.
    simulated : int
        Of those, simulated in this call (the rest came from the store, or repeat a
        point evaluated before in the run).
    best_per_generation : list of float
    metrics : dict or None
        Metrics at the best point.
    X, F : numpy.ndarray
        Every point and objective, in evaluation order.
    wall_time : float
        Seconds of this call, compilation left out, s.
    compile_time : float
        Seconds this call spent compiling kernels, s.
    """

    best: dict[str, float]
    best_objective: float
    evaluations: int
    simulated: int
    best_per_generation: list[float]
    metrics: dict[str, Any] | None
    X: np.ndarray = field(repr=False)
    F: np.ndarray = field(repr=False)
    wall_time: float = 0.0
    compile_time: float = 0.0

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (what ``--json`` prints)."""
        return {"best": self.best, "best_objective": self.best_objective,
                "evaluations": self.evaluations, "simulated_now": self.simulated,
                "best_per_generation": self.best_per_generation, "metrics": self.metrics,
                "wall_time_s": self.wall_time, "compile_time_s": self.compile_time}


def run_config(model: Model, variables: Sequence[Variable], objective: Objective, np_: int,
               generations: int, seed: int) -> dict[str, Any]:
    """Everything that determines a run's result (its store key)."""
    return {"optimizer": "bcmo", "model": model.to_mapping(),
            "variables": [[v.path, v.low, v.high] for v in variables],
            "objective": objective.text, "np": np_, "generations": generations, "seed": seed,
            # pNN is linear between order statistics: a store written when it was the
            # upper one is not reused
            **({"samples": objective.samples, "sample_seed": objective.seed,
                "quantile": "linear"} if objective.robust else {})}


def tune(model: Model, variables: Sequence[Variable], objective: Objective, *, np_: int = 50,
         generations: int = 10, seed: int = 0, store: str | Path | None = None,
         workers: int | None = None, client: Any = None,
         progress: Callable[[str], None] | None = None,
         phases: Progress = QUIET) -> TuneResult:
    """Minimise ``objective`` over the variables' box with BCMO.

    Parameters
    ----------
    model : Model
    variables : sequence of Variable
    objective : Objective
    np_, generations, seed : int
        BCMO settings.
    store : path, optional
        SQLite file; evaluations are written as they complete and reused on a rerun.
    workers : int, optional
        Simulation processes (default all cores).
    client : dask.distributed.Client, optional
        Simulate each generation on that Dask cluster (the same numbers).
    progress : callable, optional
        Receives one line per generation, its best so far (default: a line of
        ``phases``).
    phases : Progress, optional
        Shows the evaluations done and the time left (a bar on a terminal); the default
        shows nothing.

    Returns
    -------
    TuneResult
    """
    cfg = run_config(model, variables, objective, np_, generations, seed)
    db = Store(store, cfg) if store else None
    known = db.load() if db else {}
    opt = BCMO([(v.low, v.high) for v in variables], np_=np_, generations=generations,
               seed=seed)
    total = np_ * (generations + 1)
    t0, c0 = time.perf_counter(), discounted()
    Xs: list[np.ndarray] = []
    Fs: list[np.ndarray] = []
    # every point evaluated in this run: BCMO clips its moves to the box, so it lands on
    # the same corners again (59 of the paper run's 550 points); those are not simulated
    # again but copied, and stored under their own index like any evaluation
    earlier: dict[tuple[float, ...], Evaluation] = {}
    simulated = 0
    done = 0
    ranked = 0
    try:
        with Evaluator(model, variables, objective, workers, client) as ev, \
                phases.phase("BCMO", total, "evaluations") as phase:
            say = progress or phase.note
            while not opt.done:
                pts = opt.ask()
                vals = np.empty(len(pts))
                keys = [tuple(float(v) for v in x) for x in pts]
                todo: list[int] = []
                pending: set[tuple[float, ...]] = set()
                repeats: list[int] = []
                for i, key in enumerate(keys):
                    hit = known.get(done + i)
                    if hit is not None and hit[0] == key:
                        vals[i] = hit[1]
                        earlier.setdefault(key, Evaluation(key, *hit[1:], wall_time=0.0))
                    elif key in earlier or key in pending:
                        repeats.append(i)
                    else:
                        todo.append(i)
                        pending.add(key)
                if todo:
                    base = done

                    def record(k: int, e: Evaluation, base: int = base,
                               todo: list[int] = todo) -> None:
                        if db:
                            db.write(base + todo[k], e)
                        phase.advance()

                    results = ev.evaluate(pts[todo], on_result=record)
                    for k, e in zip(todo, results, strict=True):
                        vals[k] = e.objective
                        earlier[e.x] = e
                    simulated += len(todo)
                for i in repeats:  # a point met before: its simulation would be the same
                    e = replace(earlier[keys[i]], wall_time=0.0)
                    if db:
                        db.write(done + i, e)
                    vals[i] = e.objective
                opt.tell(vals)
                done += len(pts)
                phase.update(done)
                Xs.append(pts)
                Fs.append(vals)
                if len(opt.best_history) > ranked:  # a population was just ranked
                    ranked = len(opt.best_history)
                    x_best, f_best = opt.best
                    where = ", ".join(f"{v.path} = {xb:.4g}"
                                      for v, xb in zip(variables, x_best, strict=True))
                    say(f"BCMO generation {opt.generation}/{generations}: best {f_best:.6g} "
                        f"at {where}")
    finally:
        if db:
            db.close()
    x_best, f_best = opt.best
    return TuneResult(best={v.path: float(x) for v, x in zip(variables, x_best, strict=True)},
                      best_objective=f_best, evaluations=done, simulated=simulated,
                      best_per_generation=list(opt.best_history),
                      metrics=earlier[tuple(float(v) for v in x_best)].metrics,
                      X=np.vstack(Xs),
                      F=np.concatenate(Fs),
                      wall_time=time.perf_counter() - t0 - (discounted() - c0),
                      compile_time=discounted() - c0)
