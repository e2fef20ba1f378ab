"""The tolerance check: errors against the 1e-10 reference shrink as the tolerance does."""

from __future__ import annotations

import numpy as np

from exoarm.reports.reproduce import READINGS
from exoarm.reports.tolerance import TOLERANCES, objective_errors, table


def test_errors_shrink_with_tolerance():
    errors = objective_errors(points=4, seed=3, readings=READINGS[:1], workers=2)
    d = errors["printed"]
    assert set(d) == set(TOLERANCES) and all(v.shape == (4,) for v in d.values())
    # an integrator that honours its tolerance gets closer to the reference: over two
    # decades by far (one decade is not enough at 4 points: the error of a run at 1e-7
    # can exceed that of 1e-6, as last-bit changes of the arithmetic showed)
    assert np.median(d[1e-8]) < 0.1 * np.median(d[1e-6])
    assert np.all(d[1e-6] > 0.0)  # 1e-6 is a different computation, not the reference
    assert len(table(errors)) == 2 + len(TOLERANCES)
