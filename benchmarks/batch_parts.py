"""Where a batch's time goes: the right-hand side against the rest of the lane loop.

Prints, for the paper's case at rtol = atol = 1e-8 (the study's tolerance):

- one evaluation of the right-hand side at fixed states in SIMD lanes (a compiled loop
  of 200,000 calls), per vector and per run, and the same for the cuff forces that each
  output sample needs;
- a batch of 400 random gain pairs (metrics "forces", every core): its time per
  evaluation of the right-hand side and run, in thread-nanoseconds;
- the same batch on output grids of 1 ms (the paper's), 10 ms and 1 s: the steps are
  the same (a continuous run does not step onto its output times), so the difference
  is the output samples' cost.

Run: ``.venv/bin/python benchmarks/batch_parts.py`` (about a minute with the kernels
cached). Compare numbers of one run only: the machine drifts.
"""

from __future__ import annotations

import os
import sys
import time

import numba
import numpy as np

import exoarm
from exoarm import layout as L
from exoarm._simd import WIDTH, load, select, store
from exoarm.physics import loop
from exoarm.physics.pack import pack_batch
from exoarm.simulation.choice import loop_choice

TOL = {"solver.rtol": 1e-8, "solver.atol": 1e-8}
CALLS = 200_000


@numba.njit
def _rhs_loop(sys_, T, Y, P, W, DY, S2, OK, reps):
    s = 0.0
    for _ in range(reps):
        ok = loop.evaluate(sys_, load(T, 0), Y, P, W, DY, load(S2, 0) != 0.0)
        store(OK, 0, select(ok, 1.0, 0.0))
        s += DY[5, 0]
        Y[0, 0] += 1e-9  # so that no call can be hoisted out of the loop
    return s


@numba.njit
def _forces_loop(sys_, T, Y, P, W, DY, S2, reps):
    s = 0.0
    for _ in range(reps):
        loop.forces(sys_, load(T, 0), Y, P, W, DY, load(S2, 0) != 0.0)
        s += W[L.W_CUFF, 0]
        Y[0, 0] += 1e-9
    return s


def _say(text: str) -> None:
    print(f"batch_parts: {text}", file=sys.stderr, flush=True)


def main() -> None:
    paper = exoarm.load_model("paper2023").with_overrides(TOL)
    rng = np.random.default_rng(0)
    gains = rng.uniform(1.0, 500.0, (WIDTH, 2))
    P = pack_batch(paper, [{"controller.H1": a, "controller.H2": b} for a, b in gains])
    sys_ = loop_choice(paper, P[0])
    ny = 8
    Y = np.ascontiguousarray(rng.uniform(-1.0, 1.0, (ny, WIDTH)))
    T, S2 = rng.uniform(5.0, 20.0, WIDTH), np.ones(WIDTH)
    PT, W = np.ascontiguousarray(P.T), np.zeros((L.W_SIZE, WIDTH))
    DY, OK = np.zeros((ny, WIDTH)), np.zeros(WIDTH)
    _say("compiling the two loops of fixed states (first run only, about a minute)")
    _rhs_loop(sys_, T, Y, PT, W, DY, S2, OK, 10)
    _forces_loop(sys_, T, Y, PT, W, DY, S2, 10)
    _say("timing the right-hand side and the cuff forces, 3 x 2 loops")
    rhs, forces = [], []
    for _ in range(3):
        t0 = time.perf_counter()
        _rhs_loop(sys_, T, Y, PT, W, DY, S2, OK, CALLS)
        rhs.append((time.perf_counter() - t0) / CALLS)
        t0 = time.perf_counter()
        _forces_loop(sys_, T, Y, PT, W, DY, S2, CALLS)
        forces.append((time.perf_counter() - t0) / CALLS)
    e, f = float(np.median(rhs)), float(np.median(forces))
    threads = os.cpu_count() or 1
    print(f"{WIDTH} runs to a vector, {threads} threads, paper case at 1e-8")
    print(f"right-hand side at fixed states: {1e9 * e:.0f} ns a vector, "
          f"{1e9 * e / WIDTH:.1f} ns a run (median of 3 loops of {CALLS:,})")
    print(f"cuff forces (an output sample's): {1e9 * f:.0f} ns a vector of instants")
    rows = [{"controller.H1": a, "controller.H2": b}
            for a, b in rng.uniform(1.0, 500.0, (400, 2))]
    for dt in (1e-3, 1e-2, 1.0):
        m = paper.with_overrides({"solver.dt": dt})
        _say(f"a batch of 400 on a {dt:g} s grid, 3 times")
        exoarm.simulate_batch(m, rows[:20], metrics="forces")
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            b = exoarm.simulate_batch(m, rows, metrics="forces")
            times.append(time.perf_counter() - t0)
        nfev = int(b.nfev.sum())
        med = float(np.median(times))
        print(f"batch of 400, {dt:g} s grid: median {med:.3f} s (min {min(times):.3f}), "
              f"{nfev:,} evaluations, {1e9 * med * threads / nfev:.1f} thread-ns an "
              f"evaluation and run")


if __name__ == "__main__":
    main()
