"""How far the study's objective is from converged at each solver tolerance.

RMS(e_F4) (Eq. 19) at seeded random gain pairs (H1, H2) in the study's box, under each
reading, at RelTol = AbsTol = 1e-6, 1e-7 and 1e-8, against RelTol = AbsTol = 1e-10 as
the reference. ``python -m exoarm.reports.tolerance`` prints the table the README
quotes.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

import numpy as np

from exoarm.model.load import load_model
from exoarm.reports.optimization_study import BOX
from exoarm.reports.reproduce import READINGS
from exoarm.simulation.simulate import simulate_batch

TOLERANCES = (1e-6, 1e-7, 1e-8)
REFERENCE = 1e-10


def objective_errors(model_name: str = "paper2023", *, points: int = 200, seed: int = 11,
                     readings: Sequence[Any] = READINGS,
                     workers: int | None = None) -> dict[str, dict[float, np.ndarray]]:
    """|RMS(e_F4)(tol) - RMS(e_F4)(1e-10)| in N, per reading key and tolerance.

    Parameters
    ----------
    model_name : str
        Shipped model or model file.
    points : int
        Gain pairs, uniform in the study's box, from ``numpy.random.default_rng(seed)``.
    readings : sequence of Reading
        From :data:`exoarm.reports.reproduce.READINGS`.
    workers : int, optional
        Threads for the batches.
    """
    lo, hi = np.array(BOX).T
    G = np.random.default_rng(seed).uniform(lo, hi, size=(points, 2))
    out: dict[str, dict[float, np.ndarray]] = {}
    for rd in readings:
        vals = {}
        for tol in (*TOLERANCES, REFERENCE):
            m = load_model(model_name, {**rd.overrides, "solver.rtol": tol, "solver.atol": tol})
            b = simulate_batch(m, {"controller.H1": G[:, 0], "controller.H2": G[:, 1]},
                               workers=workers, metrics="forces")
            vals[tol] = np.where(b.status == 0, b.rms_eF[:, 3], np.nan)
        out[rd.key] = {tol: np.abs(vals[tol] - vals[REFERENCE]) for tol in TOLERANCES}
    return out


def table(errors: dict[str, dict[float, np.ndarray]]) -> list[str]:
    """Markdown rows: median, 95th percentile and maximum error (N), and how many > 1e-3."""
    lines = ["| Reading | RelTol = AbsTol | median | 95 % | max | points > 1e-3 N |",
             "|---|---|---|---|---|---|"]
    for key, by_tol in errors.items():
        for tol, d in by_tol.items():
            lines.append(f"| {key} | {tol:g} | {np.nanmedian(d):.1e} | "
                         f"{np.nanquantile(d, 0.95):.1e} | {np.nanmax(d):.1e} | "
                         f"{int(np.sum(d > 1e-3))} of {d.size} |")
    return lines


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200)
    parser.add_argument("--seed", type=int, default=11)
    args = parser.parse_args(argv)
    print("\n".join(table(objective_errors(points=args.points, seed=args.seed))))


if __name__ == "__main__":
    main()
