"""The force and velocity law against the signals of a stored run of the paper's arm.

u_C = H1 u_E + H3 (omega_ds - omega), with u_E = sum_i J_i^T R_i e_axis,i e_F,i (Eq. 11)
rebuilt from the cuff Jacobians and the force errors (as test_hybrid does), and its
voltage through the paper's drive, U = U_max f(u_C / s), f(x) = x / sqrt(1 + x^2),
s = mu U_max k_t / R_a (Eq. 13), from the motor constants of the model file.
"""

from __future__ import annotations

import numpy as np

import exoarm
from exoarm import dynamics

OMEGA_DS = [0.2, -0.1, 0.3, 0.1]  # a constant intended speed, so both terms act


def test_control_torque_and_voltage(paper):
    r = exoarm.simulate(paper, overrides={
        "scenario.T": 1.0, "controller.type": "force-velocity", "controller.H1": 37.0,
        "controller.H3": 15.0, "scenario.omega_ds": OMEGA_DS})
    m = r.model.motors
    stall = np.array(m.mu) * np.array(m.Umax) * np.array(m.kt) / np.array(m.Ra)
    for k in (0, 200, 1000):
        J, R = dynamics.cuff_jacobians(r.model, r.theta[k])
        u_E = sum(J[i].T @ R[i] @ np.array(c.axis) * r.e_F[k, i]
                  for i, c in enumerate(r.model.cuffs))
        np.testing.assert_allclose(r.u_E[k], u_E, rtol=1e-12, atol=1e-13)
        expected = 37.0 * u_E + 15.0 * (np.array(OMEGA_DS) - r.omega[k])
        np.testing.assert_allclose(r.u_C[k], expected, rtol=1e-12, atol=1e-12)
        x = expected / stall
        np.testing.assert_allclose(r.U_s[k], np.array(m.Umax) * x / np.sqrt(1 + x**2),
                                   rtol=1e-12, atol=1e-12)
    assert np.ptp(r.u_C) > 1.0 and np.ptp(r.omega) > 0.1  # it acts, and the arm moves
