"""Speed of exoarm against the SciPy script a researcher would write, in one run.

    make bench        (or: .venv/bin/python benchmarks/run.py [--quick])

Times, on the paper's case (20 s, H1 = 101, H2 = 343, rtol = atol = 1e-6 for both):

(a) one exoarm simulation (states on the 1 kHz grid and the RMS force errors, like for
    like with (c)), and the same with every metric;
(b) 500 simulations with different gains through ``exoarm.simulate_batch`` (a vector
    of runs per thread in SIMD lanes; the force errors, then every metric), and the same with
    ``lanes=False`` (one run per thread);
(c) the same single case through ``benchmarks/paper_numpy.py`` (NumPy + solve_ivp RK45,
    t_eval on the 1 kHz grid), each run of it between runs of (a), so that the ratio
    (c)/(a) sees the machine's drift in both;
(d) the paper's optimization: BCMO, NP = 50, MaxGen = 10 (550 evaluations) over
    H1, H2 in [1, 500], objective RMS(e_F4), batches through ``simulate_batches``; a
    point BCMO visits again (it clips to the box, so corners recur) is not simulated
    again; also at rtol = atol = 1e-7 and 1e-8, since 1e-6 is not converged everywhere in
    the box (``python -m exoarm.reports.tolerance``); each run of it right after a run
    of (c), so that its time in units of (c) compares two runs seconds apart;
(e) ``exoarm compare --tune`` at rtol = atol = 1e-8: the six controllers of the library,
    each tuned by BCMO and by CMA-ES with 550 evaluations of RMS(e_F4), then simulated
    (between two runs of (c));
(f) a robustness study of 4,096 runs of the paper's case (K, B and the masses uniform
    within +-20 %): here, and on a two-worker Dask LocalCluster on the same machine;
(g) the controller at 1 kHz with one sample of delay against the continuous loop, at
    rtol = atol = 1e-6, and (for the dependence on the tolerance) at 1e-7, 1e-8, 1e-10;
    and in a batch of 256 runs in lanes against the same batch continuous;

and prints each time with the ratio (c)/(a) at the end (each phase on stderr as it
starts). Compilation is measured apart, in fresh
processes: ``exoarm.load_model`` (which compiles nothing), one ``exoarm.simulate`` with
an empty kernel cache (compiles what a single run needs), the same with the cache it
left (load only), and the batch kernels (SIMD lanes) on top.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))

TOL = {"solver.rtol": 1e-6, "solver.atol": 1e-6}
FIRST_CALL = (
    "import os, time; t0 = time.perf_counter(); import exoarm; "
    "m = exoarm.load_model('paper2023', {'solver.rtol': 1e-6, 'solver.atol': 1e-6}); "
    "exoarm.simulate(m); t1 = time.perf_counter(); "
    "exoarm.simulate_batch(m, [{}] * ((os.cpu_count() or 1) + 1)); "  # the lane kernels
    "print(t1 - t0, time.perf_counter() - t1)"
)


def _first_call(cache: str) -> tuple[float, float, str]:
    """(seconds to the end of one simulate, seconds of a lane batch after it, stderr)."""
    env = {**os.environ, "EXOARM_CACHE_DIR": cache}
    out = subprocess.run([sys.executable, "-c", FIRST_CALL], env=env, check=True,
                         capture_output=True, text=True)
    single, batch = (float(x) for x in out.stdout.strip().splitlines()[-1].split())
    return single, batch, out.stderr


LOAD = ("import time; t0 = time.perf_counter(); import exoarm; "
        "exoarm.load_model('paper2023'); print(time.perf_counter() - t0)")


def _load_model_call(cache: str) -> float:
    """Seconds to import exoarm and load the paper's model in a fresh process (with an
    empty kernel cache: loading compiles nothing, ``tests/model/test_schema.py``)."""
    env = {**os.environ, "EXOARM_CACHE_DIR": cache}
    out = subprocess.run([sys.executable, "-c", LOAD], env=env, check=True,
                         capture_output=True, text=True)
    return float(out.stdout.strip().splitlines()[-1])


def _cli_first_call(cache: str) -> float:
    """Seconds of ``exoarm simulate`` (the command, figures included) in a fresh process
    with the kernel cache at ``cache``."""
    env = {**os.environ, "EXOARM_CACHE_DIR": cache, "EXOARM_PROGRESS": "0"}
    exe = Path(sys.executable).with_name("exoarm")
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run([str(exe), "simulate", "--out", str(Path(out) / "run")], env=env,
                       check=True, capture_output=True, text=True)
        return time.perf_counter() - t0


def _median(f, repeat: int) -> tuple[float, float]:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


_T0 = time.perf_counter()


def _step(text: str) -> None:
    """Where the bench is, on stderr (the table comes at the end, on stdout)."""
    print(f"bench: {text} ({time.perf_counter() - _T0:.0f} s so far)", file=sys.stderr,
          flush=True)


def _rounds(base, case, rounds: int, per_round: int) -> tuple[list[float], list[float]]:
    """The times of ``rounds`` times one base call then ``per_round`` case calls (base
    times, case times), so that both see the machine's drift alike (it moves by tens of
    per cent within minutes on the development machine)."""
    tb, tc = [], []
    for _ in range(rounds):
        tb.append(_median(base, 1)[0])
        tc += [_median(case, 1)[0] for _ in range(per_round)]
    return tb, tc


def _interleaved(base, case, rounds: int,
                 per_round: int) -> tuple[float, float, float, float]:
    """(median, min of base; median, min of case) of :func:`_rounds`."""
    tb, tc = _rounds(base, case, rounds, per_round)
    return statistics.median(tb), min(tb), statistics.median(tc), min(tc)


def _paired(base, case, rounds: int) -> tuple[float, float, list[float]]:
    """(median, min of case; case / base of each round) of :func:`_rounds` with one case
    call a round, so that each ratio compares two calls a few seconds apart."""
    tb, tc = _rounds(base, case, rounds, 1)
    return statistics.median(tc), min(tc), [c / b for b, c in zip(tb, tc, strict=True)]


# The absolute targets were set on a day when (c) took this long (docs/performance.md,
# 0.1.0); scaled by this run's (c), they are the same work in units of the baseline.
C_WHEN_SET = 0.97


def _cluster_overhead(model) -> tuple[float, float | None]:
    """(local s, LocalCluster s) of a 4,096-run robustness study; None without Dask."""
    from exoarm.model.schema import build_model
    from exoarm.reports.robustness import robustness

    raw = model.to_mapping()
    raw["uncertainty"] = (
        [{"path": f"cuffs.{c}.{k}", "distribution": "uniform", "spread": 0.2,
          "relative": True} for c in range(1, 5) for k in ("K", "B")]
        + [{"path": f"masses.{b}.mass", "distribution": "uniform", "spread": 0.2,
            "relative": True} for b in range(1, 4)])
    uncertain = build_model(raw, origin="bench")
    robustness(uncertain, samples=64, seed=1)  # kernels loaded
    t0 = time.perf_counter()
    robustness(uncertain, samples=4096, seed=0)
    local = time.perf_counter() - t0
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        return local, None
    cores = os.cpu_count() or 2
    with LocalCluster(n_workers=2, threads_per_worker=max(1, cores // 2), processes=True,
                      dashboard_address=None, silence_logs=40) as cluster, \
            Client(cluster) as client:
        robustness(uncertain, samples=256, seed=1, client=client)  # workers load kernels
        t0 = time.perf_counter()
        robustness(uncertain, samples=4096, seed=0, client=client)
        remote = time.perf_counter() - t0
    return local, remote


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    rep = 3 if args.quick else 10

    _step("starts in fresh processes: load_model, cold and cached simulate and command"
          " (about 2 min)")
    with tempfile.TemporaryDirectory() as cache:
        load = min(_load_model_call(cache) for _ in range(3))
        cold, cold_batch, notice = _first_call(cache)
        warm, warm_batch, _ = _first_call(cache)
    with tempfile.TemporaryDirectory() as cache:
        cli_cold, cli_warm = _cli_first_call(cache), _cli_first_call(cache)

    import exoarm
    import paper_numpy

    model = exoarm.load_model("paper2023", TOL)
    exoarm.simulate(model)  # load kernels (cached)
    rng = np.random.default_rng(0)
    gains = rng.uniform(1.0, 500.0, size=(500, 2))
    overrides = {"controller.H1": gains[:, 0], "controller.H2": gains[:, 1]}
    exoarm.simulate_batch(model, {k: v[:2] for k, v in overrides.items()})

    _step("(a) single runs and (c) the SciPy script, alternating")
    # (a) like for like with (c), each (c) among (a)s: the trajectory and the force
    # errors; then every metric
    c_med, c_min, a_med, a_min = _interleaved(lambda: paper_numpy.simulate(rtol=1e-6, atol=1e-6),
                                              lambda: exoarm.simulate(model, metrics="forces"),
                                              max(3, rep // 2), 6)
    a_all, _ = _median(lambda: exoarm.simulate(model), rep * 3)
    r = exoarm.simulate(model)
    _step("(b) batches of 500")
    b_med, b_min = _median(lambda: exoarm.simulate_batch(model, overrides, metrics="forces"),
                           max(1, rep // 3))
    b_all, _ = _median(lambda: exoarm.simulate_batch(model, overrides), max(1, rep // 3))
    batch = exoarm.simulate_batch(model, overrides)
    b1_med, b1_min = _median(lambda: exoarm.simulate_batch(model, overrides, lanes=False,
                                                           metrics="forces"),
                             max(1, rep // 3))
    ref = paper_numpy.simulate(rtol=1e-6, atol=1e-6)

    from exoarm.optimization.bcmo import BCMO, run
    from exoarm.reports.optimization_study import BOX, objective_batch

    opt = {}
    finer = {tol: exoarm.load_model("paper2023", {"solver.rtol": tol, "solver.atol": tol})
             for tol in (1e-7, 1e-8)}

    def paper_optimization(m: exoarm.Model = model, key: object = "r") -> None:
        # a fresh objective each time: it remembers the gain pairs it has simulated
        opt[key] = run(BCMO(BOX, np_=50, generations=10, seed=0), objective_batch(m))

    def scipy() -> None:
        paper_numpy.simulate(rtol=1e-6, atol=1e-6)

    _step("(d) the paper's optimization at 1e-6, 1e-7, 1e-8, each after a run of (c)")
    # (d) at 1e-6 and 1e-8, each run after a run of (c): the targets in units of (c)
    d_med, d_min, d_ratios = _paired(scipy, paper_optimization, max(3, rep // 3))
    d_fine = {}
    for tol, m in finer.items():
        d_fine[tol] = _paired(scipy, lambda m=m, tol=tol: paper_optimization(m, tol),
                              max(3, rep // 3) if tol == 1e-8 else max(1, rep // 5))

    _step("(e) the tuned comparison")
    from exoarm.reports.compare import LIBRARY, compare

    converged = finer[1e-8]
    # load (or compile) every kernel the comparison uses, outside the timing
    compare(converged.with_overrides({"scenario.T": 0.2}), LIBRARY, tune=True, budget=100)
    e_base = _median(scipy, 1)[0]
    t0 = time.perf_counter()
    cmp, _ = compare(converged, LIBRARY, tune=True, budget=550, seed=0)
    e_time = time.perf_counter() - t0
    e_base = (e_base + _median(scipy, 1)[0]) / 2  # (c) just before and just after

    _step("(f) a robustness study here and on a LocalCluster")
    f_local, f_cluster = _cluster_overhead(model)

    _step("(g) the 1 kHz loop against the continuous one")
    # (g) the controller at 1 kHz with one sample of delay against the continuous loop,
    # at the same tolerance (the same model otherwise)
    sampled = model.with_overrides({"control_loop.rate_hz": 1000.0,
                                    "control_loop.delay_samples": 1})
    exoarm.simulate(sampled, metrics="forces")
    ga_med, _, g_med, _ = _interleaved(lambda: exoarm.simulate(model, metrics="forces"),
                                       lambda: exoarm.simulate(sampled, metrics="forces"),
                                       rep * 3, 1)
    g_steps = exoarm.simulate(sampled, metrics="forces").stats
    # the same at the finer tolerances: the sampled loop steps onto each of the 20,000
    # ticks (7 evaluations each with dopri5) whatever the tolerance, the continuous run
    # takes more steps as it tightens, so the ratio depends on the tolerance
    g_fine = {}
    for tol, m in {**finer, 1e-10: exoarm.load_model(
            "paper2023", {"solver.rtol": 1e-10, "solver.atol": 1e-10})}.items():
        ms = m.with_overrides({"control_loop.rate_hz": 1000.0,
                               "control_loop.delay_samples": 1})
        exoarm.simulate(ms, metrics="forces")
        cont, _, samp, _ = _interleaved(lambda m=m: exoarm.simulate(m, metrics="forces"),
                                        lambda ms=ms: exoarm.simulate(ms, metrics="forces"),
                                        rep, 1)
        g_fine[tol] = (samp / cont, exoarm.simulate(m, metrics="forces").stats.nfev,
                       exoarm.simulate(ms, metrics="forces").stats.nfev)
    # the same loop in a batch (lanes, every core): 256 of (b)'s gain pairs at 1 kHz
    # against the same continuous, alternating
    few = {k: v[:256] for k, v in overrides.items()}
    exoarm.simulate_batch(sampled, few, metrics="forces")
    gb_cont, _, gb_samp, _ = _interleaved(
        lambda: exoarm.simulate_batch(model, few, metrics="forces"),
        lambda: exoarm.simulate_batch(sampled, few, metrics="forces"), max(2, rep // 3), 1)

    cores = os.cpu_count()
    from exoarm._simd import WIDTH

    print(f"exoarm benchmark, {cores} cores, {WIDTH} runs to a SIMD vector, "
          f"Python {sys.version.split()[0]}")
    print("paper case, T = 20 s, rtol = atol = 1e-6, 1 kHz grid")
    print(f"load_model('paper2023'), fresh process, empty cache: {load:6.2f} s  [target <= 2]"
          " (best of 3)")
    print(f"cold start: one simulate, fresh process, empty cache: {cold:6.2f} s  [target <= 20]"
          f"; then the lane-batch kernels: {cold_batch:.2f} s")
    print(f"cached start: one simulate, fresh process:           {warm:6.2f} s  [target <= 1]"
          f"; a lane batch after it: {warm_batch:.2f} s")
    print(f"the command line, exoarm simulate with its figures, fresh process: empty cache "
          f"{cli_cold:.2f} s, cached {cli_warm:.2f} s")
    print("  notice printed on the cold start: "
          + (notice.strip().splitlines()[0] if notice.strip() else "(none)"))
    print(f"(a) exoarm single run:         median {1e3 * a_med:8.2f} ms  (min {1e3 * a_min:.2f}),"
          f" {r.stats.nfev} evaluations")
    print(f"(a) the same with every metric (joint outputs at each sample): median "
          f"{1e3 * a_all:8.2f} ms")
    print(f"(b) exoarm batch of 500 gains: median {b_med:8.3f} s   (min {b_min:.3f}), "
          f"{int(batch.nfev.sum())} evaluations, {np.sum(batch.status != 0)} failed")
    print(f"(b) the same with every metric: median {b_all:8.3f} s")
    print(f"(b) the same, one run per thread: median {b1_med:8.3f} s   (min {b1_min:.3f});"
          f" lanes {b1_med / b_med:.2f}x faster")
    print(f"(c) SciPy solve_ivp + NumPy:   median {c_med:8.3f} s   (min {c_min:.3f}), "
          f"{ref.nfev} evaluations")
    print(f"(d) paper optimization, BCMO:  median {d_med:8.3f} s   (min {d_min:.3f}), "
          f"{opt['r'].nfev} evaluations ({len(np.unique(opt['r'].X, axis=0))} distinct, "
          f"each simulated once), best RMS(e_F4) {opt['r'].fun:.4f} N at "
          f"H1 = {opt['r'].x[0]:.1f}, H2 = {opt['r'].x[1]:.1f}")
    for tol, (med, low, _) in d_fine.items():
        print(f"(d) the same at rtol = atol = {tol:g}: median {med:8.3f} s   (min {low:.3f}), "
              f"best RMS(e_F4) {opt[tol].fun:.4f} N at H1 = {opt[tol].x[0]:.1f}, "
              f"H2 = {opt[tol].x[1]:.1f}")
    print(f"(e) comparison: {len(LIBRARY)} controllers, each tuned by BCMO and CMA-ES with "
          f"550 evaluations at rtol = atol = 1e-8, then simulated: {e_time:8.2f} s  "
          f"[target <= 30]; winner {cmp['ranking'][0]} "
          f"({cmp['controllers'][cmp['ranking'][0]]['objective']:.4f} N)")
    if f_cluster is not None:
        print(f"(f) robustness study, 4,096 runs of the paper's case (K, B, masses +-20 %): "
              f"local {f_local:.2f} s, two-worker LocalCluster {f_cluster:.2f} s; Dask's "
              f"overhead {100 * (f_cluster / f_local - 1):.0f} %  [target <= 15 %]")
    print(f"(g) 1 kHz loop, one sample of delay: median {1e3 * g_med:8.2f} ms, "
          f"{g_med / ga_med:.1f} x the continuous run (a) timed among them  [target <= 2]; "
          f"{g_steps.naccept} steps ({r.stats.naccept} continuous), {g_steps.nfev} evaluations")
    for tol, (ratio, n_cont, n_samp) in g_fine.items():
        print(f"(g) the same at rtol = atol = {tol:g}: {ratio:.1f} x the continuous run; "
              f"{n_samp} evaluations against {n_cont}")
    print(f"(g) in a batch, 256 of (b)'s gains at 1e-6 (lanes): median {gb_samp:.3f} s, "
          f"{gb_samp / gb_cont:.1f} x the same batch continuous ({gb_cont:.3f} s)")
    print(f"ratio (c)/(a) = {c_med / a_med:.0f}   [target >= 200]")
    d8 = d_fine[1e-8][0]
    print(f"targets: (c)/(a) >= 200 -> {'met' if c_med / a_med >= 200 else 'missed'}; "
          f"(d) at 1e-8 <= 1.5 s -> {'met' if d8 <= 1.5 else 'missed'}; "
          f"(d) at 1e-6 <= 1.2 s -> {'met' if d_med <= 1.2 else 'missed'}; "
          f"load_model <= 2 s -> {'met' if load <= 2 else 'missed'}; "
          f"cold start <= 20 s -> {'met' if cold <= 20 else 'missed'}; "
          f"cached start <= 1 s -> {'met' if warm <= 1 else 'missed'}; "
          f"comparison <= 30 s -> {'met' if e_time <= 30 else 'missed'}; "
          f"1 kHz loop <= 2 x -> {'met' if g_med <= 2 * ga_med else 'missed'}")
    k = c_med / C_WHEN_SET
    print(f"the absolute targets in units of this run's (c) ({c_med:.2f} s against "
          f"{C_WHEN_SET} s when they were set, so x {k:.2f}): "
          f"(d) at 1e-8 {d8 / k:.2f} s <= 1.5 -> {'met' if d8 <= 1.5 * k else 'missed'}; "
          f"(d) at 1e-6 {d_med / k:.2f} s <= 1.2 -> {'met' if d_med <= 1.2 * k else 'missed'}; "
          f"cold start {cold / k:.1f} s <= 20 -> {'met' if cold <= 20 * k else 'missed'}; "
          f"cached start {warm / k:.2f} s <= 1 -> {'met' if warm <= k else 'missed'}; "
          f"comparison {e_time / k:.1f} s <= 30 -> {'met' if e_time <= 30 * k else 'missed'}")

    def units(ratios: list[float]) -> str:
        each = ", ".join(f"{C_WHEN_SET * x:.2f}" for x in ratios)
        return f"{C_WHEN_SET * statistics.median(ratios):.2f} s (rounds: {each})"

    u8, u6 = (C_WHEN_SET * statistics.median(d_fine[1e-8][2]),
              C_WHEN_SET * statistics.median(d_ratios))
    ue = C_WHEN_SET * e_time / e_base
    print(f"the same, each against the (c) run just before it (median of the rounds' "
          f"ratios x {C_WHEN_SET} s): (d) at 1e-8 {units(d_fine[1e-8][2])} <= 1.5 -> "
          f"{'met' if u8 <= 1.5 else 'missed'}; (d) at 1e-6 {units(d_ratios)} <= 1.2 -> "
          f"{'met' if u6 <= 1.2 else 'missed'}; comparison {ue:.1f} s (against the mean of "
          f"(c) just before and after, {e_base:.2f} s) <= 30 -> "
          f"{'met' if ue <= 30 else 'missed'}")
    print(f"agreement: max |theta_exoarm - theta_scipy| = "
          f"{np.max(np.abs(r.theta - ref.y[:4].T)):.2e} rad")


if __name__ == "__main__":
    main()
