"""The metrics against hand-computed signals: a sine, first- and second-order step
responses, and the closed-form response of a PD-controlled pendulum for the metrics the
compiled loop sums while it runs."""

from __future__ import annotations

import numpy as np
import pytest

import exoarm
from exoarm import metrics as M


def test_array_definitions_on_known_signals():
    t = np.linspace(0.0, 2.0, 20001)
    s = 3.0 * np.sin(2 * np.pi * 5.0 * t)  # 10 whole periods
    assert M.rms(s) == pytest.approx(3.0 / np.sqrt(2) * np.sqrt(20000 / 20001), rel=1e-12)
    assert M.integral(t, s**2) == pytest.approx(9.0, rel=1e-6)  # A^2 T / 2
    # |sin| >= c for a fraction 1 - (2/pi) arcsin(c) of whole periods
    assert M.time_at_limit(s, 3.0 / 0.99 * 0.5) == pytest.approx(
        1 - 2 / np.pi * np.arcsin(0.5), abs=1e-3)
    tau = 0.1  # first order: inside the 2 % band from tau ln 50
    x = 1.0 - np.exp(-t / tau)
    assert M.settling_time(t, x, 1.0, 0.0) == pytest.approx(tau * np.log(50.0), abs=1e-4)
    assert M.overshoot(x, 1.0, 0.0) == 0.0
    zeta, wn = 0.3, 20.0  # second order: overshoot exp(-pi zeta / sqrt(1 - zeta^2))
    wd = wn * np.sqrt(1 - zeta**2)
    y = -0.5 + 0.5 * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t)
                                                    + zeta / np.sqrt(1 - zeta**2)
                                                    * np.sin(wd * t)))
    assert M.overshoot(y, 0.0, -0.5) == pytest.approx(
        100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)), rel=1e-4)
    assert M.settling_time(t, x[:100], 1.0, 0.0) == np.inf  # not settled in 10 ms
    assert np.isnan(M.overshoot(x, 0.0, 0.0))


KP, KD, B, TH_DS = 8.0, 0.3, 0.2, 1.2


def _closed_form(p, t):
    """theta, omega of I thdd = Kp (th_ds - th) - (Kd + b) thd from rest at 0."""
    c = KD + B
    wn, zeta = np.sqrt(KP / p.I), c / (2 * np.sqrt(KP * p.I))
    wd = wn * np.sqrt(1 - zeta**2)
    decay = np.exp(-zeta * wn * t)
    theta = TH_DS - TH_DS * decay * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    omega = TH_DS * decay * (wn**2 / wd) * np.sin(wd * t)
    return theta, omega, zeta


def test_compiled_metrics_of_a_pd_pendulum_match_its_closed_form(pendulum):
    p = pendulum
    r = exoarm.simulate(p.build({"controller.type": "pd-gravity", "controller.Kp": KP,
                                 "controller.Kd": KD, "scenario.theta_ds": [TH_DS],
                                 "scenario.T": 4.0, "solver.dt": 2e-4}, friction=B))
    m = r.metrics
    th, om, zeta = _closed_form(p, r.t)
    e = TH_DS - th
    assert m.rms_theta_error[0] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-6)
    assert m.final_error[0] == pytest.approx(e[-1], abs=1e-6)
    # overshoot of the sampled response, and the closed form of the continuous one
    assert m.overshoot[0] == pytest.approx(100 * (th.max() - TH_DS) / TH_DS, abs=1e-4)
    assert m.overshoot[0] == pytest.approx(100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)),
                                           rel=1e-3)
    outside = np.flatnonzero(np.abs(e) > 0.02 * TH_DS)
    assert m.settling_time[0] == pytest.approx(r.t[outside[-1] + 1], abs=1e-9)
    # the torque the law gives (La = 0, unclipped), U and I of the inverse model
    tau = KP * e - KD * om + p.m * p.g * p.a * np.sin(th)
    U = p.Ra * tau / (p.kt * p.mu) + p.ke * p.mu * om
    current = tau / (p.kt * p.mu)
    assert m.peak_U[0] == pytest.approx(np.max(np.abs(U)), rel=1e-6)
    assert m.time_at_limit[0] == 0.0
    assert m.energy[0] == pytest.approx(np.trapezoid(U * current, r.t), rel=1e-6)
    assert m.work[0] == pytest.approx(np.trapezoid(tau * om, r.t), rel=1e-5)
    # a conservation law beside the quadrature: the motor's work is the kinetic and
    # potential energy gained plus the heat of the joint's friction b
    kinetic = 0.5 * p.I * om[-1] ** 2
    potential = p.m * p.g * p.a * (1 - np.cos(th[-1]))
    heat = np.trapezoid(B * om**2, r.t)
    assert m.work[0] == pytest.approx(kinetic + potential + heat, rel=1e-5)


