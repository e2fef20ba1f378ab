"""The spread of results under uncertain parameters: ``exoarm robustness``.

The model's ``[[uncertainty]]`` entries (:mod:`exoarm.model.uncertainty`) give one seeded
sample set; every controller runs on the same samples (common random numbers), each
with its gains from the model file or given. Per controller and metric: the median, the
5 % and 95 % quantiles, the worst case and the share of runs that failed (a failed run
is left out of the quantiles and counted apart).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from exoarm.errors import ModelError
from exoarm.model.params import Model
from exoarm.model.uncertainty import sample
from exoarm.optimization.objectives import metric_value
from exoarm.progress import QUIET, Progress
from exoarm.reports.compare import with_controller
from exoarm.resources import require_rows
from exoarm.simulation.simulate import simulate_batch

# the metrics reported, by objective name (exoarm.optimization.objectives), larger worse
METRICS = ("rms_eF_all", "rms_F_H_all", "peak_F_H_all", "theta_error", "final_error",
           "time_at_limit", "energy_all")


def metric_names(model: Model) -> tuple[str, ...]:
    """The paper's objective (the last cuff's RMS force error) and :data:`METRICS`."""
    return (f"rms_eF{len(model.cuffs)}", *METRICS) if model.cuffs else METRICS


def robustness(model: Model, controllers: Sequence[str] | None = None, *, samples: int = 256,
               seed: int = 0, gains: Mapping[str, Mapping[str, float]] | None = None,
               workers: int | None = None, client: Any = None, progress: Progress = QUIET
               ) -> dict[str, Any]:
    """Every controller on one seeded sample set of the model's uncertain fields.

    Parameters
    ----------
    model : Model
        With ``[[uncertainty]]`` entries.
    controllers : sequence of str, optional
        Controller types; default the model's own.
    samples : int
        Size of the sample set.
    seed : int
        Seed of the sample set.
    gains : mapping, optional
        Per controller type, parameter -> value (default: the model's or the type's).
    client : dask.distributed.Client, optional
        Run the samples on that cluster (the same numbers as locally).

    Returns
    -------
    dict
        JSON-ready: per controller and metric the statistics, and each run's values.
    """
    if not model.uncertainty:
        raise ModelError(f"{model.name}: no [[uncertainty]] entries: nothing to sample")
    if samples < 1:
        raise ModelError(f"--samples: at least 1, got {samples}")
    names = list(controllers or [model.controller.type])
    require_rows(samples * len(names), f"--samples {samples}")
    rows = sample(model.uncertainty, samples, seed)
    certain = replace(model, uncertainty=())  # rows re-validate only the model itself
    out: dict[str, Any] = {"model": model.name, "samples": samples, "seed": seed,
                           "uncertainty": [{"path": u.path, "distribution": u.distribution,
                                            "width": u.width, "relative": u.relative,
                                            "bounds": u.bounds, "nominal": u.nominal}
                                           for u in model.uncertainty],
                           "metrics": list(metric_names(model)), "controllers": {}}
    for k, c in enumerate(names, 1):
        m = with_controller(certain, c)
        if gains and c in gains:
            m = m.with_overrides({f"controller.{p}": v for p, v in gains[c].items()})
        with progress.phase(f"robustness {k}/{len(names)} ({c})", samples) as phase:
            b = simulate_batch(m, rows, workers=workers, client=client,
                               progress=phase.update)
        values = {name: [metric_value(b.metrics[i].to_dict(), name) if b.status[i] == 0
                         else math.nan for i in range(samples)]
                  for name in metric_names(model)}
        failed = int(np.sum(b.status != 0))
        out["controllers"][c] = {
            "gains": dict(m.controller.params), "failed": failed,
            "failure_rate": failed / samples,
            "stats": {name: _stats(v) for name, v in values.items()},
            "values": values,
        }
    return out


def _stats(values: Sequence[float]) -> dict[str, float]:
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return {"median": math.nan, "q05": math.nan, "q95": math.nan, "worst": math.nan}
    return {"median": float(np.median(x)), "q05": float(np.quantile(x, 0.05)),
            "q95": float(np.quantile(x, 0.95)), "worst": float(np.max(x))}


def table(result: dict[str, Any]) -> list[str]:
    """Markdown: one row per controller and metric."""
    lines = ["| Controller | Metric | Median | 5 % | 95 % | Worst | Failed |",
             "|---|---|---|---|---|---|---|"]
    for c, e in result["controllers"].items():
        for name, s in e["stats"].items():
            lines.append(f"| {c} | {name} | {s['median']:.4g} | {s['q05']:.4g} | "
                         f"{s['q95']:.4g} | {s['worst']:.4g} | {e['failure_rate']:.1%} |")
    return lines


def violin_figure(result: dict[str, Any], path: Any) -> None:
    """One panel per metric, one violin per controller."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    names = result["metrics"]
    cols = 2
    rows = int(np.ceil(len(names) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(10, 2.4 * rows + 0.6), squeeze=False)
    labels = list(result["controllers"])
    for ax, name in zip(axes.ravel(), names, strict=False):
        data = [np.asarray(result["controllers"][c]["values"][name], dtype=float)
                for c in labels]
        data = [d[np.isfinite(d)] if np.isfinite(d).any() else np.array([np.nan])
                for d in data]
        ax.violinplot(data, showmedians=True)
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=8)
        ax.set_title(name, fontsize=9)
        ax.grid(True, alpha=0.3)
    for ax in axes.ravel()[len(names):]:
        ax.set_visible(False)
    fig.suptitle(f"{result['model']}: {result['samples']} samples of "
                 f"{len(result['uncertainty'])} uncertain fields (seed {result['seed']})",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
