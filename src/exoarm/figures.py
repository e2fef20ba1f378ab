"""The paper's figures from a :class:`~exoarm.simulation.result.SimulationResult`.

Fig. 3: joint angles against the desired angles; Fig. 4: joint speeds against the desired
speeds; Fig. 5: desired against measured interaction force at each cuff. And overlays
of several runs (a comparison of controllers): angles, cuff forces, motor voltages.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from exoarm.simulation.result import SimulationResult

KINDS = ("angles", "velocities", "forces")
DRAWN = 50_000     # samples a saved figure's line is drawn with as they are; longer ones
BUCKETS = 5_000    # are thinned to the first, last, smallest, largest of each of these runs
FILES = {"angles": "fig3_joint_angles.png", "velocities": "fig4_joint_velocities.png",
         "forces": "fig5_interaction_forces.png"}


def thinned(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The samples (t, y) of a 1-D signal that a saved figure draws: all of them up to
    :data:`DRAWN`; of a longer signal, in each of :data:`BUCKETS` runs of consecutive
    samples (of equal length to within one), the first, the last, the smallest and the
    largest, and the first nan if the run has one, in time order.

    This is M4 thinning: in each run the line reaches the values it reaches with every
    sample and joins the runs as the full line does, and a spike of one sample stays;
    with about 4.5 runs a pixel column (some 1,100 across at 10 inches and 110 dpi),
    the figure looks the same. A long run (a 4,000 s scenario has 4 million samples a
    signal) draws in seconds and in a small part of the memory. A nan stays a gap.
    """
    n = len(t)
    if n <= DRAWN:
        return t, y
    edges = np.arange(BUCKETS + 1) * n // BUCKETS
    first, last = edges[:-1], edges[1:] - 1
    # each run as a row, a short one padded with its own last sample
    rows = np.minimum(first[:, None] + np.arange(n // BUCKETS + 1)[None, :], last[:, None])
    vals = y[rows]
    gap = np.isnan(vals)
    lo = np.where(gap, np.inf, vals).argmin(axis=1)
    hi = np.where(gap, -np.inf, vals).argmax(axis=1)
    nan = gap.argmax(axis=1)
    picked = [first, last, rows[np.arange(BUCKETS), lo], rows[np.arange(BUCKETS), hi],
              rows[np.arange(BUCKETS), nan][gap.any(axis=1)]]
    keep = np.unique(np.concatenate(picked))
    return t[keep], y[keep]


def _line(ax: Any, t: np.ndarray, y: np.ndarray, thin: bool, **style: Any) -> None:
    """One signal against time on ``ax``, thinned where long if ``thin``
    (:func:`thinned`)."""
    ax.plot(*(thinned(t, y) if thin else (t, y)), **style)


def _grid(count: int, ax: Any) -> tuple[Figure, np.ndarray]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    if ax is not None:
        axes = np.atleast_1d(ax).ravel()
        if axes.size < count:
            raise ValueError(f"plot needs {count} axes, got {axes.size}")
        return axes[0].figure, axes
    cols = 2 if count > 1 else 1
    rows = int(np.ceil(count / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(10, 2.6 * rows + 0.6), sharex=True,
                             squeeze=False)
    for extra in axes.ravel()[count:]:
        extra.set_visible(False)
    return fig, axes.ravel()


def _finish(axes: np.ndarray, n: int, legend_size: int) -> None:
    """Grid on the n panels in use, time labels on the bottom row, a legend on the first."""
    for a in axes[:n]:
        a.grid(True, alpha=0.3)
    for a in axes[max(0, n - 2):n]:
        a.set_xlabel("time t (s)")
    axes[0].legend(loc="best", fontsize=legend_size)


def _save(fig: Figure, path: Path) -> Path:
    """Write fig as a PNG at path and free it."""
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_result(result: SimulationResult, kind: str = "angles", ax: Any = None, *,
                thin: bool = False) -> Figure:
    """Draw one of the paper's figures.

    Parameters
    ----------
    result : SimulationResult
    kind : {"angles", "velocities", "forces"}
    ax : matplotlib Axes or array of them, optional
        One per joint (angles, velocities) or per cuff (forces).
    thin : bool
        Draw a signal of more than :data:`DRAWN` samples thinned (:func:`thinned`), as
        the saved figures do; off by default, so that a zoom shows every sample.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    t = result.t
    if kind == "forces":
        n = result.F_ds.shape[1]
        fig, axes = _grid(n, ax)
        for c in range(n):
            a = axes[c]
            _line(a, t, result.F_ds[:, c], thin, color="tab:red", lw=1.2, label="desired $F_{ds}$")
            _line(a, t, result.F_ms[:, c], thin, color="tab:blue", lw=0.8,
                  label="measured $F_{ms}$")
            a.set_ylabel(f"link {result.model.cuffs[c].link} force (N)")
            a.set_title(f"cuff {c + 1}: RMS($e_F$) = {result.metrics.rms_eF[c]:.3f} N",
                        fontsize=9)
        title = "Desired and measured interaction forces (paper Fig. 5)"
    else:
        n = result.theta.shape[1]
        fig, axes = _grid(n, ax)
        actual = result.theta if kind == "angles" else result.omega
        desired = result.theta_ds if kind == "angles" else result.omega_ds
        sym, unit = ((r"\theta", "rad") if kind == "angles" else (r"\omega", "rad/s"))
        for j in range(n):
            a = axes[j]
            _line(a, t, desired[:, j], thin, color="tab:red", ls="--", lw=1.2,
                  label=f"desired ${sym}_{{ds}}$")
            _line(a, t, actual[:, j], thin, color="tab:blue", lw=1.0, label=f"measured ${sym}$")
            a.set_ylabel(f"${sym}_{j + 1}$ ({unit})")
        title = ("Joint angles (paper Fig. 3)" if kind == "angles"
                 else "Joint angular velocities (paper Fig. 4)")
    _finish(axes, n, 8)
    if ax is None:
        m = result.model
        fig.suptitle(f"{title}\n{m.name}, dynamics {m.variant}, {m.solver.method} "
                     f"rtol {m.solver.rtol:g}", fontsize=10)
        fig.tight_layout()
    return fig


def save_figures(result: SimulationResult, folder: Path, prefix: str = "") -> list[Path]:
    """Write the three figures as PNG files into ``folder`` (long signals thinned:
    :func:`thinned`); returns their paths."""
    return [_save(plot_result(result, kind, thin=True), Path(folder) / f"{prefix}{FILES[kind]}")
            for kind in KINDS]


OVERLAYS = ("angles", "forces", "voltages")


def plot_overlay(results: Mapping[str, SimulationResult], kind: str = "angles", *,
                 thin: bool = False) -> Figure:
    """Several runs of one arm drawn over each other, one colour per run.

    Parameters
    ----------
    results : mapping of label to SimulationResult
        Runs of models with the same joints and cuffs (a comparison's controllers).
    kind : {"angles", "forces", "voltages"}
        Joint angles (rad) with the intended ones dashed, the wearer's cuff forces F_H
        (N), or the motor voltages U (V) with the limits dotted.
    thin : bool
        Draw signals of more than :data:`DRAWN` samples thinned (:func:`thinned`), as
        the saved overlays do.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if kind not in OVERLAYS:
        raise ValueError(f"kind must be one of {', '.join(OVERLAYS)}, got {kind!r}")
    first = next(iter(results.values()))
    n = first.F_H.shape[1] if kind == "forces" else first.theta.shape[1]
    fig, axes = _grid(n, None)
    for k, (label, r) in enumerate(results.items()):
        signal = {"angles": r.theta, "forces": r.F_H, "voltages": r.U_s}[kind]
        for i in range(n):
            _line(axes[i], r.t, signal[:, i], thin, lw=0.9, color=f"C{k}", label=label)
    for i in range(n):
        a = axes[i]
        if kind == "angles":
            _line(a, first.t, first.theta_ds[:, i], thin, color="k", ls="--", lw=1.0,
                  label="intended")
            a.set_ylabel(rf"$\theta_{i + 1}$ (rad)")
        elif kind == "forces":
            a.set_ylabel(f"cuff {i + 1} $F_H$ (N)")
        else:
            umax = first.model.motors.Umax[i]
            for sign in (-1, 1):
                a.axhline(sign * umax, color="k", ls=":", lw=0.8)
            a.set_ylabel(f"$U_{i + 1}$ (V)")
    _finish(axes, n, 7)
    title = {"angles": "Joint angles", "forces": "Interaction forces at the cuffs",
             "voltages": "Motor voltages"}[kind]
    fig.suptitle(f"{title}: {first.model.name}, {first.model.scenario.intent.type} "
                 "scenario", fontsize=10)
    fig.tight_layout()
    return fig


def save_overlays(results: Mapping[str, SimulationResult], folder: Path,
                  stem: str = "compare") -> list[Path]:
    """Write the three overlays into ``folder`` as ``<stem>_angles.png``,
    ``<stem>_forces.png`` and ``<stem>_voltages.png`` (long signals thinned:
    :func:`thinned`); returns their paths."""

    return [_save(plot_overlay(results, kind, thin=True), Path(folder) / f"{stem}_{kind}.png")
            for kind in OVERLAYS]