def test_time_at_limit_counts_the_clipped_samples(pendulum):
    p = pendulum
    r = exoarm.simulate(p.build({"controller.type": "pd-gravity", "controller.Kp": KP,
                                 "controller.Kd": KD, "scenario.theta_ds": [TH_DS]},
                                friction=B, Umax=40.0))
    th, om = r.theta[:, 0], r.omega[:, 0]
    tau = KP * (TH_DS - th) - KD * om + p.m * p.g * p.a * np.sin(th)
    U = p.Ra * tau / (p.kt * p.mu) + p.ke * p.mu * om  # unclipped
    expected = np.mean(np.abs(U) >= 0.99 * 40.0)
    assert 0.01 < expected < 0.9
    assert r.metrics.time_at_limit[0] == pytest.approx(expected, abs=1.5 / r.t.size)
    assert r.metrics.peak_U[0] == 40.0


@exoarm.wearer("test-sine-force", params=[
    exoarm.Param("F0", "N", "amplitude"), exoarm.Param("w", "rad/s", "frequency")])
def sine_force(s, F0, w):
    """F_H = F0 sin(w t), N."""
    return F0 * exoarm.vec.sin(w * s.t)


def test_interaction_force_metrics_of_a_sine(pendulum):
    p = pendulum
    F0, f = 1.5, 2.5  # 5 whole periods in 2 s, a sample on each crest
    r = exoarm.simulate(p.build({"human.type": "test-sine-force", "human.F0": F0,
                                 "human.w": 2 * np.pi * f, "controller.type": "impedance",
                                 "scenario.theta_ds": [0.0]},
                                cuff={}))
    N = r.t.size - 1
    m = r.metrics
    assert m.rms_F_H[0] == pytest.approx(F0 * np.sqrt(N / 2 / (N + 1)), rel=1e-9)
    assert m.rms_F_H_all == m.rms_F_H[0]
    assert m.peak_F_H[0] == pytest.approx(F0, rel=1e-12)
    assert m.peak_F_H_all == m.peak_F_H[0]


def test_batches_report_every_metric_or_only_the_errors(paper):
    rows = [{"controller.H1": 90.0}, {"controller.H1": 120.0}]
    model = paper.with_overrides({"scenario.T": 1.0})
    full = exoarm.simulate_batch(model, rows)
    errors = exoarm.simulate_batch(model, rows, metrics="forces")
    for a, b, row in zip(full.metrics, errors.metrics, rows, strict=True):
        assert a == exoarm.simulate(model, overrides=row).metrics
        assert a.rms_eF == b.rms_eF and b.energy is None and a.energy is not None
    df = full.to_pandas()
    assert {"rms_F_H4", "settling_time_1", "energy_all", "peak_U_4"} <= set(df.columns)
    with pytest.raises(ValueError, match="metrics must be"):
        exoarm.simulate_batch(model, rows, metrics="some")


def test_to_dict_is_asdict_with_every_field():
    import dataclasses
    import json

    acc = np.zeros(exoarm.layout.ACC_SIZE)
    acc[exoarm.layout.ACC_COUNT] = 11.0
    acc[exoarm.layout.ACC_SUM_EF2:exoarm.layout.ACC_SUM_EF2 + 2] = [4.0, 9.0]
    m = M.metrics_from_sums(acc, 1, 2, span=1.0, theta0=np.zeros(1))
    d = m.to_dict()
    assert d == dataclasses.asdict(m)
    assert list(d) == [f.name for f in dataclasses.fields(m)]
    assert d["rms_F_H"] is not None and isinstance(d["rms_eF"], tuple)
    assert json.loads(json.dumps(d, allow_nan=True)).keys() == d.keys()
