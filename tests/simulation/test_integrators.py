"""The closed loop's integration: against SciPy on the same right-hand side, an analytic
solution, and energy conservation of the passive arm."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import exoarm
from exoarm import dynamics
from exoarm.dynamics import initial_state, rhs_function

# The arm alone: motors open-circuit throughout (t_switch = T), no friction, cuffs of zero
# stiffness and damping (no force; the paper's structure, so its compiled loop is shared)
PASSIVE = {**{f"cuffs.{c}.{f}": 0.0 for c in range(1, 5) for f in ("K", "B")},
           "arm.friction": [0.0, 0.0, 0.0, 0.0],
           "scenario.t_switch": 20.0, "scenario.before_switch": "open",
           "scenario.theta0": [0.3, 1.0, -0.8, 0.5], "scenario.omega0": [0.5, -1.0, 2.0, 0.0]}


@pytest.mark.parametrize("variant", ["paper", "rigid-body"])
def test_same_rhs_through_scipy_rk45_agrees(paper, variant):
    model = paper.with_overrides({"dynamics.variant": variant, "solver.rtol": 1e-9,
                                  "solver.atol": 1e-12, "scenario.T": 5.0})
    ours = exoarm.simulate(model)
    ref = solve_ivp(rhs_function(model), (0.0, 5.0), initial_state(model), method="RK45",
                    rtol=1e-10, atol=1e-12, t_eval=ours.t[::50])
    assert ref.success
    np.testing.assert_allclose(ours.theta[::50], ref.y[:4].T, atol=2e-6)
    np.testing.assert_allclose(ours.omega[::50], ref.y[4:8].T, atol=2e-5)


def test_ode45_defaults_agree_with_scipy_to_their_tolerance(paper):
    model = paper.with_overrides({"scenario.T": 2.0})
    ours = exoarm.simulate(model)
    ref = solve_ivp(rhs_function(model), (0.0, 2.0), initial_state(model), method="RK45",
                    rtol=1e-10, atol=1e-12, t_eval=ours.t)
    err = np.max(np.abs(ours.theta - ref.y[:4].T))
    # RelTol 1e-3 on this switching (saturated) loop: visibly inexact, yet close
    assert 1e-5 < err < 0.1


def _friction_only(rtol, method="dopri5", substeps=10):
    """1-DOF horizontal link, motor open: I w' = -b w, so w = w0 exp(-b t / I)."""
    return exoarm.load_model("planar2", {
        "arm.dh": [{"a": 0.3}], "masses": [{"link": 1, "mass": 1.0}],
        "arm.gravity": [0.0, 0.0, -9.81], "arm.link_inertia": [0.0],
        "arm.motor_inertia": [0.01], "arm.friction": [0.2], "cuffs": [],
        "motors.kt": [0.002], "motors.ke": [0.001], "motors.Ra": [3.0], "motors.mu": [100.0],
        "motors.Umax": [12.0], "motors.La": [0.0],
        "scenario.theta_ds": [0.0], "scenario.theta0": [0.1], "scenario.omega0": [2.0],
        "scenario.T": 2.0, "scenario.t_switch": 2.0, "solver.method": method,
        "solver.rtol": rtol, "solver.atol": rtol * 1e-3, "solver.substeps": substeps})


def test_analytic_solution_is_met_to_tolerance():
    I, b, w0, th0 = 1.0 * 0.3**2 + 0.01, 0.2, 2.0, 0.1
    for rtol in (1e-4, 1e-8):
        r = exoarm.simulate(_friction_only(rtol))
        exact_w = w0 * np.exp(-b * r.t / I)
        exact_th = th0 + w0 * I / b * (1 - np.exp(-b * r.t / I))
        assert np.max(np.abs(r.omega[:, 0] - exact_w)) < 50 * rtol * w0
        assert np.max(np.abs(r.theta[:, 0] - exact_th)) < 50 * rtol * 2.0


def test_fixed_steps_converge_at_the_methods_order():
    """Dormand-Prince in fixed steps on the closed loop: the error of the analytic decay
    falls 2^5 = 32 times when the step halves."""
    I, b, w0 = 1.0 * 0.3**2 + 0.01, 0.2, 2.0
    errs = []
    for substeps in (1, 2):
        model = _friction_only(1e-3, "dopri5", substeps).with_overrides(
            {"solver.dt": 0.1, "solver.step_control": "fixed"})
        r = exoarm.simulate(model)
        errs.append(np.max(np.abs(r.omega[:, 0] - w0 * np.exp(-b * r.t / I))))
    assert 26.0 < errs[0] / errs[1] < 38.0


def _energy(model, result):
    g = np.array(model.arm.gravity)
    E = []
    for q, v in zip(result.theta[::100], result.omega[::100], strict=True):
        T = dynamics.forward_kinematics(model, q)
        V = -sum(pm.mass * g @ (T[pm.link, :3, 3] + T[pm.link, :3, :3] @ pm.position)
                 for pm in model.arm.masses)
        E.append(0.5 * v @ dynamics.mass_matrix(model, q) @ v + V)
    return np.array(E)


@pytest.mark.parametrize("variant", ["paper", "rigid-body"])
def test_passive_arm_conserves_energy(paper, variant):
    model = paper.with_overrides({**PASSIVE, "dynamics.variant": variant,
                                  "solver.rtol": 1e-10, "solver.atol": 1e-12})
    r = exoarm.simulate(model)
    E = _energy(model, r)
    assert np.ptp(r.theta[:, 1]) > 1.0  # it really swings
    assert np.max(np.abs(E - E[0])) < 1e-6 * max(abs(E[0]), 1.0)
    loose = exoarm.simulate(model.with_overrides({"solver.rtol": 1e-3, "solver.atol": 1e-6}))
    drift = np.max(np.abs(_energy(model, loose) - E[0]))
    assert drift > 1e-6 * max(abs(E[0]), 1.0)  # the check can fail: default ode45 drifts


def test_friction_dissipates_energy(paper):
    model = paper.with_overrides({**PASSIVE, "arm.friction": [0.3] * 4, "solver.rtol": 1e-9,
                                  "solver.atol": 1e-12})
    E = _energy(model, exoarm.simulate(model))
    assert np.all(np.diff(E) < 1e-9)
