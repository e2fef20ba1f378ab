"""The force sensor of Eq. (10): P1 F_d + P2 F_H with F_d = offset + A sin(w t + phase)."""

from __future__ import annotations

import numpy as np

import exoarm


def test_reading_is_eq_10(paper):
    r = exoarm.simulate(paper, overrides={"scenario.T": 1.0, "force_sensor.P1": 0.5,
                                          "force_sensor.P2": -2.0, "disturbance.offset": 0.1,
                                          "disturbance.phase": 0.3})
    F_d = 0.1 + 0.01 * np.sin(100.0 * r.t + 0.3)
    np.testing.assert_allclose(r.F_ms, 0.5 * F_d[:, None] - 2.0 * r.F_H, atol=1e-14)
    np.testing.assert_allclose(r.e_F, r.F_ds - r.F_ms, atol=1e-15)
