"""Simulation entry points: the closed loop against an independent NumPy script of the
paper, metrics, batches, motor variants, failures and result objects."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import exoarm
from exoarm.dynamics import rhs_function
from exoarm.errors import ModelError, SimulationError
from exoarm.metrics import rms

_spec = importlib.util.spec_from_file_location(
    "paper_numpy", Path(__file__).parents[2] / "benchmarks" / "paper_numpy.py")
paper_numpy = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(paper_numpy)


@pytest.mark.parametrize(("axis3", "variant"), [("z", "paper"), ("y", "paper"),
                                                 ("z", "rigid-body"), ("y", "rigid-body")])
def test_rhs_matches_the_printed_equations(paper, rng, axis3, variant):
    model = paper.with_overrides({"cuffs.3.axis": axis3, "dynamics.variant": variant})
    ours = rhs_function(model)
    ref = paper_numpy.make_rhs(axis3=axis3, lagrangian=variant == "rigid-body")
    for _ in range(50):
        y = np.concatenate([rng.uniform(-1, 1, 4), rng.uniform(-2, 2, 4)])
        t = rng.uniform(0, 20)
        np.testing.assert_allclose(ours(t, y), ref(t, y), rtol=1e-10, atol=1e-10)


def test_trajectory_matches_the_scipy_script(paper):
    model = paper.with_overrides({"solver.rtol": 1e-10, "solver.atol": 1e-12})
    ours = exoarm.simulate(model)
    ref = paper_numpy.simulate(rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(ours.theta, ref.y[:4].T, atol=1e-6)


def test_metrics_accumulated_in_the_loop_equal_the_signals(paper):
    r = exoarm.simulate(paper)
    np.testing.assert_allclose(r.metrics.rms_eF, rms(r.e_F), rtol=1e-10)
    np.testing.assert_allclose(r.metrics.final_error, r.theta_ds[-1] - r.theta[-1], atol=1e-14)
    np.testing.assert_allclose(r.metrics.peak_error, np.max(np.abs(r.theta_ds - r.theta), 0))
    assert r.metrics.n_samples == 20001
    np.testing.assert_allclose(r.e_F, r.F_ds - r.F_ms)
    np.testing.assert_allclose(r.F_ms, 0.01 * np.sin(100 * r.t)[:, None] - r.F_H, atol=1e-14)
    assert np.all(np.abs(r.F_H) < np.array([c.Fmax for c in paper.cuffs]))
    assert np.all(np.abs(r.U_s) < 12.0)


def test_threads_simulate_every_row_exactly_once(paper, rng):
    # rows are handed out one at a time to whichever thread is free: none may be skipped
    # (its sums would stay 0) or taken twice (its counters would double)
    model = paper.with_overrides({"scenario.T": 0.3})
    gains = rng.uniform(1.0, 500.0, size=(11, 2))
    rows = [{"controller.H1": h1, "controller.H2": h2} for h1, h2 in gains]
    batch = exoarm.simulate_batch(model, rows, workers=2)
    for i, row in enumerate(rows):
        single = exoarm.simulate(model, overrides=row)
        assert batch.nfev[i] == single.stats.nfev
        np.testing.assert_array_equal(batch.rms_eF[i], single.metrics.rms_eF)


def test_many_runs_go_in_lanes_and_each_is_the_run_alone(paper, monkeypatch):
    from exoarm._simd import VECTOR
    from exoarm.simulation import simulate as S

    base = paper.with_overrides({"scenario.T": 0.4})
    sampled = {"control_loop.rate_hz": 500.0, "control_loop.delay_samples": 1,
               "control_loop.noise_std": 0.01}
    models = [base.with_overrides({"controller.H1": h}) for h in (50.0, 101.0, 300.0)]
    models += [base.with_overrides({"controller.H1": 200.0, "solver.refine": 4}),
               base.with_overrides({"dynamics.variant": "rigid-body"}),
               base.with_overrides({"controller.type": "pd-gravity"}),
               base.with_overrides({"scenario.T": 0.3}),
               base.with_overrides({**sampled, "controller.H1": 80.0}),
               base.with_overrides({**sampled, "controller.H1": 120.0})]
    chosen = []
    real = S.prepare_any
    monkeypatch.setattr(S, "prepare_any", lambda d, c: chosen.append(real(d, c)) or chosen[-1])
    many = exoarm.simulate_many(models)
    assert sum(args[1] is VECTOR for args in chosen) >= 2  # the two groups of several
    monkeypatch.undo()
    for m, r in zip(models, many, strict=True):
        alone = exoarm.simulate(m)
        np.testing.assert_array_equal(r.states, alone.states)
        assert r.metrics == alone.metrics and r.stats.nfev == alone.stats.nfev
        assert (r.held is None) == (alone.held is None)
        if r.held is not None:
            np.testing.assert_array_equal(r.held, alone.held)
    # the first four share one loop and grid (one lanes run), as do the two sampled ones;
    # another dynamics, law or grid runs apart
    walls = [r.stats.wall_time for r in many]
    assert len({walls[i] for i in (0, 1, 2, 3)}) == 1 and walls[7] == walls[8]
    assert len({walls[0], walls[4], walls[5], walls[6], walls[7]}) == 5
    assert many[0].metrics != many[1].metrics  # the lanes hold different runs


def test_a_run_alone_borrows_a_compiled_lane_kernel(paper, monkeypatch):
    from exoarm._simd import VECTOR
    from exoarm.simulation import simulate as S

    model = paper.with_overrides({"scenario.T": 0.2})
    exoarm.simulate_many([model, model])  # the lane kernel, compiled or loaded
    chosen = []
    real = S.prepare_any
    monkeypatch.setattr(S, "prepare_any", lambda d, c: chosen.append(real(d, c)) or chosen[-1])
    # as if the single run's kernel were not compiled yet
    monkeypatch.setattr(S, "ready", lambda d, args: args[1] is VECTOR)
    lone = exoarm.simulate_many([model])[0]
    assert chosen[-1][1] is VECTOR
    alone = exoarm.simulate(model)  # always its own kernel
    assert chosen[-1][1] is not VECTOR
    np.testing.assert_array_equal(lone.states, alone.states)
    assert lone.metrics == alone.metrics


def test_a_batch_gives_the_same_bits_at_either_lane_width(paper):
    """8 runs to a vector (AVX-512) or 4: the same numbers, to the bit, in a batch whose
    size fills neither width evenly."""
    import os
    import subprocess
    import sys

    from exoarm import _simd

    other = 4 if _simd.WIDTH == 8 else 8
    rows = [{"controller.H1": 10.0 + 37.0 * k, "controller.H2": 480.0 - 41.0 * k}
            for k in range(11)]
    code = f"""if True:
        import exoarm
        from exoarm import _simd
        b = exoarm.simulate_batch(exoarm.load_model("paper2023"), {rows!r}, workers=2)
        print(_simd.WIDTH, b.lanes, b.rms_eF.tobytes().hex(), b.nfev.tobytes().hex())
    """
    here = exoarm.simulate_batch(paper, rows, workers=2)
    assert np.all(here.status == 0) and here.lanes
    env = {**os.environ, "EXOARM_SIMD_WIDTH": str(other)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True).stdout.split()
    assert out == [str(other), "True", here.rms_eF.tobytes().hex(), here.nfev.tobytes().hex()]


def test_batch_equals_single_runs(paper):
    gains = [(101.0, 343.0), (20.0, 450.0), (300.0, 10.0)]
    batch = exoarm.simulate_batch(paper, [{"controller.H1": h1, "controller.H2": h2}
                                          for h1, h2 in gains], workers=2)
    assert len(batch) == 3 and np.all(batch.status == 0)
    alone = exoarm.simulate_batch(paper, batch.overrides, workers=2, lanes=False)
    np.testing.assert_array_equal(alone.rms_eF, batch.rms_eF)  # 3 rows > 2 threads: lanes
    np.testing.assert_array_equal(alone.nfev, batch.nfev)
    for i, (h1, h2) in enumerate(gains):
        single = exoarm.simulate(paper, overrides={"controller.H1": h1, "controller.H2": h2})
        np.testing.assert_allclose(batch.rms_eF[i], single.metrics.rms_eF, rtol=1e-12)
        assert batch.nfev[i] == single.stats.nfev
    columns = exoarm.simulate_batch(paper, {"controller.H1": [101.0, 20.0],
                                            "controller.H2": [343.0, 450.0]})
    np.testing.assert_allclose(columns.rms_eF, batch.rms_eF[:2], rtol=1e-12)
    df = batch.to_pandas()
    assert list(df["controller.H1"]) == [101.0, 20.0, 300.0] and "rms_eF4" in df


def test_small_inductance_tends_to_the_static_motor(paper):
    base = paper.with_overrides({"scenario.T": 2.0, "solver.rtol": 1e-8, "solver.atol": 1e-10})
    static = exoarm.simulate(base)
    err = []
    for La in (1e-3, 1e-4):
        r = exoarm.simulate(base.with_overrides({"motors.La": [La] * 4}))
        assert r.current is not None and r.current.shape == (2001, 4)
        err.append(np.max(np.abs(r.theta - static.theta)))
    assert err[1] < err[0] and err[1] < 5e-3


def test_motors_before_the_switch(paper):
    common = {"scenario.t_switch": 1.0, "scenario.T": 2.0, "solver.rtol": 1e-8,
              "solver.atol": 1e-10}
    opened = exoarm.simulate(paper, overrides={**common, "scenario.before_switch": "open"})
    shorted = exoarm.simulate(paper, overrides={**common, "scenario.before_switch": "shorted"})
    before = opened.t < 1.0
    assert np.all(opened.u_M[before] == 0.0) and np.all(opened.U_s[before] == 0.0)
    brake = 250.0**2 * 0.001 * np.array([0.002, 0.003, 0.002, 0.001]) / 3.0
    np.testing.assert_allclose(shorted.u_M[before], -brake * shorted.omega[before], atol=1e-12)
    assert np.any(opened.u_M[~before] != 0.0)


def test_blow_up_names_time_and_joint(paper):
    bad = paper.with_overrides({"solver.step_control": "fixed", "solver.dt": 0.05,
                                "solver.substeps": 1, "cuffs.4.K": 1e9, "cuffs.4.B": 1e7,
                                "cuffs.4.Fmax": 1e6})
    with pytest.raises(SimulationError, match=r"at t = [0-9.]+ s: .*joint \d"):
        exoarm.simulate(bad)
    partial = exoarm.simulate(bad, check=False)
    assert partial.stats.status != 0 and np.isinf(partial.metrics.rms_eF_all)
    batch = exoarm.simulate_batch(paper, [{}, {"solver.step_control": "fixed",
                                               "solver.dt": 0.05, "solver.substeps": 1,
                                               "cuffs.4.K": 1e9, "cuffs.4.B": 1e7,
                                               "cuffs.4.Fmax": 1e6}])
    assert batch.status[0] == 0 and batch.status[1] != 0
    assert np.isinf(batch.rms_eF[1]).all() and "joint" in batch.messages[1]


def test_a_refused_state_shrinks_the_step_until_the_run_ends():
    # angles near overflow make the wearer's forces nan, so the system refuses the
    # state (ok false) while the error estimate, which passes over nan, is 0: the step
    # must shrink, not grow without end (it did, and the run never returned)
    import subprocess
    import sys

    code = ("import exoarm; m = exoarm.load_model('paper2023', {'scenario.theta0': "
            "[1e306, 0, 0, 0], 'scenario.T': 0.001}); r = exoarm.simulate(m, check=False); "
            "print(r.stats.status, r.stats.nreject)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    status, nreject = (int(x) for x in out.stdout.split())
    assert status != 0 and 0 < nreject < 2000  # down to 16 eps(t) from the first step


def test_result_exports(paper):
    r = exoarm.simulate(paper, overrides={"scenario.T": 1.0})
    df = r.to_pandas()
    assert df.shape[0] == 1001 and df.index.name == "t"
    assert {"theta_1", "omega_4", "F_ds_4", "e_F_1", "u_M_2"} <= set(df.columns)
    np.testing.assert_array_equal(df["theta_3"].to_numpy(), r.theta[:, 2])
    np.testing.assert_array_equal(df["omega_ds_2"].to_numpy(), r.omega_ds[:, 1])
    assert "law_state_1" not in df.columns and "I_a_1" not in df.columns  # neither here
    fig = r.plot("forces")
    assert len([a for a in fig.axes if a.get_visible()]) == 4
    with pytest.raises(ValueError, match="kind must be one of"):
        r.plot("nope")
    s = r.summary()
    assert s["solver"]["nfev"] == r.stats.nfev > 0 and len(s["metrics"]["rms_eF"]) == 4


def test_indefinite_inertia_is_refused_before_the_first_step(paper):
    bad = paper.with_overrides({"arm.motor_inertia": [0.0] * 4})  # valid data: M11(0) = 0
    with pytest.raises(ModelError) as exc:
        exoarm.simulate(bad)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("paper2023: arm: the inertia matrix M(q) is not "
                                              "positive definite at q = [0. 0. 0. 0.] rad")
    batch = exoarm.simulate_batch(paper, [{}, {"arm.motor_inertia": [0.0] * 4}])
    assert batch.status[0] == 0 and batch.status[1] == 4 and "positive definite" in \
        batch.messages[1]


def test_compilation_is_timed_apart(paper):
    r = exoarm.simulate(paper, overrides={"scenario.T": 0.5})
    s = r.summary()
    assert s["wall_time_s"] == r.stats.wall_time < 1.0  # a 0.5 s run, kernels cached
    assert "compile_time_s" in s and s["compile_time_s"] >= 0.0


def test_planar_arm_reaches_its_target(planar):
    r = exoarm.simulate(planar)
    assert r.theta.shape == (10001, 2)
    assert np.all(np.abs(r.metrics.final_error) < 0.05)


def test_the_samples_written_are_found_by_bisection():
    from exoarm.simulation.simulate import _filled

    for n, k in ((1, 0), (1, 1), (10, 0), (10, 3), (10, 10), (1001, 777)):
        column = np.full(n, np.nan)
        column[:k] = np.arange(k)
        assert _filled(column) == k


def test_a_long_single_run_shows_how_far_it_is(monkeypatch):
    # the watcher over a grid filled in order, as the kernel fills it, for 1 s
    import io
    import time

    import exoarm.simulation.simulate as S
    from exoarm.progress import Progress

    monkeypatch.setattr(S, "QUIET_FOR", 0.05)  # as a long run after 2 s
    out = io.StringIO()
    column = np.full(1000, np.nan)
    with S._watch_grid(Progress(out, every=0.0, enabled=True), column):
        for k in range(20):
            column[50 * k:50 * (k + 1)] = 1.0
            time.sleep(0.05)
    lines = out.getvalue().splitlines()
    assert lines[0] == "exoarm: simulate: 1,000 output samples"
    assert lines[-1].startswith("exoarm: simulate: 1,000 of 1,000 output samples in ")
    counts = [int(x.split(": ")[2].split()[0].replace(",", "")) for x in lines[1:-1]]
    assert counts and counts == sorted(counts) and 0 < counts[0] < 1000  # on the way


def test_progress_changes_no_number_and_a_short_run_says_nothing(paper):
    import io

    from exoarm.progress import Progress

    model = paper.with_overrides({"scenario.T": 2.0})
    out = io.StringIO()
    shown = exoarm.simulate(model, progress=Progress(out, enabled=True))
    np.testing.assert_array_equal(shown.states, exoarm.simulate(model).states)
    assert out.getvalue() == ""  # done within QUIET_FOR


def test_batches_run_together_give_each_batch_alone(paper, monkeypatch):
    # two readings that differ only in a cuff's axis share one group of lanes; another
    # law is a group of its own, with the rows of another batch that name that law, and
    # the two groups run side by side, a thread each: every number is that of each batch
    # given to simulate_batch alone
    from exoarm.simulation import simulate as S

    base = paper.with_overrides({"scenario.T": 0.3})
    inplane = base.with_overrides({"cuffs.3.axis": "y"})
    pd = base.with_overrides({"controller.type": "pd-gravity"})
    gains = [{"controller.H1": 20.0 + 90.0 * k, "controller.H2": 450.0 - 80.0 * k}
             for k in range(3)]
    batches = [(base, gains), (inplane, gains),
               (pd, [{"controller.Kp": 5.0 + 10.0 * k} for k in range(4)]),
               (base, [{"controller.type": "pd-gravity", "controller.Kp": 50.0},
                       {"controller.type": "pd-gravity", "controller.Kd": 9.0}])]
    groups = []
    real = S._side_by_side
    monkeypatch.setattr(S, "_side_by_side",
                        lambda jobs, threads: groups.append(len(jobs)) or real(jobs, threads))
    seen = []
    together = exoarm.simulate_batches(batches, workers=2, progress=seen.append)
    assert groups == [2]  # 6 rows of the hybrid law (two readings) and 6 of pd-gravity
    assert seen == sorted(seen) and max(seen) == 12  # counted over both groups
    monkeypatch.undo()
    for (model, rows), got in zip(batches, together, strict=True):
        alone = exoarm.simulate_batch(model, rows, workers=2)
        assert np.all(got.status == 0) and got.overrides == rows
        np.testing.assert_array_equal(got.rms_eF, alone.rms_eF)
        np.testing.assert_array_equal(got.rms_theta_error, alone.rms_theta_error)
        np.testing.assert_array_equal(got.nfev, alone.nfev)
        assert got.messages == alone.messages
    # the cuff's axis matters: the same gains give other forces under the other reading
    assert not np.array_equal(together[0].rms_eF, together[1].rms_eF)
    assert exoarm.simulate_batches([]) == []
    with pytest.raises(ValueError, match="simulate_batches: batch 1 has no runs"):
        exoarm.simulate_batches([(base, gains), (base, [])])
    with pytest.raises(ValueError, match="metrics must be"):
        exoarm.simulate_batches([], metrics="some")
