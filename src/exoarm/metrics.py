"""Metrics of a run: force errors (Eq. 19), interaction forces, tracking, the motors' effort.

The compiled loop sums at every output sample (:mod:`exoarm.layout`, the accumulator);
:func:`metrics_from_sums` turns the sums into the values reported. The functions on
arrays below (:func:`rms`, :func:`settling_time`, ...) are the same definitions on
stored signals, for a user's own traces and for the tests.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from exoarm import layout as L

SETTLING_BAND = L.SETTLING_BAND
LIMIT_FRACTION = L.LIMIT_FRACTION


def rms(x: np.ndarray, axis: int = 0) -> np.ndarray:
    """Root mean square along ``axis``, Eq. (19): sqrt(mean(x^2))."""
    return np.sqrt(np.mean(np.square(x), axis=axis))


def settling_time(t: np.ndarray, x: np.ndarray, target: float, start: float,
                  band: float = SETTLING_BAND) -> float:
    """Time from which x stays within ``band`` |target - start| of target.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times, s.
    x : numpy.ndarray
        The signal at those times (any unit; target and start in the same).
    target, start : float
        The step's end and start values.
    band : float
        Half-width of the band, as a fraction of the step.

    Returns
    -------
    float
        The time (s) of the sample after the last one outside the band: 0.0 if none
        is, inf if the last sample is, nan for a zero step.
    """
    step = target - start
    if step == 0.0:
        return float("nan")
    out = np.flatnonzero(np.abs(x - target) > band * abs(step))
    if out.size == 0:
        return 0.0
    if out[-1] == x.size - 1:
        return float("inf")
    return float(t[out[-1] + 1])


def overshoot(x: np.ndarray, target: float, start: float) -> float:
    """Largest excursion past target, away from start, in percent of the step (>= 0;
    nan for a zero step)."""
    step = target - start
    if step == 0.0:
        return float("nan")
    return float(100.0 * max(0.0, np.max((x - target) * np.sign(step))) / abs(step))


def time_at_limit(U: np.ndarray, Umax: float, fraction: float = LIMIT_FRACTION) -> float:
    """Fraction of the samples with |U| >= ``fraction`` U_max.

    Parameters
    ----------
    U : numpy.ndarray
        Motor voltages at the samples, V.
    Umax : float
        The voltage limit, V.
    fraction : float
        The share of Umax that counts as at the limit.
    """
    return float(np.mean(np.abs(U) >= fraction * Umax))


def integral(t: np.ndarray, x: np.ndarray) -> float:
    """Trapezoidal integral of x over the grid t (s), in x's unit times s."""
    return float(np.trapezoid(x, t))


@dataclass(frozen=True)
class Metrics:
    """Scalar outcomes of one run.

    Attributes
    ----------
    rms_eF : tuple of float
        RMS of e_F at each cuff over the output grid, Eq. (19), N.
    rms_eF_all : float
        RMS of e_F over all cuffs and samples, N.
    rms_theta_error : tuple of float
        RMS of theta_ds - theta per joint over the grid, rad.
    final_error : tuple of float
        theta_ds - theta at the final time, per joint, rad.
    peak_error : tuple of float
        max |theta_ds - theta| over the run, per joint, rad.
    n_samples : int
        Number of grid samples N in Eq. (19).
    rms_eF_steps : tuple of float or None
        RMS of e_F at ode45's own output points (``solver.refine`` per step), N;
        None unless ``solver.refine > 0``.
    n_step_samples : int
        Number of those points.
    rms_F_H, peak_F_H : tuple of float or None
        RMS and peak |F_H| of the interaction (wearer's) force at each cuff, N.
    rms_F_H_all, peak_F_H_all : float or None
        The same over all cuffs, N.
    settling_time : tuple of float or None
        Per joint, time from which theta stays within 2 % of the step theta_ds(T) -
        theta_0 around theta_ds(T), s (inf: not settled by T; nan: no step).
    overshoot : tuple of float or None
        Per joint, the largest excursion past theta_ds(T), in % of the step.
    peak_U : tuple of float or None
        Per joint, max |U|, V.
    time_at_limit : tuple of float or None
        Per joint, fraction of the samples with |U| >= 0.99 U_max.
    energy : tuple of float or None
        Per joint, the motor's electrical energy, the integral of U I dt, J (negative
        where it returns more than it takes).
    energy_all : float or None
        Their sum, J.
    work : tuple of float or None
        Per joint, the motor's mechanical work on the joint, integral of u_M omega dt, J.

    The fields from ``rms_F_H`` on are None for a run with ``metrics="forces"``.
    Integrals are trapezoidal on the output grid.
    """

    rms_eF: tuple[float, ...]
    rms_eF_all: float
    rms_theta_error: tuple[float, ...]
    final_error: tuple[float, ...]
    peak_error: tuple[float, ...]
    n_samples: int
    rms_eF_steps: tuple[float, ...] | None
    n_step_samples: int
    rms_F_H: tuple[float, ...] | None = None
    rms_F_H_all: float | None = None
    peak_F_H: tuple[float, ...] | None = None
    peak_F_H_all: float | None = None
    settling_time: tuple[float, ...] | None = None
    overshoot: tuple[float, ...] | None = None
    peak_U: tuple[float, ...] | None = None
    time_at_limit: tuple[float, ...] | None = None
    energy: tuple[float, ...] | None = None
    energy_all: float | None = None
    work: tuple[float, ...] | None = None

    def to_dict(self) -> dict:
        """Plain-Python dict (JSON-ready): ``dataclasses.asdict``'s, without its deep
        copy (every field is a float, an int, a tuple of floats or None, none mutable;
        the optimizers read one per simulated point)."""
        return {name: getattr(self, name) for name in _FIELDS}


