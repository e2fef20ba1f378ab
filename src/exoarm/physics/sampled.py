"""The controller computer of a sampled loop (``[control_loop]``): sensors and one tick.

At tick k (time t_k) the computer reads the force sensor, F_ms of Eq. (10) plus a bias,
white Gaussian noise and an ADC (:func:`adc`), and the joint encoders (:func:`quantize`;
speeds by the backward difference of two readings), then evaluates the controller on
what it read (:func:`~exoarm.physics.loop.sensed`). The integrator holds the command it
returns, after the loop's delay, until the next command
(:mod:`exoarm.simulation.driver`). :func:`tick` is one run's tick; :func:`tick_lanes`
the ticks of several runs in SIMD lanes at once, from the same pieces.

The noise is counter-based: sample (seed, k, channel) is a hash of those three numbers
(SplitMix64's finalizer, Box-Muller for the normal deviate), so a run's noise does not
depend on how many runs share a batch, a thread or a SIMD lane, and any tick can be
drawn without drawing the ones before it.
"""

from __future__ import annotations

import math

import numpy as np

from exoarm._jit import jit, jit_call
from exoarm._simd import lget, lset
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


@jit
def read_sensors(sys, p: np.ndarray, l: int, k: int, y: np.ndarray, w: np.ndarray,
                 ym: np.ndarray, prev: np.ndarray) -> None:
    """Lane l's sensors at its tick k: the force readings (from the sensor forces F_ms
    in w) into w's ``W_MEAS`` slots, the measured state into ym, the encoder readings
    into prev. p, y, w, ym: one run's arrays, or slot arrays of which lane l is read and
    written (p's lane l holds lane l's run)."""
    n = n_joints(sys, p)
    std, bias = lget(p, NOISE_STD, l), lget(p, BIAS, l)
    bits, full = int(lget(p, ADC_BITS, l)), lget(p, ADC_RANGE, l)
    seed = int(lget(p, NOISE_SEED, l))
    for c in range(n_cuffs(sys, p)):
        F = lget(w, W_CUFF + CUFF_OUT * c + CuffOut.F_MS, l) + bias
        if std > 0.0:
            F += std * gaussian(seed, k, c)
        if bits > 0:
            F = adc(F, bits, full)
        lset(w, W_MEAS + c, l, F)
    for i in range(ym.shape[0]):
        lset(ym, i, l, lget(y, i, l))
    counts = lget(p, COUNTS, l)
    if counts > 0.0:
        q = 2.0 * math.pi / counts
        for j in range(n):
            th = quantize(lget(y, j, l), q)
            lset(ym, j, l, th)
            lset(ym, n + j, l, (th - prev[j]) * lget(p, RATE, l) if k > 0 else 0.0)
            prev[j] = th


@jit
def command(sys, p: np.ndarray, l: int, w: np.ndarray, dy: np.ndarray,
            cmd: np.ndarray) -> None:
    """Lane l's command, as the law left it in w and dy (:func:`sensed`), into cmd:
    U (V) per joint, then u_C (N m), then the rate of the law's state (0 without one)."""
    n = n_joints(sys, p)
    ny = dy.shape[0]
    held = n_state(sys, p) > (3 if has_inductance(sys, p) else 2) * n
    for j in range(n):
        o = W_JNT + JNT_OUT * j
        cmd[j] = lget(w, o + Jnt.U_S, l)
        cmd[n + j] = lget(w, o + Jnt.U_C, l)
        cmd[2 * n + j] = lget(dy, ny - n + j, l) if held else 0.0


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
    forces(sys, t, y, p, w, dy, stage2)
    read_sensors(sys, p, 0, k, y, w, ym, prev)
    sensed(sys, t, ym, p, w, dy, stage2)
    command(sys, p, 0, w, dy, cmd)


@jit
def tick_lanes(sys, t, due: np.ndarray, k: np.ndarray, y: np.ndarray, p: np.ndarray,
               w: np.ndarray, dy: np.ndarray, ym: np.ndarray, prev: np.ndarray,
               cmd: np.ndarray, stage2) -> None:
    """:func:`tick` of every lane l with ``due[l] != 0`` at once, each at its own time
    t (s; a vector of the lanes' times, a float with one lane) and tick ``k[l]``: the
    outputs and the law evaluated for all lanes together, the sensors read lane by lane.
    ``prev[l]`` and ``cmd[l]`` are lane l's rows. w, dy and ym are scratch, overwritten
    in every lane (ym holds y in the lanes not due). Each lane's command is bit for bit
    its run's alone (:func:`tick`)."""
    forces(sys, t, y, p, w, dy, stage2)
    for l in range(due.shape[0]):
        if due[l] != 0.0:
            read_sensors(sys, p, l, int(k[l]), y, w, ym, prev[l])
        else:
            for i in range(ym.shape[0]):
                lset(ym, i, l, lget(y, i, l))
    sensed(sys, t, ym, p, w, dy, stage2)
    for l in range(due.shape[0]):
        if due[l] != 0.0:
            command(sys, p, l, w, dy, cmd[l])
