"""Optimizer runs in lockstep: the same results as one after another, fewer batches."""

from __future__ import annotations

import numpy as np
import pytest

from exoarm.optimization import baselines
from exoarm.optimization.bcmo import BCMO, run
from exoarm.optimization.lockstep import run_together

BOX = ((-5.0, 5.0), (-5.0, 5.0))


def rosenbrock(pts: np.ndarray) -> np.ndarray:
    x, y = pts[:, 0], pts[:, 1]
    return (1 - x) ** 2 + 100 * (y - x**2) ** 2


class Counting:
    def __init__(self) -> None:
        self.sizes: list[int] = []

    def __call__(self, pts: np.ndarray) -> np.ndarray:
        self.sizes.append(len(pts))
        return rosenbrock(pts)


JOBS = {
    "BCMO": lambda f, s: run(BCMO(BOX, np_=12, generations=6, seed=s), f),
    "DE": lambda f, s: baselines.differential_evolution(f, BOX, 150, s),
    "CMA-ES": lambda f, s: baselines.cma_es(f, BOX, 84, s),
    "random": lambda f, s: baselines.random_search(f, BOX, 84, s),
}


@pytest.mark.parametrize("name", list(JOBS))
def test_lockstep_gives_the_results_of_separate_runs(name):
    job = JOBS[name]
    alone = Counting()
    separate, requests = [], []
    for s in range(7):
        before = len(alone.sizes)
        separate.append(job(alone, s))
        requests.append(len(alone.sizes) - before)
    pooled = Counting()
    together = run_together([lambda f, s=s: job(f, s) for s in range(7)], pooled)
    for a, b in zip(separate, together, strict=True):
        np.testing.assert_array_equal(a.X, b.X)
        np.testing.assert_array_equal(a.F, b.F)
        assert a.fun == b.fun
    assert sum(alone.sizes) == sum(pooled.sizes)  # every point once, none lost
    # one batch per round of requests: as many as the job that asks most often (a BCMO
    # run asks once more for each trial point that became its best)
    assert len(pooled.sizes) == max(requests) < len(alone.sizes)
    assert max(pooled.sizes) == 7 * max(alone.sizes)


def test_runs_of_different_length_and_a_failing_job():
    calls: list[int] = []

    def f(pts):
        calls.append(len(pts))
        return pts[:, 0]

    def job(k):
        def go(obj):
            return [float(obj(np.full((2, 1), float(k)))[0]) for _ in range(k)]
        return go

    out = run_together([job(1), job(3), job(2)], f)
    assert out == [[1.0], [3.0] * 3, [2.0] * 2]
    assert calls == [6, 4, 2]  # all three, then the two longer ones, then the last

    def broken(obj):
        obj(np.zeros((1, 1)))
        raise RuntimeError("this job fails")

    with pytest.raises(RuntimeError, match="this job fails"):
        run_together([job(2), broken], f)


def test_an_error_of_the_objective_reaches_every_job():
    def f(pts):
        raise ValueError("objective broke")

    with pytest.raises(ValueError, match="objective broke"):
        run_together([lambda obj: obj(np.zeros((1, 1)))] * 3, f)


def _within(seconds, fn, *args, **kw):
    """fn(*args) in a thread; fails instead of hanging the suite on a deadlock."""
    import threading

    out = {}

    def go():
        try:
            out["value"] = fn(*args, **kw)
        except BaseException as exc:
            out["error"] = exc

    t = threading.Thread(target=go, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), "run_together did not return"
    return out


def test_a_failing_progress_report_stops_no_job():
    calls = []

    def report(n):
        calls.append(n)
        if len(calls) == 1:
            raise BrokenPipeError("stderr closed")

    jobs = [lambda obj, k=k: [float(obj(np.full((1, 1), float(k)))[0]) for _ in range(3)]
            for k in range(3)]
    out = _within(30, run_together, jobs, lambda pts: pts[:, 0], on_batch=report)
    assert isinstance(out.get("error"), BrokenPipeError)  # reported once all jobs ended
    assert calls == [3, 3, 3]  # and every batch was still evaluated


def test_a_wrong_number_of_values_is_an_error_not_a_short_slice():
    out = _within(30, run_together, [lambda obj: obj(np.zeros((2, 1)))] * 2,
                  lambda pts: pts[:1, 0])
    assert isinstance(out.get("error"), ValueError)
    assert "returned 1 values for 4 points" in str(out["error"])
