"""The simulation entry points: :func:`simulate` (one run) and :func:`simulate_batch`."""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numba
import numpy as np

from exoarm.errors import SimulationError
from exoarm.metrics import Metrics, metrics_from_sums
from exoarm.model import layout as L
from exoarm.model.pack import pack, pack_batch
from exoarm.model.params import Model
from exoarm.physics.system import state_size
from exoarm.simulation import sampling as S
from exoarm.simulation.driver import integrate, integrate_batch
from exoarm.simulation.lanes import integrate_batch_lanes
from exoarm.simulation.lanes import supports as lanes_support
from exoarm.simulation.result import BatchResult, SimulationResult, SolverStats

_STATUS_TEXT = {
    S.OK: "reached the final time",
    S.BLOWUP: "state became non-finite (blow-up)",
    S.STEP_TOO_SMALL: "step size fell below the minimum",
    S.TOO_MANY_STEPS: "exceeded solver.max_steps",
    S.NOT_POSITIVE_DEFINITE: "inertia matrix not positive definite",
}


def _message(n: int, status: int, info: np.ndarray) -> str:
    if status == S.OK:
        return _STATUS_TEXT[S.OK]
    where = ""
    idx = int(info[1])
    if idx >= 0:
        kind = ("angle", "speed", "armature current")[idx // n]
        where = f", joint {idx % n + 1} {kind}"
    return f"simulation stopped at t = {info[0]:.6g} s: {_STATUS_TEXT[status]}{where}"


def simulate(model: Model, *, overrides: Mapping[str, Any] | None = None,
             check: bool = True) -> SimulationResult:
    """Simulate the model's scenario and return the sampled trajectory.

    Parameters
    ----------
    model : Model
        From :func:`exoarm.load_model`.
    overrides : mapping, optional
        Field path to value (``{"controller.H1": 120}``), applied with re-validation.
    check : bool
        Raise :class:`~exoarm.errors.SimulationError` if the run fails (default). With
        False, the partial result is returned and ``result.stats.status`` says why.

    Returns
    -------
    SimulationResult
        States and outputs on the grid ``k * solver.dt``, metrics and solver counters.

    Raises
    ------
    SimulationError
        The state blew up (naming the time and joint) or the step size collapsed.
    """
    if overrides:
        model = model.with_overrides(overrides)
    p = pack(model)
    N = int(round(model.scenario.T / model.solver.dt))
    ny = int(state_size(p))
    Y = np.full((N + 1, ny), np.nan)
    acc = np.zeros(S.ACC_SIZE)
    cnt = np.zeros(S.CNT_SIZE, dtype=np.int64)
    info = np.zeros(2)
    t0 = time.perf_counter()
    status = int(integrate(p, True, Y, acc, cnt, info))
    wall = time.perf_counter() - t0
    message = _message(model.n_joints, status, info)
    if status != S.OK and check:
        raise SimulationError(f"{model.name}: {message}")
    n, nc = model.n_joints, len(model.cuffs)
    metrics = (metrics_from_sums(acc, n, nc) if status == S.OK else _failed_metrics(n, nc))
    return SimulationResult(
        model=model, t=np.linspace(0.0, model.scenario.T, N + 1), states=Y, metrics=metrics,
        stats=SolverStats(method=model.solver.method, nfev=int(cnt[S.CNT_NFEV]),
                          naccept=int(cnt[S.CNT_NACCEPT]), nreject=int(cnt[S.CNT_NREJECT]),
                          status=status, message=message, wall_time=wall))


def _failed_metrics(n: int, nc: int) -> Metrics:
    inf = float("inf")
    return Metrics(rms_eF=(inf,) * nc, rms_eF_all=inf, rms_theta_error=(inf,) * n,
                   final_error=(inf,) * n, peak_error=(inf,) * n, n_samples=0,
                   rms_eF_steps=None, n_step_samples=0)


def _as_rows(overrides: Sequence[Mapping[str, Any]] | Mapping[str, Sequence[Any]]
             ) -> list[dict[str, Any]]:
    if isinstance(overrides, Mapping):
        lengths = {len(v) for v in overrides.values()}
        if len(lengths) != 1:
            raise ValueError("simulate_batch: every override column needs the same length")
        keys = list(overrides)
        return [{k: _plain(overrides[k][i]) for k in keys} for i in range(lengths.pop())]
    return [{k: _plain(v) for k, v in row.items()} for row in overrides]


def _plain(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v


def simulate_batch(model: Model,
                   overrides: Sequence[Mapping[str, Any]] | Mapping[str, Sequence[Any]], *,
                   workers: int | None = None, lanes: bool = True) -> BatchResult:
    """Simulate many variants of a model in parallel over the CPU cores.

    With more runs than threads, runs of one structure (same arm, cuffs and dynamics
    variant; dopri5 without ode45 ``Refine`` points; no armature inductance) go four at
    a time through SIMD lanes (:mod:`exoarm.simulation.lanes`); other batches run one
    at a time per thread. Either way each run's numbers are bit for bit those of
    :func:`simulate`.

    Parameters
    ----------
    model : Model
        The base model.
    overrides : sequence of mappings, or mapping of sequences
        One override mapping per run (``[{"controller.H1": 90}, ...]``), or columns
        (``{"controller.H1": [90, 100], "controller.H2": [300, 340]}``).
    workers : int, optional
        Threads to use; default all cores.
    lanes : bool
        False runs every row alone on its thread even where lanes apply (the same
        numbers; for timing the two paths, ``benchmarks/run.py``).

    Returns
    -------
    BatchResult
        Metrics per run; a run that fails scores +inf and keeps its message.
    """
    rows = _as_rows(overrides)
    if not rows:
        raise ValueError("simulate_batch: no runs given")
    P = pack_batch(model, rows)
    shapes = {(int(r[L.N_JOINTS]), int(r[L.N_CUFFS])) for r in P}
    if len(shapes) != 1:
        raise ValueError("simulate_batch: every run must have the same joints and cuffs")
    n, nc = shapes.pop()
    B = len(rows)
    acc = np.zeros((B, S.ACC_SIZE))
    cnt = np.zeros((B, S.CNT_SIZE), dtype=np.int64)
    info = np.zeros((B, 2))
    status = np.zeros(B, dtype=np.int64)
    threads = max(1, min(workers or os.cpu_count() or 1, numba.config.NUMBA_NUM_THREADS))
    previous = numba.get_num_threads()
    numba.set_num_threads(threads)
    use_lanes = lanes and B > threads and lanes_support(P)
    kernel = integrate_batch_lanes if use_lanes else integrate_batch
    try:
        t0 = time.perf_counter()
        kernel(P, acc, cnt, info, status, threads)
        wall = time.perf_counter() - t0
    finally:
        numba.set_num_threads(previous)
    mets = [metrics_from_sums(acc[b], n, nc) if status[b] == S.OK else _failed_metrics(n, nc)
            for b in range(B)]
    return BatchResult(
        overrides=rows,
        rms_eF=np.array([m.rms_eF for m in mets]).reshape(B, nc),
        rms_eF_all=np.array([m.rms_eF_all for m in mets]),
        rms_theta_error=np.array([m.rms_theta_error for m in mets]),
        final_error=np.array([m.final_error for m in mets]),
        peak_error=np.array([m.peak_error for m in mets]),
        status=status, messages=[_message(n, int(status[b]), info[b]) for b in range(B)],
        nfev=cnt[:, S.CNT_NFEV].copy(), wall_time=wall, metrics=mets)
