"""Where the full study's time goes: its batches, their sizes and their throughput.

    .venv/bin/python benchmarks/study_batches.py [READING] [GRID]   (about 3 minutes)

Runs one reading of ``exoarm reproduce --study full`` (``printed`` by default; the grid
100 x 100 unless GRID says otherwise): the grid, then BCMO, differential evolution,
CMA-ES and random search with 20 seeds each in lockstep, as the study does. Each call of
``simulate_batches`` is timed (the phases on stderr as ``exoarm reproduce`` shows them),
and the table gives, by batch size, the batches, their runs, their time and the
evaluations of the right-hand side per second. Equal rates for small and large batches
mean that the lanes' throughput, not the batches' tails, bounds the study.
"""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

import exoarm.simulation.simulate as simulation
from exoarm.model.load import load_model
from exoarm.progress import Progress
from exoarm.reports import optimization_study as study
from exoarm.reports.reproduce import READINGS

SIZES = ((0, 50), (50, 150), (150, 400), (400, 2000), (2000, 10**9))


def main() -> None:
    key = sys.argv[1] if len(sys.argv) > 1 else "printed"
    size = dataclasses.replace(study.FULL, grid=int(sys.argv[2]) if len(sys.argv) > 2 else 100)
    reading = next(r for r in READINGS if r.key == key)
    log: list[tuple[int, float, int]] = []
    batches = simulation.simulate_batches

    def timed(todo, **kw):
        t = time.perf_counter()
        out = batches(todo, **kw)
        log.append((sum(len(rows) for _, rows in todo), time.perf_counter() - t,
                    sum(int(np.sum(b.nfev)) for b in out)))
        return out

    simulation.simulate_batches = timed  # the batch objective imports it at each call
    model = load_model("paper2023", {**reading.overrides, **study.STUDY_TOL})
    res = study.study_reading(model, size, None, progress=Progress(), where=key)
    print(f"reading {key}, grid {size.grid} x {size.grid}: grid {res['seconds']['grid']:.1f} s, "
          f"optimizers {res['seconds']['optimizers']:.1f} s")
    runs, seconds, evals = log[0]
    print(f"grid: 1 batch, {runs} runs, {seconds:.1f} s, {evals / seconds / 1e6:.1f} million "
          f"evaluations/s, {evals / runs:,.0f} evaluations a run")
    rest = log[1:]
    for lo, hi in SIZES:
        sel = [r for r in rest if lo <= r[0] < hi]
        if sel:
            n, t, e = (sum(r[i] for r in sel) for i in range(3))
            print(f"optimizers, batches of {lo} to {min(hi, 10**6) - 1} runs: {len(sel)} "
                  f"batches, {n} runs, {t:.1f} s, {e / t / 1e6:.1f} million evaluations/s, "
                  f"{e / n:,.0f} evaluations a run")


if __name__ == "__main__":
    main()
