"""One integration loop for every mode: a batch in SIMD lanes, a batch one run per
thread and single runs give the same numbers, bit for bit, whatever the rows do."""

from __future__ import annotations

import numpy as np
import pytest

import exoarm
from exoarm import layout as L


def _fields(b, i):
    m = b.metrics[i]
    return (b.status[i], b.nfev[i], m.rms_eF, m.final_error, m.peak_error, m.rms_theta_error,
            m.rms_eF_steps, m.n_samples, b.messages[i])


def _same(model, rows, threads=2):
    lanes = exoarm.simulate_batch(model, rows, workers=threads)
    alone = exoarm.simulate_batch(model, rows, workers=threads, lanes=False)
    for i in range(len(rows)):
        assert _fields(lanes, i) == _fields(alone, i), rows[i]
    return lanes


def _gains(rng, k):
    return [{"controller.H1": a, "controller.H2": b} for a, b in rng.uniform(1.0, 500.0, (k, 2))]


def test_random_gains_more_rows_than_lanes(paper, rng):
    model = paper.with_overrides({"scenario.T": 1.0, "scenario.t_switch": 0.3})
    b = _same(model, _gains(rng, 11))
    assert np.all(b.status == L.OK) and all(m.n_samples == 1001 for m in b.metrics)
    single = exoarm.simulate(model, overrides=b.overrides[5])
    assert single.stats.nfev == b.nfev[5] and single.metrics.rms_eF == b.metrics[5].rms_eF
    assert single.stats.nreject > 0  # the rejection path was taken


@pytest.mark.parametrize("overrides", [
    {"dynamics.variant": "rigid-body"},
    {"motors.La": [1e-3, 0.0, 2e-3, 1e-4], "solver.rtol": 1e-6, "solver.atol": 1e-6},
    {"solver.refine": 4},
    {"solver.method": "rk4", "solver.dt": 0.002, "solver.substeps": 2},
    {"solver.method": "bs23", "solver.rtol": 1e-5},
    {"solver.method": "dopri5", "solver.step_control": "fixed", "solver.substeps": 3},
])
def test_lanes_cover_what_one_run_does(paper, rng, overrides):
    model = paper.with_overrides({"scenario.T": 0.5, **overrides})
    b = _same(model, _gains(rng, 6))
    assert np.all(b.status == L.OK)
    single = exoarm.simulate(model, overrides=b.overrides[2])
    assert (single.stats.nfev, single.metrics) == (b.nfev[2], b.metrics[2])


def test_the_planar_arm(planar, rng):
    arm = planar.with_overrides({"scenario.T": 1.0})
    _same(arm, [{"controller.H1": h} for h in rng.uniform(1.0, 500.0, 5)])


def test_one_row_and_three_idle_lanes(paper):
    model = paper.with_overrides({"scenario.T": 0.5})
    lanes = exoarm.simulate_batch(model, [{}, {}], workers=1)  # 2 rows > 1 thread: lanes
    assert _fields(lanes, 0) == _fields(lanes, 1)
    single = exoarm.simulate(model)
    assert single.metrics == lanes.metrics[0] and single.stats.nfev == lanes.nfev[0]


def test_failures_mixed_with_good_rows(paper):
    # per-lane endings: too many steps, M not positive definite before the start, a
    # controller on from t = 0 (no stage 1), blow-up
    model = paper.with_overrides({"scenario.T": 1.0, "scenario.t_switch": 0.2})
    blow = {"cuffs.4.K": 1e9, "cuffs.4.B": 1e7, "cuffs.4.Fmax": 1e6, "solver.max_steps": 2000}
    rows = [{}, {"solver.max_steps": 12}, {"arm.motor_inertia.1": 0.0},  # M11(0) = 0
            {"scenario.t_switch": 0.0}, {}, {"solver.max_steps": 3}, {"controller.H1": 450.0},
            blow]
    b = _same(model, rows)
    assert list(b.status) == [L.OK, L.TOO_MANY_STEPS, L.NOT_POSITIVE_DEFINITE, L.OK, L.OK,
                              L.TOO_MANY_STEPS, L.OK, b.status[7]]
    assert b.status[7] in (L.BLOWUP, L.STEP_TOO_SMALL, L.TOO_MANY_STEPS)
    assert "not positive definite at q = " in b.messages[2]
    assert np.isinf(b.rms_eF[1]).all() and b.messages[1].startswith("simulation stopped at t")
    shorted = model.with_overrides({"scenario.before_switch": "shorted"})
    _same(shorted, [{"controller.H1": h} for h in (10.0, 100.0, 300.0)])


