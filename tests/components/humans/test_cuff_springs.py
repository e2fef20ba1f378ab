"""The wearer's saturating spring-dampers, Eq. (5) and (6), against NumPy on a stored run."""

from __future__ import annotations

import numpy as np

import exoarm


def test_force_is_the_saturated_spring_damper(paper):
    r = exoarm.simulate(paper, overrides={"scenario.T": 2.0, "cuffs.2.K": 300.0,
                                          "cuffs.2.B": 7.0, "cuffs.4.lever": 0.05})
    for c, cuff in enumerate(r.model.cuffs):
        j = cuff.joint - 1
        eta = (cuff.K * cuff.lever * (r.theta_ds[:, j] - r.theta[:, j])
               + cuff.B * cuff.lever * (r.omega_ds[:, j] - r.omega[:, j])) / cuff.Fmax
        np.testing.assert_allclose(r.F_H[:, c], cuff.Fmax * eta / np.sqrt(1 + eta ** 2),
                                   rtol=1e-12, atol=1e-14)
        assert np.all(np.abs(r.F_H[:, c]) < cuff.Fmax)


def test_each_cuff_needs_its_parameters(paper):
    import pytest

    with pytest.raises(exoarm.ModelError, match="cuffs.5.K: missing .wearer model "
                                                "'cuff-springs' needs it at every cuff"):
        paper.with_overrides({"cuffs": [*paper.to_mapping()["cuffs"],
                                        {"link": 4, "lever": 0.1, "B": 1.0, "Fmax": 1.0}]})
