"""Components of the user's own: a law in a Python file, selected from a model file or
from Python, compiled into single runs, batches, and SIMD lanes where it can be."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import fsolve

import exoarm
from exoarm import dynamics
from exoarm.model.load import load_plugins

EXAMPLE = Path(__file__).parents[2] / "examples" / "joint_pd.py"
NO_WEARER = {"cuffs.1.K": 0.0, "cuffs.2.K": 0.0, "cuffs.3.K": 0.0, "cuffs.4.K": 0.0,
             "cuffs.1.B": 0.0, "cuffs.2.B": 0.0, "cuffs.3.B": 0.0, "cuffs.4.B": 0.0}


@pytest.fixture(scope="module")
def pd_model():
    load_plugins([str(EXAMPLE)])
    return exoarm.load_model("paper2023", {"controller.type": "joint-pd",
                                           "controller.Kp": [40.0, 30.0, 20.0, 10.0],
                                           "controller.Kd": 4.0, **NO_WEARER})


def test_the_law_is_what_the_file_says(pd_model):
    r = exoarm.simulate(pd_model, overrides={"scenario.T": 1.0})
    for k in (0, 250, 1000):
        G = dynamics.gravity(pd_model, r.theta[k])
        want = (np.array([40.0, 30.0, 20.0, 10.0]) * (r.theta_ds[k] - r.theta[k])
                + 4.0 * (r.omega_ds[k] - r.omega[k]) + G)
        np.testing.assert_allclose(r.u_C[k], want, rtol=1e-12, atol=1e-12)


def test_it_settles_where_the_motor_map_balances_gravity(pd_model):
    """At rest u_M = G: with the paper's drive u_M = s f(u_C / s), f(x) = x/sqrt(1+x^2),
    the equilibrium solves s_j f(u_C,j / s_j) = G_j(theta) with u_C = Kp e + G; solved
    here by SciPy, independently of the simulation."""
    s = np.array(pd_model.motors.stall_torque)
    Kp = np.array(pd_model.controller.Kp)
    theta_ds = np.array(pd_model.scenario.theta_ds)

    def residual(theta):
        G = dynamics.gravity(pd_model, theta)
        u = Kp * (theta_ds - theta) + G
        return s * (u / s) / np.sqrt(1 + (u / s) ** 2) - G

    theta_eq = fsolve(residual, theta_ds, xtol=1e-13)
    r = exoarm.simulate(pd_model, overrides={"scenario.T": 40.0, "solver.rtol": 1e-9,
                                             "solver.atol": 1e-11, "solver.dt": 0.01})
    np.testing.assert_allclose(r.theta[-1], theta_eq, atol=1e-6)
    assert np.max(np.abs(theta_eq - theta_ds)) > 1e-3  # the drive's distortion shows


def test_from_a_model_file_and_the_command_line(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "exoarm.cli", "simulate", "paper2023", "--json",
         "--set", f"model.components=[{json.dumps(str(EXAMPLE))}]",
         "--set", "controller.type=joint-pd", "--set", "controller.Kp=40",
         "--set", "controller.Kd=4", "--set", "scenario.T=0.5", "--out", str(tmp_path / "r")],
        capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["metrics"]["n_samples"] == 501
    model = json.loads((tmp_path / "r" / "model.json").read_text())
    assert model["controller"] == {"type": "joint-pd", "Kp": [40.0] * 4, "Kd": [4.0] * 4}


def test_batches_run_it_in_lanes(pd_model):
    rows = [{"controller.Kp": kp} for kp in (5.0, 20.0, 60.0, 90.0, 150.0)]
    model = pd_model.with_overrides({"scenario.T": 0.5})
    b = exoarm.simulate_batch(model, rows, workers=2)
    assert b.lanes
    for i, row in enumerate(rows):
        single = exoarm.simulate(model, overrides=row)
        assert b.metrics[i] == single.metrics and b.nfev[i] == single.stats.nfev


@exoarm.controller("test-bang", params=[exoarm.Param("U", "N m", "torque", default=2.0)])
def bang(s, U):
    """A law that branches on a value: no vector form."""
    if s.theta_err > 0.0:
        return U + s.gravity
    return -U + s.gravity


def test_a_law_without_a_vector_form_runs_one_run_per_thread(paper, capfd):
    model = paper.with_overrides({"controller.type": "test-bang", "scenario.T": 0.3})
    rows = [{"controller.U": u} for u in (0.5, 1.0, 1.5)]
    b = exoarm.simulate_batch(model, rows, workers=2)
    assert not b.lanes
    assert "not for 4-lane vectors: controller 'test-bang'" in capfd.readouterr().err
    for i, row in enumerate(rows):
        single = exoarm.simulate(model, overrides=row)
        assert b.metrics[i] == single.metrics
    assert single.u_C.shape == (301, 4)  # output signals one instant at a time


@exoarm.controller("test-broken")
def broken(s):
    """A typo: JointSignals has no field 'theta_error'."""
    return s.theta_error


def test_a_law_that_does_not_compile_is_one_line(paper):
    model = paper.with_overrides({"controller.type": "test-broken", "scenario.T": 0.1})
    with pytest.raises(exoarm.ModelError) as exc:
        exoarm.simulate(model)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("controller 'test-broken': does not compile: "
                                              "Unknown attribute 'theta_error' of type "
                                              "JointSignals")
    assert "test_registry.py" in msg  # where in the user's file


def test_names_and_files():
    with pytest.raises(ValueError, match="already defined"):
        exoarm.controller("hybrid")(lambda s: 0.0)
    with pytest.raises(exoarm.ModelError, match="model.components.1: no such file"):
        exoarm.load_model("paper2023", {"model.components": ["no_such_law.py"]})
    with pytest.raises(exoarm.ModelError, match="unknown controller type 'joint-pid'"):
        exoarm.load_model("paper2023", {"controller.type": "joint-pid"})
