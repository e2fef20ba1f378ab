"""Packing: a batch of gain overrides packed once equals re-validating every model."""

from __future__ import annotations

import numpy as np
import pytest

from exoarm.errors import ModelError
from exoarm.model.pack import CONTROLLER_SLOTS, pack, pack_batch


def test_gain_rows_pack_like_rebuilt_models(paper):
    rows = [{"controller.H1": 3.5, "controller.H2": 480.0}, {"controller.c": -0.2},
            {"controller.P1": 0.0, "controller.a": 7}, {}, {"solver.rtol": 1e-5}]
    P = pack_batch(paper, rows)
    for row, p in zip(rows, P, strict=True):
        assert np.array_equal(p, pack(paper.with_overrides(row)))
    assert P[0, CONTROLLER_SLOTS["controller.H1"]] == 3.5


@pytest.mark.parametrize("value", [float("nan"), float("inf"), "101", True])
def test_bad_gain_is_rejected_as_the_model_file_would(paper, value):
    with pytest.raises(ModelError) as fast:
        pack_batch(paper, [{"controller.H1": 1.0}, {"controller.H1": value}])
    with pytest.raises(ModelError) as slow:
        paper.with_overrides({"controller.H1": value})
    assert str(fast.value) == str(slow.value) and "controller.H1" in str(fast.value)
