"""`exoarm optimize`: objectives, variables, the store, and resuming a killed run."""

from __future__ import annotations

import csv
import json
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import exoarm
from exoarm.errors import ModelError
from exoarm.optimization.objectives import parse_objective, parse_variables
from exoarm.optimization.tune import tune

ARGS = ["optimize", "paper2023", "--vars", "controller.H1=1:500,controller.H2=1:500",
        "--np", "10", "--generations", "10", "--objective", "rms_eF4", "--seed", "3",
        "--workers", "2", "--landscape", "0", "--json",
        "--set", "solver.rtol=1e-6", "--set", "solver.atol=1e-6"]


def _interruptible() -> None:
    # a shell that starts the suite in the background makes its children ignore SIGINT,
    # and Python then installs no KeyboardInterrupt handler: give the child the default
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def cli(*args: str, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "exoarm.cli", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_interruptible)


def stored(path: Path) -> int:
    if not path.exists():
        return 0
    try:
        with sqlite3.connect(path, timeout=5) as db:
            return db.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
    except sqlite3.OperationalError:
        return 0


def evaluations(folder: Path) -> np.ndarray:
    with open(folder / "evaluations.csv") as f:
        rows = list(csv.reader(f))[1:]
    return np.array(rows, dtype=float)


def test_objectives_and_variables_parse():
    obj = parse_objective("0.5*rms_eF4 + 2*theta_error", 4)
    assert obj.terms == ((0.5, "rms_eF4"), (2.0, "theta_error"))
    m = {"rms_eF": [1.0, 2.0, 3.0, 4.0], "rms_eF_all": 2.7, "rms_theta_error": [0.3, 0.4, 0, 0],
         "final_error": [0.1, -0.2, 0.0, 0.0]}
    assert obj.of_metrics(m) == pytest.approx(0.5 * 4.0 + 2 * np.sqrt((0.09 + 0.16) / 4))
    assert parse_objective("final_error", 4).of_metrics(m) == pytest.approx(0.2)
    assert obj.of_metrics(m, status=1) == float("inf")
    for bad, msg in [("rms_eF9", "cuffs 1..4"), ("speed", "unknown metric"), ("2**x", "term")]:
        with pytest.raises(ModelError, match=msg):
            parse_objective(bad, 4)
    v = parse_variables("controller.H1=1:500, controller.H2=1:500")
    assert [(x.path, x.low, x.high) for x in v] == [("controller.H1", 1, 500),
                                                     ("controller.H2", 1, 500)]
    for bad in ("controller.H1", "controller.H1=5:1", "a=1:x", "a=1:2,a=1:3"):
        with pytest.raises(ModelError):
            parse_variables(bad)


def test_failed_simulations_score_inf_and_are_recorded(paper, tmp_path):
    # an absurdly stiff wearer with coarse fixed steps blows up. Such points must score
    # +inf, be stored, and not stop the run.
    model = paper.with_overrides({"solver.step_control": "fixed", "solver.dt": 0.05,
                                  "solver.substeps": 1, "scenario.T": 2.0,
                                  "cuffs.4.K": 1e9, "cuffs.4.B": 1e7})
    store = tmp_path / "s.sqlite"
    r = tune(model, parse_variables("cuffs.4.Fmax=1:1e6"), parse_objective("rms_eF4", 4),
             np_=4, generations=1, seed=0, store=store, workers=1, progress=lambda s: None)
    assert r.evaluations == 8 and np.any(np.isinf(r.F))
    with sqlite3.connect(store) as db:
        rows = db.execute("SELECT objective, status, message FROM evaluations").fetchall()
    assert len(rows) == 8 and any(s != 0 and "joint" in m for _, s, m in rows)


def test_tune_matches_bcmo_on_the_same_values(paper):
    from exoarm.optimization.bcmo import minimize

    model = paper.with_overrides({"scenario.T": 1.0})
    obj = parse_objective("rms_eF4", 4)
    r = tune(model, parse_variables("controller.H1=1:500,controller.H2=1:500"), obj, np_=6,
             generations=2, seed=1, workers=1, progress=lambda s: None)

    def f(x):
        res = exoarm.simulate(model, overrides={"controller.H1": x[0], "controller.H2": x[1]})
        return res.metrics.rms_eF[3]

    ref = minimize(f, [(1, 500), (1, 500)], np_=6, generations=2, seed=1)
    np.testing.assert_array_equal(r.X, ref.X)
    np.testing.assert_allclose(r.F, ref.F, rtol=1e-12)
    assert r.best_objective == pytest.approx(ref.fun, rel=1e-12)
    assert r.simulated == len(np.unique(r.X, axis=0))


