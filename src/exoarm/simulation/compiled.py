"""Compiling a kernel before it runs, and saying so when that takes a while.

The first run of a combination of components compiles its kernels (tens of seconds),
later runs load them from the on-disk cache (:mod:`exoarm._jit`). :func:`prepare`
compiles or loads the kernel for the given arguments before the run is timed, so that a
result's ``wall_time`` is the simulation's alone, and prints one line to stderr before
a compilation starts. How long a compilation took is remembered in the cache folder, so
that the next notice on this machine can say.
"""

from __future__ import annotations

import json
import sys
import time
from typing import Any

import numba

from exoarm._jit import CACHE_DIR

# Seconds on the 2-core machine the project is developed on, until measured here.
_DEFAULT_SECONDS = {"single run": 15.0, "batch": 45.0, "scalar batch": 25.0,
                    "output signals": 8.0, "ode": 8.0}
_TIMES = CACHE_DIR / "compile_seconds.json"
quiet = False
"""Set True to suppress the notices (tests, and callers with their own progress)."""


def _known() -> dict[str, float]:
    try:
        return json.loads(_TIMES.read_text())
    except (OSError, ValueError):
        return {}


def _remember(what: str, seconds: float) -> None:
    try:
        data = _known()
        data[what] = round(seconds, 1)
        _TIMES.parent.mkdir(parents=True, exist_ok=True)
        _TIMES.write_text(json.dumps(data))
    except OSError:
        pass


def _ready(dispatcher: Any, sig: tuple) -> bool:
    """Whether the kernel for sig is compiled in this process or in the disk cache."""
    if sig in dispatcher.overloads:
        return True
    try:  # Numba's own lookup (Dispatcher.compile), without loading
        cache = dispatcher._cache
        key = cache._index_key(sig, dispatcher.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # another Numba: say nothing rather than something wrong
        return True


def prepare(dispatcher: Any, args: tuple, what: str) -> float:
    """Compile (or load) ``dispatcher`` for ``args``; returns the seconds it took.

    Parameters
    ----------
    dispatcher : numba dispatcher
        The kernel about to run.
    args : tuple
        The arguments it will be called with.
    what : str
        Which kernel, for the notice (``"single run"``, ``"batch"``, ...).
    """
    sig = tuple(numba.typeof(a) for a in args)
    t0 = time.perf_counter()
    if _ready(dispatcher, sig):
        return time.perf_counter() - t0
    if not quiet:
        about = _known().get(what, _DEFAULT_SECONDS.get(what, 20.0))
        print(f"exoarm: compiling the {what} kernels for these components "
              f"(first run only, about {about:.0f} s)", file=sys.stderr, flush=True)
    dispatcher.compile(sig)
    seconds = time.perf_counter() - t0
    _remember(what, seconds)
    if not quiet:
        print(f"exoarm: compiled in {seconds:.1f} s (cached for later runs)", file=sys.stderr,
              flush=True)
    return seconds
