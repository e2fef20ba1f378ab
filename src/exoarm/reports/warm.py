"""Compile, in a second process, the kernels a long job will need later.

``exoarm reproduce`` starts by compiling the lane kernel of its first reading (the
printed arm dynamics), one core busy; the lane kernels of its other dynamics and of its
comparison take tens of seconds each to compile. A child process started at the beginning
(``python -m exoarm.reports.warm MODEL``) compiles those on the idle core into the
shared kernel cache, in the order the job needs them; the job then loads them instead of
compiling. Nothing depends on it: a kernel the child has not finished is compiled by the
job as before, with the same result.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from exoarm.model.params import Model

TINY = {"scenario.T": 0.01, "solver.dt": 0.01}


def loops(model_name: str, study: str = "short") -> list[Model]:
    """Tiny models of the loops the job runs, in the order it first needs their lane
    kernels: Lagrangian dynamics, admittance (a law with a state), printed; for the
    ``full`` study, whose comparison runs under every reading, last admittance with the
    Lagrangian dynamics."""
    from exoarm.model.load import load_model
    from exoarm.reports.optimization_study import STUDY_TOL

    overrides = [{"dynamics.variant": "rigid-body"}, {"controller.type": "admittance"},
                 {"dynamics.variant": "paper"}]
    if study == "full":
        overrides.append({"dynamics.variant": "rigid-body", "controller.type": "admittance"})
    return [load_model(model_name, {**override, **STUDY_TOL, **TINY})
            for override in overrides]


def warm(model_name: str, study: str = "short") -> None:
    """The lane kernels of the study's Lagrangian dynamics, then those of the
    comparison's law with a state of its own (admittance); then the printed dynamics'
    lanes, which the job compiles itself first (here a load, normally). The job's single
    runs borrow these (:func:`~exoarm.simulation.simulate.simulate_many`). Then, at the
    lowest priority (the job's study, on every core, comes first): for the ``full``
    study the lanes of admittance with the Lagrangian dynamics, which its comparison
    needs after some ten minutes; last, for the first three, the output signals kernels
    that the readings' and the comparison's figures need, which the job would otherwise
    compile on one core with the other idle."""
    import os

    from exoarm.simulation import compiled
    from exoarm.simulation.simulate import simulate_batch, simulate_many

    compiled.quiet = True
    rows = [{}] * 8  # more rows than threads: the lane kernel
    models = loops(model_name, study)
    for m in models[:3]:
        simulate_batch(m, rows, metrics="forces")
    if hasattr(os, "nice"):  # from here on, only the time the job leaves idle
        os.nice(19)
    for m in models[3:]:
        simulate_batch(m, rows, metrics="forces")
    for m in (models[2], models[0], models[1]):  # in the order the job needs them
        _ = simulate_many([m, m])[0].e_F  # two runs: the lane kernel, compiled above


def start(model_name: str, study: str = "short"):
    """The child process for ``study``, or None if it cannot start (the job compiles as
    before)."""
    import os
    import subprocess

    try:
        return subprocess.Popen([sys.executable, "-m", "exoarm.reports.warm", model_name,
                                 study],
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL,
                                env={**os.environ, "EXOARM_PROGRESS": "0"})
    except OSError:
        return None


if __name__ == "__main__":
    warm(sys.argv[1] if len(sys.argv) > 1 else "paper2023",
         sys.argv[2] if len(sys.argv) > 2 else "short")
