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
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import Any

from exoarm.errors import OutputError

MARKER = ".exoarm-run"
"""An empty file in every run folder exoarm writes: what may be replaced."""

RUN_FILES = ("summary.json", "best.json", "compare.json", "robustness.json", "report.md")
"""One of these marks a run folder written before :data:`MARKER` existed, if every
entry at its top is a file of the kinds in :data:`OLD_RUN_ENTRIES` (or ``readings/``)."""

OLD_RUN_ENTRIES = (".png", ".json", ".md", ".csv")


def _umask() -> int:
    try:  # Linux says it without changing it
        with open("/proc/self/status", encoding="ascii") as f:
            return next(int(ln.split()[1], 8) for ln in f if ln.startswith("Umask:"))
    except (OSError, StopIteration, ValueError):
        mask = os.umask(0o22)
        os.umask(mask)
        return mask


def is_run_folder(path: Path) -> bool:
    """Whether ``path`` is a folder exoarm may replace: an empty one, one it marked
    (:data:`MARKER`), or one it wrote before it marked them."""
    if not path.is_dir() or path.is_symlink():
        return False
    if (path / MARKER).is_file():
        return True
    entries = list(path.iterdir())
    return not entries or (
        any((path / f).is_file() for f in RUN_FILES)
        and all((e.is_file() and e.suffix in OLD_RUN_ENTRIES)
                or (e.is_dir() and e.name == "readings") for e in entries))


def check_target(target: str | Path, option: str = "--out") -> Path:
    """``target`` as a run folder to write, or an :class:`~exoarm.errors.OutputError`
    naming ``option``: call it before the work whose results go there.

    The target must not exist, or be a run folder (:func:`is_run_folder`), and the
    nearest existing folder above it must take a new folder. Nothing is created. The
    path comes back normalized (``a/../b`` is ``b``), so that what was checked is what
    is written, whatever folders are made on the way.
    """
    text = str(target)
    target = Path(os.path.normpath(text))
    if not text.strip() or target.name in ("", ".", ".."):
        raise OutputError(f"{option} {text!r}: names no folder of its own; give the "
                          "folder to write the run into")
    try:
        if target.is_symlink() or (target.exists() and not target.is_dir()):
            raise OutputError(f"{option} {target}: exists and is not a folder; give "
                              "another path")
        if os.path.ismount(target):
            raise OutputError(f"{option} {target}: is a mount point; give a folder in it")
        if target.exists() and not is_run_folder(target):
            raise OutputError(f"{option} {target}: exists and is not a run folder (no "
                              f"{MARKER}, and not empty), so it is left alone; give "
                              "another path or remove it")
        ancestor = target.absolute().parent  # the nearest folder that exists
        while not ancestor.exists() and ancestor != ancestor.parent:
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            raise NotADirectoryError(f"{ancestor} is a file")
        probe = tempfile.mkdtemp(prefix=f".{target.name}.probe-", dir=ancestor)
    except OSError as exc:
        raise OutputError(f"{option} {target}: cannot write a folder there "
                          f"({exc.strerror or exc})") from None
    try:
        os.rmdir(probe)
    except OSError:
        pass  # an empty hidden folder; the target itself is writable
    return target


@contextmanager
def run_folder(target: str | Path, option: str = "--out") -> Iterator[Path]:
    """Yield a temporary folder; on success it becomes ``target`` (checked by
    :func:`check_target` first, and again before it is replaced). A SIGTERM meanwhile
    (``timeout``, a batch system's limit) removes it, as Ctrl-C does, and raises
    :class:`Terminated`."""
    target = check_target(target, option)
    target.parent.mkdir(parents=True, exist_ok=True)
    with _sigterm_raises() as swapping:
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
        try:
            yield tmp
            (tmp / MARKER).touch()
            mode = tmp.stat().st_mode & 0o7000  # the setgid bit a shared folder gives
            os.chmod(tmp, mode | (0o777 & ~_umask()))  # as mkdir would (mkdtemp: 0700)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        with swapping():
            _swap(tmp, target, option)


class Terminated(KeyboardInterrupt):
    """SIGTERM while a run folder was being written (the folder is gone)."""


@contextmanager
def _sigterm_raises() -> Iterator[Callable[[], Any]]:
    """While the block runs (in the main thread), SIGTERM raises :class:`Terminated` at
    once, and the next one is ignored, so that the cleanup runs to its end; within the
    ``swapping()`` block it waits for the block's end. Elsewhere SIGTERM does what it
    did before: a process killed while it simulates has no folder to remove."""
    import signal
    import threading

    state = {"swapping": False, "pending": False}

    def handler(signum: int, frame: Any) -> None:  # noqa: ARG001
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if state["swapping"]:
            state["pending"] = True
            return
        raise Terminated

    @contextmanager
    def swapping() -> Iterator[None]:
        state["swapping"] = True
        try:
            yield
        finally:
            state["swapping"] = False
        if state["pending"]:
            raise Terminated  # the run is in place; the process still ends as asked

    if threading.current_thread() is not threading.main_thread():
        yield swapping
        return
    before = signal.getsignal(signal.SIGTERM)
    try:
        signal.signal(signal.SIGTERM, handler)
        yield swapping
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL if before is None else before)


def _swap(tmp: Path, target: Path, option: str) -> None:
    """Put the written folder ``tmp`` in place of ``target``."""
    kept = f"the results are in {tmp}"
    if target.exists() and not is_run_folder(target):  # changed while the work ran
        raise OutputError(f"{option} {target}: is no longer a run folder, so it is left "
                          f"alone; {kept}")
    old = None
    try:
        if target.exists():
            old = target.with_name(f".{target.name}.old-{tmp.name.rsplit('-', 1)[-1]}")
            target.rename(old)
        tmp.rename(target)
    except OSError as exc:
        if old is not None and not target.exists():
            try:
                old.rename(target)  # the previous run back in place
            except OSError:
                kept += f", the previous run in {old}"
        raise OutputError(f"{option} {target}: could not be put in place "
                          f"({exc.strerror or exc}); {kept}") from None
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def write_json(path: Path, data: Any) -> None:
    """JSON with sorted keys and a trailing newline; non-finite floats become strings."""
    path.write_text(json.dumps(_finite(data), indent=2, sort_keys=True) + "\n",
                    encoding="utf-8")


CSV_ROWS = 20_000   # rows written at a time by :func:`write_csv`


def write_csv(path: Path, frame: Any, progress: Any = None, *, chunk: int = CSV_ROWS
              ) -> None:
    """A pandas DataFrame as CSV, every digit (``%.17g``: the numbers read back are the
    frame's own), ``chunk`` rows at a time; a frame of more than five chunks is a phase
    of ``progress`` (a :class:`exoarm.progress.Progress`), since a million rows take
    minutes. For a frame of numbers the file is the one ``frame.to_csv(path,
    float_format="%.17g")`` writes (pandas picks a datetime column's format per chunk);
    a failure leaves a partial file, which :func:`run_folder` removes with the folder."""
    n = len(frame)
    long = progress is not None and n > 5 * chunk
    phase = progress.phase(f"writing {path.name}", n, "rows") if long else nullcontext()
    with open(path, "w", encoding="utf-8", newline="") as f, phase as counter:
        for start in range(0, max(n, 1), chunk):
            part = frame.iloc[start:start + chunk]
            part.to_csv(f, header=start == 0, float_format="%.17g")
            if counter is not None:
                counter.advance(len(part))


def _finite(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_finite(v) for v in x]
    return x
