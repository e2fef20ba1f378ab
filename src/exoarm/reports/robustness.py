"""The spread of results under uncertain parameters: ``exoarm robustness``.

The model's ``[[uncertainty]]`` entries (:mod:`exoarm.model.uncertainty`) give one seeded
sample set; every controller runs on the same samples (common random numbers), each
with its gains from the model file or given. Per controller and metric: the median, the
5 % and 95 % quantiles, the worst case and the share of runs that failed (a failed run
is left out of the quantiles and counted apart).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from exoarm.errors import ModelError
from exoarm.model.params import Model
from exoarm.model.uncertainty import sample_model
from exoarm.optimization.objectives import metric_value, quantile
from exoarm.progress import QUIET, Progress
from exoarm.reports.compare import with_controller
from exoarm.resources import require_rows
from exoarm.simulation.cluster import CHUNK
from exoarm.simulation.simulate import simulate_batch

# the metrics reported, by objective name (exoarm.optimization.objectives), larger worse
METRICS = ("rms_eF_all", "rms_F_H_all", "peak_F_H_all", "theta_error", "final_error",
           "time_at_limit", "energy_all")


def metric_names(model: Model) -> tuple[str, ...]:
    """The paper's objective (the last cuff's RMS force error) and :data:`METRICS`."""
    return (f"rms_eF{len(model.cuffs)}", *METRICS) if model.cuffs else METRICS


def robustness(model: Model, controllers: Sequence[str] | None = None, *, samples: int = 256,
               seed: int = 0, gains: Mapping[str, Mapping[str, float]] | None = None,
               workers: int | None = None, client: Any = None, store: Any = None,
               progress: Progress = QUIET, phase: str | None = None) -> dict[str, Any]:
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
    store : path, optional
        SQLite file: each sample's metrics are committed as its chunk of
        :data:`STORE_CHUNK` finishes, and a rerun (or a larger ``samples`` with the same
        seed: a larger set extends a smaller one) simulates only what is missing.
    phase : str, optional
        Name of the progress phases (default ``"robustness k/n"``).

    Returns
    -------
    dict
        JSON-ready: per controller and metric the statistics, and each run's values.
    """
    per = prepare(model, controllers, samples=samples, gains=gains)
    names = list(per)
    rows = sample_model(model, samples, seed)
    out: dict[str, Any] = {"model": model.name, "samples": samples, "seed": seed,
                           "uncertainty": [{"path": u.path, "distribution": u.distribution,
                                            "width": u.width, "relative": u.relative,
                                            "bounds": u.bounds, "nominal": u.nominal}
                                           for u in model.uncertainty],
                           "metrics": list(metric_names(model)), "controllers": {}}
    cl = model.control_loop
    # the noise is seeded from the set's seed too: a store written before is not reused
    noise = {"noise_seeds": "seed, i"} if cl.discrete and cl.noise_std > 0 else {}
    for k, (c, m) in enumerate(per.items(), 1):
        values, status, messages = _run(m, rows, metric_names(model), workers, client, store,
                              {"entries": out["uncertainty"], "seed": seed, **noise},
                              progress, f"{phase or f'robustness {k}/{len(names)}'} ({c})")
        failed = int(np.sum(np.array(status) != 0))
        first = next((i for i, st in enumerate(status) if st != 0), None)
        out["controllers"][c] = {
            "gains": dict(m.controller.params), "failed": failed,
            "failure_rate": failed / samples,
            "first_failure": None if first is None else {"sample": first,
                                                         "message": messages[first]},
            "stats": {name: _stats(v) for name, v in values.items()},
            "values": values,
        }
    return out


def prepare(model: Model, controllers: Sequence[str] | None = None, *, samples: int = 256,
            gains: Mapping[str, Mapping[str, float]] | None = None) -> dict[str, Model]:
    """The checks of :func:`robustness` before anything runs or connects: the model's
    uncertain fields, the sample count, every controller with its gains. Returns each
    controller's model, without the uncertainty (the rows re-validate only the model)."""
    if not model.uncertainty:
        raise ModelError(f"{model.name}: no [[uncertainty]] entries: nothing to sample "
                         "(add them to the model file or with --set 'uncertainty=[...]', "
                         "as exoarm robustness --help shows)")
    if samples < 1:
        raise ModelError(f"--samples: at least 1, got {samples}")
    names = list(controllers or [model.controller.type])
    require_rows(samples * len(names), f"--samples {samples}")
    certain = replace(model, uncertainty=())
    per = {}
    for c in names:
        m = with_controller(certain, c)
        if gains and c in gains:
            m = m.with_overrides({f"controller.{p}": v for p, v in gains[c].items()})
        try:  # each uncertain field must be one of this controller's model too
            m.with_overrides({u.path: u.nominal for u in model.uncertainty})
        except ModelError as exc:
            raise ModelError(f"--controllers {c}: the [[uncertainty]] entries do not fit "
                             f"it: {exc}") from None
        per[c] = m
    return per


STORE_CHUNK = 256  # samples per committed chunk with a store (a last one under
# cluster.CHUNK joins the one before)


