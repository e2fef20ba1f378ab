"""Metrics of a run: RMS of the force errors (Eq. 19) and joint-angle errors.

The compiled loop sums squares at every output sample (:mod:`exoarm.layout`, the
accumulator); :func:`metrics_from_sums` turns the sums into the values reported. :func:`rms`
is the same definition on stored arrays.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from exoarm import layout as L


def rms(x: np.ndarray, axis: int = 0) -> np.ndarray:
    """Root mean square along ``axis``, Eq. (19): sqrt(mean(x^2))."""
    return np.sqrt(np.mean(np.square(x), axis=axis))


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
    """

    rms_eF: tuple[float, ...]
    rms_eF_all: float
    rms_theta_error: tuple[float, ...]
    final_error: tuple[float, ...]
    peak_error: tuple[float, ...]
    n_samples: int
    rms_eF_steps: tuple[float, ...] | None
    n_step_samples: int

    def to_dict(self) -> dict:
        """Plain-Python dict (JSON-ready)."""
        return asdict(self)


def metrics_from_sums(acc: np.ndarray, n_joints: int, n_cuffs: int) -> Metrics:
    """Build :class:`Metrics` from the accumulator of one run."""
    count = acc[L.ACC_COUNT]
    sums = acc[L.ACC_SUM_EF2:L.ACC_SUM_EF2 + n_cuffs]
    ref_count = acc[L.ACC_REF_COUNT]
    ref = acc[L.ACC_REF_SUM_EF2:L.ACC_REF_SUM_EF2 + n_cuffs]
    all_rms = float(np.sqrt(sums.sum() / (count * n_cuffs))) if n_cuffs else 0.0
    return Metrics(
        rms_eF=tuple(float(v) for v in np.sqrt(sums / count)),
        rms_eF_all=all_rms,
        rms_theta_error=tuple(float(v) for v in np.sqrt(
            acc[L.ACC_SUM_TH2:L.ACC_SUM_TH2 + n_joints] / count)),
        final_error=tuple(float(v) for v in acc[L.ACC_FINAL_ERR:L.ACC_FINAL_ERR + n_joints]),
        peak_error=tuple(float(v) for v in acc[L.ACC_PEAK_ERR:L.ACC_PEAK_ERR + n_joints]),
        n_samples=int(count),
        rms_eF_steps=(tuple(float(v) for v in np.sqrt(ref / ref_count)) if ref_count else None),
        n_step_samples=int(ref_count),
    )


def failed_metrics(n_joints: int, n_cuffs: int) -> Metrics:
    """The metrics of a run that did not finish: +inf everywhere."""
    inf = float("inf")
    return Metrics(rms_eF=(inf,) * n_cuffs, rms_eF_all=inf, rms_theta_error=(inf,) * n_joints,
                   final_error=(inf,) * n_joints, peak_error=(inf,) * n_joints, n_samples=0,
                   rms_eF_steps=None, n_step_samples=0)