def test_a_repeated_point_is_copied_not_simulated(paper):
    # in one variable, BCMO's clipped moves land on the box's ends again and again
    model = paper.with_overrides({"scenario.T": 0.2})
    obj = parse_objective("rms_eF4", 4)
    r = tune(model, parse_variables("controller.H1=1:500"), obj, np_=6, generations=3,
             seed=0, workers=1, progress=lambda s: None)
    distinct, where = np.unique(r.X, axis=0, return_inverse=True)
    assert r.evaluations == 24 and r.simulated == len(distinct) < 24
    for k, x in enumerate(distinct):  # the same point always has the same value
        f = exoarm.simulate(model, overrides={"controller.H1": x[0]})
        assert np.all(r.F[where.ravel() == k] == f.metrics.rms_eF[3])


def test_compilation_is_timed_apart_from_the_work(paper, monkeypatch):
    # a compilation in the middle (here 0.3 s of sleep, reported as a compilation is)
    # goes to compile_time, not to wall_time
    import exoarm.optimization.tune as T
    from exoarm.progress import discount

    real = T.Evaluator.evaluate
    first = []

    def compiling_first(self, pts, **kw):
        if not first:
            first.append(1)
            time.sleep(0.3)
            discount(0.3)
        return real(self, pts, **kw)

    monkeypatch.setattr(T.Evaluator, "evaluate", compiling_first)
    model = paper.with_overrides({"scenario.T": 0.2})
    lines = []
    t0 = time.perf_counter()
    r = tune(model, parse_variables("controller.H1=1:500"), parse_objective("rms_eF4", 4),
             np_=4, generations=1, seed=0, workers=1, progress=lines.append)
    elapsed = time.perf_counter() - t0
    assert r.compile_time == pytest.approx(0.3, abs=1e-9)
    assert r.wall_time <= elapsed - 0.3 and r.summary()["compile_time_s"] == r.compile_time
    assert len(lines) == 2 and lines[-1].startswith("BCMO generation 1/1: best ")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_killed_run_resumes_to_the_uninterrupted_result(tmp_path, sig):
    full = cli(*ARGS, "--store", str(tmp_path / "full.sqlite"), "--out",
               str(tmp_path / "full"), cwd=tmp_path)
    out_full, err = full.communicate(timeout=600)
    assert full.returncode == 0, err
    ref = json.loads(out_full)
    assert ref["evaluations"] == 110

    store = tmp_path / "part.sqlite"
    part = cli(*ARGS, "--store", str(store), "--out", str(tmp_path / "part"), cwd=tmp_path)
    deadline = time.time() + 300
    while stored(store) < 30 and part.poll() is None and time.time() < deadline:
        time.sleep(0.005)
    part.send_signal(sig)
    _, err = part.communicate(timeout=120)
    n_before = stored(store)
    assert part.returncode != 0 and 0 < n_before < 110, (part.returncode, n_before)
    assert "Traceback" not in err
    assert not (tmp_path / "part").exists()  # no half-written run folder

    again = cli(*ARGS, "--store", str(store), "--out", str(tmp_path / "part"), cwd=tmp_path)
    out, err = again.communicate(timeout=600)
    assert again.returncode == 0, err
    res = json.loads(out)
    X = evaluations(tmp_path / "full")[:, :2]  # repeats of an earlier point are copied
    new = [i for i in range(n_before, 110) if not any((X[:i] == X[i]).all(axis=1))]
    assert res["simulated_now"] == len(new)
    assert res["best"] == ref["best"] and res["best_objective"] == ref["best_objective"]
    np.testing.assert_array_equal(evaluations(tmp_path / "part"), evaluations(tmp_path / "full"))
    assert stored(store) == 110


