"""Admittance control against the linear ODE it should leave (matrix exponential, SciPy).

A wearer (conftest) pushes the pendulum's cuff with a constant force F0: u_H = F0 l
(l = 0.2 m by geometry), and with the disturbance off the sensor reads F_ms = -F_H, so
u_F = -u_H. With gravity and friction cancelled the law leaves

    Mv d omega_v/dt = u_H - Dv omega_v,    I thdd = Kv (omega_v - thd) + u_H,

from rest with omega_v(0) = 0; at steady state omega_v = u_H / Dv and the joint turns
at u_H (1/Dv + 1/Kv).
"""

from __future__ import annotations

import numpy as np
import pytest

import exoarm

MV, DV, KV, F0 = 0.05, 0.5, 20.0, 2.0



def test_speed_and_virtual_state_follow_the_linear_system(pendulum, propagate):
    r = exoarm.simulate(pendulum.build({
        "human.type": "test-constant-force", "human.F0": F0,
        "controller.type": "admittance", "controller.Mv": MV, "controller.Dv": DV,
        "controller.Kv": KV, "scenario.theta_ds": [0.0]}, cuff={}))
    I, uH = pendulum.I, F0 * pendulum.lever
    assert r.law_state.shape == (r.t.size, 1) and np.max(np.abs(r.U_s)) < 1.0e4
    # x = (theta, omega, omega_v, 1)
    A = np.array([[0.0, 1.0, 0.0, 0.0],
                  [0.0, -KV / I, KV / I, uH / I],
                  [0.0, 0.0, -DV / MV, uH / MV],
                  [0.0, 0.0, 0.0, 0.0]])
    ref = propagate(A, [0.0, 0.0, 0.0, 1.0], r.t)
    np.testing.assert_allclose(r.theta[:, 0], ref[:, 0], rtol=0, atol=1e-6)
    np.testing.assert_allclose(r.omega[:, 0], ref[:, 1], rtol=0, atol=1e-6)
    np.testing.assert_allclose(r.law_state[:, 0], ref[:, 2], rtol=0, atol=1e-6)
    assert r.law_state[-1, 0] == pytest.approx(uH / DV, rel=1e-8)
    assert r.omega[-1, 0] == pytest.approx(uH * (1.0 / DV + 1.0 / KV), rel=1e-8)
    assert r.theta[-1, 0] > 1.0  # it turned far: the gravity compensation mattered

