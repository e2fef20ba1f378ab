"""The full study's controller comparisons tuned together against one after another.

    .venv/bin/python benchmarks/compare_together.py [READINGS] [SCENARIOS] [ROUNDS]

READINGS and SCENARIOS are comma-separated (default ``printed,inplane`` and ``step``;
the full study's are the four readings and ``step,minimum-jerk``), ROUNDS the number of
alternating rounds (default 2). Each round tunes the six controllers of the library
under each (reading, scenario) as ``exoarm reproduce --study full`` does (BCMO and CMA-ES,
550 evaluations each, RelTol = AbsTol = 1e-8): first one comparison after another
(``compare``), then all together (``compare_many``), in this process. It prints each
time, their ratio, and whether both gave the same tuned gains, objectives and rankings.
About 100 s a round with the defaults on the 2-core AVX-512 machine.
"""

from __future__ import annotations

import sys
import time

from exoarm.model.load import load_model
from exoarm.reports import compare as C
from exoarm.reports import optimization_study as OS
from exoarm.reports.reproduce import READINGS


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

    def what(results: list) -> list:
        return [({c: {k: v for k, v in e.items() if k != "metrics"}
                  for c, e in r["controllers"].items()}, r["ranking"]) for r in results]

    print(f"{len(cases)} comparisons ({', '.join(keys)} x {', '.join(scenarios)}), "
          f"6 controllers, BCMO and CMA-ES, 550 evaluations each, 1e-8")
    for k in range(1, rounds + 1):
        t0 = time.perf_counter()
        a = alone()
        t1 = time.perf_counter()
        b = together()
        t2 = time.perf_counter()
        same = what(a) == what(b)
        print(f"round {k}: one after another {t1 - t0:.1f} s, together {t2 - t1:.1f} s "
              f"({(t2 - t1) / (t1 - t0):.2f} x); the same results: {same}")


if __name__ == "__main__":
    main()
