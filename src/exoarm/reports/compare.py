"""Controllers side by side: the same arm, wearer, scenario and objective for each.

:func:`compare` runs each controller with its shipped gains or, with ``tune=True``, with
the gains BCMO finds for the objective within the budget (CMA-ES runs beside it on the
same budget, and its best is reported next to BCMO's). Every tuning run of every
controller goes in lockstep (:func:`exoarm.optimization.lockstep.run_together`), so
their batches pool. The result is a JSON-ready dict; :func:`table` renders it as
markdown and :func:`exoarm.figures.save_overlays` draws the runs over each other.

Fairness: one objective, one evaluation budget, one optimizer seed and the tuning
bounds each controller declares beside its parameters; every law drives the same motors
under the same voltage limit (torque laws through the motors' inverse static model).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from exoarm.errors import ModelError
from exoarm.model.components import registered, types_of
from exoarm.model.params import Model
from exoarm.optimization import baselines
from exoarm.optimization.bcmo import BCMO, run
from exoarm.optimization.lockstep import run_together
from exoarm.optimization.objectives import (
    Objective,
    Variable,
    batch_objective,
    evaluate_together,
    parse_objective,
)
from exoarm.progress import QUIET, Progress
from exoarm.resources import require_rows
from exoarm.simulation.result import SimulationResult
from exoarm.simulation.simulate import require_outputs, simulate_many

LIBRARY = ("hybrid", "force-velocity", "pd-gravity", "impedance", "transparent", "admittance")
SCENARIOS = ("step", "minimum-jerk", "sinusoid")
NP = 50             # BCMO population, the paper's
REACH = 2.0         # s, duration of the minimum-jerk reach made from a step
SWING = 0.25        # Hz, frequency of the sinusoid made from a step
METHODS = ("BCMO", "CMA-ES")


def with_controller(model: Model, name: str) -> Model:
    """The model driven by controller type ``name`` (its shipped gains unless the model
    already has that type)."""
    if model.controller.type == name:
        return model
    if registered("controller", name) is None:
        raise ModelError(f"--controllers: unknown controller type {name!r} (types: "
                         f"{', '.join(types_of('controller'))})")
    return model.with_overrides({"controller.type": name})


def with_scenario(model: Model, name: str | None) -> Model:
    """The model's step scenario as scenario ``name``: a minimum-jerk reach to the same
    angles over :data:`REACH` s, or a sinusoid between the start and those angles at
    :data:`SWING` Hz, starting at rest (None or the model's own type: unchanged)."""
    intent = model.scenario.intent
    if name is None or name == intent.type:
        return model
    if name not in SCENARIOS:
        raise ModelError(f"--scenario: unknown scenario {name!r} ({', '.join(SCENARIOS)})")
    if intent.type != "step":
        raise ModelError(f"--scenario {name}: made from a step scenario, and this model's "
                         f"is {intent.type!r}; set scenario.type and its fields instead")
    start = np.array(model.scenario.theta0)
    target = np.array(intent.params["theta_ds"])
    if name == "minimum-jerk":
        return model.with_overrides({"scenario.type": name, "scenario.target": list(target),
                                     "scenario.duration": REACH})
    return model.with_overrides({"scenario.type": name,
                                 "scenario.center": list((start + target) / 2),
                                 "scenario.amplitude": list((target - start) / 2),
                                 "scenario.frequency": SWING,
                                 "scenario.phase": [-math.pi / 2] * model.n_joints})


def tuned_variables(model: Model) -> tuple[Variable, ...]:
    """Every parameter of the model's controller, within its declared tuning bounds."""
    spec = registered("controller", model.controller.type)
    out = tuple(Variable(f"controller.{p.name}", *p.tune) for p in spec.params
                if p.per == "scalar" and p.tune is not None)
    if not out:
        raise ModelError(f"controller type {spec.name!r} declares no tuning bounds")
    return out


def tune_many(problems: Sequence[tuple[dict[str, Model], Objective]], budget: int, seed: int,
              workers: int | None = None, progress: Progress = QUIET,
              phase_name: str = "tuning", methods: Sequence[str] = METHODS,
              client: Any = None) -> list[dict[str, dict[str, Any]]]:
    """The ``methods`` (BCMO, CMA-ES) for every controller of several comparisons.

    Every tuning run of every comparison goes in lockstep, and the points of one round
    are simulated in one call (:func:`exoarm.optimization.objectives.evaluate_together`),
    so that rows of comparisons whose loops agree share lanes and small batches run side
    by side. Each comparison's result is the one it gets tuned alone.

    Parameters
    ----------
    problems : sequence of (dict of Model, Objective)
        Each comparison's models by controller type, and its objective.
    budget : int
        Evaluations per tuning run (BCMO: NP 50, ``budget / 50 - 1`` generations).
    seed : int
        Seed of both optimizers.
    workers : int, optional
        Threads of the simulations; default all cores.
    progress : Progress
        Shows one phase, ``phase_name``, over the evaluations of all the tunings.
    methods : sequence of str
        Which of :data:`METHODS` tune.
    client : dask.distributed.Client, optional
        Run the simulations on this Dask cluster (the same numbers, bit for bit).

    Returns
    -------
    list of dict
        Per comparison, per controller and method: the best gains, their objective value
        and the evaluations spent.
    """
    if not methods or any(m not in METHODS for m in methods):
        raise ValueError(f"methods: some of {METHODS}, got {methods!r}")
    generations = max(1, budget // NP - 1)
    names = [(i, c) for i, (models, _) in enumerate(problems) for c in models]
    variables = [tuned_variables(problems[i][0][c]) for i, c in names]
    objectives = [batch_objective(problems[i][0][c], v, problems[i][1], workers, client=client)
                  for (i, c), v in zip(names, variables, strict=True)]
    width = 1 + max(len(v) for v in variables)

    def tagged(k: int, f: Callable) -> Callable[[np.ndarray], np.ndarray]:
        d = len(variables[k])

        def call(X: np.ndarray) -> np.ndarray:
            X = np.atleast_2d(X)
            padded = np.zeros((len(X), width))
            padded[:, 0], padded[:, 1:1 + d] = k, X
            return f(padded)
        return call

    def evaluate(rows: np.ndarray) -> np.ndarray:  # the pooled points of every job
        out = np.empty(len(rows))
        mine = [rows[:, 0] == k for k in range(len(names))]
        asked = [k for k in range(len(names)) if mine[k].any()]
        values = evaluate_together([(objectives[k], rows[mine[k], 1:1 + len(variables[k])])
                                    for k in asked])
        for k, v in zip(asked, values, strict=True):
            out[mine[k]] = v
        return out

    jobs = []
    for k in range(len(names)):
        box = [(v.low, v.high) for v in variables[k]]
        if "BCMO" in methods:
            jobs.append(lambda f, k=k, box=box: run(
                BCMO(box, np_=NP, generations=generations, seed=seed), tagged(k, f)))
        if "CMA-ES" in methods:
            jobs.append(lambda f, k=k, box=box: baselines.cma_es(
                tagged(k, f), box, NP * (generations + 1), seed))
    with progress.phase(phase_name, len(jobs) * NP * (generations + 1),
                        "evaluations") as phase:
        results = run_together(jobs, evaluate, on_batch=phase.advance)
    used = [m for m in METHODS if m in methods]
    out: list[dict[str, dict[str, Any]]] = [{} for _ in problems]
    for k, (i, c) in enumerate(names):
        mine = results[len(used) * k:len(used) * (k + 1)]
        out[i][c] = {m: {"gains": {v.path.split(".")[1]: float(x)
                                   for v, x in zip(variables[k], r.x, strict=True)},
                         "objective": float(r.fun), "nfev": int(r.nfev)}
                     for m, r in zip(used, mine, strict=True)}
    return out


def compare(model: Model, controllers: Sequence[str] = LIBRARY, *,
            scenario: str | None = None, tune: bool = False, objective: str | None = None,
            budget: int = 550, seed: int = 0, workers: int | None = None,
            methods: Sequence[str] = METHODS, progress: Progress = QUIET, where: str = "",
            client: Any = None) -> tuple[dict[str, Any], dict[str, SimulationResult]]:
    """Each controller on the model's arm, wearer and (optionally converted) scenario.

    Parameters
    ----------
    model : Model
    controllers : sequence of str
        Controller types, :data:`LIBRARY` by default.
    scenario : str, optional
        ``"step"``, ``"minimum-jerk"`` or ``"sinusoid"`` (see :func:`with_scenario`).
    tune : bool
        Tune every controller's declared parameters (BCMO, CMA-ES beside it).
    objective : str, optional
        What tuning minimises and the table ranks by (``--objective`` of ``optimize``);
        default the RMS force error at the last cuff (``rms_eF4`` on the paper's arm).
    budget : int
        Evaluations per tuning run (BCMO: NP 50, ``budget / 50 - 1`` generations).
    seed : int
        Seed of both optimizers.
    methods : sequence of str
        Which of :data:`METHODS` tune (the gains are BCMO's; CMA-ES's best is reported
        beside them).
    client : dask.distributed.Client, optional
        Run the tuning's simulations on this Dask cluster (the same numbers, bit for
        bit); the final runs stay here.

    Returns
    -------
    dict, dict of SimulationResult
        The comparison (JSON-ready) and each controller's final run.
    """
    return compare_many([(model, scenario)], controllers, tune=tune, objective=objective,
                        budget=budget, seed=seed, workers=workers, methods=methods,
                        progress=progress, where=[where], client=client)[0]


def compare_many(cases: Sequence[tuple[Model, str | None]],
                 controllers: Sequence[str] = LIBRARY, *, tune: bool = False,
                 objective: str | None = None, budget: int = 550, seed: int = 0,
                 workers: int | None = None, methods: Sequence[str] = METHODS,
                 progress: Progress = QUIET, where: Sequence[str] | None = None,
                 client: Any = None
                 ) -> list[tuple[dict[str, Any], dict[str, SimulationResult]]]:
    """:func:`compare` of several cases with the same controllers and tuning, their
    tunings together (:func:`tune_many`).

    Parameters
    ----------
    cases : sequence of (Model, str or None)
        Each a model and the scenario to make from its step (as ``scenario`` of
        :func:`compare`).
    controllers, tune, objective, budget, seed, workers, methods, progress, client
        As in :func:`compare`, for every case.
    where : sequence of str, optional
        Each case's name in the progress phases of its final runs.

    Returns
    -------
    list of (dict, dict of SimulationResult)
        Per case, what :func:`compare` returns for it alone; but with ``tune`` its
        ``seconds["tuning"]`` is that of all the cases' tuning, and
        ``seconds["tuned_together"]`` says how many cases shared it.
    """
    if not cases:
        raise ValueError("compare_many: no cases given")
    where = list(where) if where is not None else [""] * len(cases)
    if len(where) != len(cases):
        raise ValueError(f"compare_many: {len(where)} names in where for {len(cases)} cases")
    prepared = [prepare(m, controllers, scenario=sc, tune=tune, objective=objective,
                        budget=budget, methods=methods) for m, sc in cases]
    # every case's final runs are kept until the last: checked together, before tuning
    require_outputs([m for _, _, models in prepared for m in models.values()], signals=True)
    t0 = time.perf_counter()
    tunings: list[dict[str, Any]] = [{} for _ in cases]
    if tune:
        name = (f"tuning {where[0]}" if len(cases) == 1
                else f"tuning {len(cases)} comparisons together")
        tunings = tune_many([(models, goal) for goal, _, models in prepared], budget, seed,
                            workers, progress, name.strip(), methods, client)
    t_tune = time.perf_counter() - t0
    seconds: dict[str, float] = ({"tuning": t_tune, "tuned_together": len(cases)} if tune
                                 else {"tuning": t_tune})
    return [_final(model, goal, base, models, tuning, tune, budget, seed, progress, w,
                   seconds)
            for (model, _), (goal, base, models), tuning, w
            in zip(cases, prepared, tunings, where, strict=True)]


def _final(model: Model, goal: Objective, base: Model, models: dict[str, Model],
           tuning: dict[str, Any], tune: bool, budget: int, seed: int, progress: Progress,
           where: str, seconds: dict[str, float]
           ) -> tuple[dict[str, Any], dict[str, SimulationResult]]:
    """One comparison's final runs (each controller with its tuned or shipped gains)
    and its JSON-ready entry."""
    t0 = time.perf_counter()
    results: dict[str, SimulationResult] = {}
    entries: dict[str, Any] = {}
    with progress.phase(f"final runs {where}".strip(), len(models), "runs") as phase:
        chosen = {c: (tuning[c]["BCMO"]["gains"] if tune else
                      {p: v for p, v in m.controller.params.items()})
                  for c, m in models.items()}
        # each law alone on the lane kernel the tuning compiled (simulate_many borrows it)
        runs = simulate_many([m.with_overrides({f"controller.{k}": v
                                                for k, v in chosen[c].items()})
                              for c, m in models.items()], check=False)
        for c, r in zip(models, runs, strict=True):
            gains = chosen[c]
            results[c] = r
            mets = r.metrics.to_dict()
            entries[c] = {"gains": gains, "status": r.stats.status, "message": r.stats.message,
                          "objective": goal.of_metrics(mets, r.stats.status),
                          "metrics": mets, "nfev": r.stats.nfev,
                          **({"tuning": tuning[c]} if tune else {})}
            phase.advance()
    ranking = sorted(entries, key=lambda c: entries[c]["objective"])
    return ({"model": model.name, "variant": model.variant,
             "scenario": base.scenario.intent.type, "objective": goal.text,
             "tuned": tune, "budget": budget if tune else None, "seed": seed if tune else None,
             "rtol": model.solver.rtol, "atol": model.solver.atol,
             "controllers": entries, "ranking": ranking,
             "seconds": {**seconds, "total": seconds["tuning"] + time.perf_counter() - t0}},
            results)


def prepare(model: Model, controllers: Sequence[str] = LIBRARY, *,
            scenario: str | None = None, tune: bool = False, objective: str | None = None,
            budget: int = 550, methods: Sequence[str] = METHODS
            ) -> tuple[Objective, Model, dict[str, Model]]:
    """The checks of :func:`compare` before anything runs or connects (the controllers,
    the budget, the objective, the final runs' memory); returns the objective, the
    model with its scenario, and each controller's model."""
    if not controllers:
        raise ModelError("--controllers: name at least one controller type")
    if len(set(controllers)) != len(controllers):
        raise ModelError("--controllers: a controller is named twice")
    if tune and budget < 2 * NP:
        raise ModelError(f"--budget: at least {2 * NP} evaluations (NP {NP}, one "
                         f"generation), got {budget}")
    if tune:
        require_rows(2 * len(controllers) * budget, f"--budget {budget}")
    goal = parse_objective(objective or f"rms_eF{max(1, len(model.cuffs))}", len(model.cuffs))
    if goal.robust:
        raise ModelError(f"--objective {goal.text}: compare ranks single runs; use "
                         "exoarm robustness for statistics over samples")
    base = with_scenario(model, scenario)
    models = {c: with_controller(base, c) for c in controllers}
    require_outputs(list(models.values()), signals=True)  # the final runs, before tuning
    if tune and "BCMO" not in methods:
        raise ValueError("methods: BCMO gives the tuned gains, so it must be among them")
    return goal, base, models


def _worst(values: Sequence[float]) -> float:
    """The largest value, ignoring nan (a joint without a step); nan if all are."""
    known = [v for v in values if not math.isnan(v)]
    return max(known) if known else math.nan


def _fmt(x: float, spec: str = ".3f") -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else (
        "not settled" if x == math.inf else format(x, spec))


def table(comparison: dict[str, Any]) -> list[str]:
    """The comparison as a markdown table, best objective first."""
    cmp = comparison
    cma = " | CMA-ES best" if cmp["tuned"] and "CMA-ES" in next(
        iter(cmp["controllers"].values()))["tuning"] else ""
    lines = [f"| Controller | Gains | {cmp['objective']} (N){cma} | RMS F_H, all cuffs (N) "
             "| Peak F_H (N) | RMS angle error (rad) | Settling, slowest joint (s) "
             "| Overshoot, largest (%) | Peak U (V) | Time at the voltage limit, most "
             "| Electrical energy (J) |",
             "|---|---|---|---|---|---|---|---|---|---|---|" + ("---|" if cma else "")]
    for c in cmp["ranking"]:
        e = cmp["controllers"][c]
        m = e["metrics"]
        gains = ", ".join(f"{k} " + (f"{v:.4g}" if not isinstance(v, list | tuple) else
                                     "[" + ", ".join(f"{x:.4g}" for x in v) + "]")
                          for k, v in e["gains"].items())
        if e["status"] != 0:
            lines.append(f"| {c} | {gains} | failed: {e['message']} |" + " |" * (8 + bool(cma)))
            continue
        theta = float(np.sqrt(np.mean(np.square(m["rms_theta_error"]))))
        beside = (f" | {e['tuning']['CMA-ES']['objective']:.4f}" if cma else "")
        lines.append(
            f"| {c} | {gains} | {e['objective']:.4f}{beside} | {m['rms_F_H_all']:.3f} "
            f"| {m['peak_F_H_all']:.3f} | {theta:.4f} | {_fmt(_worst(m['settling_time']), '.2f')} "
            f"| {_fmt(_worst(m['overshoot']), '.1f')} | {max(m['peak_U']):.2f} "
            f"| {max(m['time_at_limit']):.2f} | {m['energy_all']:.1f} |")
    return lines
