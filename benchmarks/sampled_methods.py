"""The 1 kHz loop's integrator: dopri5 against bs23 at the same tolerance.

    .venv/bin/python benchmarks/sampled_methods.py        (about 3 minutes)

The paper's case (20 s, H1 = 101, H2 = 343) with the controller at 1 kHz and one
sample of delay (``[control_loop]``), and the continuous loop beside it. For each
tolerance rtol = atol and method: the evaluations of the right-hand side, the largest
joint-angle error against dopri5 at rtol 1e-12, atol 1e-14 (the same loop), and the
time, median of 15 rounds that alternate the three cases within one process.

Every step of a sampled loop ends on a tick or before it, so a step is at most 1 ms;
bs23 needs 3 evaluations a step and one more at a tick, dopri5 6 and one more.
"""

from __future__ import annotations

import time

import numpy as np

import exoarm

LOOP = {"control_loop.rate_hz": 1000.0, "control_loop.delay_samples": 1}
ROUNDS = 15


def model(tol: float, method: str, sampled: bool, atol: float | None = None):
    ov = {"solver.rtol": tol, "solver.atol": atol or tol, "solver.method": method,
          **(LOOP if sampled else {})}
    return exoarm.load_model("paper2023", ov)


def main() -> None:
    refs = {s: exoarm.simulate(model(1e-12, "dopri5", s, 1e-14), metrics="forces")
            for s in (False, True)}
    print("loop        tolerance  method  evaluations  max |theta error| (rad)  "
          "median time    x continuous dopri5")
    for tol in (1e-6, 1e-8):
        cases = {("continuous", "dopri5"): model(tol, "dopri5", False),
                 ("1 kHz", "dopri5"): model(tol, "dopri5", True),
                 ("1 kHz", "bs23"): model(tol, "bs23", True)}
        runs = {k: exoarm.simulate(m, metrics="forces") for k, m in cases.items()}
        times: dict = {k: [] for k in cases}
        for _ in range(ROUNDS):
            for k, m in cases.items():
                t0 = time.perf_counter()
                exoarm.simulate(m, metrics="forces")
                times[k].append(time.perf_counter() - t0)
        base = np.median(times[("continuous", "dopri5")])
        for (loop, method), r in runs.items():
            err = np.max(np.abs(r.theta - refs[loop == "1 kHz"].theta))
            med = np.median(times[(loop, method)])
            print(f"{loop:11s} {tol:9.0e}  {method:6s}  {r.stats.nfev:11,d}  {err:23.2e}  "
                  f"{1e3 * med:8.1f} ms  {med / base:8.2f}")


if __name__ == "__main__":
    main()
