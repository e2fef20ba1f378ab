"""The desired force of Eq. (8) against NumPy on a stored run."""

from __future__ import annotations

import numpy as np

import exoarm
from exoarm import dynamics


def test_desired_force_is_eq_8(paper):
    r = exoarm.simulate(paper, overrides={"scenario.T": 1.0, "desired_force.a": 0.7,
                                          "desired_force.b": -0.3, "desired_force.c": 0.2})
    for k in (0, 333, 1000):
        G = dynamics.gravity(r.model, r.theta[k])
        for c, cuff in enumerate(r.model.cuffs):
            j = cuff.joint - 1
            want = (0.7 * (r.omega_ds[k, j] - r.omega[k, j])
                    - 0.3 * (r.theta_ds[k, j] - r.theta[k, j]) + 0.2 * G[j])
            assert r.F_ds[k, c] == np.float64(want) or abs(r.F_ds[k, c] - want) < 1e-13
