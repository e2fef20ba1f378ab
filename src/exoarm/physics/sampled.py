"""The controller computer of a sampled loop (``[control_loop]``): sensors and one tick.

At tick k (time t_k) the computer reads the force sensor, F_ms of Eq. (10) plus a bias,
white Gaussian noise and an ADC (:func:`adc`), and the joint encoders (:func:`quantize`;
speeds by the backward difference of two readings), then evaluates the controller on
what it read (:func:`~exoarm.physics.loop.sensed`). The integrator holds the command it
returns, after the loop's delay, until the next command
(:mod:`exoarm.simulation.driver`).

The noise is counter-based: sample (seed, k, channel) is a hash of those three numbers
(SplitMix64's finalizer, Box-Muller for the normal deviate), so a run's noise does not
depend on how many runs share a batch, a thread or a SIMD lane, and any tick can be
drawn without drawing the ones before it.
"""

from __future__ import annotations

import math

import numpy as np

from exoarm._jit import jit, jit_call
from exoarm.layout import (
    ADC_BITS,
    ADC_RANGE,
    BIAS,
    COUNTS,
    CUFF_OUT,
    JNT_OUT,
    NOISE_SEED,
    NOISE_STD,
    RATE,
    W_CUFF,
    W_JNT,
    W_MEAS,
    CuffOut,
    Jnt,
)
from exoarm.physics.loop import forces, sensed
from exoarm.physics.structure import has_inductance, n_cuffs, n_joints, n_state

_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)


@jit
def _mix(x: np.uint64) -> np.uint64:
    """SplitMix64's finalizer: a bijection of 64-bit integers that mixes every bit."""
    x = (x ^ (x >> _S30)) * _M1
    x = (x ^ (x >> _S27)) * _M2
    return x ^ (x >> _S31)


@jit
def uniform(seed: int, k: int, channel: int) -> float:
    """A uniform deviate in (0, 1) for (seed, tick k, channel), each >= 0."""
    h = _mix(np.uint64(seed) + _GOLDEN)
    h = _mix(h ^ (np.uint64(k) * _GOLDEN))
    h = _mix(h ^ np.uint64(channel))
    return (float(h >> _S11) + 0.5) * 2.0 ** -53


@jit
def gaussian(seed: int, k: int, channel: int) -> float:
    """A standard normal deviate for (seed, tick k, channel): Box-Muller from the
    uniforms of channels 2 channel and 2 channel + 1."""
    u1 = uniform(seed, k, 2 * channel)
    u2 = uniform(seed, k, 2 * channel + 1)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@jit
def quantize(x: float, step: float) -> float:
    """x rounded to the nearest multiple of step (a mid-tread quantizer): the error lies
    in [-step/2, step/2)."""
    return step * math.floor(x / step + 0.5)


@jit
def adc(x: float, bits: int, full_scale: float) -> float:
    """An ADC reading of x: ``2**bits`` codes of step ``2 full_scale / 2**bits`` over
    [-full_scale, full_scale), mid-tread, clipped to the first and last code (units of
    x)."""
    half = 2.0 ** (bits - 1)
    step = full_scale / half
    code = min(max(math.floor(x / step + 0.5), -half), half - 1.0)
    return code * step


@jit_call
def tick(sys, t: float, k: int, y: np.ndarray, p: np.ndarray, w: np.ndarray,
         dy: np.ndarray, ym: np.ndarray, prev: np.ndarray, cmd: np.ndarray,
         stage2: bool) -> None:
    """The computer's tick k at time t (s) of one run with true state y.

    Writes the command into ``cmd``: the motor voltage U (V) of each joint in
    ``cmd[0:n]``, the control torque u_C (N m) in ``cmd[n:2n]``, the rate of the law's
    state in ``cmd[2n:3n]`` (0 for a law without one). ``ym`` receives the measured
    state; ``prev`` holds the previous encoder readings (rad), updated here; w and dy
    are scratch.
    """
    n = n_joints(sys, p)
    forces(sys, t, y, p, w, dy, stage2)
    std, bias, bits, full = p[NOISE_STD], p[BIAS], int(p[ADC_BITS]), p[ADC_RANGE]
    seed = int(p[NOISE_SEED])
    for c in range(n_cuffs(sys, p)):
        F = w[W_CUFF + CUFF_OUT * c + CuffOut.F_MS] + bias
        if std > 0.0:
            F += std * gaussian(seed, k, c)
        if bits > 0:
            F = adc(F, bits, full)
        w[W_MEAS + c] = F
    ny = y.shape[0]
    for i in range(ny):
        ym[i] = y[i]
    if p[COUNTS] > 0.0:
        q = 2.0 * math.pi / p[COUNTS]
        for j in range(n):
            th = quantize(y[j], q)
            ym[j] = th
            ym[n + j] = (th - prev[j]) * p[RATE] if k > 0 else 0.0
            prev[j] = th
    sensed(sys, t, ym, p, w, dy, stage2)
    held = n_state(sys, p) > (3 if has_inductance(sys, p) else 2) * n
    for j in range(n):
        o = W_JNT + JNT_OUT * j
        cmd[j] = w[o + Jnt.U_S]
        cmd[n + j] = w[o + Jnt.U_C]
        cmd[2 * n + j] = dy[ny - n + j] if held else 0.0
