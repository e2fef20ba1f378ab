"""Figures of a tuning run: convergence, and for two variables the objective landscape."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from exoarm.optimization.objectives import Variable


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def convergence_plot(best_per_generation: Sequence[float], path: Path, label: str) -> None:
    """Best objective after initialisation (generation 0) and after each generation."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 3.6))
    ax.plot(range(len(best_per_generation)), best_per_generation, "o-", color="tab:blue")
    ax.set_xlabel("generation")
    ax.set_ylabel(f"best {label}")
    ax.set_title("BCMO convergence", fontsize=10)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def landscape_plot(variables: Sequence[Variable], grid_x: np.ndarray, grid_y: np.ndarray,
                   values: np.ndarray, X: np.ndarray, best: Sequence[float], path: Path,
                   label: str, marks: dict[str, Sequence[float]] | None = None,
                   points_label: str = "evaluated", best_label: str = "best found",
                   title: str = "Objective landscape and BCMO evaluations",
                   point_size: float = 8.0) -> None:
    """Objective over the box (values[i, j] at grid_x[j], grid_y[i]) with the points X
    drawn on it (markers of ``point_size`` points squared) and ``best`` starred. Colours
    span the minimum to the 95th percentile, so that a few very bad corners do not
    flatten the rest."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    finite = np.where(np.isfinite(values), values, np.nan)
    mesh = ax.pcolormesh(grid_x, grid_y, finite, shading="nearest", cmap="viridis",
                         vmin=np.nanmin(finite), vmax=np.nanquantile(finite, 0.95))
    fig.colorbar(mesh, ax=ax, label=label, extend="max")
    ax.scatter(X[:, 0], X[:, 1], s=point_size, c="white", edgecolors="black",
               linewidths=0.4 if point_size < 20 else 1.0, label=f"{points_label} ({len(X)})",
               zorder=3, clip_on=False)
    # above the points and not clipped: a best point on the box's edge (the printed
    # reading's grid minimum is at H1 = 500) was half hidden
    ax.scatter([best[0]], [best[1]], marker="*", s=220, c="red", edgecolors="black",
               label=best_label, zorder=5, clip_on=False)
    for name, pt in (marks or {}).items():
        ax.scatter([pt[0]], [pt[1]], marker="X", s=120, c="orange", edgecolors="black",
                   label=name, zorder=4, clip_on=False)
    ax.set_xlabel(variables[0].path)
    ax.set_ylabel(variables[1].path)
    ax.set_xlim(variables[0].low, variables[0].high)
    ax.set_ylim(variables[1].low, variables[1].high)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
