"""The full study's controller comparisons tuned together against one after another.

    .venv/bin/python benchmarks/compare_together.py [READINGS] [SCENARIOS] [ROUNDS]

READINGS and SCENARIOS are comma-separated (default ``printed,inplane`` and ``step``;
the full study's are the four readings and ``step,minimum-jerk``), ROUNDS the number of
rounds (default 2). Each round tunes the six controllers of the library under each
(reading, scenario) as ``exoarm reproduce --study full`` does (BCMO and CMA-ES, 550
evaluations each, RelTol = AbsTol = 1e-8): one comparison after another (``compare``)
and all together (``compare_many``), in this process, in turn (one after another first
in odd rounds, together first in even ones). It prints both times, their ratio, and
whether both gave the same comparisons (all but their times); then the calls of
``simulate_batches`` of the last round together, by size: the calls, their runs, their
time and the thread-nanoseconds an evaluation of the right-hand side. About 100 s a
round with the defaults on the 2-core AVX-512 machine.
"""

from __future__ import annotations

import json
import sys
import time

import numba

from _calls import by_size, timed_calls
from exoarm.model.load import load_model
from exoarm.reports import compare as C
from exoarm.reports import optimization_study as OS
from exoarm.reports.reproduce import READINGS
from exoarm.resources import cores

SIZES = ((0, 50), (50, 150), (150, 400), (400, 10**9))


def _fail(text: str) -> None:
    print(f"compare_together: {text}", file=sys.stderr)
    raise SystemExit(2)


def main() -> None:
    args = sys.argv[1:]
    if len(args) > 3:
        _fail("at most three arguments: READINGS SCENARIOS ROUNDS")
    keys = (args[0] if args else "printed,inplane").split(",")
    scenarios = (args[1] if len(args) > 1 else "step").split(",")
    known = {r.key: r for r in READINGS}
    if bad := [k for k in keys if k not in known]:
        _fail(f"READINGS: unknown {', '.join(bad)} (readings: {', '.join(known)})")
    if bad := [s for s in scenarios if s not in C.SCENARIOS]:
        _fail(f"SCENARIOS: unknown {', '.join(bad)} ({', '.join(C.SCENARIOS)})")
    try:
        rounds = int(args[2]) if len(args) > 2 else 2
    except ValueError:
        rounds = 0
    if rounds < 1:
        _fail(f"ROUNDS: a positive whole number, got {args[2]!r}")
    cases = [(load_model("paper2023", {**known[k].overrides, **OS.STUDY_TOL}), sc)
             for k in keys for sc in scenarios]

    def alone() -> list:
        return [C.compare(m, C.LIBRARY, scenario=sc, tune=True, budget=550, seed=0)[0]
                for m, sc in cases]

    def together() -> list:
        return [r for r, _ in C.compare_many(cases, C.LIBRARY, tune=True, budget=550,
                                             seed=0)]

    def what(results: list) -> str:  # everything but the times (as JSON: nan == nan)
        return json.dumps([{k: v for k, v in r.items() if k != "seconds"} for r in results],
                          sort_keys=True)

    print(f"{len(cases)} comparisons ({', '.join(keys)} x {', '.join(scenarios)}), "
          f"{len(C.LIBRARY)} controllers, BCMO and CMA-ES, 550 evaluations each, 1e-8")
    threads = max(1, min(cores(), numba.config.NUMBA_NUM_THREADS))
    log: list[tuple[int, float, int]] = []
    for k in range(1, rounds + 1):
        times = {}
        # the order alternates, so that neither always comes first after a change of speed
        for name in (("alone", "together") if k % 2 else ("together", "alone")):
            t0 = time.perf_counter()
            if name == "alone":
                a = alone()
            else:
                with timed_calls() as log:
                    b = together()
            times[name] = time.perf_counter() - t0
        print(f"round {k}: one after another {times['alone']:.1f} s, together "
              f"{times['together']:.1f} s ({times['together'] / times['alone']:.2f} x); "
              f"the same results: {what(a) == what(b)}")
    for band, calls, n, t, e in by_size(log, SIZES):
        print(f"together (round {rounds}), calls of {band} runs: {calls} calls, {n} runs, "
              f"{t:.1f} s, {threads * 1e9 * t / e:.0f} thread-ns an evaluation")


if __name__ == "__main__":
    main()
