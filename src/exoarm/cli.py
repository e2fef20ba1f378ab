"""Command line: ``exoarm simulate``, ``optimize``, ``compare``, ``robustness``, ``reproduce``,
``cache``.

Errors a user can cause print one line, ``exoarm: error: ...``, and exit with status 2;
no traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

from exoarm.errors import ExoarmError, ModelError, OutputError


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line, as exoarm's own: no usage block."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _out(args: argparse.Namespace, default: Path) -> Path:
    """The run folder to write, checked before the work (``--out`` or ``default``); a
    ``--store`` must lie outside it (the run folder is replaced whole)."""
    import os

    from exoarm.runfolder import check_target

    out = check_target(args.out if args.out is not None else default)
    store = getattr(args, "store", None)
    if store is not None and Path(os.path.abspath(store)).is_relative_to(
            Path(os.path.abspath(out))):
        raise OutputError(f"--store {store}: inside the run folder {out}, which the run "
                          "replaces whole; put the store elsewhere")
    return out


def _check_common(args: argparse.Namespace) -> None:
    """Seeds and worker counts, before anything runs."""
    for name in ("seed", "sample_seed"):
        value = getattr(args, name, None)
        if value is not None and not 0 <= value < 2**31:
            raise ModelError(f"--{name.replace('_', '-')}: must be in 0..2^31 - 1, got {value}")
    workers = getattr(args, "workers", None)
    if workers is not None and workers < 1:
        raise ModelError(f"--workers: must be >= 1, got {workers}")


@contextlib.contextmanager
def _cluster(args: argparse.Namespace, wanted: bool = True) -> Iterator[Any]:
    """The Dask client of ``--scheduler`` (or ``$EXOARM_SCHEDULER``), closed when the
    block ends; None for this machine, or where the command sends nothing to a cluster
    (``wanted`` False: the variable is not even read)."""
    from exoarm.simulation.cluster import connect

    client = connect(args.scheduler) if wanted else None
    try:
        yield client
    finally:
        if client is not None:
            client.close()


def _overrides(assignments: Sequence[str]) -> dict:
    from exoarm.model.load import parse_assignment

    return dict(parse_assignment(a) for a in assignments)


def cmd_simulate(args: argparse.Namespace) -> int:
    from exoarm.figures import save_figures
    from exoarm.model.load import load_model
    from exoarm.progress import Progress
    from exoarm.runfolder import run_folder, write_csv, write_json
    from exoarm.simulation.simulate import require_outputs, simulate

    model = load_model(args.model, _overrides(args.set))
    out = _out(args, Path("runs") / model.name)
    require_outputs([model], signals=args.csv or not args.no_figures)
    progress = Progress(enabled=False if args.quiet else None)
    result = simulate(model, progress=progress)  # shows itself after a few seconds
    summary = result.summary()
    with run_folder(out) as tmp:
        write_json(tmp / "summary.json", summary)
        write_json(tmp / "model.json", model.to_mapping())
        if args.csv:  # every digit: the numbers read back are the run's own
            write_csv(tmp / "signals.csv", result.to_pandas(), progress)
        if not args.no_figures:
            save_figures(result, tmp)
    if args.json:
        print(json.dumps(json.loads((out / "summary.json").read_text()), indent=2))
    else:
        m = result.metrics
        print(f"{model.name}: RMS(e_F) per cuff = "
              + ", ".join(f"{v:.4f}" for v in m.rms_eF) + " N; final |theta_ds - theta| = "
              + ", ".join(f"{abs(v):.4f}" for v in m.final_error) + " rad; "
              + f"{result.stats.nfev} evaluations, {1e3 * result.stats.wall_time:.1f} ms")
        print(f"wrote {out}/")
    return 0


def cmd_optimize(args: argparse.Namespace) -> int:
    from exoarm.model.load import load_model
    from exoarm.optimization.objectives import parse_objective, parse_variables
    from exoarm.resources import require_rows

    model = load_model(args.model, _overrides(args.set))
    variables = parse_variables(args.vars, model)
    objective = parse_objective(args.objective, len(model.cuffs))
    if objective.robust:
        from dataclasses import replace

        if args.samples < 1:
            raise ModelError(f"--samples: at least 1, got {args.samples}")
        if not model.uncertainty:
            raise ModelError(f"--objective {objective.text}: the model has no "
                             "[[uncertainty]] entries to take statistics over")
        objective = replace(objective, samples=args.samples, seed=args.sample_seed)
        require_rows(args.np * args.samples, "--np x --samples")
    for v in variables:  # every variable must be a numeric field the model accepts
        for value in (v.low, v.high):
            try:
                model.with_overrides({v.path: value})
            except ModelError as exc:  # it was said as an override: say it as --vars
                text = str(exc)
                raise ModelError("--vars " + text.removeprefix("--set ") if
                                 text.startswith("--set ") else f"--vars {v.path}: {text}"
                                 ) from None
        node = model.to_mapping()
        for part in v.path.split("."):
            node = node[int(part) - 1] if isinstance(node, list) else node.get(part)
        if isinstance(node, bool) or not isinstance(node, int | float):
            raise ModelError(f"--vars {v.path}: not a numeric field of the model")
    if args.np < 2 or args.generations < 0:
        raise ModelError("--np must be >= 2 and --generations >= 0")
    if args.landscape and len(variables) != 2:
        raise ModelError(f"--landscape: a landscape is drawn over two variables; --vars "
                         f"names {len(variables)}")
    args.landscape = LANDSCAPE if args.landscape is None else args.landscape
    if args.landscape < 0 or args.landscape == 1:
        raise ModelError(f"--landscape: must be 0 (none) or >= 2, got {args.landscape}")
    require_rows(args.np * (args.generations + 1), "--np x (--generations + 1)")
    if len(variables) == 2:
        require_rows(args.landscape ** 2 * (args.samples if objective.robust else 1),
                     f"--landscape {args.landscape}")
    out = _out(args, Path("runs") / f"optimize-{model.name}")
    with _cluster(args) as client:
        return _optimize(args, model, variables, objective, out, client)


def _optimize(args: argparse.Namespace, model: Any, variables: Any, objective: Any,
              out: Path, client: Any) -> int:
    """:func:`cmd_optimize` once its input is checked: tune, write, print."""
    import numpy as np

    from exoarm.optimization.evaluator import Evaluator
    from exoarm.optimization.plots import convergence_plot, landscape_plot
    from exoarm.optimization.tune import tune
    from exoarm.progress import Progress
    from exoarm.runfolder import run_folder, write_json

    phases = Progress(enabled=False if args.quiet else None)
    result = tune(model, variables, objective, np_=args.np, generations=args.generations,
                  seed=args.seed, store=args.store, workers=args.workers, client=client,
                  progress=None if not args.quiet else (lambda line: None), phases=phases)
    check = _tight_check(model, variables, objective, result)
    with run_folder(out) as tmp:
        summary = {**result.summary(), "objective": objective.text, "np": args.np,
                   "generations": args.generations, "seed": args.seed,
                   "variables": {v.path: [v.low, v.high] for v in variables},
                   **({"at_tight_tolerance": check} if check else {})}
        write_json(tmp / "best.json", summary)
        header = ",".join([v.path for v in variables] + ["objective"])
        np.savetxt(tmp / "evaluations.csv", np.column_stack([result.X, result.F]),
                   delimiter=",", header=header, comments="")
        convergence_plot(result.best_per_generation, tmp / "convergence.png", objective.text)
        if len(variables) == 2 and args.landscape > 0:
            gx = np.linspace(variables[0].low, variables[0].high, args.landscape)
            gy = np.linspace(variables[1].low, variables[1].high, args.landscape)
            pts = np.array([(x, y) for y in gy for x in gx])
            with Evaluator(model, variables, objective, args.workers, client) as ev, \
                    phases.phase(f"landscape {args.landscape} x {args.landscape}",
                                 len(pts)) as phase:
                vals = np.array([e.objective for e in ev.evaluate(
                    pts, on_result=lambda i, e: phase.advance())])
            landscape_plot(variables, gx, gy, vals.reshape(len(gy), len(gx)), result.X,
                           list(result.best.values()), tmp / "landscape.png", objective.text)
    if args.json:
        print(json.dumps(json.loads((out / "best.json").read_text()), indent=2))
    else:
        best = ", ".join(f"{k} = {v!r}" for k, v in result.best.items())
        print(f"best {objective.text} = {result.best_objective:.6g} at {best} "
              f"({result.evaluations} evaluations, {result.simulated} simulated now, "
              f"{result.wall_time:.1f} s" + (f", compiling {result.compile_time:.1f} s apart)"
                                            if result.compile_time >= 0.05 else ")"))
        if check:
            value = (f"the run failed ({check['failed']})" if "failed" in check
                     else f"{objective.text} = {check['objective']:.6g}")
            print(f"the same point at solver.rtol = {check['rtol']:g}, solver.atol = "
                  f"{check['atol']:g}: {value} (tuned at rtol = {model.solver.rtol:g}, "
                  f"atol = {model.solver.atol:g}; --set solver.rtol={TIGHT:g} --set "
                  f"solver.atol={TIGHT:g} tunes at that tolerance)")
        print(f"wrote {out}/")
    return 0


LANDSCAPE = 25  # --landscape's default: a 25 x 25 grid for two variables

TIGHT = 1e-8
"""The tolerance at which :func:`cmd_optimize` re-simulates a best point tuned at a
looser one (the optimization study's converged tolerance for the paper's objective)."""


def _tight_check(model: Any, variables: Any, objective: Any,
                 result: Any) -> dict[str, float] | None:
    """The best point's objective again with rtol and atol at most :data:`TIGHT`, if the
    run was tuned with adaptive steps at a looser tolerance (not for robust objectives,
    nor when the tolerances are among the variables)."""
    from exoarm.optimization.evaluator import Evaluator

    solver = model.solver
    if (objective.robust or solver.step_control != "adaptive"
            or max(solver.rtol, solver.atol) <= TIGHT
            or any(v.path.startswith("solver.") for v in variables)):
        return None
    rtol, atol = min(solver.rtol, TIGHT), min(solver.atol, TIGHT)
    tight = model.with_overrides({"solver.rtol": rtol, "solver.atol": atol})
    with Evaluator(tight, variables, objective, workers=1) as ev:
        e = ev.evaluate([list(result.best.values())])[0]
    return {"rtol": rtol, "atol": atol, "objective": e.objective,
            **({"failed": e.message or f"status {e.status}"} if e.status != 0 else {})}


def _report(args: argparse.Namespace, out: Path, name: str, result: dict,
            title: str, lines: list[str], draw: Any) -> int:
    """Write ``<name>.json``, ``<name>.md`` (title and table) and the figures (``draw``
    into the folder) into the run folder ``out`` at once; print the JSON or the table."""
    from exoarm.runfolder import run_folder, write_json

    with run_folder(out) as tmp:
        write_json(tmp / f"{name}.json", result)
        (tmp / f"{name}.md").write_text(f"# {title}\n\n" + "\n".join(lines) + "\n",
                                       encoding="utf-8")
        draw(tmp)
    if args.json:
        print(json.dumps(json.loads((out / f"{name}.json").read_text()), indent=2))
    else:
        print("\n".join(lines))
        print(f"wrote {out}/")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from exoarm.figures import save_overlays
    from exoarm.model.load import load_model
    from exoarm.progress import Progress
    from exoarm.reports.compare import compare, prepare, table

    if args.budget is not None and not args.tune:
        raise ModelError("--budget: the evaluations of tuning, so only with --tune (without "
                         "it each controller runs once, with its shipped gains)")
    if args.scheduler is not None and not args.tune:
        raise ModelError("--scheduler: runs the tuning's simulations, so only with --tune "
                         "(without it each controller runs once, here)")
    args.budget = 550 if args.budget is None else args.budget
    model = load_model(args.model, _overrides(args.set))
    names = [c.strip() for c in args.controllers.split(",") if c.strip()]
    out = _out(args, Path("runs") / f"compare-{model.name}")
    prepare(model, names, scenario=args.scenario, tune=args.tune, objective=args.objective,
            budget=args.budget)  # every check before the cluster is asked
    with _cluster(args, wanted=args.tune) as client:
        result, runs = compare(model, names, scenario=args.scenario, tune=args.tune,
                               objective=args.objective, budget=args.budget, seed=args.seed,
                               workers=args.workers, client=client,
                               progress=Progress(enabled=False if args.quiet else None))
    how = (f"tuned by BCMO, {args.budget} evaluations, seed {args.seed}" if args.tune
           else "shipped gains")
    return _report(args, out, "compare", result,
                   f"Controllers on {model.name}, {result['scenario']} scenario ({how})",
                   table(result), lambda folder: save_overlays(runs, folder))


def cmd_robustness(args: argparse.Namespace) -> int:
    from exoarm.model.load import load_model
    from exoarm.progress import Progress
    from exoarm.reports.robustness import prepare, robustness, table, violin_figure

    model = load_model(args.model, _overrides(args.set))
    names = ([c.strip() for c in args.controllers.split(",") if c.strip()]
             if args.controllers is not None else None)
    if names == []:
        raise ModelError(f"--controllers {args.controllers!r}: names no controller type")
    out = _out(args, Path("runs") / f"robustness-{model.name}")
    prepare(model, names, samples=args.samples)  # every check before the cluster is asked
    with _cluster(args) as client:
        result = robustness(model, names, samples=args.samples, seed=args.seed,
                            workers=args.workers, client=client, store=args.store,
                            progress=Progress(enabled=False if args.quiet else None))
    return _report(args, out, "robustness", result,
                   f"Robustness of {model.name}: {args.samples} samples, seed {args.seed}",
                   table(result), lambda folder: violin_figure(result, folder / "robustness.png"))


def cmd_reproduce(args: argparse.Namespace) -> int:
    from exoarm.progress import Progress
    from exoarm.reports.reproduce import reproduce

    if args.scheduler is not None and args.study == "none":
        raise ModelError("--scheduler: runs the study's simulations, so not with --study "
                         "none (the paper's runs alone run here)")
    from exoarm.runfolder import check_target

    out = args.out if args.out is not None else "runs/reproduce"
    check_target(out)  # before the cluster is asked (reproduce checks it again)
    with _cluster(args, wanted=args.study != "none") as client:
        reproduce(out, model=args.model, study=args.study, workers=args.workers,
                  progress=Progress(enabled=False if args.quiet else None), client=client)
    print(f"wrote {out}/report.md")
    return 0


def cmd_cache(args: argparse.Namespace) -> int:
    import time

    from exoarm import kernel_cache as kc

    def mb(n: int) -> str:
        return f"{n / 1e6:.1f} MB"

    if args.clear:
        removed = kc.clear_others()
        kept = f"; kept {kc.current().name}, this exoarm's" if kc.current().is_dir() else ""
        print(f"removed {len(removed)} kernel folder{'s' * (len(removed) != 1)} of other "
              f"sources ({mb(sum(f.bytes for f in removed))}){kept}")
        return 0
    found = kc.folders()
    total = sum(f.bytes for f in found)
    print(f"kernel cache: {kc.CACHE_DIR} ({len(found)} folder{'s' * (len(found) != 1)}, "
          f"{mb(total)})")
    for f in found:
        when = ("last written " + time.strftime("%Y-%m-%d %H:%M", time.localtime(f.modified))
                if f.modified else "empty")
        print(f"  {f.path.name}  {mb(f.bytes):>9}  "
              + ("this exoarm's sources" if f.current else when))
    others = [f for f in found if not f.current]
    if others:
        print(f"exoarm cache --clear removes the {len(others)} of other sources "
              f"({mb(sum(f.bytes for f in others))})")
    return 0


EXAMPLES = {
    "simulate": ("examples:\n  exoarm simulate paper2023 --set controller.H1=120 "
                 "--set cuffs.3.axis=y\n  exoarm simulate --csv --no-figures    "
                 "# runs/paper2023/signals.csv, e.g. for MATLAB's readtable"),
    "optimize": ("example:\n  exoarm optimize paper2023 --vars controller.H1=1:500,"
                 "controller.H2=1:500 --objective rms_eF4 --seed 0 --store runs/tune.sqlite"),
    "compare": ("examples:\n  exoarm compare                   # six controllers, shipped gains"
                "\n  exoarm compare --tune --scenario minimum-jerk --budget 550 --seed 0"),
    "robustness": ("example:\n  exoarm robustness paper2023 --samples 256 --seed 0 "
                   "--controllers hybrid,pd-gravity \\\n    --set 'uncertainty=[{path="
                   "\"cuffs.4.K\", distribution=\"uniform\", spread=0.2, relative=true}]'"),
    "cache": ("examples:\n  exoarm cache            # the kernel folders and their sizes"
              "\n  exoarm cache --clear    # remove those of other exoarm sources"),
    "reproduce": ("examples:\n  exoarm reproduce                 # the report in "
                  "runs/reproduce/, short study\n  exoarm reproduce --study full    "
                  "# the complete optimization study\n  exoarm reproduce --study full "
                  "--scheduler tcp://head:8786   # on a Dask cluster"),
}


def build_parser() -> argparse.ArgumentParser:
    from exoarm import __version__

    parser = _Parser(
        prog="exoarm", description="Simulate, tune and compare controllers of an upper-limb "
        "exoskeleton and its wearer.", epilog="example:\n  exoarm reproduce",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"exoarm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    def command(name: str, text: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=text, description=text[0].upper() + text[1:] + ".",
                              epilog=EXAMPLES[name],
                              formatter_class=argparse.RawDescriptionHelpFormatter)

    sim = command("simulate", "simulate a model and write a run folder")
    sim.add_argument("model", nargs="?", default="paper2023",
                     help="shipped model name or TOML path (default paper2023)")
    sim.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                     help="override a model field, e.g. controller.H1=120 (repeatable)")
    sim.add_argument("--out", help="run folder (default runs/MODEL)")
    sim.add_argument("--json", action="store_true", help="print the summary as JSON")
    sim.add_argument("--csv", action="store_true",
                     help="also write signals.csv: t (s) and every signal on the output "
                          "grid (angles rad, speeds rad/s, torques N m, voltages V, "
                          "forces N), the columns of SimulationResult.to_pandas()")
    sim.add_argument("--no-figures", action="store_true",
                     help="write no figures (they take most of a short run's time)")
    sim.add_argument("--quiet", action="store_true",
                     help="no progress or compile notices on stderr")
    sim.set_defaults(func=cmd_simulate)
    opt = command("optimize", "tune model fields with BCMO by simulation")
    opt.add_argument("model", nargs="?", default="paper2023",
                     help="shipped model name or TOML path (default paper2023)")
    opt.add_argument("--vars", required=True, metavar="PATH=LO:HI,...",
                     help="fields to tune with bounds, e.g. "
                          "controller.H1=1:500,controller.H2=1:500; a bare PATH takes the "
                          "bounds its component declares")
    opt.add_argument("--np", type=int, default=50, help="population size NP (default 50)")
    opt.add_argument("--generations", type=int, default=10, help="MaxGen (default 10)")
    opt.add_argument("--objective", default="rms_eF4",
                     help="rms_eF<k>, rms_eF_all, theta_error, final_error, ..., a weighted "
                          "sum like 0.5*rms_eF4+2*theta_error, or a robust one like "
                          "p95(rms_eF4) (default rms_eF4)")
    opt.add_argument("--seed", type=int, default=0,
                     help="seed of BCMO's random numbers (default 0)")
    opt.add_argument("--samples", type=int, default=64,
                     help="for a robust objective such as p95(rms_eF4): the size of its "
                          "seeded sample set of the model's [[uncertainty]] fields "
                          "(default 64)")
    opt.add_argument("--sample-seed", type=int, default=0,
                     help="seed of that sample set (default 0)")
    opt.add_argument("--store", metavar="RUN.sqlite",
                     help="SQLite file of evaluations; rerunning the command resumes")
    opt.add_argument("--workers", type=int, default=None,
                     help="simulation processes (default all cores)")
    opt.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                     help="fixed model overrides, as for simulate")
    opt.add_argument("--scheduler", default=None, metavar="ADDRESS",
                     help="run the simulations on this Dask scheduler (default "
                          "$EXOARM_SCHEDULER, else this machine)")
    opt.add_argument("--landscape", type=int, default=None, metavar="N",
                     help="for two variables, an N x N grid of the objective, N^2 more "
                          "simulations (default 25; 0: none)")
    opt.add_argument("--out", help="run folder (default runs/optimize-MODEL)")
    opt.add_argument("--json", action="store_true", help="print the result as JSON")
    opt.add_argument("--quiet", action="store_true", help="no progress lines")
    opt.set_defaults(func=cmd_optimize)
    from exoarm.reports.compare import LIBRARY, SCENARIOS

    cmp = command("compare", "run controllers side by side on one arm, wearer and objective")
    cmp.add_argument("model", nargs="?", default="paper2023",
                     help="shipped model name or TOML path (default paper2023)")
    cmp.add_argument("--controllers", default=",".join(LIBRARY), metavar="A,B,...",
                     help=f"controller types (default {','.join(LIBRARY)})")
    cmp.add_argument("--scenario", choices=SCENARIOS, default=None,
                     help="make the model's step a minimum-jerk reach to its target in 2 s or a "
                          "0.25 Hz sinusoid about it (default the model's own scenario)")
    cmp.add_argument("--tune", action="store_true",
                     help="tune each controller's gains by BCMO (CMA-ES beside it)")
    cmp.add_argument("--objective", default=None,
                     help="what tuning minimises and the table ranks by, as for optimize "
                          "(default the last cuff's RMS force error: rms_eF4 on paper2023)")
    cmp.add_argument("--budget", type=int, default=None,
                     help="evaluations per tuning run, with --tune (default 550; at least 100: "
                          "BCMO's first population of 50 and one generation; rounded down "
                          "to a whole generation)")
    cmp.add_argument("--seed", type=int, default=0, help="optimizer seed (default 0)")
    cmp.add_argument("--workers", type=int, default=None, help="threads (default all cores)")
    cmp.add_argument("--scheduler", default=None, metavar="ADDRESS",
                     help="with --tune, run the tuning's simulations on this Dask scheduler "
                          "(default $EXOARM_SCHEDULER, else this machine)")
    cmp.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                     help="model overrides, as for simulate")
    cmp.add_argument("--out", help="run folder (default runs/compare-MODEL)")
    cmp.add_argument("--json", action="store_true", help="print the comparison as JSON")
    cmp.add_argument("--quiet", action="store_true", help="no progress lines")
    cmp.set_defaults(func=cmd_compare)

    rob = command("robustness", "the spread of the metrics under the model's uncertain fields")
    rob.add_argument("model", nargs="?", default="paper2023",
                     help="shipped model name or TOML path (default paper2023)")
    rob.add_argument("--samples", type=int, default=256, help="sample set size (default 256)")
    rob.add_argument("--seed", type=int, default=0, help="seed of the sample set (default 0)")
    rob.add_argument("--controllers", default=None, metavar="A,B,...",
                     help="controller types, each on the same samples (default the model's)")
    rob.add_argument("--workers", type=int, default=None, help="threads (default all cores)")
    rob.add_argument("--store", metavar="R.sqlite",
                     help="SQLite file of each sample's metrics; a rerun resumes")
    rob.add_argument("--scheduler", default=None, metavar="ADDRESS",
                     help="run on a Dask cluster (tcp://host:8786; default $EXOARM_SCHEDULER, "
                          "else this machine)")
    rob.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                     help="model overrides, as for simulate (uncertainty=[{...}] too)")
    rob.add_argument("--out", help="run folder (default runs/robustness-MODEL)")
    rob.add_argument("--json", action="store_true", help="print the result as JSON")
    rob.add_argument("--quiet", action="store_true", help="no progress lines")
    rob.set_defaults(func=cmd_robustness)

    rep = command("reproduce", "reproduce the paper under each reading")
    rep.add_argument("--out", help="run folder (default runs/reproduce)")
    rep.add_argument("--model", default="paper2023", help=argparse.SUPPRESS)
    rep.add_argument("--study", choices=("short", "full", "quick", "none"), default="short",
                     help="optimization study: short (30 x 30 grid, 2 seeds, the other "
                          "optimizers under the first reading only; the default, a few "
                          "minutes on 2 cores), full (100 x 100 grid, 20 seeds, every "
                          "optimizer under every reading; 15 to 40 minutes on 2 cores), "
                          "quick (test-sized), none (the reproduction table and figures "
                          "only: no study, controller comparison or hardware section)")
    rep.add_argument("--workers", type=int, default=None, help="threads (default all cores)")
    rep.add_argument("--scheduler", default=None, metavar="ADDRESS",
                     help="run the study's, the comparison's and the hardware section's "
                          "simulations on this Dask scheduler (default $EXOARM_SCHEDULER, "
                          "else this machine)")
    rep.add_argument("--quiet", action="store_true",
                     help="no progress or compile notices on stderr")
    rep.set_defaults(func=cmd_reproduce)

    cache = command("cache", "list the compiled-kernel cache, or clear what no longer serves")
    cache.add_argument("--clear", action="store_true",
                       help="remove the kernel folders of other exoarm sources (older "
                            "versions, other checkouts), keeping this one's; run it while "
                            "no other exoarm version is running")
    cache.set_defaults(func=cmd_cache)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``exoarm`` command."""
    args = build_parser().parse_args(argv)  # --help, --version: nothing heavy imported
    from exoarm.runfolder import Terminated
    from exoarm.simulation import compiled

    was_quiet = compiled.quiet
    try:
        _check_common(args)
        compiled.quiet = was_quiet or getattr(args, "quiet", False)  # compile notices too
        return args.func(args)
    except ExoarmError as exc:
        print(f"exoarm: error: {exc}", file=sys.stderr)
        return 2
    except MemoryError as exc:  # what the checks before the work could not foresee
        print(f"exoarm: error: out of memory ({exc or 'MemoryError'}); ask for less "
              "(scenario.T / solver.dt, --samples, --budget)", file=sys.stderr)
        return 2
    except Terminated:  # SIGTERM while a run folder was written: it is gone
        print("exoarm: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("exoarm: interrupted", file=sys.stderr)
        return 130
    finally:
        compiled.quiet = was_quiet


if __name__ == "__main__":
    sys.exit(main())
