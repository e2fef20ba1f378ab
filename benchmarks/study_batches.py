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

from _calls import by_size, timed_calls
from exoarm.model.load import load_model
from exoarm.progress import Progress
from exoarm.reports import optimization_study as study
from exoarm.reports.reproduce import READINGS

SIZES = ((0, 50), (50, 150), (150, 400), (400, 2000), (2000, 10**9))


def main() -> None:
    key = sys.argv[1] if len(sys.argv) > 1 else "printed"
    size = dataclasses.replace(study.FULL, grid=int(sys.argv[2]) if len(sys.argv) > 2 else 100)
    reading = next(r for r in READINGS if r.key == key)
    model = load_model("paper2023", {**reading.overrides, **study.STUDY_TOL})
    with timed_calls() as log:
        res = study.study_reading(model, size, None, progress=Progress(), where=key)
    print(f"reading {key}, grid {size.grid} x {size.grid}: grid {res['seconds']['grid']:.1f} s, "
          f"optimizers {res['seconds']['optimizers']:.1f} s")
    runs, seconds, evals = log[0]
    print(f"grid: 1 batch, {runs} runs, {seconds:.1f} s, {evals / seconds / 1e6:.1f} million "
          f"evaluations/s, {evals / runs:,.0f} evaluations a run")
    for band, calls, n, t, e in by_size(log[1:], SIZES):
        print(f"optimizers, batches of {band} runs: {calls} batches, {n} runs, {t:.1f} s, "
              f"{e / t / 1e6:.1f} million evaluations/s, {e / n:,.0f} evaluations a run")


if __name__ == "__main__":
    main()
