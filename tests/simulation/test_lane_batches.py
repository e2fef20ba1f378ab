"""The lane integrator against the one-row-per-thread one: the same numbers, bit for bit."""

from __future__ import annotations

import numba
import numpy as np

from exoarm.model import layout as L
from exoarm.model.pack import pack_batch
from exoarm.simulation import sampling as S
from exoarm.simulation.driver import integrate_batch
from exoarm.simulation.lanes import integrate_batch_lanes, supports


def _run(kernel, P, threads):
    B = len(P)
    out = (np.zeros((B, S.ACC_SIZE)), np.zeros((B, S.CNT_SIZE), dtype=np.int64),
           np.zeros((B, 2)), np.full(B, -1, dtype=np.int64))
    previous = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        kernel(P, *out, threads)
    finally:
        numba.set_num_threads(previous)
    return out


def _same(P, threads=2):
    assert supports(P)
    one, lanes = _run(integrate_batch, P, threads), _run(integrate_batch_lanes, P, threads)
    for a, b in zip(one, lanes, strict=True):
        np.testing.assert_array_equal(a, b)
    return lanes


def test_random_gains_more_rows_than_lanes(paper, rng):
    model = paper.with_overrides({"scenario.T": 1.0, "scenario.t_switch": 0.3})
    gains = rng.uniform(1.0, 500.0, (11, 2))
    P = pack_batch(model, [{"controller.H1": a, "controller.H2": b} for a, b in gains])
    acc, cnt, info, status = _same(P)
    assert np.all(status == S.OK) and np.all(acc[:, S.ACC_COUNT] == 1001)
    assert np.any(cnt[:, S.CNT_NREJECT] > 0)  # the rejection path was taken


def test_rigid_body_dynamics_and_the_planar_arm(paper, planar, rng):
    model = paper.with_overrides({"scenario.T": 0.5, "dynamics.variant": "rigid-body"})
    gains = rng.uniform(1.0, 500.0, (6, 2))
    _same(pack_batch(model, [{"controller.H1": a, "controller.H2": b} for a, b in gains]))
    arm = planar.with_overrides({"scenario.T": 1.0})
    _same(pack_batch(arm, [{"controller.H1": h} for h in rng.uniform(1.0, 500.0, 5)]))


def test_one_row_and_three_idle_lanes(paper):
    _same(pack_batch(paper.with_overrides({"scenario.T": 0.5}), [{}]), threads=1)


def test_failures_mixed_with_good_rows(paper):
    # per-lane endings: too many steps, M not positive definite at t = 0, a controller on
    # from t = 0 (no stage 1), the motors shorted before the switch (a separate batch)
    model = paper.with_overrides({"scenario.T": 1.0})
    rows = [{}, {"solver.max_steps": 12}, {}, {"scenario.t_switch": 0.0}, {},
            {"solver.max_steps": 3}, {"controller.H1": 450.0}]
    P = pack_batch(model, rows)
    P[2, L.MOTOR_INERTIA + 1] = -50.0
    _, _, info, status = _same(P)
    assert list(status) == [S.OK, S.TOO_MANY_STEPS, S.NOT_POSITIVE_DEFINITE, S.OK, S.OK,
                            S.TOO_MANY_STEPS, S.OK]
    assert info[1, 0] > 0.0
    shorted = model.with_overrides({"scenario.before_switch": "shorted",
                                    "scenario.t_switch": 0.5})
    _same(pack_batch(shorted, [{"controller.H1": h} for h in (10.0, 100.0, 300.0)]))


def test_blow_up(paper):
    bad = {"cuffs.4.K": 1e9, "cuffs.4.B": 1e7, "cuffs.4.Fmax": 1e6, "solver.max_steps": 2000,
           "scenario.T": 0.5}
    P = pack_batch(paper, [{"scenario.T": 0.5}, bad])
    status = _same(P)[3]
    assert status[0] == S.OK and status[1] != S.OK


def test_supports_only_one_structure(paper):
    P = pack_batch(paper, [{}, {}])
    assert supports(P)
    assert supports(pack_batch(paper, [{"dynamics.variant": "rigid-body"}] * 2))
    assert not supports(pack_batch(paper, [{}, {"dynamics.variant": "rigid-body"}]))
    assert not supports(pack_batch(paper, [{"solver.method": "rk4"}]))
    assert not supports(pack_batch(paper, [{"solver.refine": 4}]))
    assert not supports(pack_batch(paper, [{"motors.La": [1e-3] * 4}]))
