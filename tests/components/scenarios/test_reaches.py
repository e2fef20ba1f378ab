"""Minimum-jerk and sinusoidal intent against their closed forms."""

from __future__ import annotations

import numpy as np
import pytest

import exoarm

THETA0 = np.array([0.0, 0.1, -0.2, 0.3])
TARGET = np.array([0.5, -0.3, 0.4, 0.3])


@pytest.fixture(scope="module")
def reach():
    m = exoarm.load_model("paper2023", {
        "scenario.type": "minimum-jerk", "scenario.target": TARGET.tolist(),
        "scenario.duration": 0.8, "scenario.start": 0.1, "scenario.theta0": THETA0.tolist(),
        "scenario.T": 1.2, "solver.dt": 1e-4})
    return m, exoarm.simulate(m)


def test_minimum_jerk_is_the_quintic(reach):
    _, r = reach
    tau = np.clip((r.t - 0.1) / 0.8, 0.0, 1.0)[:, None]
    # the polynomial by its coefficients (numpy evaluates it), not the code's Horner form
    shape = np.polynomial.Polynomial([0, 0, 0, 10, -15, 6])
    np.testing.assert_allclose(r.theta_ds, THETA0 + (TARGET - THETA0) * shape(tau),
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(r.omega_ds, (TARGET - THETA0) / 0.8 * shape.deriv()(tau),
                               rtol=0, atol=1e-13)


def test_minimum_jerk_ends_at_rest_and_its_speed_is_the_angles_derivative(reach):
    _, r = reach
    dt = r.t[1] - r.t[0]
    before, after = r.t <= 0.1, r.t >= 0.9
    assert np.all(r.theta_ds[before] == THETA0)
    np.testing.assert_allclose(r.theta_ds[after] - TARGET, 0.0, atol=1e-15)
    assert np.all(r.omega_ds[before] == 0.0) and np.all(np.abs(r.omega_ds[after]) < 1e-15)
    # speed: central differences of the angle; acceleration from the speed, 60 d/D^2
    # tau (1 - tau)(1 - 2 tau), zero at both ends
    np.testing.assert_allclose(np.gradient(r.theta_ds, dt, axis=0)[1:-1], r.omega_ds[1:-1],
                               atol=2e-6)
    acc = np.gradient(r.omega_ds, dt, axis=0)
    tau = np.clip((r.t - 0.1) / 0.8, 0.0, 1.0)[:, None]
    exact = 60.0 * (TARGET - THETA0) / 0.8**2 * tau * (1 - tau) * (1 - 2 * tau)
    inside = (r.t > 0.11) & (r.t < 0.89)
    np.testing.assert_allclose(acc[inside], exact[inside], atol=1e-5)
    assert np.abs(exact[[0, -1]]).max() == 0.0


def test_sinusoid_against_numpy():
    m = exoarm.load_model("paper2023", {
        "scenario.type": "sinusoid", "scenario.center": [0.1, 0.2, 0.3, 0.4],
        "scenario.amplitude": [0.05, 0.1, 0.0, 0.2], "scenario.frequency": 1.5,
        "scenario.phase": [0.0, 1.0, 2.0, 3.0], "scenario.T": 0.5})
    r = exoarm.simulate(m)
    arg = 2 * np.pi * 1.5 * r.t[:, None] + np.array([0.0, 1.0, 2.0, 3.0])
    amp = np.array([0.05, 0.1, 0.0, 0.2])
    np.testing.assert_allclose(r.theta_ds, np.array([0.1, 0.2, 0.3, 0.4]) + amp * np.sin(arg),
                               atol=1e-15)
    np.testing.assert_allclose(r.omega_ds, 2 * np.pi * 1.5 * amp * np.cos(arg), atol=1e-14)


def test_bad_reach_parameters_are_one_line():
    with pytest.raises(exoarm.ModelError, match="scenario.duration"):
        exoarm.load_model("paper2023", {"scenario.type": "minimum-jerk",
                                        "scenario.target": [0.1] * 4, "scenario.duration": 0})
    with pytest.raises(exoarm.ModelError, match="scenario.target"):
        exoarm.load_model("paper2023", {"scenario.type": "minimum-jerk",
                                        "scenario.target": [0.1] * 3})
