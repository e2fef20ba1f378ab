"""Command line: ``exoarm simulate`` and ``exoarm reproduce``.

Errors a user can cause print one line, ``exoarm: error: ...``, and exit with status 2;
no traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from exoarm.errors import ExoarmError


def _overrides(assignments: Sequence[str]) -> dict:
    from exoarm.model.load import parse_assignment

    return dict(parse_assignment(a) for a in assignments)


def cmd_simulate(args: argparse.Namespace) -> int:
    from exoarm.figures import save_figures
    from exoarm.model.load import load_model
    from exoarm.runfolder import run_folder, write_json
    from exoarm.simulation.simulate import simulate

    model = load_model(args.model, _overrides(args.set))
    result = simulate(model)
    summary = result.summary()
    out = Path(args.out) if args.out else Path("runs") / model.name
    with run_folder(out) as tmp:
        write_json(tmp / "summary.json", summary)
        write_json(tmp / "model.json", dict(model.source))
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


def cmd_reproduce(args: argparse.Namespace) -> int:
    from exoarm.reports.reproduce import reproduce

    out = Path(args.out)
    reproduce(out, model=args.model)
    print(f"wrote {out}/report.md")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="exoarm", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="simulate a model and write a run folder")
    sim.add_argument("model", nargs="?", default="paper2023",
                     help="shipped model name or TOML path (default paper2023)")
    sim.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                     help="override a model field, e.g. controller.H1=120 (repeatable)")
    sim.add_argument("--out", help="run folder (default runs/MODEL)")
    sim.add_argument("--json", action="store_true", help="print the summary as JSON")
    sim.set_defaults(func=cmd_simulate)
    rep = sub.add_parser("reproduce", help="reproduce the paper under each reading")
    rep.add_argument("--out", default="runs/reproduce", help="run folder")
    rep.add_argument("--model", default="paper2023", help=argparse.SUPPRESS)
    rep.set_defaults(func=cmd_reproduce)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``exoarm`` command."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ExoarmError as exc:
        print(f"exoarm: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("exoarm: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
