"""Progress of long work, on stderr: a bar on a terminal, a line every few seconds in a log.

Work is a sequence of named phases ("grid 3/4 (as printed)"), each with a count of
things to do ("runs", "evaluations"). On a terminal each phase is a `rich` progress bar
with the count and the time left; when stderr is not a terminal (a log file, CI) a phase
prints a line when it starts, one every :attr:`Progress.every` seconds while it runs,
and one when it ends, so that a log shows where a long run is::

    exoarm: grid 3/4 (as printed): 6,200 of 10,000 runs, 41 s left

``EXOARM_PROGRESS=0`` in the environment, or ``Progress(enabled=False)``, silences it.
Updates may come from any thread.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time
from collections.abc import Callable, Iterator
from types import TracebackType
from typing import TextIO


def _count(n: int) -> str:
    return f"{n:,}"


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


@contextlib.contextmanager
def alongside(work: Callable[[threading.Event], None]) -> Iterator[None]:
    """Run ``work(stop)`` in a daemon thread while the block runs; ``stop`` is set when
    the block ends, and the thread is joined. For watchers of compiled work that gives
    the GIL back (a kernel, a compilation): ``work`` waits on ``stop`` between looks."""
    stop = threading.Event()
    thread = threading.Thread(target=work, args=(stop,), daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()


_OPEN: set[Phase] = set()  # the phases now running, for :func:`discount`


_DISCOUNTED = [0.0]  # seconds left out so far in this process


def discount(seconds: float) -> None:
    """Leave ``seconds`` (a compilation in the middle of a phase) out of the rate of
    every running phase, so that its time left is the work's."""
    _DISCOUNTED[0] += seconds
    for phase in list(_OPEN):
        with phase._lock:
            if phase._first is not None:
                phase._first = (phase._first[0] + seconds, phase._first[1])


def discounted() -> float:
    """Seconds left out by :func:`discount` so far in this process (compilations), s."""
    return _DISCOUNTED[0]


class Phase:
    """One named phase of :class:`Progress`; a context manager. Use :meth:`update` with
    the count done so far, or :meth:`advance`."""

    def __init__(self, owner: Progress, name: str, total: int, unit: str) -> None:
        self.owner, self.name, self.total, self.unit = owner, name, max(0, int(total)), unit
        self.done = 0
        self._lock = threading.Lock()
        self._t0 = time.perf_counter()
        self._last = self._t0
        self._bar = None
        self._task = None
        self._first: tuple[float, int] | None = None

    def __enter__(self) -> Phase:
        self._t0 = self._last = time.perf_counter()
        _OPEN.add(self)
        if not self.owner.enabled:
            return self
        if self.owner.terminal:
            from rich.console import Console
            from rich.markup import escape
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                                 MofNCompleteColumn(), TextColumn(self.unit),
                                 TimeElapsedColumn(), TextColumn("left"),
                                 TimeRemainingColumn(),
                                 console=Console(file=self.owner.stream), transient=False,
                                 redirect_stdout=False)
            self._bar.start()
            self._task = self._bar.add_task(escape(self.name), total=self.total or None)
        else:
            self.owner.say(f"{self.name}: {_count(self.total)} {self.unit}")
        return self

    def update(self, done: int) -> None:
        """Set the count done so far (it never goes back)."""
        with self._lock:
            self._set(done)

    def advance(self, n: int = 1) -> None:
        """Count n more done."""
        with self._lock:
            self._set(self.done + n)

    def _set(self, done: int) -> None:
        """:meth:`update`, with the lock held."""
        if done <= self.done:
            return
        self.done = min(int(done), self.total) if self.total else int(done)
        if self._first is None:  # the rate counts from here: a compilation before
            self._first = (time.perf_counter(), self.done)  # the first count is not work
        if not self.owner.enabled:
            return
        if self._bar is not None:
            self._bar.update(self._task, completed=self.done)
            return
        now = time.perf_counter()
        if now - self._last >= self.owner.every and self.done < self.total:
            self._last = now
            self.owner.say(self.line(now))

    def note(self, text: str) -> None:
        """One line of news in the phase (a generation's best, say): above the bar on a
        terminal, else ``exoarm: text``."""
        if not self.owner.enabled:
            return
        if self._bar is not None:
            from rich.markup import escape

            self._bar.console.print(escape(text))
        else:
            self.owner.say(text)

    def line(self, now: float | None = None) -> str:
        """The phase as one line: counts and the time left (or taken, once done)."""
        now = time.perf_counter() if now is None else now
        elapsed = now - self._t0
        head = f"{self.name}: {_count(self.done)} of {_count(self.total)} {self.unit}"
        if self.done >= self.total:
            return f"{head} in {_duration(elapsed)}"
        if self._first is None or self.done == self._first[1] or now <= self._first[0]:
            return head
        t1, d1 = self._first
        rate = (self.done - d1) / (now - t1)
        return f"{head}, {_duration((self.total - self.done) / rate)} left"

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        _OPEN.discard(self)
        if self._bar is not None:
            self._bar.stop()
        elif self.owner.enabled and kind is None:
            self.owner.say(self.line())


class Progress:
    """Where progress goes.

    Parameters
    ----------
    stream : file, optional
        Default ``sys.stderr``.
    every : float
        Seconds between lines when ``stream`` is not a terminal.
    enabled : bool, optional
        Default: on unless ``EXOARM_PROGRESS=0``.
    """

    def __init__(self, stream: TextIO | None = None, *, every: float = 5.0,
                 enabled: bool | None = None) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.every = every
        self.enabled = (os.environ.get("EXOARM_PROGRESS", "1") != "0"
                        if enabled is None else enabled)
        isatty = getattr(self.stream, "isatty", None)
        self.terminal = bool(isatty and isatty())

    def phase(self, name: str, total: int, unit: str = "runs") -> Phase:
        """A phase of ``total`` ``unit`` (use it in a ``with`` block)."""
        return Phase(self, name, total, unit)

    def say(self, text: str) -> None:
        """One line, ``exoarm: text``."""
        if self.enabled:
            print(f"exoarm: {text}", file=self.stream, flush=True)


QUIET = Progress(enabled=False)
"""A :class:`Progress` that shows nothing."""
