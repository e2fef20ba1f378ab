"""Writing a run folder atomically: everything or nothing, never half a folder.

Files are written into a temporary sibling folder, which then replaces the target in
two renames; a previous run in the target is removed only after the new one is in place.
Only a run folder is ever replaced: :func:`check_target` refuses, before any work, a
target that is a file, a folder of something else, or a place that cannot be written.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from exoarm.errors import OutputError

MARKER = ".exoarm-run"
"""An empty file in every run folder exoarm writes: what may be replaced."""

RUN_FILES = ("summary.json", "best.json", "compare.json", "robustness.json", "report.md")
"""Files that mark a run folder written before :data:`MARKER` existed."""

_UMASK = os.umask(0)
os.umask(_UMASK)


def is_run_folder(path: Path) -> bool:
    """Whether ``path`` is a folder exoarm may replace: an empty one, or a run folder."""
    if not path.is_dir() or path.is_symlink():
        return False
    return ((path / MARKER).is_file() or any((path / f).is_file() for f in RUN_FILES)
            or not any(path.iterdir()))


def check_target(target: str | Path, option: str = "--out") -> Path:
    """``target`` as a run folder to write, or an :class:`~exoarm.errors.OutputError`
    naming ``option``: call it before the work whose results go there.

    The target must not exist, or be a run folder (or an empty folder), and the nearest
    existing folder above it must take a new folder. Nothing is created.
    """
    text, target = str(target), Path(target)
    if text.strip() == "" or target.name in ("", ".", ".."):
        raise OutputError(f"{option} {text!r}: names no folder of its own; give the "
                          "folder to write the run into")
    if target.is_symlink() or (target.exists() and not target.is_dir()):
        raise OutputError(f"{option} {target}: exists and is not a folder; give another "
                          "path")
    if target.exists() and not is_run_folder(target):
        raise OutputError(f"{option} {target}: exists and is not a run folder (no "
                          f"{MARKER}, and not empty), so it is left alone; give another "
                          "path or remove it")
    ancestor = target.absolute().parent  # the nearest folder that exists takes a new one
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    try:
        if not ancestor.is_dir():
            raise NotADirectoryError(f"{ancestor} is a file")
        os.rmdir(tempfile.mkdtemp(prefix=f".{target.name}.probe-", dir=ancestor))
    except OSError as exc:
        raise OutputError(f"{option} {target}: cannot write a folder there "
                          f"({exc.strerror or exc})") from None
    return target


@contextmanager
def run_folder(target: str | Path, option: str = "--out") -> Iterator[Path]:
    """Yield a temporary folder; on success it becomes ``target`` (checked by
    :func:`check_target` first)."""
    target = check_target(target, option)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
    try:
        yield tmp
        (tmp / MARKER).touch()
        os.chmod(tmp, 0o777 & ~_UMASK)  # as a plain mkdir would (mkdtemp makes 0700)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.old-{tmp.name.rsplit('-', 1)[-1]}")
        target.rename(old)
    tmp.rename(target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def write_json(path: Path, data: Any) -> None:
    """JSON with sorted keys and a trailing newline; non-finite floats become strings."""
    path.write_text(json.dumps(_finite(data), indent=2, sort_keys=True) + "\n",
                    encoding="utf-8")


def _finite(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_finite(v) for v in x]
    return x
