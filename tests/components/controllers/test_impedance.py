"""Joint impedance against the linear ODE it should leave, and Hooke's law at rest.

A wearer (conftest) pushes the pendulum's cuff with a constant force F0, a torque
F0 l with l = 0.2 m the cuff's lever arm by geometry (see conftest). Gravity and
friction cancelled, the joint obeys I thdd = K (th_ds - th) - D thd + F0 l whatever b
is: solved here by the matrix exponential (SciPy), and at rest th - th_ds = F0 l / K.
"""

from __future__ import annotations

import numpy as np
import pytest

import exoarm

K, D, F0, TH_DS = 20.0, 2.5, 3.0, 0.5



def _run(pendulum, b):
    return exoarm.simulate(pendulum.build({
        "human.type": "test-constant-force", "human.F0": F0,
        "controller.type": "impedance", "controller.K": K, "controller.D": D,
        "scenario.theta_ds": [TH_DS], "scenario.T": 3.0}, cuff={}, friction=b))


def test_trajectory_and_rest_deflection_do_not_depend_on_friction(pendulum, propagate):
    I, tau = pendulum.I, F0 * pendulum.lever
    # x = (theta, omega, 1): the affine system as a linear one
    A = np.array([[0.0, 1.0, 0.0], [-K / I, -D / I, (K * TH_DS + tau) / I], [0.0, 0.0, 0.0]])
    for b in (0.05, 3.0):
        r = _run(pendulum, b)
        assert np.all(r.F_H == F0) and np.max(np.abs(r.U_s)) < 1.0e4
        np.testing.assert_allclose(r.u_H[:, 0], tau, rtol=1e-14)  # J^T R F_H, the lever
        ref = propagate(A, [0.0, 0.0, 1.0], r.t)
        np.testing.assert_allclose(r.theta[:, 0], ref[:, 0], rtol=0, atol=1e-7)
        np.testing.assert_allclose(r.omega[:, 0], ref[:, 1], rtol=0, atol=1e-6)
        assert r.theta[-1, 0] - TH_DS == pytest.approx(tau / K, rel=1e-8)
        assert tau / K > 0.02  # a visible deflection

