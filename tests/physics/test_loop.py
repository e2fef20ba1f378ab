"""The closed loop (Eq. 3) written once: compiled for WIDTH runs in SIMD lanes, each lane
is the one-run right-hand side bit for bit; sampled at WIDTH instants, each is the
one-instant output."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from exoarm import layout as L
from exoarm._simd import WIDTH, load, select, store
from exoarm.physics import loop
from exoarm.physics.pack import pack_batch
from exoarm.simulation.choice import loop_choice

N = WIDTH  # lanes of a vector


@numba.njit
def _lanes_rhs(sys, T, Y, P, W, DY, S2, OK):
    ok = loop.evaluate(sys, load(T, 0), Y, P, W, DY, load(S2, 0) != 0.0)
    store(OK, 0, select(ok, 1.0, 0.0))


@numba.njit
def _instants(sys, T, Y, p, W, DY, S2, level):
    if level == L.FORCES:
        loop.forces(sys, load(T, 0), Y, p, W, DY, load(S2, 0) != 0.0)
    else:
        loop.joint_outputs(sys, load(T, 0), Y, p, W, DY, load(S2, 0) != 0.0)


def _compare(model, P, Y2, T, S2):
    sys = loop_choice(model, P[0])
    ny = Y2.shape[0]
    DY, OK = np.zeros((ny, N)), np.zeros(N)
    _lanes_rhs(sys, T, np.ascontiguousarray(Y2), np.ascontiguousarray(P.T), np.zeros((L.W_SIZE, N)),
               DY, S2, OK)
    for lane in range(N):
        dy = np.zeros(ny)
        ok = loop.evaluate(sys, T[lane], Y2[:, lane].copy(), P[lane], np.zeros(L.W_SIZE), dy,
                           bool(S2[lane]))
        assert ok == (OK[lane] == 1.0)
        if ok:
            np.testing.assert_array_equal(DY[:, lane], dy)
    return OK


@pytest.mark.parametrize("overrides", [{}, {"cuffs.3.axis": "y"},
                                       {"scenario.before_switch": "shorted"},
                                       {"dynamics.variant": "rigid-body"},
                                       {"dynamics.variant": "rigid-body", "cuffs.3.axis": "y"},
                                       {"motors.La": [1e-3, 0.0, 2e-3, 1e-4]}])
def test_each_lane_is_the_one_run_right_hand_side(paper, rng, overrides):
    m = paper.with_overrides(overrides)
    ny = 12 if "motors.La" in overrides else 8
    for _ in range(40):
        gains = rng.uniform(1.0, 500.0, (N, 2))
        P = pack_batch(m, [{"controller.H1": a, "controller.H2": b} for a, b in gains])
        _compare(m, P, rng.uniform(-3.0, 3.0, (ny, N)), rng.uniform(0.0, 20.0, N),
                 (rng.uniform(size=N) < 0.6) * 1.0)


def test_any_chain_the_planar_arm(planar, rng):
    for _ in range(40):
        P = pack_batch(planar, [{"controller.H1": h} for h in rng.uniform(1.0, 500.0, N)])
        _compare(planar, P, rng.uniform(-3.0, 3.0, (4, N)), rng.uniform(0.0, 20.0, N),
                 (rng.uniform(size=N) < 0.6) * 1.0)


def test_angles_beyond_the_reduction_range(paper, rng):
    # lanes with |theta| >= 2^19 rad, or a disturbance phase that large, take the C
    # library's sin and cos, as one run does
    P = pack_batch(paper, [{}] * N)
    Y2 = rng.uniform(-1.0, 1.0, (8, N))
    Y2[1, 0], Y2[3, 2] = 3.0e6, -1.0e7
    T = 1.0 + np.arange(N)
    T[1], T[3] = 2.0e4, 1.0e5
    _compare(paper, P, Y2, T, np.ones(N))


def test_not_positive_definite_lane_is_flagged(paper, rng):
    P = pack_batch(paper, [{}] * N)
    P[2, L.MOTOR_INERTIA + 1] = -50.0  # M of lane 2 indefinite
    OK = _compare(paper, P, rng.uniform(-1.0, 1.0, (8, N)), np.ones(N), np.ones(N))
    np.testing.assert_array_equal(OK, np.where(np.arange(N) == 2, 0.0, 1.0))


@pytest.mark.parametrize("level", [L.FORCES, L.OUTPUTS])
def test_instants_in_lanes_are_one_instant_outputs(paper, rng, level):
    m = paper.with_overrides({"scenario.t_switch": 5.0, "scenario.before_switch": "shorted"})
    p = pack_batch(m, [{}])[0]
    sys = loop_choice(m, p)
    for _ in range(20):
        Y2 = rng.uniform(-2.0, 2.0, (8, N))
        T = rng.uniform(0.0, 10.0, N)
        S2 = (T >= 5.0) * 1.0
        W = np.zeros((L.W_SIZE, N))
        _instants(sys, T, Y2, p, W, np.zeros((8, N)), S2, level)
        for lane in range(N):
            w = np.zeros(L.W_SIZE)
            (loop.forces if level == L.FORCES else loop.joint_outputs)(
                sys, T[lane], Y2[:, lane].copy(), p, w, np.zeros(8), bool(S2[lane]))
            cuffs = slice(L.W_CUFF, L.W_CUFF + L.CUFF_OUT * 4)
            np.testing.assert_array_equal(W[cuffs, lane], w[cuffs])
            if level == L.OUTPUTS:
                joints = slice(L.W_JNT, L.W_JNT + L.JNT_OUT * 4)
                np.testing.assert_array_equal(W[joints, lane], w[joints])
