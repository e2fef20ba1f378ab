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
DRAWN = 50_000     # samples a line is drawn with as they are; longer ones are thinned
BUCKETS = 5_000    # ... to the first, smallest, largest and last sample of each bucket
FILES = {"angles": "fig3_joint_angles.png", "velocities": "fig4_joint_velocities.png",
         "forces": "fig5_interaction_forces.png"}


def thinned(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The samples (t, y) a line is drawn with: all of them up to :data:`DRAWN`; of a
    longer signal, the first and last sample and, in each of :data:`BUCKETS` runs of
    consecutive samples, the smallest and the largest y, in time order.

    Min-max thinning: in each run the line reaches the values it reaches with every
    sample, and a spike of one sample stays; with about 4.5 runs a pixel column (some
    1,100 across at 10 inches and 110 dpi), the figure looks the same. A long run (a
    4,000 s scenario has 4 million samples a signal) draws in seconds and in a small
    part of the memory. A nan in a bucket is kept (np.argmin and np.argmax pick it), so
    a gap stays a gap.
    """
    n = len(t)
    if n <= DRAWN:
        return t, y
    size = n // BUCKETS
    body = y[:size * BUCKETS].reshape(BUCKETS, size)
    start = np.arange(BUCKETS) * size
    lo, hi = start + body.argmin(axis=1), start + body.argmax(axis=1)
    rest = np.arange(size * BUCKETS, n)
    extra = [] if rest.size == 0 else [rest[y[rest].argmin()], rest[y[rest].argmax()]]
    keep = np.unique(np.concatenate([[0, n - 1], lo, hi, extra]).astype(np.int64))
    return t[keep], y[keep]


def _line(ax: Any, t: np.ndarray, y: np.ndarray, **style: Any) -> None:
    """One signal against time on ``ax``, thinned where long (:func:`thinned`)."""
    ax.plot(*thinned(t, y), **style)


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


def plot_result(result: SimulationResult, kind: str = "angles", ax: Any = None) -> Figure:
    """Draw one of the paper's figures.

    Parameters
    ----------
    result : SimulationResult
    kind : {"angles", "velocities", "forces"}
    ax : matplotlib Axes or array of them, optional
        One per joint (angles, velocities) or per cuff (forces).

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
            _line(a, t, result.F_ds[:, c], color="tab:red", lw=1.2, label="desired $F_{ds}$")
            _line(a, t, result.F_ms[:, c], color="tab:blue", lw=0.8, label="measured $F_{ms}$")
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
            _line(a, t, desired[:, j], color="tab:red", ls="--", lw=1.2,
                  label=f"desired ${sym}_{{ds}}$")
            _line(a, t, actual[:, j], color="tab:blue", lw=1.0, label=f"measured ${sym}$")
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
    """Write the three figures as PNG files into ``folder``; returns their paths."""

    return [_save(plot_result(result, kind), Path(folder) / f"{prefix}{FILES[kind]}")
            for kind in KINDS]


OVERLAYS = ("angles", "forces", "voltages")


def plot_overlay(results: Mapping[str, SimulationResult], kind: str = "angles") -> Figure:
    """Several runs of one arm drawn over each other, one colour per run.

    Parameters
    ----------
    results : mapping of label to SimulationResult
        Runs of models with the same joints and cuffs (a comparison's controllers).
    kind : {"angles", "forces", "voltages"}
        Joint angles (rad) with the intended ones dashed, the wearer's cuff forces F_H
        (N), or the motor voltages U (V) with the limits dotted.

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
            _line(axes[i], r.t, signal[:, i], lw=0.9, color=f"C{k}", label=label)
    for i in range(n):
        a = axes[i]
        if kind == "angles":
            _line(a, first.t, first.theta_ds[:, i], color="k", ls="--", lw=1.0,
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
    ``<stem>_forces.png`` and ``<stem>_voltages.png``; returns their paths."""

    return [_save(plot_overlay(results, kind), Path(folder) / f"{stem}_{kind}.png")
            for kind in OVERLAYS]
