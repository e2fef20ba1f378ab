"""The reproduction's hardware section: the controllers on a sampled loop with uncertain
wearer and arm.

Each controller of the comparison, with its tuned gains, and the hybrid law at the
paper's gains run on the paper's case with the controller at :data:`LOOP` (1 kHz, one
sample of delay, zero-order hold) and the wearer's cuff stiffness K and damping B and
the link masses each uniform within +-20 % of nominal, on one seeded sample set that
every controller shares (:func:`exoarm.reports.robustness.robustness`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from exoarm.model.load import load_model
from exoarm.model.params import Model
from exoarm.model.schema import build_model
from exoarm.progress import QUIET, Progress
from exoarm.reports.robustness import robustness
from exoarm.simulation.simulate import simulate_many

LOOP = {"control_loop.rate_hz": 1000.0, "control_loop.delay_samples": 1}
SPREAD = 0.2                                       # relative, uniform
SAMPLES = {"full": 256, "short": 32, "quick": 6}   # samples by study size
PAPER = "hybrid (paper's gains)"


def uncertain(model: Model) -> Model:
    """The model with K and B of every cuff and every point mass uniform within
    +-:data:`SPREAD` of nominal."""
    entries = [{"path": f"cuffs.{c}.{f}", "distribution": "uniform", "spread": SPREAD,
                "relative": True} for c in range(1, len(model.cuffs) + 1) for f in ("K", "B")]
    entries += [{"path": f"masses.{i}.mass", "distribution": "uniform", "spread": SPREAD,
                 "relative": True} for i in range(1, len(model.arm.masses) + 1)]
    raw = model.to_mapping()
    raw["uncertainty"] = entries
    return build_model(raw, origin=model.name)


def run_hardware(model_name: str, controllers: dict[str, Any] | None, study: str,
                 paper_gains: dict[str, float], workers: int | None = None,
                 progress: Progress = QUIET, client: Any = None) -> dict[str, Any] | None:
    """The section's numbers (JSON-ready), or None without a comparison to take the
    tuned gains from; the studies' batches run on ``client``'s Dask cluster if given."""
    if controllers is None or study not in SAMPLES:
        return None
    cmp = controllers["runs"]["printed/step"]
    T = controllers["T"]
    continuous_model = load_model(model_name, {**controllers["tolerance"],
                                               **({"scenario.T": T} if T is not None else {})})
    base = continuous_model.with_overrides(LOOP)
    model = uncertain(base)
    n = SAMPLES[study]
    objective = f"rms_eF{len(base.cuffs)}"
    plan: list[tuple[str, str, dict[str, float], float | None]] = [
        (PAPER, "hybrid", paper_gains, None)]
    plan += [(c, c, e["gains"], e["objective"]) for c, e in cmp["controllers"].items()]
    rows: dict[str, Any] = {}
    for k, (label, c, gains, continuous) in enumerate(plan, 1):
        res = robustness(model, [c], samples=n, seed=0, gains={c: gains}, workers=workers,
                         client=client, progress=progress, phase=f"hardware {k}/{len(plan)}, "
                         + ("the paper's gains" if label == PAPER else "tuned")
                         )["controllers"][c]
        # one run each, on the lane kernel the study compiled (simulate_many borrows it)
        nominal = simulate_many([base.with_overrides({
            "controller.type": c, **{f"controller.{p}": v for p, v in gains.items()}})],
            metrics="forces", check=False)[0]
        if continuous is None:
            continuous = _value(simulate_many([continuous_model.with_overrides({
                f"controller.{p}": v for p, v in gains.items()})], metrics="forces",
                check=False)[0])
        rows[label] = {"type": c, "gains": gains, "continuous": continuous,
                       "sampled_nominal": _value(nominal), "stats": res["stats"][objective],
                       "failure_rate": res["failure_rate"]}
    return {"samples": n, "seed": 0, "spread": SPREAD, "loop": LOOP,
            "objective": objective, "T": T,
            "uncertain": [u.path for u in model.uncertainty], "rows": rows}


def _value(r: Any) -> float:
    """The last cuff's RMS force error of a run, N (inf if it failed)."""
    return float(r.metrics.rms_eF[-1]) if r.stats.status == 0 else float("inf")


def finding(hw: dict[str, Any] | None) -> str:
    """One clause for the report's findings."""
    if hw is None:
        return ""
    rows = hw["rows"]
    best = min((c for c in rows if c != PAPER), key=lambda c: rows[c]["stats"]["q95"])
    return (f"; on a 1 kHz loop with one sample of delay and ±{100 * hw['spread']:g} % in K, "
            f"B and the masses, 95 % of runs stay under {rows[PAPER]['stats']['q95']:.4f} N for "
            f"the paper's gains and {rows[best]['stats']['q95']:.4f} N for {best} (the "
            "lowest)")


def section(hw: dict[str, Any] | None) -> list[str]:
    """The report's section: one row per controller."""
    if hw is None:
        return []
    horizon = "20 s" if hw["T"] is None else f"{hw['T']:g} s (test-sized)"
    lines = [
        "## On hardware: a sampled loop and an uncertain wearer",
        "",
        f"The controllers of the comparison with their tuned gains (the step, as printed), "
        f"and the hybrid law at the paper's gains, with the controller running at "
        f"{hw['loop']['control_loop.rate_hz']:g} Hz, "
        f"{hw['loop']['control_loop.delay_samples']} sample of delay and a zero-order "
        f"hold, on {hw['samples']} samples (seed {hw['seed']}) with the wearer's K and B "
        f"at every cuff and every link mass uniform within ±{100 * hw['spread']:g} % of nominal "
        f"(the same samples for every controller); horizon {horizon}. Values are "
        f"RMS(e_F{hw['objective'][-1]}) in N: continuous and sampled at the nominal "
        "parameters, then the median, 95 % quantile and worst over the samples. Numbers: "
        "`hardware.json`.",
        "",
        "| Controller | Continuous | Sampled, nominal | Median | 95 % | Worst | Failed |",
        "|---|---|---|---|---|---|---|",
    ]
    for label, r in hw["rows"].items():
        s = r["stats"]
        name = f"{label} (tuned)" if label == "hybrid" else label
        lines.append(f"| {name} | {r['continuous']:.4f} | {r['sampled_nominal']:.4f} | "
                     f"{s['median']:.4f} | {s['q95']:.4f} | {s['worst']:.4f} | "
                     f"{100 * r['failure_rate']:.0f} % |")
    worst = max(hw["rows"], key=lambda c: _shift(hw["rows"][c]))
    moved = 100 * _shift(hw["rows"][worst])
    lines += ["", f"The loop itself moves RMS(e_F) by up to {moved:.1f} % at nominal "
              f"parameters ({worst}).", ""]
    return lines


def _shift(row: dict[str, Any]) -> float:
    c, s = row["continuous"], row["sampled_nominal"]
    return abs(s - c) / c if np.isfinite(c) and np.isfinite(s) and c > 0 else 0.0
