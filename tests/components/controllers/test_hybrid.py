"""The paper's hybrid law, Eq. (12), against the signals of a stored run."""

from __future__ import annotations

import numpy as np

import exoarm
from exoarm import dynamics


def test_control_torque_is_eq_12(paper):
    """u_C = H1 u_E + H2 (theta_ds - theta), with u_E = sum_i J_i^T R_i e_axis,i e_F,i
    (Eq. 11) rebuilt here from the cuff Jacobians and the force errors."""
    r = exoarm.simulate(paper, overrides={"scenario.T": 1.0, "controller.H1": 37.0,
                                          "controller.H2": 210.0})
    for k in (0, 200, 1000):
        J, R = dynamics.cuff_jacobians(r.model, r.theta[k])
        u_E = sum(J[i].T @ R[i] @ np.array(c.axis) * r.e_F[k, i]
                  for i, c in enumerate(r.model.cuffs))
        np.testing.assert_allclose(r.u_E[k], u_E, rtol=1e-12, atol=1e-13)
        expected = 37.0 * u_E + 210.0 * (r.theta_ds[k] - r.theta[k])
        np.testing.assert_allclose(r.u_C[k], expected, rtol=1e-12, atol=1e-12)
    assert np.ptp(r.u_C) > 1.0  # it acts


def test_declaration(paper):
    from exoarm.model.components import lookup

    spec = lookup("controller", "hybrid", "test", "controller.type")
    assert [p.name for p in spec.params] == ["H1", "H2"]
    assert spec.param("H2").unit == "N m/rad" and spec.param("H1").tune == (1.0, 500.0)
