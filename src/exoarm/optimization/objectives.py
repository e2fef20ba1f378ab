"""Objectives of a tuning run, and the variables it tunes.

Objective names (cuffs and joints numbered from 1):

- ``rms_eF<k>``: RMS force error at cuff k, Eq. (19), N (the paper's is ``rms_eF4``);
- ``rms_eF_all``: RMS force error over every cuff, N;
- ``theta_error``: RMS of theta_ds - theta over every joint and sample, rad;
- ``final_error``: largest |theta_ds - theta| at the final time, rad;
- ``rms_F_H<k>``, ``rms_F_H_all``, ``peak_F_H_all``: the wearer's interaction force, N;
- ``energy_all``: the motors' electrical energy, J; ``time_at_limit``: the largest
  fraction of time a motor spends at its voltage limit;
- a weighted sum of these, written ``0.5*rms_eF4 + 2*theta_error``;
- robust terms over the model's uncertain fields (``[[uncertainty]]``): ``p95(rms_eF4)``
  (any ``pNN``), ``median(...)``, ``mean(...)``, ``worst(...)`` of a metric over one
  fixed, seeded sample set, the same for every candidate (common random numbers).

A run that failed (blow-up, step-size collapse) scores +inf.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from exoarm.errors import ModelError
from exoarm.model.components import KINDS, registered
from exoarm.model.params import Model

_TERM = re.compile(r"^\s*(?:([0-9.eE+-]+)\s*\*\s*)?(?:(median|mean|worst|p\d{1,2})\(\s*"
                   r"([A-Za-z_][A-Za-z0-9_]*)\s*\)|([A-Za-z_][A-Za-z0-9_]*))\s*$")


def quantile(values: Any, q: float) -> float:
    """The q-quantile of ``values``, linear between the order statistics at (n - 1) q
    (NumPy's default, as ``exoarm robustness`` reports it), +inf where either of them is
    +inf (a failed run) instead of NumPy's nan."""
    v = np.sort(np.asarray(values, dtype=float))
    h = (len(v) - 1) * q
    lo = int(np.floor(h))
    if h == lo:  # on an order statistic (NumPy would weigh the next one by 0: inf * 0)
        return float(v[lo])
    if np.isinf(v[lo + 1]):
        return float(v[lo + 1])
    return float(np.quantile(v, q))


@dataclass(frozen=True)
class Objective:
    """A weighted sum of named metrics; ``terms`` is ((weight, name), ...)."""

    text: str
    terms: tuple[tuple[float, str], ...]
    aggregates: tuple[str, ...] = ()   # per term, for a robust objective
    samples: int = 64                  # size of the sample set of a robust objective
    seed: int = 0                      # its seed

    @property
    def robust(self) -> bool:
        """Whether the terms are statistics over a sample set of uncertain fields."""
        return bool(self.aggregates)

    def over_samples(self, metrics: list[dict[str, Any] | None]) -> tuple[float, dict]:
        """A robust objective's value from the metrics of each sample (None: failed,
        counted as +inf), and the value of each term."""
        total, parts = 0.0, {}
        for (w, name), agg in zip(self.terms, self.aggregates, strict=True):
            v = np.array([metric_value(m, name) if m is not None else np.inf
                          for m in metrics], dtype=float)
            v = np.where(np.isnan(v), np.inf, v)
            if agg == "median":
                x = float(np.median(v))
            elif agg == "mean":
                x = float(np.mean(v))
            elif agg == "worst":
                x = float(np.max(v))
            else:
                x = quantile(v, int(agg[1:]) / 100)
            parts[f"{agg}({name})"] = x
            total += w * x
        return (float(total) if np.isfinite(total) else float("inf")), parts

    @property
    def metrics(self) -> str:
        """What the runs must report: ``"forces"`` if every term is a force or angle
        error, else ``"all"`` (see :func:`exoarm.simulate_batch`)."""
        full = any(name in _ALL_ONLY or name.startswith("rms_F_H") for _, name in self.terms)
        return "all" if full else "forces"

    def of_metrics(self, metrics: dict[str, Any], status: int = 0) -> float:
        """Objective of one run from its metric dict (as :meth:`Metrics.to_dict`)."""
        if status != 0:
            return float("inf")
        total = 0.0
        for w, name in self.terms:
            total += w * metric_value(metrics, name)
        return float(total) if np.isfinite(total) else float("inf")


def metric_value(metrics: dict[str, Any], name: str) -> float:
    """Value of one named metric (see the module docstring)."""
    if name == "rms_eF_all":
        return float(metrics["rms_eF_all"])
    if name == "theta_error":
        return float(np.sqrt(np.mean(np.square(metrics["rms_theta_error"]))))
    if name == "final_error":
        return float(np.max(np.abs(metrics["final_error"])))
    if name in ("rms_F_H_all", "peak_F_H_all", "energy_all"):
        return float(metrics[name])
    if name == "time_at_limit":
        return float(np.max(metrics["time_at_limit"]))
    m = re.fullmatch(r"(rms_eF|rms_F_H)(\d+)", name)
    if m:
        return float(metrics[m.group(1)][int(m.group(2)) - 1])
    raise KeyError(name)


_ALL_ONLY = ("rms_F_H_all", "peak_F_H_all", "energy_all", "time_at_limit")
_NAMES = ("rms_eF_all", "theta_error", "final_error", *_ALL_ONLY)


def parse_objective(text: str, n_cuffs: int) -> Objective:
    """Parse ``--objective``; raises ModelError naming the bad term."""
    terms, aggregates = [], []
    for part in text.split("+"):
        m = _TERM.match(part)
        if not m:
            raise ModelError(f"--objective {text!r}: cannot read term {part.strip()!r} "
                             "(use NAME, WEIGHT*NAME or p95(NAME) joined by +)")
        weight = float(m.group(1)) if m.group(1) else 1.0
        name = m.group(3) or m.group(4)
        if m.group(2):
            aggregates.append(m.group(2))
        k = re.fullmatch(r"(?:rms_eF|rms_F_H)(\d+)", name)
        if k and not 1 <= int(k.group(1)) <= n_cuffs:
            raise ModelError(f"--objective {text!r}: {name}: the model has cuffs 1..{n_cuffs}")
        if not k and name not in _NAMES:
            raise ModelError(f"--objective {text!r}: unknown metric {name!r} (rms_eF<k>, "
                             f"rms_F_H<k>, {', '.join(_NAMES)})")
        terms.append((weight, name))
    if aggregates and len(aggregates) != len(terms):
        raise ModelError(f"--objective {text!r}: either every term is a statistic over the "
                         "samples (p95(...), median(...)) or none is")
    return Objective(text=text, terms=tuple(terms), aggregates=tuple(aggregates))


@dataclass(frozen=True)
class Variable:
    """A tuned model field and its bounds."""

    path: str
    low: float
    high: float


def declared_bounds(model: Model, path: str) -> tuple[float, float] | None:
    """The tuning bounds a component declares for the parameter at ``path``
    (``controller.H1``, ``cuffs.2.K``), or None."""
    parts = path.split(".")
    section = "human" if parts[0] == "cuffs" else parts[0]
    if section not in KINDS or KINDS[section][0] != section or section == "dynamics":
        return None
    spec = registered(section, getattr(model, section).type)
    param = spec.param(parts[-1]) if spec is not None else None
    return None if param is None or param.tune is None else tuple(param.tune)


def parse_variables(text: str, model: Model | None = None) -> tuple[Variable, ...]:
    """Parse ``--vars controller.H1=1:500,controller.H2=1:500``; with a model, a bare
    ``PATH`` takes the bounds its component declares (``Param(..., tune=(lo, hi))``)."""
    out = []
    for item in text.split(","):
        if model is not None and "=" not in item and item.strip():
            bounds = declared_bounds(model, item.strip())
            if bounds is None:
                raise ModelError(f"--vars {item.strip()!r}: no tuning bounds declared for "
                                 "it; write PATH=LOW:HIGH")
            out.append(Variable(item.strip(), float(bounds[0]), float(bounds[1])))
            continue
        if "=" not in item or ":" not in item.split("=", 1)[1]:
            raise ModelError(f"--vars {item.strip()!r}: expected PATH=LOW:HIGH")
        path, rng = (s.strip() for s in item.split("=", 1))
        lo_s, hi_s = rng.split(":", 1)
        try:
            lo, hi = float(lo_s), float(hi_s)
        except ValueError:
            raise ModelError(f"--vars {item.strip()!r}: bounds must be numbers") from None
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise ModelError(f"--vars {item.strip()!r}: need finite LOW < HIGH")
        out.append(Variable(path, lo, hi))
    if len({v.path for v in out}) != len(out):
        raise ModelError(f"--vars {text!r}: a path appears twice")
    return tuple(out)


def batch_objective(model: Model, variables: Sequence[Variable], objective: Objective,
                    workers: int | None = None, *, client: Any = None) -> BatchObjective:
    """(k, d) points of the variables -> the objective of each (+inf for a failed run),
    through :func:`exoarm.simulate_batches` (all cores), or :func:`exoarm.simulate_batch`
    on ``client``'s Dask cluster; a call's ``progress=`` receives the runs it has
    finished so far.

    A simulation is a deterministic function of its point, so a point met before is
    answered from memory and each new point is simulated once (BCMO clips its moves to
    the box and lands on the same corners again and again).

    The new points of a call are simulated longest first, as far as the work of the
    nearest point simulated before (in the box scaled to unit sides) predicts it, so
    that the batch's last lanes and threads do not wait on one long run. In the paper's
    case a run's evaluations follow H1 closely (correlation 0.99 over 500 random gain
    pairs at 1e-8). The values do not depend on the order.

    Several such objectives answer their points in one batch with
    :func:`evaluate_together`.
    """
    return BatchObjective(model, tuple(variables), objective, workers, client)


class _Plan(NamedTuple):
    keys: list[tuple[float, ...]]   # every point asked for
    new: list[tuple[float, ...]]    # those not met before, longest first
    scaled: np.ndarray              # the new ones in the unit box
    rows: list[dict[str, float]]    # their override rows


class BatchObjective:
    """The batch objective of :func:`batch_objective`: call it with (k, d) points."""

    def __init__(self, model: Model, variables: tuple[Variable, ...], objective: Objective,
                 workers: int | None, client: Any) -> None:
        self.model, self.variables, self.objective = model, variables, objective
        self.workers, self.client = workers, client
        self._seen: dict[tuple[float, ...], float] = {}
        self._low = np.array([v.low for v in variables])
        self._span = np.array([v.high - v.low for v in variables])
        self._done: list[np.ndarray] = []   # simulated points, scaled to the unit box
        self._work: list[np.ndarray] = []   # their evaluations of the right-hand side

    def __call__(self, pts: np.ndarray,
                 progress: Callable[[int], None] | None = None) -> np.ndarray:
        return evaluate_together([(self, pts)], progress=progress)[0]

    def _plan(self, pts: np.ndarray) -> _Plan:
        """The keys of the points, the new ones longest first, scaled, and their rows."""
        keys = [tuple(float(v) for v in x) for x in np.atleast_2d(np.asarray(pts, float))]
        new = list(dict.fromkeys(k for k in keys if k not in self._seen))
        if not new:
            return _Plan(keys, [], np.empty((0, len(self.variables))), [])
        scaled = (np.array(new) - self._low) / self._span
        order = self._longest_first(scaled)
        new, scaled = [new[i] for i in order], scaled[order]
        rows = [{v.path: x for v, x in zip(self.variables, k, strict=True)} for k in new]
        return _Plan(keys, new, scaled, rows)

    def _longest_first(self, x: np.ndarray) -> np.ndarray:
        """The order of the new points x (scaled) by the predicted work, longest first."""
        if not self._done or len(x) < 2:
            return np.arange(len(x))
        from scipy.spatial import cKDTree  # a study's rounds: thousands against 54,000

        nearest = cKDTree(np.concatenate(self._done)).query(x)[1]
        return np.argsort(-np.concatenate(self._work)[nearest], kind="stable")

    def _absorb(self, plan: _Plan, b: Any) -> None:
        """Remember the values and work of the new points of ``plan`` (batch result b)."""
        for k, m, st in zip(plan.new, b.metrics, b.status, strict=True):
            self._seen[k] = self.objective.of_metrics(m.to_dict(), int(st))
        self._done.append(plan.scaled)
        self._work.append(np.asarray(b.nfev, dtype=float))


def evaluate_together(requests: Sequence[tuple[BatchObjective, np.ndarray]], *,
                      progress: Callable[[int], None] | None = None) -> list[np.ndarray]:
    """The values of each objective at its points.

    The new points of all the objectives are simulated in one call of
    :func:`exoarm.simulate_batches` (one per kind of metrics they need), so their rows
    share lanes where their loops agree, with the first objective's ``workers``; with a
    Dask ``client``, one batch per objective. The values are those each objective gives
    alone.

    Parameters
    ----------
    requests : sequence of (BatchObjective, numpy.ndarray)
        Each objective (at most once) and its (k, d) points.
    progress : callable, optional
        Called with the runs finished so far, over all the objectives.

    Returns
    -------
    list of numpy.ndarray
        Per request, the (k,) values (+inf for a failed run).
    """
    if len({id(obj) for obj, _ in requests}) != len(requests):
        raise ValueError("evaluate_together: an objective is asked twice; join its points")
    plans = [obj._plan(pts) for obj, pts in requests]
    todo = [(obj, plan) for (obj, _), plan in zip(requests, plans, strict=True) if plan.new]
    parts = [[(o, p) for o, p in todo if o.client is None and o.objective.metrics == kind]
             for kind in ("forces", "all")]
    parts = [part for part in parts if part] + [[(o, p)] for o, p in todo
                                                if o.client is not None]
    before = 0
    for part in parts:
        def step(k: int, before: int = before) -> None:
            if progress is not None:
                progress(before + k)
        for (o, p), b in zip(part, _simulate(part, step), strict=True):
            o._absorb(p, b)
        before += sum(len(p.rows) for _, p in part)
    return [np.array([obj._seen[k] for k in plan.keys])
            for (obj, _), plan in zip(requests, plans, strict=True)]


def _simulate(part: list[tuple[BatchObjective, _Plan]],
              progress: Callable[[int], None]) -> list[Any]:
    """The batch results of the new rows of ``part``: objectives that agree on their
    metrics and run here (one call), or one objective with a Dask client."""
    from exoarm.simulation.simulate import simulate_batch, simulate_batches

    first = part[0][0]
    if first.client is not None:
        return [simulate_batch(first.model, part[0][1].rows, workers=first.workers,
                               metrics=first.objective.metrics, client=first.client,
                               progress=progress)]
    return simulate_batches([(o.model, p.rows) for o, p in part], workers=first.workers,
                            metrics=first.objective.metrics, progress=progress)
