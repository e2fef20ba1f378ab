"""PD with gravity compensation against the closed-form step response of a pendulum.

With G cancelled and La = 0, the 1-DOF loop is I thdd = Kp (th_ds - th) - (Kd + b) thd
(the law does not cancel friction): a damped oscillator whose step response is written
out here from I, Kp and Kd + b. The drive is checked against the motor's inverse static
model U = R_a u_C / (k_t mu) + k_e mu omega and its clip at +-U_max, from the model's
constants.
"""

from __future__ import annotations

import numpy as np

import exoarm

KP, KD, B, TH_DS = 8.0, 0.3, 0.2, 1.2  # a large swing: G(theta) reaches 0.98 m g a


def _run(pendulum, Umax=1.0e4, theta0=0.0):
    return exoarm.simulate(pendulum.build({
        "controller.type": "pd-gravity", "controller.Kp": KP, "controller.Kd": KD,
        "scenario.theta_ds": [TH_DS], "scenario.theta0": [theta0]}, friction=B, Umax=Umax))


def _law(p, r):
    """u_C by the documented law, from the stored angle and speed."""
    th, om = r.theta[:, 0], r.omega[:, 0]
    return KP * (TH_DS - th) - KD * om + p.m * p.g * p.a * np.sin(th)


def _voltage(p, r):
    """The inverse static model from the motor's constants, unclipped."""
    return p.Ra * _law(p, r) / (p.kt * p.mu) + p.ke * p.mu * r.omega[:, 0]


def test_step_response_is_the_damped_oscillator(pendulum):
    r = _run(pendulum)
    I, c = pendulum.I, KD + B
    wn, zeta = np.sqrt(KP / I), c / (2.0 * np.sqrt(KP * I))
    wd = wn * np.sqrt(1.0 - zeta**2)
    e = -TH_DS * np.exp(-zeta * wn * r.t) * (np.cos(wd * r.t)
                                             + zeta * wn / wd * np.sin(wd * r.t))
    np.testing.assert_allclose(r.theta[:, 0], TH_DS + e, rtol=0, atol=1e-6)
    assert r.theta[:, 0].max() > TH_DS + 0.5  # it swings well past: G matters
    np.testing.assert_allclose(r.u_C[:, 0], _law(pendulum, r), rtol=1e-10, atol=1e-12)


def test_voltage_is_the_inverse_static_model(pendulum):
    r = _run(pendulum)
    U = _voltage(pendulum, r)
    assert np.max(np.abs(r.U_s)) < 1.0e4 and np.max(np.abs(U)) > 100.0  # never clipped
    np.testing.assert_allclose(r.U_s[:, 0], U, rtol=1e-10, atol=1e-10)
    # La = 0 and unclipped: the motor gives the joint exactly the law's torque
    np.testing.assert_allclose(r.u_M[:, 0], _law(pendulum, r), rtol=1e-9, atol=1e-10)


def test_low_umax_clips_the_voltage_exactly(pendulum):
    r = _run(pendulum, Umax=40.0, theta0=2.4)  # starts above: pushed down, then up
    U = _voltage(pendulum, r)
    over, under = U > 40.0, U < -40.0
    assert over.sum() > 100 and under.sum() > 100
    assert np.all(r.U_s[over, 0] == 40.0) and np.all(r.U_s[under, 0] == -40.0)
    inside = ~(over | under)
    np.testing.assert_allclose(r.U_s[inside, 0], U[inside], rtol=1e-10, atol=1e-10)
