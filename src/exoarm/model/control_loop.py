"""The ``[control_loop]`` block: the controller as it runs on hardware.

Absent, or without ``rate_hz``, the controller acts in continuous time on exact
measurements, as in the paper. With ``rate_hz`` it runs at ticks ``t_k = k / rate_hz``:
at each tick it reads the sensors (the force sensor with bias, Gaussian noise and an
ADC; the joint encoders), evaluates its law, and the command it computes is applied
``delay_samples`` ticks later and held (zero-order hold) until the next command. The
integrator steps onto every tick, so no step straddles a change of the command.

Fields (all optional; units SI):

``rate_hz``
    Loop rate, Hz (> 0).
``delay_samples``
    Ticks between reading the sensors and applying the command they give (0: the same
    tick), an integer >= 0, shorter than the run.
``noise_std``, ``bias``
    Standard deviation of the force sensor's white Gaussian noise (N, >= 0) and its
    constant offset (N), added to the sensor's reading F_ms of Eq. (10).
``adc_bits``, ``adc_range``
    The force ADC: a mid-tread quantizer with ``2**adc_bits`` codes over
    ``[-adc_range, adc_range)`` N (step ``2 adc_range / 2**adc_bits``), clipping outside.
    Both or neither.
``counts_per_rev``
    Joint encoder resolution: angles are read as ``q round(theta / q)`` with ``q = 2 pi /
    counts_per_rev``, and speeds as the backward difference of two readings (0 at the
    first tick).
``seed``
    Seed of the sensor noise (an integer in [0, 2**53)); the noise of a run depends on
    the seed, the tick and the cuff only, so it is the same alone, in a batch or in any
    SIMD lane.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

KEYS = ("rate_hz", "delay_samples", "noise_std", "bias", "adc_bits", "adc_range",
        "counts_per_rev", "seed")
MAX_DELAY = 100_000          # ticks; the delay line is allocated per SIMD lane
MAX_SEED = 2**53             # seeds travel as float64 in the packed vector


@dataclass(frozen=True)
class ControlLoop:
    """The sampled control loop and its sensors (see the module docstring).

    Attributes
    ----------
    rate_hz : float or None
        Loop rate, Hz; None for the continuous-time controller.
    delay_samples : int
        Delay of the command, ticks.
    noise_std, bias : float
        Force sensor noise (standard deviation) and offset, N.
    adc_bits : int or None
        Force ADC resolution, bits (None: no quantization).
    adc_range : float or None
        Force ADC full scale: readings lie in [-adc_range, adc_range), N.
    counts_per_rev : int or None
        Encoder counts per joint revolution (None: exact angles and speeds).
    seed : int
        Seed of the sensor noise.
    """

    rate_hz: float | None = None
    delay_samples: int = 0
    noise_std: float = 0.0
    bias: float = 0.0
    adc_bits: int | None = None
    adc_range: float | None = None
    counts_per_rev: int | None = None
    seed: int = 0

    @property
    def discrete(self) -> bool:
        """Whether the controller runs at ticks (``rate_hz`` is set)."""
        return self.rate_hz is not None

    def to_mapping(self) -> dict[str, Any]:
        """The non-default fields, as in a model file."""
        default = ControlLoop()
        return {f.name: getattr(self, f.name) for f in fields(self)
                if getattr(self, f.name) != getattr(default, f.name)}


def parse_control_loop(ck: Any, raw: Mapping[str, Any], T: float,
                       max_steps: int) -> ControlLoop:
    """Validate the ``[control_loop]`` table against the run (``scenario.T``, s) and the
    step budget; ``ck`` is the model's :class:`~exoarm.model.schema.Checker`."""
    raw = ck.table(raw, "control_loop", set(KEYS))
    if not raw:
        return ControlLoop()
    rate = raw.get("rate_hz")
    if rate is None:
        extra = sorted(raw)
        raise ck.fail(f"control_loop.{extra[0]}", "needs control_loop.rate_hz (the sensors "
                      "are read and the command is updated at the loop's ticks)")
    rate = ck.positive(rate, "control_loop.rate_hz")
    ticks = T * rate
    if ticks > max_steps:
        raise ck.fail("control_loop.rate_hz", f"{rate:g} Hz over scenario.T = {T:g} s is "
                      f"{ticks:.4g} ticks, more than solver.max_steps = {max_steps} (every "
                      "tick ends a step)")
    delay = ck.integer(raw.get("delay_samples", 0), "control_loop.delay_samples", 0,
                       MAX_DELAY)
    if delay / rate >= T:
        raise ck.fail("control_loop.delay_samples", f"{delay} samples at {rate:g} Hz "
                      f"({delay / rate:g} s) is not shorter than the run (scenario.T = "
                      f"{T:g} s)")
    bits, full = raw.get("adc_bits"), raw.get("adc_range")
    if (bits is None) != (full is None):
        given, missing = ("adc_bits", "adc_range") if full is None else ("adc_range",
                                                                         "adc_bits")
        raise ck.fail(f"control_loop.{given}", f"needs control_loop.{missing} too (an ADC "
                      "has a resolution and a range)")
    counts = raw.get("counts_per_rev")
    return ControlLoop(
        rate_hz=rate, delay_samples=delay,
        noise_std=ck.nonnegative(raw.get("noise_std", 0.0), "control_loop.noise_std"),
        bias=ck.number(raw.get("bias", 0.0), "control_loop.bias"),
        adc_bits=None if bits is None else ck.integer(bits, "control_loop.adc_bits", 1, 32),
        adc_range=None if full is None else ck.positive(full, "control_loop.adc_range"),
        counts_per_rev=None if counts is None else ck.integer(
            counts, "control_loop.counts_per_rev", 1, 2**40),
        seed=ck.integer(raw.get("seed", 0), "control_loop.seed", 0, MAX_SEED - 1))
