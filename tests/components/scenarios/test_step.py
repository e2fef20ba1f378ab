"""The paper's scenario, Eq. (17): constant intent."""

from __future__ import annotations

import numpy as np

import exoarm


def test_intent_is_constant(paper):
    r = exoarm.simulate(paper, overrides={"scenario.T": 0.5,
                                          "scenario.theta_ds": [0.1, 0.2, 0.3, 0.4],
                                          "scenario.omega_ds": [0.0, 0.5, 0.0, -0.5]})
    np.testing.assert_array_equal(r.theta_ds, np.tile([0.1, 0.2, 0.3, 0.4], (501, 1)))
    np.testing.assert_array_equal(r.omega_ds, np.tile([0.0, 0.5, 0.0, -0.5], (501, 1)))
