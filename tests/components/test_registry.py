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


def test_it_settles_where_its_torque_balances_gravity(pd_model):
    """At rest u_M = G. Through the inverse static model, u_M = u_C = Kp e + G while the
    voltage is within ±Umax (so e = 0: gravity compensated exactly) and u_M = ±s where
    it is clipped (at rest U = u_C / gain, so u_M = clip(u_C, ±s)). The arm's own motors
    cannot hold joint 3 at 0.25 rad (G > s for joints 2 and 3 there): it sags until
    G_3 = s_3, the others settle at theta_ds (joint 3 settles slowly, hence T = 80 s).
    That equilibrium is solved here by SciPy, independently of the simulation."""
    s = np.array(pd_model.motors.stall_torque)
    Kp = np.array(pd_model.controller.Kp)
    theta_ds = np.array(pd_model.scenario.theta_ds)
    assert np.all(dynamics.gravity(pd_model, theta_ds)[1:3] > s[1:3])

    def residual(theta):
        G = dynamics.gravity(pd_model, theta)
        return np.clip(Kp * (theta_ds - theta) + G, -s, s) - G

    theta_eq = fsolve(residual, theta_ds - 0.05, xtol=1e-13)
    np.testing.assert_allclose(residual(theta_eq), 0.0, atol=1e-10)
    r = exoarm.simulate(pd_model, overrides={"scenario.T": 80.0, "solver.rtol": 1e-9,
                                             "solver.atol": 1e-11, "solver.dt": 0.01})
    np.testing.assert_allclose(r.theta[-1], theta_eq, atol=1e-6)
    np.testing.assert_allclose(r.theta[-1][[0, 1, 3]], theta_ds[[0, 1, 3]], atol=1e-6)
    assert theta_ds[2] - r.theta[-1][2] > 1e-2  # the clipped joint sags
    assert r.u_C[-1][2] > s[2] and abs(r.u_C[-1][1]) < s[1]  # joint 3 clipped, 2 not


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
    assert "not for SIMD lanes: controller 'test-bang'" in capfd.readouterr().err
    for i, row in enumerate(rows):
        single = exoarm.simulate(model, overrides=row)
        assert b.metrics[i] == single.metrics
    assert single.u_C.shape == (301, 4)  # output signals one instant at a time


@exoarm.controller("test-broken")
def broken(s):
    """A typo: JointSignals has no field 'theta_error'."""
    return s.theta_error


def test_a_law_that_does_not_compile_is_one_line(paper, capfd):
    model = paper.with_overrides({"controller.type": "test-broken", "scenario.T": 0.1})
    with pytest.raises(exoarm.ModelError) as exc:
        exoarm.simulate(model)
    # an error in every mode: no notice that the vector mode was given up for another
    assert "not for SIMD lanes" not in capfd.readouterr().err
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


@exoarm.wearer("test-scaled-springs", params=[
    exoarm.Param("gain", "", "scale of every cuff's force", default=1.0),
    exoarm.Param("K", "N/m", "stiffness", per="cuff", check="nonnegative"),
    exoarm.Param("B", "N s/m", "damping", per="cuff", check="nonnegative"),
    exoarm.Param("Fmax", "N", "saturation", per="cuff", check="positive"),
    exoarm.Param("lever", "m", "lever", per="cuff"),
])
def scaled_springs(s, gain, K, B, Fmax, lever):
    """A wearer with a parameter of its own section besides the per-cuff ones."""
    eta = (K * lever * s.theta_err + B * lever * s.omega_err) / Fmax
    return gain * Fmax * eta / exoarm.vec.sqrt(1.0 + eta * eta)


def test_a_users_wearer_keeps_its_parameters_through_the_model(paper):
    m = paper.with_overrides({"human.type": "test-scaled-springs", "human.gain": 7.0})
    assert m.human.gain == 7.0 and m.cuffs[0].K == 1.0e4  # the cuffs' K, B, ... kept
    again = m.with_overrides({"controller.H1": 5.0}).with_overrides({"controller.H1": 101.0})
    assert again == m and again.human.gain == 7.0
    r = exoarm.simulate(m, overrides={"scenario.T": 0.2})
    one = exoarm.simulate(m.with_overrides({"human.gain": 1.0}), overrides={"scenario.T": 0.2})
    # at t = 0 both runs share the state, so the force is the gain times the other's
    assert abs(one.F_H[0, 1]) > 1.0
    assert r.F_H[0, 1] == pytest.approx(7.0 * one.F_H[0, 1], rel=1e-12)


def test_a_file_of_the_users_types_can_be_retyped_by_overrides(tmp_path):
    mapping = exoarm.load_model("paper2023").to_mapping()
    mapping["model"]["components"] = [str(EXAMPLE)]
    mapping["controller"] = {"type": "joint-pd", "Kp": 30.0, "Kd": 3.0}
    path = tmp_path / "pd.toml"
    path.write_text(_toml(mapping))
    m = exoarm.load_model(path, {"controller.type": "hybrid", "controller.H1": 10.0,
                                 "controller.H2": 20.0})
    assert m.controller.params == {"H1": 10.0, "H2": 20.0}
    assert exoarm.load_model(path).controller.type == "joint-pd"


@exoarm.controller("test-unpacking-hybrid", params=[
    exoarm.Param("H1", "", "force gain"), exoarm.Param("H2", "N m/rad", "position gain")])
def unpacking_hybrid(s, H1, H2):
    """The hybrid law, reading its signals by unpacking, not by name."""
    t, th, om, th_ds, om_ds, th_err, om_err, grav, fric, u_E, u_F, state = s
    return H1 * u_E + H2 * th_err


def test_a_users_law_gets_every_signal_however_it_reads_them(paper):
    model = paper.with_overrides({"scenario.T": 0.5})
    ours = exoarm.simulate(model)
    user = exoarm.simulate(model.with_overrides({"controller.type": "test-unpacking-hybrid",
                                                 "controller.H1": 101.0,
                                                 "controller.H2": 343.0}))
    assert user.metrics == ours.metrics and user.stats.nfev == ours.stats.nfev


def _toml(mapping):
    """A small TOML writer for the test's model file (tables, arrays of tables)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
        return repr(float(v)) if isinstance(v, float) else str(v)

    lines = []
    for section, body in mapping.items():
        if isinstance(body, list):
            for entry in body:
                lines += [f"[[{section}]]"] + [f"{k} = {value(v)}" for k, v in entry.items()]
        else:
            lines += [f"[{section}]"] + [f"{k} = {value(v)}" for k, v in body.items()]
    return "\n".join(lines) + "\n"


def test_a_kernel_tag_names_the_module_a_law_was_imported_as(tmp_path):
    """A cached kernel refers to the user's functions by module: the same file imported
    under another name (``import my_law`` after ``model.components``, or a copy in
    another folder) must not share its cache entry, which it could not load; the same
    file under the same name must (no recompilation)."""
    import importlib.util
    import linecache

    from exoarm.components.registry import _tag

    path = tmp_path / "my_law.py"
    path.write_text("def law(s, K):\n    return K * s.theta_err\n")

    def imported(name):
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module.law

    a, a_again, b = imported("exoarm_user_my_law_1"), imported("exoarm_user_my_law_1"), \
        imported("my_law")
    tag = _tag(a)
    assert tag == _tag(a_again)
    assert tag != _tag(b)
    path.write_text("def law(s, K):\n    return 2.0 * K * s.theta_err\n")
    linecache.checkcache(str(path))  # as a new process would read it
    assert _tag(imported("exoarm_user_my_law_1")) != tag  # an edit: compiled anew