def _run(model: Model, rows: list[dict[str, float]], names: Sequence[str],
         workers: int | None, client: Any, store: Any, sampling: dict[str, Any],
         progress: Progress, phase_name: str
         ) -> tuple[dict[str, list[float]], list[int], list[str]]:
    """Each metric's value on each sample (nan where the run failed or the model rejects
    the sample), the statuses and the failures' messages; with a store, only the
    samples it lacks are simulated (its key: the model, the uncertainty entries and the
    seed)."""
    from exoarm.optimization.evaluator import Evaluation
    from exoarm.optimization.store import Store

    n = len(rows)
    values: dict[str, list[float]] = {name: [math.nan] * n for name in names}
    status = [0] * n
    messages = [""] * n
    db = None
    if store is not None:  # the key leaves out the size: a larger set extends it
        db = Store(store, {"study": "robustness", "model": model.to_mapping(), **sampling})
        known = db.load()
        for i, (_, _, metrics, st, msg) in known.items():
            if i < n:
                status[i], messages[i] = st, msg
                for name in names:
                    values[name][i] = metrics["values"][name]
        todo = [i for i in range(n) if i not in known]
    else:
        todo = list(range(n))
    size = STORE_CHUNK if db is not None else max(1, len(todo))
    bounds = [*range(0, len(todo), size), len(todo)]
    if len(bounds) > 2 and bounds[-1] - bounds[-2] < CHUNK:
        del bounds[-2]  # a short last chunk goes with the one before (a cluster's task)
    try:
        with progress.phase(phase_name, len(todo)) as phase:
            for start, end in itertools.pairwise(bounds):
                chunk = todo[start:end]
                b = _batch(model, [rows[i] for i in chunk], workers, client,
                           lambda d, s=start: phase.update(s + d))
                for j, i in enumerate(chunk):
                    status[i], messages[i] = int(b.status[j]), b.messages[j]
                    m = b.metrics[j].to_dict() if b.status[j] == 0 else None
                    for name in names:
                        values[name][i] = metric_value(m, name) if m else math.nan
                    if db is not None:
                        first = values[names[0]][i]
                        db.write(i, Evaluation(
                            x=tuple(rows[i].values()),
                            objective=first if math.isfinite(first) else math.inf,
                            metrics={"values": {name: values[name][i] for name in names}},
                            status=status[i], message=b.messages[j], wall_time=0.0))
    finally:
        if db is not None:
            db.close()
    return values, status, messages


REJECTED = -1  # status of a sample the model rejects (two fields at odds, say)


def _batch(model: Model, rows: list[dict[str, float]], workers: int | None, client: Any,
           progress: Any) -> Any:
    """simulate_batch, with a sample the model rejects failing alone (status -1)."""
    from exoarm.simulation.result import BatchResult

    try:
        return simulate_batch(model, rows, workers=workers, client=client, progress=progress)
    except ModelError as exc:
        if len(rows) == 1:
            n, nc = model.n_joints, len(model.cuffs)
            from exoarm.metrics import failed_metrics

            inf = np.full((1, 1), np.inf)
            return BatchResult(overrides=rows, rms_eF=np.full((1, nc), np.inf),
                               rms_eF_all=inf[0], rms_theta_error=np.full((1, n), np.inf),
                               final_error=np.full((1, n), np.inf),
                               peak_error=np.full((1, n), np.inf),
                               status=np.array([REJECTED]), messages=[str(exc)],
                               nfev=np.zeros(1, np.int64), wall_time=0.0,
                               metrics=[failed_metrics(n, nc)])
    parts = [_batch(model, [r], workers, client, None) for r in rows]
    if progress is not None:
        progress(len(rows))
    return BatchResult.concat(parts)


def _stats(values: Sequence[float]) -> dict[str, float]:
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return {"median": math.nan, "q05": math.nan, "q95": math.nan, "worst": math.nan}
    return {"median": float(np.median(x)), "q05": quantile(x, 0.05),
            "q95": quantile(x, 0.95), "worst": float(np.max(x))}


def table(result: dict[str, Any]) -> list[str]:
    """Markdown: one row per controller and metric, then why the first failed run of each
    controller failed."""
    lines = ["| Controller | Metric | Median | 5 % | 95 % | Worst | Failed |",
             "|---|---|---|---|---|---|---|"]
    for c, e in result["controllers"].items():
        for name, s in e["stats"].items():
            lines.append(f"| {c} | {name} | {s['median']:.4g} | {s['q05']:.4g} | "
                         f"{s['q95']:.4g} | {s['worst']:.4g} | {e['failure_rate']:.1%} |")
    why = [f"- {c}: {e['failed']} of {result['samples']} runs failed; the first, sample "
           f"{e['first_failure']['sample']}: {e['first_failure']['message']}"
           for c, e in result["controllers"].items() if e.get("first_failure")]
    return lines + ([""] + why if why else [])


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
        shown = [k for k, d in enumerate(data) if np.isfinite(d).sum() > 0]
        if shown:  # a controller whose every run failed has no violin
            ax.violinplot([data[k][np.isfinite(data[k])] for k in shown],
                          positions=[k + 1 for k in shown], showmedians=True)
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=8)
        ax.set_title(name, fontsize=9)
        ax.ticklabel_format(axis="y", useOffset=False)  # 3.00003, not 1e-5 + 2.9999
        ax.grid(True, alpha=0.3)
    for ax in axes.ravel()[len(names):]:
        ax.set_visible(False)
    fig.suptitle(f"{result['model']}: {result['samples']} samples of "
                 f"{len(result['uncertainty'])} uncertain field"
                 f"{'s' * (len(result['uncertainty']) != 1)} (seed {result['seed']})",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
