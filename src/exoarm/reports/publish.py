"""Put a reproduction report into the docs site: ``python -m exoarm.reports.publish``.

Copies ``RUN/report.md`` to ``DOCS/reproduction.md`` (its figure links pointing into
``DOCS/reproduction/``) and the figures it shows to ``DOCS/reproduction/``, so that the
site shows the numbers exactly as ``exoarm reproduce`` wrote them. Usage::

    exoarm reproduce --out runs/reproduce
    python -m exoarm.reports.publish runs/reproduce docs
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

from exoarm.errors import ExoarmError

IMAGE = re.compile(r"!\[([^\]]*)\]\(([^)]+\.png)\)")


def publish(run: str | Path, docs: str | Path) -> Path:
    """Copy the report and its figures; returns the page written."""
    run, docs = Path(run), Path(docs)
    report = run / "report.md"
    if not report.is_file():
        raise ExoarmError(f"{report}: no such file (run `exoarm reproduce --out {run}`)")
    text = report.read_text(encoding="utf-8")
    missing = [m.group(2) for m in IMAGE.finditer(text) if not (run / m.group(2)).is_file()]
    if missing:
        raise ExoarmError(f"{run}: {missing[0]}: no such figure (the report shows it)")
    figures = docs / "reproduction"
    if figures.exists():
        shutil.rmtree(figures)
    figures.mkdir(parents=True)
    for name in sorted(set(m.group(2) for m in IMAGE.finditer(text))):
        shutil.copyfile(run / name, figures / Path(name).name)
    page = docs / "reproduction.md"
    note = (f"<!-- written by `python -m exoarm.reports.publish {run} {docs}` from "
            "`exoarm reproduce`; do not edit by hand -->\n")
    page.write_text(note + IMAGE.sub(lambda m: f"![{m.group(1)}](reproduction/"
                                     f"{Path(m.group(2)).name})", text), encoding="utf-8")
    return page


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m exoarm.reports.publish RUN_FOLDER DOCS_FOLDER", file=sys.stderr)
        return 2
    try:
        print(f"wrote {publish(*args)}")
    except ExoarmError as exc:
        print(f"exoarm: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
