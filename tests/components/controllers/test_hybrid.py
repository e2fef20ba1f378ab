"""The paper's hybrid law, Eq. (12), against the signals of a stored run."""

from __future__ import annotations

import numpy as np

import exoarm


def test_control_torque_is_eq_12(paper):
    r = exoarm.simulate(paper, overrides={"scenario.T": 1.0, "controller.H1": 37.0,
                                          "controller.H2": 210.0})
    expected = 37.0 * r.u_E + 210.0 * (r.theta_ds - r.theta)
    np.testing.assert_allclose(r.u_C, expected, rtol=1e-13, atol=1e-12)
    assert np.ptp(r.u_C) > 1.0  # it acts


def test_declaration(paper):
    from exoarm.model.components import lookup

    spec = lookup("controller", "hybrid", "test", "controller.type")
    assert [p.name for p in spec.params] == ["H1", "H2"]
    assert spec.param("H2").unit == "N m/rad" and spec.param("H1").tune == (1.0, 500.0)
