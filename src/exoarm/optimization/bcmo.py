"""Balancing Composite Motion Optimization (Le-Duc, Nguyen, Nguyen-Xuan, Inf. Sci. 2020).

Implemented as the authors' reference MATLAB function behaves (``docs/paper-notes.md``,
section "BCMO"): ranking by sorting, a trial point built around the centre of the box,
the instant global point, composite motion with the exponential balancing factor,
positions updated in place, clipping to the box, no greedy selection; NP evaluations at
the start and NP per generation.

The core is ask/tell: :meth:`BCMO.ask` returns the positions to evaluate next (NP at the
start; each generation first the trial point, then the NP - 1 motions, which depend on
positions only and so form one batch) and :meth:`BCMO.tell` takes their objective values.
Given the seed, the sequence of asked positions depends only on the told values, so an
interrupted run replays exactly.

The motions depend on the trial point's value only through whether it becomes the
rank-1 member, which it seldom does (it is built around the centre of the box), so
:func:`run` evaluates each trial point in one batch with the motions that follow if it
does not (:meth:`BCMO.motions_if_not_better`), and asks for the motions again only if it
does: the same points and values as one request after the other, in one batch instead
of two.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class OptimizeResult:
    """Outcome of :func:`minimize`.

    Attributes
    ----------
    x : numpy.ndarray
        Best point found.
    fun : float
        Objective at ``x``.
    nfev : int
        Objective evaluations, NP (MaxGen + 1).
    best_per_generation : numpy.ndarray
        Best objective after initialisation (entry 0) and after each generation.
    X, F : numpy.ndarray
        Every evaluated point and its value, in evaluation order.
    """

    x: np.ndarray
    fun: float
    nfev: int
    best_per_generation: np.ndarray
    X: np.ndarray = field(repr=False)
    F: np.ndarray = field(repr=False)


class BCMO:
    """Ask/tell BCMO over a box.

    Parameters
    ----------
    bounds : sequence of (low, high)
        One pair per variable.
    np_ : int
        Population size NP (>= 2).
    generations : int
        MaxGen.
    seed : int
        Seed of the random stream (NumPy PCG64).
    """

    def __init__(self, bounds: Sequence[tuple[float, float]], np_: int = 50,
                 generations: int = 10, seed: int = 0) -> None:
        b = np.asarray(bounds, dtype=float)
        if b.ndim != 2 or b.shape[1] != 2 or not np.all(b[:, 0] < b[:, 1]):
            raise ValueError("bounds must be (low, high) pairs with low < high")
        if np_ < 2:
            raise ValueError("np_ (population size) must be at least 2")
        self.lb, self.ub = b[:, 0].copy(), b[:, 1].copy()
        self.d = b.shape[0]
        self.NP = int(np_)
        self.generations = int(generations)
        self.rng = np.random.default_rng(seed)
        self.generation = 0          # generations completed
        self.X: np.ndarray | None = None   # population, sorted best first
        self.F: np.ndarray | None = None
        self.best_history: list[float] = []
        self._phase = "init"
        self._pending: np.ndarray | None = None
        self._xio: np.ndarray | None = None

    @property
    def done(self) -> bool:
        """True once MaxGen generations have been told."""
        return self.generation >= self.generations and self._phase == "trial"

    @property
    def best(self) -> tuple[np.ndarray, float]:
        """Best point so far and its value."""
        assert self.X is not None and self.F is not None
        return self.X[0].copy(), float(self.F[0])

    def _clip(self, x: np.ndarray) -> np.ndarray:
        return np.clip(x, self.lb, self.ub)

    @staticmethod
    def _sign(rng: np.random.Generator) -> float:
        return 1.0 if rng.random() < 0.5 else -1.0

    @property
    def phase(self) -> str:
        """What the next :meth:`ask` returns: ``"init"`` (the NP random points),
        ``"trial"`` (the trial point) or ``"motion"`` (the NP - 1 motions)."""
        return self._phase

    def motions_if_not_better(self) -> np.ndarray:
        """The NP - 1 motions that follow the pending trial point if it does not become
        the rank-1 member, shape (NP - 1, d); the optimizer's state is unchanged.

        Call after :meth:`ask` has returned a trial point. If the trial's value is not
        below the best, the next :meth:`ask` after :meth:`tell` returns exactly these
        points (the motions draw the same random numbers whatever the trial's value).
        """
        if self._phase != "trial" or self._pending is None:
            raise RuntimeError("motions_if_not_better() needs a pending trial point")
        return self._motions(copy.deepcopy(self.rng), self.X[0].copy())

    def _motions(self, rng: np.random.Generator, xio: np.ndarray) -> np.ndarray:
        """Composite motion of ranks 2..NP towards the instant global point ``xio``,
        in place on a copy of the population, drawing from ``rng``."""
        X, NP, d = self.X.copy(), self.NP, self.d
        for i in range(2, NP + 1):
            j = int(rng.integers(1, i))        # rank 1..i-1
            dist = np.sum(np.abs(xio - X[j - 1])) / d
            if rng.random() < 0.5:
                kvj = np.exp(-(j / NP) * dist) * rng.random(d)
            else:
                kvj = np.exp(-(1.0 - j / NP) * dist) * (-rng.random(d))
            kvij = self._sign(rng) * rng.random(d)
            X[i - 1] = self._clip(X[i - 1] + kvij * (X[j - 1] - X[i - 1])
                                  + kvj * (xio - X[j - 1]))
        return X[1:]

    def ask(self) -> np.ndarray:
        """Positions to evaluate next, shape (k, d)."""
        if self._pending is not None:
            return self._pending.copy()
        if self._phase == "init":
            self._pending = self.lb + self.rng.random((self.NP, self.d)) * (self.ub - self.lb)
        elif self.done:
            raise RuntimeError("BCMO is done: all generations have been evaluated")
        elif self._phase == "trial":
            X, NP = self.X, self.NP
            k1 = int(self.rng.integers(2, NP + 1))      # rank 2..NP
            k2 = int(self.rng.integers(2, k1 + 1))      # rank 2..k1
            kvt = self._sign(self.rng) * self.rng.random(self.d)
            kvr = self._sign(self.rng) * self.rng.random(self.d)
            vt = kvt * (X[k2 - 1] - X[k1 - 1])
            vr = kvr * (X[0] - X[k2 - 1])
            u = self._clip(0.5 * (self.lb + self.ub) + vt + vr)
            self._pending = u[None, :]
        else:  # composite motion of ranks 2..NP, in place, using positions only
            self._pending = self._motions(self.rng, self._xio)
        return self._pending.copy()

    def tell(self, values: Sequence[float]) -> None:
        """Objective values of the positions last asked, in the same order."""
        if self._pending is None:
            raise RuntimeError("tell() without a pending ask()")
        f = np.asarray(values, dtype=float).reshape(-1)
        if f.shape[0] != self._pending.shape[0]:
            raise ValueError(f"expected {self._pending.shape[0]} values, got {f.shape[0]}")
        f = np.where(np.isnan(f), np.inf, f)
        pts, self._pending = self._pending, None
        if self._phase == "init":
            self.X, self.F = pts, f
            self._sort()
            self.best_history.append(float(self.F[0]))
            self._phase = "trial"
        elif self._phase == "trial":
            if f[0] < self.F[0]:  # strictly better: the trial is the new rank-1 member
                self.X[0], self.F[0] = pts[0], f[0]
            self._xio = self.X[0].copy()
            self._phase = "motion"
        else:
            self.X[1:], self.F[1:] = pts, f  # kept whether or not better
            self._sort()
            self.generation += 1
            self.best_history.append(float(self.F[0]))
            self._phase = "trial"

    def _sort(self) -> None:
        order = np.argsort(self.F, kind="stable")
        self.X, self.F = self.X[order], self.F[order]


def run(optimizer: BCMO, evaluate: Callable[[np.ndarray], np.ndarray], *,
        ahead: bool = True) -> OptimizeResult:
    """Drive an ask/tell BCMO to the end; ``evaluate`` maps (k, d) points to k values.

    With ``ahead`` (the default), each trial point goes to ``evaluate`` in one batch with
    :meth:`BCMO.motions_if_not_better`; if the trial becomes the rank-1 member, the motions
    it changes are evaluated in a second call. The result is the same either way (the
    points, their values and their order); ``ahead=False`` makes one call per request.
    """
    Xs, Fs = [], []

    def tell(pts: np.ndarray, vals: np.ndarray) -> None:
        optimizer.tell(vals)
        Xs.append(pts)
        Fs.append(vals)

    def values(pts: np.ndarray) -> np.ndarray:
        return np.asarray(evaluate(pts), dtype=float).reshape(-1)

    while not optimizer.done:
        pts = optimizer.ask()
        if not (ahead and optimizer.phase == "trial"):
            tell(pts, values(pts))
            continue
        guess = optimizer.motions_if_not_better()
        both = values(np.vstack([pts, guess]))
        if both.shape[0] != len(pts) + len(guess):
            raise ValueError(f"expected {len(pts) + len(guess)} values, got {both.shape[0]}")
        tell(pts, both[:len(pts)])
        motions = optimizer.ask()
        tell(motions, both[len(pts):] if np.array_equal(motions, guess) else values(motions))
    x, fun = optimizer.best
    X, F = np.vstack(Xs), np.concatenate(Fs)
    return OptimizeResult(x=x, fun=fun, nfev=F.shape[0],
                          best_per_generation=np.array(optimizer.best_history), X=X, F=F)


def minimize(f: Callable[[np.ndarray], float], bounds: Sequence[tuple[float, float]], *,
             np_: int = 50, generations: int = 10, seed: int = 0) -> OptimizeResult:
    """Minimise a Python function of one point (d,) over a box with BCMO.

    Parameters
    ----------
    f : callable
        ``f(x) -> float``; NaN counts as +inf.
    bounds : sequence of (low, high)
    np_ : int
        Population size NP.
    generations : int
        MaxGen; the evaluation count is ``np_ * (generations + 1)``.
    seed : int

    Returns
    -------
    OptimizeResult
    """
    opt = BCMO(bounds, np_=np_, generations=generations, seed=seed)
    # one point at a time: nothing to gain from evaluating the motions ahead
    return run(opt, lambda pts: np.array([f(x) for x in pts]), ahead=False)
