"""The calls of ``simulate_batches`` a block makes, timed: for the benchmarks that say
where a study's time goes by the size of its batches."""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator

import numpy as np

import exoarm.simulation.simulate as simulation


@contextlib.contextmanager
def timed_calls() -> Iterator[list[tuple[int, float, int]]]:
    """Within the block, each call of ``simulate_batches`` appends (runs, seconds,
    evaluations of the right-hand side) to the list yielded. The batch objective looks
    the function up at each call, so replacing the module's name reaches it."""
    log: list[tuple[int, float, int]] = []
    real = simulation.simulate_batches

    def timed(todo, **kw):
        t = time.perf_counter()
        out = real(todo, **kw)
        log.append((sum(len(rows) for _, rows in todo), time.perf_counter() - t,
                    sum(int(np.sum(b.nfev)) for b in out)))
        return out

    simulation.simulate_batches = timed
    try:
        yield log
    finally:
        simulation.simulate_batches = real


def by_size(log: list[tuple[int, float, int]], sizes: tuple[tuple[int, int], ...]
            ) -> Iterator[tuple[str, int, int, float, int]]:
    """Per band [lo, hi) of sizes with calls in it: its label ("50 to 149", or "400 and
    more" for the last, open band), the calls, their runs, seconds and evaluations."""
    for lo, hi in sizes:
        sel = [r for r in log if lo <= r[0] < hi]
        if sel:
            band = f"{lo} to {hi - 1}" if hi < 10**9 else f"{lo} and more"
            yield band, len(sel), sum(r[0] for r in sel), sum(r[1] for r in sel), \
                sum(r[2] for r in sel)