def test_optimize_writes_its_run_folder(tmp_path):
    p = cli("optimize", "planar2", "--vars", "controller.H1=0:20,controller.H2=100:1000",
            "--np", "6", "--generations", "2", "--objective", "0.1*rms_eF_all+theta_error",
            "--set", "scenario.T=1", "--workers", "1", "--landscape", "4", "--out",
            str(tmp_path / "o"), "--json", cwd=tmp_path)
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    res = json.loads(out)
    assert set(res["best"]) == {"controller.H1", "controller.H2"}
    assert res["evaluations"] == 18 and len(res["best_per_generation"]) == 3
    assert res["metrics"]["n_samples"] == 1001
    assert "exoarm: BCMO generation 2/2: best " in err  # each generation's best
    assert res["compile_time_s"] >= 0.0 and res["wall_time_s"] > 0.0
    assert "exoarm: BCMO: 18 evaluations\n" in err  # the phases, in a log
    assert "exoarm: BCMO: 18 of 18 evaluations in " in err
    assert "exoarm: landscape 4 x 4: 16 of 16 runs in " in err
    ev = evaluations(tmp_path / "o")
    assert ev.shape == (18, 3) and np.min(ev[:, 2]) == pytest.approx(res["best_objective"])
    for name in ("best.json", "convergence.png", "landscape.png"):
        assert (tmp_path / "o" / name).exists()
    # tuned at ode45's default tolerance: the best point again at 1e-8, as a single run
    model = exoarm.load_model("planar2", {"scenario.T": 1.0, "solver.rtol": 1e-8,
                                          "solver.atol": 1e-8, **res["best"]})
    assert exoarm.load_model("planar2").solver.rtol > 1e-8
    again = parse_objective("0.1*rms_eF_all+theta_error", len(model.cuffs)).of_metrics(
        exoarm.simulate(model).metrics.to_dict())
    assert res["at_tight_tolerance"] == {"rtol": 1e-8, "atol": 1e-8,
                                         "objective": pytest.approx(again, rel=1e-12)}


def test_the_check_at_a_tight_tolerance_never_loosens_one():
    from types import SimpleNamespace

    from exoarm.cli import _tight_check

    model = exoarm.load_model("planar2", {"scenario.T": 1.0, "solver.rtol": 1e-9,
                                          "solver.atol": 1e-6})
    variables = parse_variables("controller.H1=0:20")
    objective = parse_objective("rms_eF_all", len(model.cuffs))
    result = SimpleNamespace(best={"controller.H1": 5.0})
    check = _tight_check(model, variables, objective, result)
    assert (check["rtol"], check["atol"]) == (1e-9, 1e-8) and "failed" not in check
    again = exoarm.simulate(model.with_overrides({"solver.atol": 1e-8,
                                                  "controller.H1": 5.0}))
    assert check["objective"] == pytest.approx(again.metrics.rms_eF_all, rel=1e-12)
    tight = model.with_overrides({"solver.atol": 1e-9})
    assert _tight_check(tight, variables, objective, result) is None
    tuned_tol = parse_variables("solver.rtol=1e-6:1e-3")
    assert _tight_check(model, tuned_tol, objective, result) is None


def test_optimize_rejects_bad_variables(tmp_path):
    for vars_, msg in [("controller.H9=1:2", "controller.H9"),
                       ("dynamics.variant=1:2", "dynamics.variant"),
                       ("cuffs.4.Fmax=-1:2", "cuffs.4.Fmax")]:
        p = cli("optimize", "--vars", vars_, "--np", "4", "--generations", "1", cwd=tmp_path)
        _, err = p.communicate(timeout=120)
        assert p.returncode == 2 and msg in err and "Traceback" not in err, err


def test_a_point_the_model_rejects_does_not_spoil_its_chunk(paper):
    # points are simulated in chunks, as one batch; a value the model file's rules reject
    # (here a negative saturation force) fails only its own point
    from exoarm.optimization.evaluator import Evaluator

    model = paper.with_overrides({"scenario.T": 0.5})
    ev = Evaluator(model, parse_variables("cuffs.4.Fmax=-1:2"), parse_objective("rms_eF4", 4),
                   workers=1)
    got = ev.evaluate(np.array([[1.0], [-0.5], [2.0]]))
    assert [e.status for e in got] == [0, -1, 0] and "cuffs.4.Fmax" in got[1].message
    assert np.isinf(got[1].objective)
    for e in (got[0], got[2]):
        single = exoarm.simulate(model, overrides={"cuffs.4.Fmax": e.x[0]})
        assert e.objective == single.metrics.rms_eF[3]


def test_a_bare_path_takes_the_bounds_its_component_declares(paper):
    v = parse_variables("controller.H1, controller.H2=2:3", paper)
    assert [(x.path, x.low, x.high) for x in v] == [("controller.H1", 1.0, 500.0),
                                                   ("controller.H2", 2.0, 3.0)]
    for bare in ("cuffs.2.K", "solver.rtol", "scenario.T"):  # nothing declared there
        with pytest.raises(exoarm.ModelError, match=f"--vars '{bare}': no tuning bounds"):
            parse_variables(bare, paper)
    with pytest.raises(exoarm.ModelError, match="expected PATH=LOW:HIGH"):
        parse_variables("controller.H1")  # without a model, bounds are required
