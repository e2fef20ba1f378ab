"""The 4-lane right-hand side against the scalar one, lane by lane, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from exoarm.model import layout as L
from exoarm.model.pack import pack_batch
from exoarm.physics import lanes as PL
from exoarm.physics import system
from exoarm.physics.workspace import new_workspace

N = PL.LANES


def _lanes(P):
    Pl = np.ascontiguousarray(P.T).ravel()
    W = np.zeros(PL.W_LANE_SIZE * N)
    for lane in range(N):
        PL.lane_constants(P[lane], W, lane)
    return Pl, W


def _compare(P, Y2, T, S2):
    Pl, W = _lanes(P)
    DY, OK = np.zeros(Y2.size), np.zeros(N)
    PL.evaluate_lanes(T, np.ascontiguousarray(Y2).ravel(), Pl, W, DY, S2, OK)
    for lane in range(N):
        dy = np.zeros(Y2.shape[0])
        ok = system.evaluate(T[lane], Y2[:, lane].copy(), P[lane], new_workspace(), dy,
                             bool(S2[lane]))
        assert ok == (OK[lane] == 1.0)
        if ok:
            np.testing.assert_array_equal(DY.reshape(-1, N)[:, lane], dy)
    return OK


@pytest.mark.parametrize("overrides", [{}, {"cuffs.3.axis": "y"},
                                       {"scenario.before_switch": "shorted"},
                                       {"dynamics.variant": "rigid-body"},
                                       {"dynamics.variant": "rigid-body", "cuffs.3.axis": "y"}])
def test_each_lane_is_the_scalar_right_hand_side(paper, rng, overrides):
    m = paper.with_overrides(overrides)
    for _ in range(50):
        gains = rng.uniform(1.0, 500.0, (N, 2))
        P = pack_batch(m, [{"controller.H1": a, "controller.H2": b} for a, b in gains])
        assert PL.supports(P[0])
        Y2 = rng.uniform(-3.0, 3.0, (8, N))
        _compare(P, Y2, rng.uniform(0.0, 20.0, N), (rng.uniform(size=N) < 0.6) * 1.0)


def test_any_chain_the_planar_arm(planar, rng):
    for _ in range(50):
        P = pack_batch(planar, [{"controller.H1": h} for h in rng.uniform(1.0, 500.0, N)])
        _compare(P, rng.uniform(-3.0, 3.0, (4, N)), rng.uniform(0.0, 20.0, N),
                 (rng.uniform(size=N) < 0.6) * 1.0)


def test_angles_beyond_the_reduction_range(paper, rng):
    # lanes with |theta| >= 2^19 rad, or a disturbance phase that large, take the C
    # library's sin and cos, as the scalar kernels do
    P = pack_batch(paper, [{}] * N)
    Y2 = rng.uniform(-1.0, 1.0, (8, N))
    Y2[1, 0], Y2[3, 2] = 3.0e6, -1.0e7
    _compare(P, Y2, np.array([1.0, 2.0e4, 3.0, 1.0e5]), np.ones(N))


def test_not_positive_definite_lane_is_flagged(paper, rng):
    P = pack_batch(paper, [{}] * N)
    P[2, L.MOTOR_INERTIA + 1] = -50.0  # M of lane 2 indefinite
    OK = _compare(P, rng.uniform(-1.0, 1.0, (8, N)), np.ones(N), np.ones(N))
    np.testing.assert_array_equal(OK, [1.0, 1.0, 0.0, 1.0])


def test_supports(paper, planar):
    assert PL.supports(pack_batch(paper, [{"dynamics.variant": "rigid-body"}])[0])
    assert PL.supports(pack_batch(planar, [{}])[0])
    assert not PL.supports(pack_batch(paper, [{"motors.La": [1e-3] * 4}])[0])