_FIELDS = tuple(f.name for f in fields(Metrics))


def _floats(v: np.ndarray) -> tuple[float, ...]:
    return tuple(float(x) for x in v)


def metrics_from_sums(acc: np.ndarray, n_joints: int, n_cuffs: int, *,
                      span: float | None = None, theta0: np.ndarray | None = None
                      ) -> Metrics:
    """Build :class:`Metrics` from the accumulator of one run.

    Parameters
    ----------
    acc : numpy.ndarray
        (ACC_SIZE,) the sums the integration loop accumulated over the output samples
        (slots named in :mod:`exoarm.layout`, ``ACC_*``).
    n_joints, n_cuffs : int
        The model's joints and cuffs.
    span : float, optional
        The run's duration, s.
    theta0 : numpy.ndarray, optional
        Its initial angles, rad. ``span`` and ``theta0`` are needed for the metrics
        beyond the force and angle errors; without them those are None.
    """
    count = acc[L.ACC_COUNT]
    sums = acc[L.ACC_SUM_EF2:L.ACC_SUM_EF2 + n_cuffs]
    ref_count = acc[L.ACC_REF_COUNT]
    ref = acc[L.ACC_REF_SUM_EF2:L.ACC_REF_SUM_EF2 + n_cuffs]
    all_rms = float(np.sqrt(sums.sum() / (count * n_cuffs))) if n_cuffs else 0.0
    base = Metrics(
        rms_eF=_floats(np.sqrt(sums / count)),
        rms_eF_all=all_rms,
        rms_theta_error=_floats(np.sqrt(acc[L.ACC_SUM_TH2:L.ACC_SUM_TH2 + n_joints] / count)),
        final_error=_floats(acc[L.ACC_FINAL_ERR:L.ACC_FINAL_ERR + n_joints]),
        peak_error=_floats(acc[L.ACC_PEAK_ERR:L.ACC_PEAK_ERR + n_joints]),
        n_samples=int(count),
        rms_eF_steps=(_floats(np.sqrt(ref / ref_count)) if ref_count else None),
        n_step_samples=int(ref_count),
    )
    if span is None or theta0 is None:
        return base

    def joints(start: int) -> np.ndarray:
        return acc[start:start + n_joints]

    def cuffs(start: int) -> np.ndarray:
        return acc[start:start + n_cuffs]

    dt = span / (count - 1) if count > 1 else 0.0
    fh2 = cuffs(L.ACC_SUM_FH2)
    step = joints(L.ACC_TARGET) - np.asarray(theta0, dtype=float)
    last_out = joints(L.ACC_LAST_OUT)
    settle = np.where(last_out < 0.0, 0.0, last_out + dt)
    settle = np.where(last_out >= span - 0.5 * dt, np.inf, settle)
    with np.errstate(divide="ignore", invalid="ignore"):
        over = np.where(step == 0.0, np.nan, 100.0 * joints(L.ACC_OVER) / np.abs(step))
    settle = np.where(step == 0.0, np.nan, settle)
    energy = dt * (joints(L.ACC_SUM_PE) - 0.5 * joints(L.ACC_EDGE_PE))
    work = dt * (joints(L.ACC_SUM_PM) - 0.5 * joints(L.ACC_EDGE_PM))
    return Metrics(**{**base.to_dict(),
                      "rms_F_H": _floats(np.sqrt(fh2 / count)),
                      "rms_F_H_all": (float(np.sqrt(fh2.sum() / (count * n_cuffs)))
                                      if n_cuffs else 0.0),
                      "peak_F_H": _floats(cuffs(L.ACC_PEAK_FH)),
                      "peak_F_H_all": float(cuffs(L.ACC_PEAK_FH).max()) if n_cuffs else 0.0,
                      "settling_time": _floats(settle), "overshoot": _floats(over),
                      "peak_U": _floats(joints(L.ACC_PEAK_U)),
                      "time_at_limit": _floats(joints(L.ACC_AT_LIMIT) / count),
                      "energy": _floats(energy), "energy_all": float(energy.sum()),
                      "work": _floats(work)})


def failed_metrics(n_joints: int, n_cuffs: int) -> Metrics:
    """The metrics of a run that did not finish: +inf everywhere."""
    inf = float("inf")
    return Metrics(rms_eF=(inf,) * n_cuffs, rms_eF_all=inf, rms_theta_error=(inf,) * n_joints,
                   final_error=(inf,) * n_joints, peak_error=(inf,) * n_joints, n_samples=0,
                   rms_eF_steps=None, n_step_samples=0)
