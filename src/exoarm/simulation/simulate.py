"""The simulation entry points: :func:`simulate` (one run), :func:`simulate_batch` and
:func:`simulate_batches`."""

from __future__ import annotations

import contextlib
import itertools
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba
import numpy as np
from numba.core import types

from exoarm import layout as L
from exoarm._simd import VECTOR
from exoarm.errors import ModelError, SimulationError
from exoarm.metrics import Metrics, failed_metrics, metrics_from_sums
from exoarm.model.params import Model
from exoarm.physics.dispatch import Choice
from exoarm.physics.pack import pack, pack_batch
from exoarm.progress import Progress, alongside
from exoarm.resources import (
    BYTES_PER_ROW,
    available_bytes,
    cores,
    require,
    require_rows,
    size_text,
)
from exoarm.simulation import driver
from exoarm.simulation.choice import (
    inertia_angles,
    loop_choice,
    loop_choice_names,
    single_run_choice,
)
from exoarm.simulation.compiled import prepare_any, ready
from exoarm.simulation.result import BatchResult, SimulationResult, SolverStats


def _message(model: Model, status: int, info: np.ndarray, p: np.ndarray | None = None) -> str:
    if status == L.OK:
        return L.STATUS_TEXT[L.OK]
    n = model.n_joints
    if status == L.NOT_POSITIVE_DEFINITE and info[0] < 0.0:
        r = int(info[1])
        theta0 = np.array(model.scenario.theta0) if p is None else p[L.THETA0:L.THETA0 + n]
        q = theta0 if r == 0 else inertia_angles(n)[r - 1]
        return (f"arm: the inertia matrix M(q) is not positive definite at q = "
                f"{np.array2string(q, precision=3)} rad (add link or motor inertia, or "
                "masses that move with every joint)")
    where = ""
    idx = int(info[1])
    if idx >= 0:
        kind = ("angle", "speed", "armature current")[idx // n]
        where = f", joint {idx % n + 1} {kind}"
    return f"simulation stopped at t = {info[0]:.6g} s: {L.STATUS_TEXT[status]}{where}"


def simulate(model: Model, *, overrides: Mapping[str, Any] | None = None,
             check: bool = True, metrics: str = "all",
             progress: Progress | None = None) -> SimulationResult:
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
    metrics : str
        ``"all"`` (default) or ``"forces"``, as in :func:`simulate_batch`.
    progress : Progress, optional
        Where a run still going after :data:`QUIET_FOR` s shows how far it is (output
        samples done, time left); the default shows nothing.

    Returns
    -------
    SimulationResult
        States and outputs on the grid ``k * solver.dt``, metrics and solver counters.

    Raises
    ------
    ModelError
        M(q) is not positive definite (checked before the first step, whatever
        ``check`` says), or an override is invalid.
    SimulationError
        The state blew up (naming the time and joint) or the step size collapsed.
    ValueError
        ``metrics`` is neither ``"all"`` nor ``"forces"``.
    """
    if overrides:
        model = model.with_overrides(overrides)
    return _simulate_many([model], check, metrics, alone_in_lanes=False,
                          progress=progress)[0]


QUIET_FOR = 2.0  # s a single run goes before it shows progress


def _filled(column: np.ndarray) -> int:
    """How many samples of an output column the kernel has written: it writes them in
    order over a column of NaN (a binary search, not a scan of millions)."""
    lo, hi = 0, column.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if np.isnan(column[mid]):
            hi = mid
        else:
            lo = mid + 1
    return lo


@contextlib.contextmanager
def _watch_grid(progress: Progress | None, column: np.ndarray) -> Iterator[None]:
    """While the block runs, a phase of ``progress`` counting the samples of ``column``
    written, opened only once the run has gone :data:`QUIET_FOR` s."""
    if progress is None or not progress.enabled:
        yield
        return

    def poll(stop: threading.Event) -> None:
        if stop.wait(QUIET_FOR):
            return
        with progress.phase("simulate", column.shape[0], "output samples") as phase:
            while not stop.wait(0.25):
                phase.update(_filled(column))
            phase.update(_filled(column))

    with alongside(poll):
        yield


def simulate_many(models: Sequence[Model], *, check: bool = True,
                  metrics: str = "all") -> list[SimulationResult]:
    """Simulate several models' scenarios, each result as :func:`simulate` gives it.

    Models that share a compiled loop (component types, structure) and an output grid run
    together, in SIMD lanes on one thread (8 runs to a vector with AVX-512, else 4), each
    lane bit for bit the run that :func:`simulate` makes alone; a model that shares them
    with no other runs alone (in the lane kernel if that is compiled and the single run's
    is not). Each result's ``stats.wall_time`` and ``stats.compile_time`` are then those
    of its group, and its trajectories are views of its group's one array.

    Parameters
    ----------
    models : sequence of Model
        The runs.
    check, metrics
        As in :func:`simulate`.

    Returns
    -------
    list of SimulationResult
        In the order of ``models``.
    """
    return _simulate_many(models, check, metrics, alone_in_lanes=True)


def require_outputs(models: Sequence[Model], signals: bool = False) -> None:
    """Refuse, with one line naming ``scenario.T / solver.dt``, runs whose output grids
    (and with ``signals`` their output signals, what figures and CSV files draw on)
    would not fit in memory together: before any of them runs."""
    from exoarm.simulation.signals import N_CUFF_SIGNALS, N_JOINT_SIGNALS

    total, most = 0.0, 0
    for model in models:
        N = int(round(model.scenario.T / model.solver.dt)) + 1
        n, ny = model.n_joints, int(pack(model)[L.N_STATE])
        held = 3 * n if model.control_loop.discrete else 0
        # what _simulate_many allocates: the grid's times and outputs, its states and
        # held commands; then the signals
        total += 8.0 * N * (1 + 3 * n) + 8.0 * N * (ny + held)
        if signals:
            total += 16.0 * N * (N_CUFF_SIGNALS * len(model.cuffs) + N_JOINT_SIGNALS * n)
        most = max(most, N)
    runs = f"{len(models)} runs of " if len(models) > 1 else ""
    count = f"{most:,}" if most < 10**15 else f"{most:.3g}"
    require(total, f"scenario.T / solver.dt: {runs}{count} output samples"
            + (" and their signals" if signals else ""))


def _simulate_many(models: Sequence[Model], check: bool, metrics: str,
                   alone_in_lanes: bool, progress: Progress | None = None
                   ) -> list[SimulationResult]:
    """:func:`simulate_many`; ``alone_in_lanes`` False keeps a run alone on the single
    run's kernel (what :func:`simulate` does)."""
    flag = _metrics_flag(metrics)
    # every grid before any is made (the output signals are checked when asked for)
    require_outputs(models)
    runs = []
    groups: dict[tuple, list[int]] = {}
    for i, model in enumerate(models):
        N = int(round(model.scenario.T / model.solver.dt))
        n = model.n_joints
        p = pack(model)
        p[L.ALL_METRICS] = flag
        # a sampled loop also stores the command held at each sample (U, u_C, law rate)
        held = 3 * n if model.control_loop.discrete else 0
        runs.append((model, p, held))
        # lanes share the loop's code and the structure columns (law and scenario codes,
        # the sampled loop's switch: ``layout.STRUCTURE``), and the grid
        key = (loop_choice(model, p), p[L.STRUCTURE].tobytes(), N, held)
        groups.setdefault(key, []).append(i)
    results: list[SimulationResult] = [None] * len(runs)  # type: ignore[list-item]
    for (sys, _, N, held), idx in groups.items():
        P = np.stack([runs[i][1] for i in idx])
        B, ny = len(idx), int(P[0, L.N_STATE])
        Y = np.full((B, N + 1, ny + held), np.nan)
        acc = np.zeros((B, L.ACC_SIZE))
        cnt = np.zeros((B, L.CNT_SIZE), dtype=np.int64)
        info = np.zeros((B, 2))
        status = np.full(B, -1, dtype=np.int64)
        rest = driver.row_args(P, acc, cnt, info, status,
                               inertia_angles(int(P[0, L.N_JOINTS])), Y)
        t0 = time.perf_counter()
        shared = sum(key[0] == sys for key in groups) > 1
        args = prepare_any(driver.run_rows, _modes(
            sys, rest, B > 1 or (alone_in_lanes and _lanes_at_hand(sys, rest, shared)),
            shared))
        compile_time = time.perf_counter() - t0
        t0 = time.perf_counter()
        with _watch_grid(progress if B == 1 else None, Y[0, :, 0]):
            driver.run_rows(*args)
        wall = time.perf_counter() - t0
        for k, i in enumerate(idx):
            results[i] = _result(runs[i][0], P[k], Y[k], held, acc[k], cnt[k], info[k],
                                 int(status[k]), check, wall, compile_time)
    return results


def _result(model: Model, p: np.ndarray, Y: np.ndarray, held: int, acc: np.ndarray,
            cnt: np.ndarray, info: np.ndarray, st: int, check: bool, wall: float,
            compile_time: float) -> SimulationResult:
    """One finished run's result from its packed vector, stored grid and counters."""
    n, nc = model.n_joints, len(model.cuffs)
    ny = Y.shape[1] - held
    N = Y.shape[0] - 1
    message = _message(model, st, info)
    if st == L.NOT_POSITIVE_DEFINITE and info[0] < 0.0:
        raise ModelError(f"{model.name}: {message}")
    if st != L.OK and check:
        raise SimulationError(f"{model.name}: {message}")
    metrics = (_metrics(acc, p, n, nc) if st == L.OK else failed_metrics(n, nc))
    return SimulationResult(
        model=model, t=np.linspace(0.0, model.scenario.T, N + 1), states=Y[:, :ny],
        held=Y[:, ny:] if held else None, metrics=metrics,
        stats=SolverStats(method=model.solver.method, nfev=int(cnt[L.CNT_NFEV]),
                          naccept=int(cnt[L.CNT_NACCEPT]),
                          nreject=int(cnt[L.CNT_NREJECT]), status=st, message=message,
                          wall_time=wall, compile_time=compile_time))


def _metrics_flag(metrics: str) -> float:
    if metrics not in ("all", "forces"):
        raise ValueError(f"metrics must be 'all' or 'forces', got {metrics!r}")
    return 1.0 if metrics == "all" else 0.0


def _metrics(acc: np.ndarray, p: np.ndarray, n: int, nc: int) -> Metrics:
    """The metrics of one finished run from its sums and packed vector."""
    if p[L.ALL_METRICS] == 0.0:
        return metrics_from_sums(acc, n, nc)
    return metrics_from_sums(acc, n, nc, span=p[L.T_FINAL] - p[L.T_START],
                             theta0=p[L.THETA0:L.THETA0 + n])


Rows = Sequence[Mapping[str, Any]] | Mapping[str, Sequence[Any]]


def _as_rows(overrides: Rows, who: str = "simulate_batch") -> list[dict[str, Any]]:
    """The rows of a batch, refused before they are built if they would not fit
    (``who`` begins the messages)."""
    if isinstance(overrides, Mapping):
        lengths = {len(v) for v in overrides.values()}
        if len(lengths) > 1:
            raise ValueError(f"{who}: every override column needs the same length")
        count = lengths.pop() if lengths else 0
        require_rows(count, who)
        keys = list(overrides)
        return [{k: _plain(overrides[k][i]) for k in keys} for i in range(count)]
    if not isinstance(overrides, Sequence):  # an iterator: taken only as far as fits
        overrides = iter(overrides)
        first = list(itertools.islice(overrides, ROWS_UNASKED))
        if len(first) == ROWS_UNASKED:
            have = available_bytes()
            room = max(ROWS_UNASKED, int(have // (2 * BYTES_PER_ROW)))
            first += itertools.islice(overrides, room - ROWS_UNASKED)
            if next(overrides, None) is not None:
                raise ModelError(f"{who}: more than {room:,} runs would need more "
                                 f"than half of the {size_text(have)} of memory available")
        overrides = first
    require_rows(len(overrides), who)
    return [{k: _plain(v) for k, v in row.items()} for row in overrides]


ROWS_UNASKED = 4096  # rows of an iterator taken before the free memory is read


def _plain(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v


def simulate_batch(model: Model, overrides: Rows, *,
                   workers: int | None = None, lanes: bool = True,
                   metrics: str = "all", client: Any = None,
                   progress: Callable[[int], None] | None = None) -> BatchResult:
    """Simulate many variants of a model in parallel over the CPU cores.

    Rows are grouped by the loop they need (component types and structure: joints, D-H
    rows, cuffs and masses on their links), one compiled loop each. A group with more
    runs than threads goes through SIMD lanes, a vector of runs at a time, others one run at a
    time per thread. Either way each run's numbers are bit for bit those of
    :func:`simulate`.

    Parameters
    ----------
    model : Model
        The base model.
    overrides : sequence or iterator of mappings, or mapping of sequences
        One override mapping per run (``[{"controller.H1": 90}, ...]``), or columns
        (``{"controller.H1": [90, 100], "controller.H2": [300, 340]}``). An iterator is
        taken only as far as half the free memory holds the runs; more is refused.
    workers : int, optional
        Threads to use; default all cores.
    lanes : bool
        False runs every row alone on its thread even where lanes apply (the same
        numbers; for timing the two paths, ``benchmarks/run.py``).
    metrics : str
        ``"all"`` (default): every metric of :class:`~exoarm.metrics.Metrics`;
        ``"forces"``: only the force and angle errors (what the paper's objective
        needs), which spares the joint outputs at every sample.
    client : dask.distributed.Client, optional
        Run the batch on that Dask cluster, in chunks of at least 64 runs per task
        (:mod:`exoarm.simulation.cluster`); the numbers are the local run's, bit for bit.
    progress : callable, optional
        Called with the number of runs finished so far, about 4 times a second while
        the batch runs (from another thread) and once at the end.

    Returns
    -------
    BatchResult
        Metrics per run; a run that fails scores +inf and keeps its message.
    """
    rows = _as_rows(overrides)
    if not rows:
        raise ValueError("simulate_batch: no runs given")
    _metrics_flag(metrics)
    if client is not None:
        from exoarm.simulation.cluster import run_batch

        return run_batch(client, model, rows, metrics, progress)
    return _run_batches([(model, rows)], ["simulate_batch"], workers, lanes, metrics,
                        progress)[0]


def simulate_batches(batches: Sequence[tuple[Model, Rows]], *, workers: int | None = None,
                     lanes: bool = True, metrics: str = "all",
                     progress: Callable[[int], None] | None = None) -> list[BatchResult]:
    """Several batches, each a base model and its override rows, run as one.

    Rows of any of the batches that need the same compiled loop and structure share its
    SIMD lanes: two models that differ only in parameters (a cuff's axis, say) fill the
    same vectors. Where the call has several such groups and none needs more than a
    thread's share of the rows, the groups run side by side, one thread each, largest
    first; otherwise one after another on every thread, as in :func:`simulate_batch`.
    Either way each run's numbers are bit for bit those of :func:`simulate`, and so
    those of each batch given to :func:`simulate_batch` alone (only ``lanes`` of a
    result may differ: a group of a few rows on one thread takes lanes where it would
    go one run per thread on several).

    Parameters
    ----------
    batches : sequence of (Model, rows)
        Each a base model and its rows, as :func:`simulate_batch` takes them.
    workers, lanes, metrics
        As in :func:`simulate_batch`, for the whole call.
    progress : callable, optional
        Called with the number of runs of all batches finished so far, about 4 times a
        second while they run and once at the end.

    Returns
    -------
    list of BatchResult
        One per batch, in order; each one's ``wall_time`` is the whole call's.

    Raises
    ------
    ValueError
        A batch has no rows, override columns of unequal lengths, or runs with other
        joints or cuffs than its first; ``metrics`` is not ``"all"`` or ``"forces"``.
    ModelError
        The rows would not fit in memory, or a row is not a valid override.
    """
    _metrics_flag(metrics)
    todo, names = [], [f"simulate_batches, batch {k}" for k in range(len(batches))]
    for k, ((model, overrides), name) in enumerate(zip(batches, names, strict=True)):
        rows = _as_rows(overrides, name)
        if not rows:
            raise ValueError(f"simulate_batches: batch {k} has no runs")
        todo.append((model, rows))
    require_rows(sum(len(rows) for _, rows in todo), "simulate_batches")
    return _run_batches(todo, names, workers, lanes, metrics, progress) if todo else []


def _run_batches(batches: list[tuple[Model, list[dict[str, Any]]]], names: list[str],
                 workers: int | None, lanes: bool, metrics: str,
                 progress: Callable[[int], None] | None) -> list[BatchResult]:
    """:func:`simulate_batches` of rows already checked, here (``names`` begin each
    batch's messages)."""
    flag = _metrics_flag(metrics)
    starts = np.cumsum([0] + [len(rows) for _, rows in batches])
    B = int(starts[-1])
    P = np.empty((B, L.SIZE))  # each batch packed into its slice: one copy of the rows
    for (model, rows), name, lo, hi in zip(batches, names, starts[:-1], starts[1:],
                                           strict=True):
        P[lo:hi] = pack_batch(model, rows)
        if len({(int(r[L.N_JOINTS]), int(r[L.N_CUFFS])) for r in P[lo:hi]}) != 1:
            raise ValueError(f"{name}: every run must have the same joints and cuffs")
    P[:, L.ALL_METRICS] = flag
    acc = np.zeros((B, L.ACC_SIZE))
    cnt = np.zeros((B, L.CNT_SIZE), dtype=np.int64)
    info = np.zeros((B, 2))
    status = np.full(B, -1, dtype=np.int64)
    threads = max(1, min(workers or cores(), numba.config.NUMBA_NUM_THREADS))
    keyed: dict[tuple, tuple[Model, int, list[list[int]]]] = {}
    for (model, rows), first in zip(batches, starts, strict=False):
        for key, (m, b, idx) in _groups(model, rows, P[first:first + len(rows)]).items():
            if key not in keyed:
                keyed[key] = (m, int(first) + b, [])
            keyed[key][2].append([int(first) + i for i in idx])
    # a group's rows from several batches are taken in turn, one of each, so that each
    # batch's own order (longest first, as an objective sorts its points) holds
    groups = [(loop_choice(m, P[b]), np.array([i for turn in itertools.zip_longest(*parts)
                                              for i in turn if i is not None]))
              for m, b, parts in keyed.values()]
    side_by_side = len(groups) > 1 and max(len(idx) for _, idx in groups) * threads <= B
    per_group = 1 if side_by_side else threads
    jobs = []
    for sys, idx in groups:
        Pg = np.ascontiguousarray(P[idx])
        out = (np.zeros((len(idx), L.ACC_SIZE)), np.zeros((len(idx), L.CNT_SIZE), np.int64),
               np.zeros((len(idx), 2)), np.full(len(idx), -1, dtype=np.int64))
        rest = driver.row_args(Pg, *out, inertia_angles(int(Pg[0, L.N_JOINTS])))
        # a small group (an optimizer's single trial point too) goes one run per thread,
        # unless the lane kernel is at hand and that would compile one
        shared = sum(other == sys for other, _ in groups) > 1
        args = prepare_any(driver.run_rows, _modes(sys, rest, lanes and (
            len(idx) > per_group
            or (len(idx) <= 4 and per_group <= 4 and _lanes_at_hand(sys, rest, shared))),
            shared))
        jobs.append((idx, args, out))
    t0 = time.perf_counter()
    with _watch(progress, [out[3] for _, _, out in jobs]):
        if side_by_side:
            _side_by_side([args for _, args, _ in jobs], threads)
        else:
            for _, args, _ in jobs:
                driver.batch(args, threads)
    wall = time.perf_counter() - t0
    for idx, _, out in jobs:
        acc[idx], cnt[idx], info[idx], status[idx] = out
    if progress is not None:
        progress(B)
    # a batch went in lanes if every group holding rows of it did
    batch_of = np.repeat(np.arange(len(batches)), np.diff(starts))
    in_lanes = np.ones(len(batches), dtype=bool)
    for idx, args, _ in jobs:
        in_lanes[batch_of[idx]] &= args[1] is VECTOR
    return [_batch_result(model, rows, P[lo:hi], acc[lo:hi], cnt[lo:hi], info[lo:hi],
                          status[lo:hi], wall, bool(k))
            for (model, rows), lo, hi, k in zip(batches, starts[:-1], starts[1:], in_lanes,
                                                strict=True)]


def _side_by_side(jobs: list[tuple], threads: int) -> None:
    """Run each group's :func:`driver.run_rows` arguments on one thread of a pool of
    ``threads``, the largest groups first."""
    order = sorted(range(len(jobs)), key=lambda k: -jobs[k][3].shape[0])
    with ThreadPoolExecutor(max_workers=min(threads, len(jobs))) as pool:
        try:
            for f in [pool.submit(driver.batch, jobs[k], 1) for k in order]:
                f.result()
        except BaseException:  # Ctrl-C: each group ends with the rows its lanes hold
            for args in jobs:
                args[driver._COUNTER][0] = args[3].shape[0]
            raise


def _batch_result(model: Model, rows: list[dict[str, Any]], P: np.ndarray, acc: np.ndarray,
                  cnt: np.ndarray, info: np.ndarray, status: np.ndarray, wall: float,
                  in_lanes: bool) -> BatchResult:
    """One batch's result from its packed rows, metric sums, counters and outcomes."""
    B = len(rows)
    n, nc = int(P[0, L.N_JOINTS]), int(P[0, L.N_CUFFS])
    models = [model if not _changes_choice(row) else model.with_overrides(row) for row in rows]
    mets = [_metrics(acc[b], P[b], n, nc) if status[b] == L.OK else failed_metrics(n, nc)
            for b in range(B)]
    return BatchResult(
        overrides=rows,
        rms_eF=np.array([m.rms_eF for m in mets]).reshape(B, nc),
        rms_eF_all=np.array([m.rms_eF_all for m in mets]),
        rms_theta_error=np.array([m.rms_theta_error for m in mets]),
        final_error=np.array([m.final_error for m in mets]),
        peak_error=np.array([m.peak_error for m in mets]),
        status=status.copy(), messages=[_message(models[b], int(status[b]), info[b], P[b])
                                        for b in range(B)],
        nfev=cnt[:, L.CNT_NFEV].copy(), wall_time=wall, metrics=mets, lanes=in_lanes)


@contextlib.contextmanager
def _watch(progress: Callable[[int], None] | None,
           statuses: list[np.ndarray]) -> Iterator[None]:
    """While the block runs (kernels that release the GIL), report the rows of
    ``statuses`` that have ended (status set), every 0.25 s from a thread."""
    if progress is None:
        yield
        return

    def poll(stop: threading.Event) -> None:
        while not stop.wait(0.25):
            progress(sum(int(np.count_nonzero(s >= 0)) for s in statuses))

    with alongside(poll):
        yield


def prepare_batches(model: Model) -> None:
    """Compile (or load) the batch kernels ``simulate_batch`` needs for this model, in
    lanes and one run per thread, without running them: for a parent process whose
    workers would otherwise each compile the same kernels at once."""
    P = pack(model)[None, :]
    rest = driver.row_args(P, np.zeros((1, L.ACC_SIZE)), np.zeros((1, L.CNT_SIZE), np.int64),
                           np.zeros((1, 2)), np.zeros(1, np.int64),
                           inertia_angles(model.n_joints))
    sys = loop_choice(model, P[0])
    prepare_any(driver.run_rows, _modes(sys, rest, True))
    prepare_any(driver.run_rows, _modes(sys, rest, False))


def _one_run_choice(sys: Choice, rest: tuple, shared: bool) -> Choice:
    """The Choice of the one-run kernels for a group of rows (``rest``: its
    :func:`driver.row_args`, ``sys``: its loop's choice). A group alone gets a kernel of
    its own controller, scenario and kind of loop (:func:`single_run_choice`), the least
    to compile; groups that differ only in those (``shared``: several in one call, as
    the final runs of a comparison) share the lane loop's choice, one compilation for
    all, which is also taken wherever this process has it loaded. The numbers are the
    same either way."""
    if shared or one_run_loaded(sys):
        return sys
    return single_run_choice(sys, rest[0])


def one_run_loaded(sys: Choice) -> bool:
    """Whether this process holds a one-run kernel of the loop for ``sys``, compiled or
    loaded (a group's structure fixes the rest of its signature)."""
    typ = numba.typeof(sys)
    return any(sig[0] == typ and sig[1] == types.float64
               for sig in list(driver.run_rows.overloads))  # a copy: threads compile


def _modes(sys: Choice, rest: tuple, lanes: bool,
           shared: bool = False) -> list[tuple[tuple, str]]:
    """The kernels ``prepare_any`` tries for :func:`driver.run_rows` with ``rest``
    (:func:`driver.row_args`): runs in lanes first if ``lanes``, then one run, then
    one run at one instant at a time, the one-run kernels of
    :func:`_one_run_choice`."""
    one_sys = _one_run_choice(sys, rest, shared)
    one = [((one_sys, 0.0, VECTOR, *rest), "single run"),
           ((one_sys, 0.0, 0.0, *rest), "one-instant")]
    return [((sys, VECTOR, VECTOR, *rest), "batch"), *one] if lanes else one


def _lanes_at_hand(sys: Choice, rest: tuple, shared: bool = False) -> bool:
    """Whether the lane kernel is compiled (here or on disk) and the single run's is not:
    a run alone then takes it, the same numbers without a compilation."""
    return (ready(driver.run_rows, (sys, VECTOR, VECTOR, *rest))
            and not ready(driver.run_rows, (_one_run_choice(sys, rest, shared), 0.0,
                                            VECTOR, *rest)))


def _changes_choice(row: Mapping[str, Any]) -> bool:
    return any(path.endswith(".type") or path in ("dynamics.variant", "solver.method")
               for path in row)


def _groups(model: Model, rows: list[dict[str, Any]],
            P: np.ndarray) -> dict[tuple, tuple[Model, int, list[int]]]:
    """Row indices by the compiled loop they need (components and structure): per key,
    a model of the group, the index of a row of it, and the rows."""
    keys: dict[tuple, tuple[Model, int, list[int]]] = {}
    structure = P[:, L.STRUCTURE]
    for b, row in enumerate(rows):
        m = model.with_overrides(row) if _changes_choice(row) else model
        key = (loop_choice_names(m), structure[b].tobytes())
        keys.setdefault(key, (m, b, []))[2].append(b)
    return keys


__all__ = ["Metrics", "require_outputs", "simulate", "simulate_batch", "simulate_batches",
           "simulate_many"]