def test_threads_simulate_every_row_exactly_once(paper, rng):
    # rows are handed out one at a time to whichever lane is free: none may be skipped
    # (its sums would stay 0) or taken twice (its counters would double)
    model = paper.with_overrides({"scenario.T": 0.3})
    rows = _gains(rng, 11)
    batch = exoarm.simulate_batch(model, rows, workers=2)
    for i, row in enumerate(rows):
        single = exoarm.simulate(model, overrides=row)
        assert batch.nfev[i] == single.stats.nfev
        assert batch.metrics[i] == single.metrics


def test_rows_of_other_components_and_structures_are_grouped(paper):
    model = paper.with_overrides({"scenario.T": 0.3})
    # armature inductance adds the currents to the state: another structure (one that
    # tests/simulation/test_simulate.py compiles too)
    inductive = {"motors.La": [1e-4] * 4}
    rows = [{}, {"dynamics.variant": "rigid-body"}, inductive, {}, inductive]
    b = exoarm.simulate_batch(model, rows, workers=2)
    for i, row in enumerate(rows):
        single = exoarm.simulate(model, overrides=row)
        assert b.metrics[i] == single.metrics and b.nfev[i] == single.stats.nfev
    assert b.metrics[0] == b.metrics[3] and b.metrics[2] == b.metrics[4]
    assert b.metrics[0] != b.metrics[1] != b.metrics[2]


def test_lanes_that_tick_at_other_times(paper):
    # the ticks of a batch's lanes are taken together after each step, but only the
    # lanes whose step ended on a tick take one: rates that put ticks at other steps
    # (300 and 777 Hz fall between the others'; a step is at most a tenth of its
    # segment, 40 ms, so the 20 Hz lane takes several steps a tick), delays, noise and
    # encoders, a row that fails mid-run, and a continuous row (a group of its own), each
    # bit for bit its run alone
    model = paper.with_overrides({"scenario.T": 0.5, "scenario.t_switch": 0.1,
                                  "solver.rtol": 1e-8, "solver.atol": 1e-8})
    noisy = {"control_loop.noise_std": 0.05, "control_loop.counts_per_rev": 4096}
    rows = [{"control_loop.rate_hz": 1000.0, "control_loop.delay_samples": 1, **noisy},
            {"control_loop.rate_hz": 300.0, "control_loop.seed": 3, **noisy},
            {},
            {"control_loop.rate_hz": 777.0, "control_loop.delay_samples": 2},
            {"control_loop.rate_hz": 1000.0, "cuffs.4.K": 1e9, "cuffs.4.B": 1e7,
             "cuffs.4.Fmax": 1e6, "solver.max_steps": 2000},
            {"control_loop.rate_hz": 2000.0, "controller.H1": 300.0, **noisy},
            {"control_loop.rate_hz": 20.0, "control_loop.seed": 4, **noisy}]
    b = _same(model, rows, threads=1)
    assert list(b.status) == [L.OK] * 4 + [b.status[4]] + [L.OK] * 2
    assert b.status[4] in (L.BLOWUP, L.STEP_TOO_SMALL, L.TOO_MANY_STEPS)
    single = exoarm.simulate(model, overrides=rows[6])
    assert single.stats.nfev == b.nfev[6] and single.metrics.rms_eF == b.metrics[6].rms_eF
    assert single.stats.naccept > 2 * 10  # more than two steps a tick
