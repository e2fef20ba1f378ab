"""Other optimizers at a fixed evaluation budget, for comparison with BCMO.

Each takes ``evaluate((k, d) points) -> (k,) values`` (a batch, so that simulations run in
parallel), a box, a budget and a seed, and returns the best point, its value and every
evaluated point. Failed runs (+inf) are passed to rank-based CMA-ES as a large finite
value.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

Batch = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class BaselineResult:
    """Best point, its value, and every evaluation (in order) of one run."""

    x: np.ndarray
    fun: float
    nfev: int
    X: np.ndarray = field(repr=False)
    F: np.ndarray = field(repr=False)


class _Budget:
    """Wraps a batch objective: counts, records and truncates at the budget."""

    def __init__(self, evaluate: Batch, budget: int) -> None:
        self.evaluate, self.budget = evaluate, budget
        self.X: list[np.ndarray] = []
        self.F: list[np.ndarray] = []
        self.n = 0

    def __call__(self, pts: np.ndarray) -> np.ndarray:
        pts = np.atleast_2d(pts)
        room = self.budget - self.n
        vals = np.full(len(pts), np.inf)
        if room > 0:
            take = pts[:room]
            vals[:len(take)] = np.asarray(self.evaluate(take), dtype=float)
            self.X.append(take)
            self.F.append(vals[:len(take)])
            self.n += len(take)
        return vals

    def result(self) -> BaselineResult:
        X, F = np.vstack(self.X), np.concatenate(self.F)
        i = int(np.argmin(F))
        return BaselineResult(x=X[i].copy(), fun=float(F[i]), nfev=len(F), X=X, F=F)


def random_search(evaluate: Batch, bounds: Sequence[tuple[float, float]], budget: int,
                  seed: int) -> BaselineResult:
    """``budget`` points drawn uniformly in the box, evaluated as one batch."""
    b = np.asarray(bounds, dtype=float)
    rng = np.random.default_rng(seed)
    wrapped = _Budget(evaluate, budget)
    wrapped(b[:, 0] + rng.random((budget, len(b))) * (b[:, 1] - b[:, 0]))
    return wrapped.result()


def differential_evolution(evaluate: Batch, bounds: Sequence[tuple[float, float]],
                           budget: int, seed: int) -> BaselineResult:
    """SciPy's ``differential_evolution`` (best1bin, deferred updating, no polishing).

    The population is 25 d, so that with d = 2 a generation is 50 evaluations, like
    BCMO's NP = 50; iterations run until the budget is spent.
    """
    from scipy.optimize import differential_evolution as de

    d = len(bounds)
    popsize = 25
    gens = max(0, budget // (popsize * d) - 1)
    wrapped = _Budget(evaluate, budget)
    de(lambda X: wrapped(X.T), bounds, popsize=popsize, maxiter=gens, seed=seed, tol=0.0,
       atol=0.0, polish=False, vectorized=True, updating="deferred", init="latinhypercube")
    return wrapped.result()


# CMA-ES's own arithmetic (exp and log in NumPy, an eigendecomposition in the BLAS)
# rounds differently from one CPU to another (NumPy and OpenBLAS pick AVX-512 or AVX2
# code at run time), and its path turns a difference in the last bit into another
# point within a few generations. Its points are evaluated rounded to a grid of
# 2^-20 of each side of the box (exactly: scaling by a power of two), so that the
# points simulated, and the result, are the same on every CPU.
CMA_GRID = 2.0 ** 20


def cma_es(evaluate: Batch, bounds: Sequence[tuple[float, float]], budget: int,
           seed: int, popsize: int = 10) -> BaselineResult:
    """CMA-ES (the ``cma`` package) in the box scaled to [0, 1]^d, started at its centre
    with sigma 0.3, population ``popsize``, until the budget is spent; each point is
    evaluated on the grid of :data:`CMA_GRID` steps per side nearest to it."""
    import cma

    b = np.asarray(bounds, dtype=float)
    lo, span = b[:, 0], b[:, 1] - b[:, 0]
    wrapped = _Budget(evaluate, budget)
    rng = _GlobalRandom()
    with rng:
        es = cma.CMAEvolutionStrategy(np.full(len(b), 0.5), 0.3,
                                      {"bounds": [0.0, 1.0], "popsize": popsize,
                                       "seed": seed + 1, "verbose": -9, "maxfevals": budget,
                                       "tolfun": 0, "tolx": 0, "tolflatfitness": 10**9})
    while wrapped.n < budget:
        with rng:
            U = np.array(es.ask())
        vals = wrapped(lo + np.round(U * CMA_GRID) / CMA_GRID * span)
        with rng:
            es.tell(list(U), list(np.nan_to_num(vals, posinf=1e300)))
    return wrapped.result()


class _GlobalRandom:
    """``cma`` draws from NumPy's global random state (and seeds it): inside this
    context that state is this run's own, so that runs in threads
    (:mod:`exoarm.optimization.lockstep`) draw what each would draw alone."""

    _lock = threading.Lock()

    def __init__(self) -> None:
        self.state: dict | None = None

    def __enter__(self) -> None:
        self._lock.acquire()
        self.outer = np.random.get_state()  # noqa: NPY002 (cma uses the global state)
        if self.state is not None:
            np.random.set_state(self.state)  # noqa: NPY002

    def __exit__(self, *exc: object) -> None:
        self.state = np.random.get_state()  # noqa: NPY002
        np.random.set_state(self.outer)  # noqa: NPY002
        self._lock.release()
