"""Is the paper's optimum real? The optimization study of ``exoarm reproduce``.

For each reading of the paper (issue #2's report), at one tolerance:

- RMS(e_F4) on a dense grid over [1, 500]^2 of (H1, H2): its minimum, and the value and
  rank of the paper's (101, 343);
- BCMO with the paper's settings (NP 50, MaxGen 10) over several seeds;
- at the same budget, SciPy's differential evolution, CMA-ES and random search
  (under every reading in the full study, under the first in the short one);
- whether BCMO lands at (101, 343), and whether (101, 343) is the grid optimum.

Simulations run through :func:`exoarm.simulate_batches` (all cores); the seeds of a method
run in lockstep (:func:`exoarm.optimization.lockstep.run_together`), so that their
batches go together.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from exoarm.model.load import load_model
from exoarm.model.params import Model
from exoarm.optimization import baselines
from exoarm.optimization.bcmo import BCMO, run
from exoarm.optimization.lockstep import run_together
from exoarm.optimization.objectives import Variable, batch_objective, parse_objective
from exoarm.progress import QUIET, Progress
from exoarm.resources import require_rows

PAPER_POINT = (101.0, 343.0)
BOX = ((1.0, 500.0), (1.0, 500.0))
NEAR = 25.0  # "lands at (101, 343)": within 25 (5 % of the box) in both gains


@dataclass(frozen=True)
class StudySize:
    """How big the study is."""

    name: str
    grid: int            # grid points per axis
    seeds: int
    np_: int             # BCMO population
    generations: int     # BCMO MaxGen
    T: float | None      # override of scenario.T (None: the paper's 20 s)
    baselines_everywhere: bool = True  # False: the other methods under the first reading only

    @property
    def budget(self) -> int:
        """Evaluations per optimizer run, NP (MaxGen + 1)."""
        return self.np_ * (self.generations + 1)


FULL = StudySize("full", grid=100, seeds=20, np_=50, generations=10, T=None)
SHORT = StudySize("short", grid=30, seeds=2, np_=50, generations=10, T=None,
                  baselines_everywhere=False)
QUICK = StudySize("quick", grid=12, seeds=20, np_=6, generations=2, T=2.0)
SIZES = {"full": FULL, "short": SHORT, "quick": QUICK}
# converged for the objective: at 200 random gain pairs per reading RMS(e_F4) is within
# 6.5e-5 N of RelTol 1e-10 in three readings, 3.2e-3 N in the in-plane + Lagrangian one;
# 1e-6 was off by up to 0.16 N
# (``python -m exoarm.reports.tolerance``; a few grid cells stay sensitive, see README)
STUDY_TOL = {"solver.rtol": 1e-8, "solver.atol": 1e-8}


def objective_batch(model: Model, workers: int | None = None, *, client: Any = None
                    ) -> Callable[..., np.ndarray]:
    """(k, 2) gain pairs -> RMS(e_F4) (N) of each, +inf for a failed run; a call's
    ``progress=`` receives the runs it has finished so far (see :func:`exoarm.simulate_batches`).

    Each distinct pair is simulated once
    (:func:`exoarm.optimization.objectives.batch_objective`): 59 of the 550 points of
    the paper's BCMO run with seed 0 repeat an earlier one, 46 of them (1, 500).
    """
    variables = (Variable("controller.H1", *BOX[0]), Variable("controller.H2", *BOX[1]))
    return batch_objective(model, variables, parse_objective("rms_eF4", len(model.cuffs)),
                           workers, client=client)


def _stats(results: list[Any]) -> dict[str, Any]:
    best = np.array([r.fun for r in results])
    X = np.array([r.x for r in results])
    near = np.all(np.abs(X - np.array(PAPER_POINT)) <= NEAR, axis=1)
    return {"best_median": float(np.median(best)), "best_min": float(best.min()),
            "best_max": float(best.max()),
            "best_q25": float(np.quantile(best, 0.25)), "best_q75": float(np.quantile(best, 0.75)),
            "H1_median": float(np.median(X[:, 0])), "H1_q25": float(np.quantile(X[:, 0], 0.25)),
            "H1_q75": float(np.quantile(X[:, 0], 0.75)),
            "H2_median": float(np.median(X[:, 1])), "H2_q25": float(np.quantile(X[:, 1], 0.25)),
            "H2_q75": float(np.quantile(X[:, 1], 0.75)),
            "near_paper_point": int(near.sum()), "runs": len(results),
            "nfev": int(results[0].nfev), "points": X.tolist(), "values": best.tolist()}


def study_reading(model: Model, size: StudySize, workers: int | None = None, *,
                  with_baselines: bool = True, progress: Progress = QUIET,
                  where: str = "", client: Any = None) -> dict[str, Any]:
    """The whole study for one model (one reading); ``where`` names it in the progress
    phases ("3/4 (as printed)"); ``with_baselines=False`` runs BCMO alone; ``client``
    runs the simulations on its Dask cluster."""
    evaluate = objective_batch(model, workers, client=client)
    methods: dict[str, Callable[[Callable, int], Any]] = {
        "BCMO": lambda f, s: run(BCMO(BOX, np_=size.np_, generations=size.generations,
                                      seed=s), f),
        "differential evolution": lambda f, s: baselines.differential_evolution(
            f, BOX, size.budget, s),
        "CMA-ES": lambda f, s: baselines.cma_es(f, BOX, size.budget, s),
        "random search": lambda f, s: baselines.random_search(f, BOX, size.budget, s),
    }
    if not with_baselines:
        methods = {"BCMO": methods["BCMO"]}
    require_rows(size.grid ** 2 + 1 + len(methods) * size.seeds * size.budget,
                 f"study {size.name!r} (grid {size.grid} x {size.grid}, {size.seeds} seeds)")
    t0 = time.perf_counter()
    g = np.linspace(BOX[0][0], BOX[0][1], size.grid)
    pts = np.array([(h1, h2) for h2 in g for h1 in g])
    with progress.phase(f"grid {where}".strip(), len(pts) + 1) as phase:
        # one batch, the paper's point too
        values = evaluate(np.vstack([pts, PAPER_POINT]), progress=phase.update)
    grid = values[:-1].reshape(size.grid, size.grid)  # grid[i, j] at H1 = g[j], H2 = g[i]
    at_paper = float(values[-1])
    i, j = np.unravel_index(np.nanargmin(np.where(np.isfinite(grid), grid, np.nan)),
                            grid.shape)
    t_grid = time.perf_counter() - t0
    t1 = time.perf_counter()
    # every seed of every method in lockstep: their batches pool into one
    jobs = [lambda f, s=s, fn=fn: fn(f, s) for fn in methods.values() for s in range(size.seeds)]
    with progress.phase(f"optimizers {where}".strip(), len(jobs) * size.budget,
                        "evaluations") as phase:
        results = run_together(jobs, evaluate, on_batch=phase.advance)
    out = {name: _stats(results[k * size.seeds:(k + 1) * size.seeds])
           for k, name in enumerate(methods)}
    times = {"optimizers": time.perf_counter() - t1}
    finite = grid[np.isfinite(grid)]
    return {
        "grid_n": size.grid, "grid_axis": g.tolist(), "grid": grid.tolist(),
        "grid_min": float(grid[i, j]), "grid_argmin": [float(g[j]), float(g[i])],
        "at_paper_point": at_paper,
        "paper_point_rank": int(np.sum(finite < at_paper)) + 1, "grid_size": int(grid.size),
        "grid_failed": int(np.sum(~np.isfinite(grid))),
        "methods": out, "seconds": {"grid": t_grid, **times},
    }


def run_study(model_name: str, readings: list[Any], size: StudySize,
              workers: int | None = None, progress: Progress = QUIET, client: Any = None
              ) -> dict[str, Any]:
    """The study under each reading (on ``client``'s Dask cluster if given); returns a
    JSON-ready dict."""
    res: dict[str, Any] = {"size": asdict(size), "tolerance": STUDY_TOL,
                           "paper_point": PAPER_POINT, "near": NEAR, "readings": {}}
    for k, rd in enumerate(readings, 1):
        overrides: dict[str, Any] = {**rd.overrides, **STUDY_TOL}
        if size.T is not None:
            overrides["scenario.T"] = size.T
        model = load_model(model_name, overrides)
        res["readings"][rd.key] = {"label": rd.label, **study_reading(
            model, size, workers, with_baselines=size.baselines_everywhere or k == 1,
            progress=progress, where=f"{k}/{len(readings)} ({rd.key})", client=client)}
    return res


def study_table(study: dict[str, Any]) -> list[str]:
    """Markdown: the second table of the report, and one sentence per reading."""
    size = study["size"]
    lines = [
        "| Reading | Grid minimum of RMS(e_F4) | RMS(e_F4) at (101, 343) | Method "
        f"({size['seeds']} seeds, {size['np_'] * (size['generations'] + 1)} evaluations each) "
        "| Best RMS(e_F4): median [min, max] | Where: median H1 [IQR], H2 [IQR] "
        f"| Runs within ±{study['near']:g} of (101, 343) |",
        "|---|---|---|---|---|---|---|",
    ]
    sentences = []
    for rd in study["readings"].values():
        first = True
        for name, m in rd["methods"].items():
            lead = (f"| {rd['label']} | {rd['grid_min']:.4f} N at "
                    f"({rd['grid_argmin'][0]:.0f}, {rd['grid_argmin'][1]:.0f}) | "
                    f"{rd['at_paper_point']:.4f} N (rank {rd['paper_point_rank']} of "
                    f"{rd['grid_size']}) " if first else "| | | ")
            first = False
            lines.append(
                f"{lead}| {name} | {m['best_median']:.4f} [{m['best_min']:.4f}, "
                f"{m['best_max']:.4f}] | {m['H1_median']:.0f} [{m['H1_q25']:.0f}, "
                f"{m['H1_q75']:.0f}], {m['H2_median']:.0f} [{m['H2_q25']:.0f}, "
                f"{m['H2_q75']:.0f}] | {m['near_paper_point']} of {m['runs']} |")
        b = rd["methods"]["BCMO"]
        finds = "finds" if b["near_paper_point"] > b["runs"] / 2 else "does not find"
        is_opt = (rd["paper_point_rank"] <= max(1, rd["grid_size"] // 100))
        sentences.append(
            f"- **{rd['label']}**: BCMO {finds} (101, 343) ({b['near_paper_point']} of "
            f"{b['runs']} seeds land within ±{study['near']:g}; its median best point is "
            f"({b['H1_median']:.0f}, {b['H2_median']:.0f})). (101, 343) "
            + ("is" if is_opt else "is not")
            + f" the grid optimum: RMS(e_F4) there is {rd['at_paper_point']:.4f} N, rank "
            f"{rd['paper_point_rank']} of {rd['grid_size']}, against a grid minimum of "
            f"{rd['grid_min']:.4f} N at ({rd['grid_argmin'][0]:.0f}, "
            f"{rd['grid_argmin'][1]:.0f}).")
    return lines + [""] + sentences


def landscape_figure(rd: dict[str, Any], path: Any) -> None:
    """The grid of one reading with the BCMO best points and the paper's point."""
    from exoarm.optimization.plots import landscape_plot

    g = np.array(rd["grid_axis"])
    pts = np.array(rd["methods"]["BCMO"]["points"])
    variables = (Variable("controller.H1", *BOX[0]), Variable("controller.H2", *BOX[1]))
    landscape_plot(variables, g, g, np.array(rd["grid"]), pts, rd["grid_argmin"], path,
                   "RMS(e_F4) (N)", marks={"paper (101, 343)": PAPER_POINT},
                   points_label="BCMO best point of each seed", best_label="grid minimum",
                   title=f"RMS(e_F4) over the gains: {rd['label']}",
                   point_size=60.0)  # a few points: large enough to find on the valley
