"""The integrators on their own: tableaus against SciPy's, textbook problems with known
answers, each method's order of convergence, and MATLAB's step-size control against an
independent transcription of ode45 and ode23."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from scipy.integrate import RK23, RK45, solve_ivp

from exoarm.simulation.ode import solve
from exoarm.simulation.tableau import tableau


@numba.njit
def oscillator(t, y, dy):
    dy[0] = y[1]
    dy[1] = -y[0]


@numba.njit
def kepler(t, y, dy):
    r3 = math.sqrt(y[0] * y[0] + y[1] * y[1]) ** 3
    dy[0] = y[2]
    dy[1] = y[3]
    dy[2] = -y[0] / r3
    dy[3] = -y[1] / r3


@numba.njit
def van_der_pol(t, y, dy):
    dy[0] = y[1]
    dy[1] = (1.0 - y[0] * y[0]) * y[1] - y[0]


def _full(tab):
    """(A, b, c, e, P) of a Tableau as NumPy arrays, SciPy's shapes."""
    s = tab.stages
    A = np.zeros((s, s))
    for i, row in enumerate(tab.a):
        A[i, :len(row)] = row
    return A, np.array(tab.b), np.array(tab.c), np.array(tab.e), np.array(tab.dense)


@pytest.mark.parametrize(("name", "ref"), [("dopri5", RK45), ("bs23", RK23)])
def test_tableaus_are_scipys(name, ref):
    A, b, c, e, P = _full(tableau(name))
    np.testing.assert_allclose(A[:, :ref.A.shape[1]], ref.A, rtol=1e-15, atol=0)
    assert not A[:, ref.A.shape[1]:].any()
    np.testing.assert_allclose(b, ref.B, rtol=1e-15)
    np.testing.assert_allclose(c, ref.C, rtol=1e-15)
    np.testing.assert_allclose(e, -ref.E, rtol=1e-15)  # SciPy stores b_hat - b
    np.testing.assert_allclose(P, ref.P, rtol=1e-15)


def test_rk4_is_the_classical_method():
    tab = tableau("rk4")
    assert tab.c == (0.0, 0.5, 0.5, 1.0) and tab.b == (1 / 6, 1 / 3, 1 / 3, 1 / 6)
    assert tab.e is None and tab.dense is None


@pytest.mark.parametrize("method", ["dopri5", "bs23"])
def test_harmonic_oscillator_to_tolerance(method):
    sol = solve(oscillator, (0.0, 10.0), [1.0, 0.0], method=method, rtol=1e-10, atol=1e-12,
                dt=0.01)
    assert sol.success
    err = np.max(np.abs(sol.y - np.c_[np.cos(sol.t), -np.sin(sol.t)]))
    assert err < 1e-7            # at grid points between steps too (dense output)
    loose = solve(oscillator, (0.0, 10.0), [1.0, 0.0], method=method, rtol=1e-4, atol=1e-7,
                  dt=0.01)
    assert np.max(np.abs(loose.y[:, 0] - np.cos(loose.t))) > 10 * err  # tolerance matters
    assert loose.nfev < sol.nfev


def test_kepler_orbit_energy_and_period():
    """e = 0.5, a = 1, GM = 1: period 2 pi, energy -1/2, back at perihelion after a period."""
    e = 0.5
    y0 = [1.0 - e, 0.0, 0.0, math.sqrt((1.0 + e) / (1.0 - e))]
    sol = solve(kepler, (0.0, 2.0 * math.pi), y0, rtol=1e-10, atol=1e-12,
                dt=2.0 * math.pi / 1000)
    x, y, vx, vy = sol.y.T
    energy = 0.5 * (vx ** 2 + vy ** 2) - 1.0 / np.hypot(x, y)
    assert np.max(np.abs(energy + 0.5)) < 1e-8
    np.testing.assert_allclose(sol.y[-1], y0, atol=1e-7)
    assert np.min(np.hypot(x, y)[100:900]) > 1.0 - e + 0.01  # it went round, not nowhere
    assert abs(np.min(x) + (1.0 + e)) < 1e-6                 # aphelion at x = -(1 + e)


def test_van_der_pol_agrees_with_scipy_at_tight_tolerance():
    ours = solve(van_der_pol, (0.0, 20.0), [2.0, 0.0], rtol=1e-12, atol=1e-12, dt=0.05)
    ref = solve_ivp(lambda t, y: [y[1], (1 - y[0] ** 2) * y[1] - y[0]], (0.0, 20.0),
                    [2.0, 0.0], method="DOP853", rtol=1e-13, atol=1e-13, t_eval=ours.t)
    assert ref.success
    np.testing.assert_allclose(ours.y, ref.y.T, atol=2e-9)


