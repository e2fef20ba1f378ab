"""The sampled control loop ([control_loop]) against independent references.

- At high rates the sampled loop converges to the continuous one at first order (the
  zero-order hold's error is O(1/rate)), with and without a delay.
- A 1-DOF PD loop on a gravity-free pendulum turns unstable at the delay that the
  exact discretization's characteristic equation predicts (the spectral radius of the
  sampled loop with the delay line, from SciPy's expm), and its envelope grows or
  decays at that radius per tick.
- Inside the loop, the force the controller reads is the sensor's force plus the bias,
  the counter-based noise and the ADC of the specification (recovered from the held
  voltage of an arm that cannot move), and the encoder's reading is the quantized angle.
- Noise is reproducible per seed, and a run is the same alone and in a batch's lanes.
"""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit
from scipy.linalg import expm

import exoarm
from exoarm.physics.sampled import adc, gaussian, quantize


def _pd(pendulum, extra=None, **kw):
    return pendulum.build({"controller.type": "pd-gravity", "controller.Kp": 5.0,
                           "controller.Kd": 0.5, "scenario.theta_ds": [0.4],
                           "scenario.T": 1.0, **(extra or {})}, **kw)


@pytest.mark.parametrize("delay", [0, 1])
def test_high_rates_converge_to_the_continuous_loop_at_first_order(pendulum, delay):
    m = _pd(pendulum)
    ref = exoarm.simulate(m).theta[:, 0]
    errs = []
    for rate in (1000.0, 2000.0, 4000.0, 8000.0):
        r = exoarm.simulate(m.with_overrides({"control_loop.rate_hz": rate,
                                              "control_loop.delay_samples": delay}))
        assert r.stats.naccept >= rate * 1.0  # at least one step per tick
        errs.append(np.max(np.abs(r.theta[:, 0] - ref)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert errs[0] > 1e-5  # the hold is visible at 1 kHz
    assert np.all(np.abs(orders - 1.0) < 0.1), orders


def test_ticks_off_the_output_grid_and_fixed_steps_land_on_every_tick(pendulum):
    # 300 Hz ticks fall between the 1 kHz output samples; classical RK4 with fixed steps
    # (no error control) and dopri5 with tight error control must agree if both step
    # onto every tick, and differ from the 1 kHz loop
    m = _pd(pendulum, {"control_loop.rate_hz": 300.0, "control_loop.delay_samples": 1})
    adaptive = exoarm.simulate(m)
    fixed = exoarm.simulate(m.with_overrides({"solver.method": "rk4",
                                              "solver.step_control": "fixed",
                                              "solver.substeps": 4}))
    faster = exoarm.simulate(m.with_overrides({"control_loop.rate_hz": 1000.0}))
    assert np.max(np.abs(fixed.theta - adaptive.theta)) < 1e-7
    assert np.max(np.abs(faster.theta - adaptive.theta)) > 1e-4
    assert adaptive.stats.naccept >= 300


# The delay-margin case: no gravity, no friction, so the plant between ticks is
# I theta'' = v - c omega with the held v = tau_(k-d) + c omega_(k-d) of the
# inverse-static drive and c = (mu kt / Ra)(ke mu) its back-EMF damping.
KP, KD, RATE = 16.0, 1.6, 100.0


def _spectral_radius(pendulum, d):
    I = pendulum.I
    c = (pendulum.mu * pendulum.kt / pendulum.Ra) * (pendulum.ke * pendulum.mu)
    Ts = 1.0 / RATE
    M = np.zeros((3, 3))
    M[0, 1], M[1, 1], M[1, 2] = 1.0, -c / I, 1.0 / I
    E = expm(M * Ts)
    Phi, Gam = E[:2, :2], E[:2, 2:]
    K = np.array([[KP, KD - c]])
    n = 2 * (d + 1)
    A = np.zeros((n, n))
    A[:2, :2] = Phi
    A[:2, 2 * d:2 * d + 2] -= Gam @ K
    for i in range(d):
        A[2 * (i + 1):2 * (i + 2), 2 * i:2 * i + 2] = np.eye(2)
    return max(abs(np.linalg.eigvals(A)))


def test_a_pd_loop_turns_unstable_at_the_predicted_delay_margin(pendulum):
    radii = [_spectral_radius(pendulum, d) for d in range(12)]
    d_crit = next(d for d, r in enumerate(radii) if r > 1.0)
    assert d_crit == 7  # the case is chosen so (0.9928 at 6, 1.0038 at 7)
    m = pendulum.build({"arm.gravity": [0.0, 0.0, 0.0], "controller.type": "pd-gravity",
                        "controller.Kp": KP, "controller.Kd": KD,
                        "scenario.theta_ds": [0.1], "scenario.T": 10.0, "solver.dt": 0.01,
                        "solver.rtol": 1e-9, "solver.atol": 1e-12,
                        "control_loop.rate_hz": RATE}, friction=0.0)
    for d in (d_crit - 1, d_crit):
        r = exoarm.simulate(m.with_overrides({"control_loop.delay_samples": d}))
        e = np.abs(r.theta[:, 0] - 0.1)
        early, late = e[100:200].max(), e[800:900].max()
        growth = np.log(late / early) / 700.0  # per tick
        assert (late > 5 * early) == (d >= d_crit)
        assert growth == pytest.approx(np.log(radii[d]), abs=1e-3)


@njit(cache=False)
def _expected_reads(seed, n, bias, std, bits, full):
    out = np.empty(n)
    for k in range(n):
        F = bias + std * gaussian(seed, k, 0)
        out[k] = adc(F, bits, full) if bits > 0 else F
    return out


@pytest.mark.parametrize("bits", [0, 6])
def test_the_controller_reads_bias_noise_and_adc_as_specified(pendulum, bits):
    # an arm that cannot move (motor inertia 1e9) and a wearer exerting nothing, under
    # the transparent law u_C = G + b omega - Kf J^T F_read: the held voltage is
    # -Kf lever F_read / gain, so each tick's reading can be recovered from it
    Kf, bias, std, full = 10.0, 0.3, 0.05, 0.5
    extra = {"control_loop.adc_bits": bits, "control_loop.adc_range": full} if bits else {}
    m = pendulum.build({"arm.motor_inertia": [1e9], "controller.type": "transparent",
                        "controller.Kf": Kf, "controller.Dt": 0.0, "scenario.T": 0.5,
                        "scenario.theta_ds": [0.0],
                        "control_loop.rate_hz": 1000.0, "control_loop.bias": bias,
                        "control_loop.noise_std": std, "control_loop.seed": 11, **extra},
                       cuff={"K": 0.0, "B": 0.0, "Fmax": 1.0, "lever": 0.2})
    r = exoarm.simulate(m)
    gain = pendulum.mu * pendulum.kt / pendulum.Ra
    read = -r.U_s[1:, 0] * gain / (Kf * pendulum.lever)  # sample k shows tick k-1's
    expected = _expected_reads(11, len(read), bias, std, bits, full)
    assert np.allclose(read, expected, atol=1e-6)
    if bits == 0:
        assert abs(read.mean() - bias) < 4 * std / np.sqrt(len(read))
        assert read.std() == pytest.approx(std, rel=0.1)
    else:
        step = 2 * full / 2**bits
        assert np.allclose(read / step, np.round(read / step), atol=1e-4)


def test_the_controller_reads_the_encoder_count_not_the_angle(pendulum):
    counts, Kp = 64, 5.0
    m = _pd(pendulum, {"arm.motor_inertia": [1e9], "scenario.theta0": [0.3],
                       "scenario.theta_ds": [0.5], "scenario.T": 0.1,
                       "control_loop.rate_hz": 1000.0, "control_loop.counts_per_rev": counts})
    r = exoarm.simulate(m)
    gain = pendulum.mu * pendulum.kt / pendulum.Ra
    th_q = float(quantize(0.3, 2 * np.pi / counts))
    G = pendulum.m * pendulum.g * pendulum.a * np.sin(th_q)
    assert th_q != pytest.approx(0.3, abs=1e-3)
    assert np.allclose(r.U_s[1:, 0], (Kp * (0.5 - th_q) + G) / gain, rtol=1e-8)


def test_noise_is_reproducible_per_seed_and_the_same_in_lanes(paper):
    m = paper.with_overrides({"scenario.T": 1.0, "control_loop.rate_hz": 1000.0,
                              "control_loop.delay_samples": 1, "control_loop.noise_std": 0.05,
                              "control_loop.adc_bits": 12, "control_loop.adc_range": 5.0,
                              "control_loop.counts_per_rev": 4096})
    seeds = [0, 1, 2, 3, 4]
    rows = [{"control_loop.seed": s} for s in seeds]
    batch = exoarm.simulate_batch(m, rows)
    alone = [exoarm.simulate(m.with_overrides(row), metrics="forces") for row in rows]
    for b, single in enumerate(alone):
        assert batch.metrics[b].rms_eF == single.metrics.rms_eF  # bit for bit
    again = exoarm.simulate(m.with_overrides(rows[0]), metrics="forces")
    assert again.metrics.rms_eF == alone[0].metrics.rms_eF
    assert alone[0].metrics.rms_eF != alone[1].metrics.rms_eF
