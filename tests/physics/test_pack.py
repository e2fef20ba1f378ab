"""Packing: a batch of gain overrides packed once equals re-validating every model; every
component's parameters land in its block in the declared order."""

from __future__ import annotations

import numpy as np
import pytest

from exoarm import layout as L
from exoarm.errors import ModelError
from exoarm.physics.dispatch import block_layout
from exoarm.physics.pack import pack, pack_batch, value_slot
from exoarm.physics.structure import Structure


def test_gain_rows_pack_like_rebuilt_models(paper):
    rows = [{"controller.H1": 3.5, "controller.H2": 480.0}, {"desired_force.c": -0.2},
            {"force_sensor.P1": 0.0, "desired_force.a": 7}, {}, {"solver.rtol": 1e-5},
            {"cuffs.2.K": 50.0}]
    P = pack_batch(paper, rows)
    for row, p in zip(rows, P, strict=True):
        assert np.array_equal(p, pack(paper.with_overrides(row)))
    slot, _ = value_slot(paper, "controller.H1")
    assert P[0, slot] == 3.5 and slot == L.BLOCK["controller"]
    assert value_slot(paper, "cuffs.2.K") is None  # a cuff's wearer parameter: repacked
    assert value_slot(paper, "scenario.theta_ds") is None  # per joint: repacked


@pytest.mark.parametrize("value", [float("nan"), float("inf"), "101", True])
def test_bad_gain_is_rejected_as_the_model_file_would(paper, value):
    with pytest.raises(ModelError) as fast:
        pack_batch(paper, [{"controller.H1": 1.0}, {"controller.H1": value}])
    with pytest.raises(ModelError) as slow:
        paper.with_overrides({"controller.H1": value})
    assert str(fast.value) == str(slow.value) and "controller.H1" in str(fast.value)


def test_blocks_hold_the_declared_parameters(paper):
    from exoarm.model.components import lookup

    p = pack(paper)
    human = lookup("human", "cuff-springs", "t", "human")
    layout = {name: off for name, off, _ in block_layout(human)}
    base = L.BLOCK["human"]
    for c, cuff in enumerate(paper.cuffs):
        assert p[base + layout["K"] + c] == cuff.K
        assert p[base + layout["k_eta"] + c] == cuff.K * cuff.lever / cuff.Fmax
    assert p[L.BLOCK["scenario"]:L.BLOCK["scenario"] + 4].tolist() == [0.25] * 4
    assert p[L.Y0:L.Y0 + 8].tolist() == [0.0] * 8 and p[L.N_STATE] == 8


def test_structure_round_trips(paper, planar):
    for model in (paper, planar, paper.with_overrides({"motors.La": 1e-3})):
        s = Structure.of(pack(model))
        assert Structure.parse(s.key()) == s
    s = Structure.of(pack(paper))
    assert (s.joints, s.rows, s.state) == (4, (1, 1, 1, 1, 0), 8)
    assert s.cuffs == ((0, 0), (1, 1), (2, 2), (3, 3)) and s.masses == (1, 2, 3)
