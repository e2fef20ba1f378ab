"""Transparent mode: the interaction force of a minimum-jerk reach against a bound
derived here in closed form.

Derivation. On the 1-DOF pendulum (conftest) the law cancels G and b omega exactly (the
compensation uses the arm's own terms), and with the disturbance off the sensor reads
F_ms = -F_H, so u_F = -u_H and the joint obeys I thdd = u_C + u_H - G - b thd =
(1 + Kf) u_H. The wearer is the cuff-springs model with Fmax so large that
Fmax f(eta) = Fmax eta to 1e-12: F_H = K l e + B l de/dt with e = th_ds - th (l the
wearer's lever), and u_H = r F_H (r = 0.2 m, the cuff's lever arm by geometry). Hence
thdd = k e + c de/dt with k = (1 + Kf) r l K / I, c = (1 + Kf) r l B / I, i.e.

    e'' + c e' + k e = thdd_ds,    thdd = thdd_ds - e'',

from rest with e(0) = e'(0) = 0 (the arm starts where the reach does). thdd is
thdd_ds through the filter G(s) = (c s + k) / (s^2 + c s + k), so |thdd(t)| <=
||g||_1 max|thdd_ds| with g the filter's impulse response (integrated here with SciPy),
and the minimum-jerk acceleration peaks at 10 sqrt(3) / 3 * Dtheta / T_r^2. The force
is F_H = I thdd / ((1 + Kf) r), so |F_H| <= I ||g||_1 10 sqrt(3)/3 Dtheta / (T_r^2
(1 + Kf) r). The bound is nearly reached (thdd follows thdd_ds closely when the loop
is fast), so the test also asks for more than 0.3 of it. A second test solves the
error equation itself with SciPy and compares the whole force F_H = l (K e + B e').
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp, trapezoid
from scipy.signal import impulse

import exoarm

KW, BW, LW, REACH, DUR = 100.0, 5.0, 0.2, 1.0, 1.0  # wearer's K, B, lever; reach, s


def _run(pendulum, Kf):
    return exoarm.simulate(pendulum.build({
        "controller.type": "transparent", "controller.Kf": Kf,
        "scenario.type": "minimum-jerk", "scenario.target": [REACH],
        "scenario.duration": DUR, "scenario.start": 0.0, "scenario.T": 1.5},
        cuff={"K": KW, "B": BW, "Fmax": 1.0e7, "lever": LW}))


def _bound(p, Kf):
    k = (1.0 + Kf) * p.lever * LW * KW / p.I
    c = (1.0 + Kf) * p.lever * LW * BW / p.I
    t = np.linspace(0.0, 60.0 / c, 100001)  # e^-30: the tail is negligible
    _, g = impulse(([c, k], [1.0, c, k]), T=t)
    acc = 10.0 * np.sqrt(3.0) / 3.0 * REACH / DUR**2
    return p.I * trapezoid(np.abs(g), t) * acc / ((1.0 + Kf) * p.lever)


def test_peak_force_is_within_the_derived_bound(pendulum):
    peaks = []
    for Kf in (5.0, 20.0):
        r = _run(pendulum, Kf)
        assert np.max(np.abs(r.U_s)) < 1.0e4 and np.all(r.F_ms == -r.F_H)
        peak, bound = np.max(np.abs(r.F_H)), _bound(pendulum, Kf)
        assert 0.3 * bound < peak <= bound
        peaks.append(peak)
    assert peaks[1] < 0.5 * peaks[0]  # a larger Kf hides more of the arm's inertia


def test_force_is_the_linear_error_equations(pendulum):
    p, Kf = pendulum, 5.0
    k = (1.0 + Kf) * p.lever * LW * KW / p.I
    c = (1.0 + Kf) * p.lever * LW * BW / p.I

    def rhs(t, x):
        tau = min(max(t / DUR, 0.0), 1.0)
        acc = 60.0 * REACH / DUR**2 * tau * (1 - tau) * (1 - 2 * tau)
        return [x[1], acc - c * x[1] - k * x[0]]

    r = _run(p, Kf)
    ref = solve_ivp(rhs, (0.0, 1.5), [0.0, 0.0], t_eval=r.t, rtol=1e-12, atol=1e-14,
                    method="DOP853", max_step=0.01)
    np.testing.assert_allclose(r.F_H[:, 0], LW * (KW * ref.y[0] + BW * ref.y[1]),
                               rtol=0, atol=1e-8)
