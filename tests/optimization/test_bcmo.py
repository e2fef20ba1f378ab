"""BCMO as its authors' reference behaves: convergence, bounds, counts, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from exoarm.optimization.bcmo import BCMO, minimize, run


def sphere(x):
    return float(np.sum(np.square(x)))


def rastrigin(x):
    return float(10 * len(x) + np.sum(x**2 - 10 * np.cos(2 * np.pi * x)))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sphere_converges(seed):
    r = minimize(sphere, [(-100.0, 100.0)] * 10, np_=50, generations=300, seed=seed)
    assert r.fun < 1e-12
    start = minimize(sphere, [(-100.0, 100.0)] * 10, np_=50, generations=0, seed=seed)
    assert start.fun > 1e3  # the random start is far from the optimum


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rastrigin_reaches_the_global_minimum(seed):
    # The BCMO paper reports the global minimum 0 on Rastrigin (d = 10, NP = 50).
    r = minimize(rastrigin, [(-5.12, 5.12)] * 10, np_=50, generations=1000, seed=seed)
    assert r.fun < 1e-8
    np.testing.assert_allclose(r.x, 0.0, atol=1e-5)


def test_every_point_stays_in_bounds_and_counts_are_exact():
    lb, ub = np.array([-1.0, 2.0, 10.0]), np.array([1.0, 3.0, 500.0])
    seen = []

    def f(x):
        seen.append(x.copy())
        return float(np.sum((x - ub - 1.0) ** 2))  # optimum outside: pushes against bounds

    r = minimize(f, list(zip(lb, ub, strict=True)), np_=20, generations=15, seed=3)
    X = np.array(seen)
    assert len(X) == r.nfev == 20 * (15 + 1)
    assert np.all(X >= lb) and np.all(X <= ub)
    assert np.any(X == ub) and np.any(X == lb)  # clipping really happened


def test_best_never_gets_worse():
    r = minimize(rastrigin, [(-5.12, 5.12)] * 5, np_=30, generations=40, seed=5)
    assert np.all(np.diff(r.best_per_generation) <= 0)
    assert len(r.best_per_generation) == 41
    assert r.fun == r.best_per_generation[-1] == np.min(r.F)


def test_ask_tell_equals_minimize_and_seed_determines_the_run():
    bounds = [(-5.12, 5.12)] * 4
    a = minimize(rastrigin, bounds, np_=12, generations=8, seed=7)
    opt = BCMO(bounds, np_=12, generations=8, seed=7)
    X, F = [], []
    while not opt.done:
        pts = opt.ask()
        assert np.array_equal(pts, opt.ask())  # asking twice returns the same points
        vals = [rastrigin(x) for x in pts]
        opt.tell(vals)
        X.append(pts)
        F.extend(vals)
    np.testing.assert_array_equal(np.vstack(X), a.X)
    np.testing.assert_array_equal(F, a.F)
    assert opt.best[1] == a.fun
    b = minimize(rastrigin, bounds, np_=12, generations=8, seed=8)
    assert not np.array_equal(a.X, b.X)


def test_batches_are_np_then_one_plus_np_minus_one():
    opt = BCMO([(0.0, 1.0)] * 2, np_=6, generations=2, seed=0)
    sizes = []
    r = run(opt, lambda pts: (sizes.append(len(pts)), np.sum(pts, axis=1))[1], ahead=False)
    assert sizes == [6, 1, 5, 1, 5] and r.nfev == 18


def _trials_that_became_best(f, bounds, np_, generations, seed):
    """How many trial points became the rank-1 member, by a plain ask/tell loop."""
    opt, best = BCMO(bounds, np_=np_, generations=generations, seed=seed), 0
    while not opt.done:
        trial = opt.phase == "trial"
        pts = opt.ask()
        vals = [f(x) for x in pts]
        best += trial and vals[0] < opt.F[0]
        opt.tell(vals)
    return best


@pytest.mark.parametrize(("f", "centre"), [(sphere, 0.0), (rastrigin, 3.0)])
def test_evaluating_the_motions_ahead_changes_nothing_but_the_batches(f, centre):
    # sphere about the box centre: trial points (built around the centre) often become
    # rank 1, so the motions are asked again; rastrigin off-centre: they seldom do
    bounds = [(centre - 5.0, centre + 5.0)] * 3
    became_best = _trials_that_became_best(f, bounds, 8, 12, 4)
    if f is sphere:
        assert became_best >= 1
    calls = []

    def batch(pts):
        calls.append(len(pts))
        return np.array([f(x) for x in pts])

    a = run(BCMO(bounds, np_=8, generations=12, seed=4), batch)
    # a trial that became the best: its motions (which move towards it) asked again
    assert calls[0] == 8 and calls.count(8) == 12 + 1
    assert len(calls) == 1 + 12 + became_best and calls.count(7) == became_best
    b = run(BCMO(bounds, np_=8, generations=12, seed=4), batch, ahead=False)
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.F, b.F)
    np.testing.assert_array_equal(a.best_per_generation, b.best_per_generation)
    assert a.nfev == b.nfev == 8 * 13


def test_motions_if_not_better_needs_a_pending_trial():
    opt = BCMO([(0.0, 1.0)], np_=4, generations=1)
    with pytest.raises(RuntimeError, match="pending trial"):
        opt.motions_if_not_better()


def test_misuse_is_reported():
    with pytest.raises(ValueError, match="low < high"):
        BCMO([(1.0, 1.0)])
    opt = BCMO([(0.0, 1.0)], np_=4, generations=1)
    with pytest.raises(RuntimeError, match="without a pending ask"):
        opt.tell([1.0])
    opt.ask()
    with pytest.raises(ValueError, match="expected 4 values"):
        opt.tell([1.0])