@pytest.mark.parametrize(("method", "order"), [("dopri5", 5), ("bs23", 3), ("rk4", 4)])
def test_order_of_convergence(method, order):
    """Fixed steps h and h/2 on the oscillator over [0, 2]: error ratio 2^order."""
    errs = []
    for substeps in (4, 8):
        sol = solve(oscillator, (0.0, 2.0), [1.0, 0.0], method=method, step_control="fixed",
                    dt=0.5, substeps=substeps)
        errs.append(np.max(np.abs(sol.y - np.c_[np.cos(sol.t), -np.sin(sol.t)])))
        assert sol.naccept == 4 * substeps
    assert math.log2(errs[0] / errs[1]) == pytest.approx(order, abs=0.25)


def _matlab(f, t0, t1, y0, rtol, atol, name):
    """ode45 / ode23 of MATLAB (R2023), transcribed here from its documented algorithm
    in NumPy, independently of exoarm: the steps' ends, nfev and rejections."""
    A, b, c, e, _ = _full(tableau(name))
    pw = {"dopri5": 1 / 5, "bs23": 1 / 3}[name]
    floor = {"dopri5": 0.1, "bs23": 0.5}[name]
    s = len(b)
    y = np.array(y0, float)
    t = t0
    threshold = atol / rtol
    hmax = 0.1 * (t1 - t0)
    f0 = f(t, y)
    nfev = 1
    rh = np.max(np.abs(f0) / np.maximum(np.abs(y), threshold)) / (0.8 * rtol ** pw)
    absh = min(hmax, t1 - t0)
    if absh * rh > 1:
        absh = 1 / rh
    K = np.zeros((s + 1, y.size))
    K[0] = f0
    ends, nrej = [], 0
    done = False
    while not done:
        hmin = 16 * np.spacing(t)
        absh = min(hmax, max(hmin, absh))
        h = absh
        if 1.1 * absh >= abs(t1 - t):
            h = t1 - t
            absh = abs(h)
            done = True
        nofailed = True
        while True:
            for i in range(1, s):
                K[i] = f(t + c[i] * h, y + h * (A[i, :i] @ K[:i]))
            ynew = y + h * (b @ K[:s])
            tnew = t1 if done else t + h
            K[s] = f(tnew, ynew)
            nfev += s
            err = absh * np.max(np.abs(e @ K) / np.maximum(np.maximum(np.abs(y), np.abs(ynew)),
                                                            threshold))
            if err > rtol:
                nrej += 1
                if nofailed:
                    nofailed = False
                    absh = max(hmin, absh * max(floor, 0.8 * (rtol / err) ** pw))
                else:
                    absh = max(hmin, 0.5 * absh)
                h = absh
                done = False
            else:
                break
        if nofailed:
            temp = 1.25 * (err / rtol) ** pw
            absh = absh / temp if temp > 0.2 else 5.0 * absh
        t, y = tnew, ynew
        K[0] = K[s]
        ends.append(t)
    return np.array(ends), y, nfev, nrej


@pytest.mark.parametrize("method", ["dopri5", "bs23"])
def test_step_control_is_matlabs(method):
    f = lambda t, y: np.array([y[1], (1 - y[0] ** 2) * y[1] - y[0]])  # noqa: E731
    ends, y_end, nfev, nrej = _matlab(f, 0.0, 10.0, [2.0, 0.0], 1e-4, 1e-7, method)
    ours = solve(van_der_pol, (0.0, 10.0), [2.0, 0.0], method=method, rtol=1e-4, atol=1e-7,
                 dt=10.0)
    assert ours.naccept == len(ends) and ours.nreject == nrej > 0
    assert ours.nfev == nfev + 1  # exoarm also counts the evaluation at the first output
    np.testing.assert_allclose(ours.y[-1], y_end, rtol=1e-10, atol=1e-12)


def test_bad_arguments():
    with pytest.raises(ValueError, match="no error estimate"):
        solve(oscillator, (0.0, 1.0), [1.0, 0.0], method="rk4", step_control="adaptive")
    with pytest.raises(ValueError, match="dt must divide"):
        solve(oscillator, (0.0, 1.0), [1.0, 0.0], dt=0.3)
    with pytest.raises(KeyError, match="no method 'euler'"):
        solve(oscillator, (0.0, 1.0), [1.0, 0.0], method="euler")
