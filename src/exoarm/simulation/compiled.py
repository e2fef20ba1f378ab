"""Compiling a kernel before it runs, and saying so when that takes a while.

The first run of a combination of components compiles its kernels (tens of seconds),
later runs load them from the on-disk cache (:mod:`exoarm._jit`). :func:`prepare`
compiles or loads the kernel for the given arguments before the run is timed, so that a
result's ``wall_time`` is the simulation's alone, and prints one line to stderr before
a compilation starts. How long a compilation took is remembered in the cache folder, so
that the next notice on this machine can say.
"""

from __future__ import annotations

import contextlib
import json
import math
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numba
import numpy as np
from numba.core.caching import NullCache
from numba.core.compiler_lock import global_compiler_lock
from numba.core.errors import TypingError

from exoarm._blas import defer_blas_check
from exoarm._compile_speed import install as faster_typing
from exoarm._jit import CACHE_DIR
from exoarm._linkonly import linking_only
from exoarm._simd import VECTOR
from exoarm.errors import ModelError
from exoarm.physics.dispatch import Choice
from exoarm.progress import alongside, discount

# Seconds each kind of compilation takes, first in its process, on the 2-core machine
# the project is developed on (fresh processes, empty kernel caches): what a notice says
# until this machine has measured its own.
_DEFAULT_SECONDS = {"single run": 25.0, "batch": 40.0,
                    "one-instant": 25.0, "output signals": 7.5, "ode": 12.0}
_TIMES = CACHE_DIR / "compile_seconds.json"
_compiled = [False]  # whether this process has compiled a kernel yet
quiet = False
"""Set True to suppress the notices (tests, and callers with their own progress)."""


def _known() -> dict[str, float]:
    """Kind -> seconds of this machine's last measured compilation of that kind."""
    try:
        data = json.loads(_TIMES.read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict):
        return {}
    out = {}
    for k, v in data.items():
        if isinstance(v, list) and v:  # an older file: [seconds, a speed probe's seconds]
            v = v[0]
        if isinstance(v, (int, float)) and not isinstance(v, bool) and 0 < v < math.inf:
            out[k] = float(v)
    return out


def _remember(what: str, seconds: float) -> None:
    try:
        data = _known()
        data[what] = max(round(seconds, 1), 0.1)  # what _known takes back: > 0
        _TIMES.parent.mkdir(parents=True, exist_ok=True)
        _TIMES.write_text(json.dumps(data))
    except OSError:
        pass


_LATER = ", after another"  # a compilation after the process's first reuses its callees
_LATER_SHARE = 0.6  # of the first one's time, until measured


def estimate(what: str) -> float:
    """Seconds a compilation of kind ``what`` should take: this machine's last one if
    measured, else the development machine's. ``what`` ending in ``_LATER`` is one after
    another compilation in the same process (it reuses that one's callees, so it takes
    less).

    Not scaled by a measure of the machine's speed at the moment: a fixed piece of
    Python timed just before a compilation varies twofold at random between fresh
    processes, and the compilation's time does not follow it (``CHANGELOG.md``).
    """
    first = what.removesuffix(_LATER)
    known = _known()
    if what in known:
        return known[what]
    share = _LATER_SHARE if what != first else 1.0
    return share * (known.get(first) or _DEFAULT_SECONDS.get(first, 50.0))


def _on_disk(dispatcher: Any, sig: tuple) -> bool:
    """Whether the kernel for sig is in the disk cache (never, for one that does not
    cache)."""
    if isinstance(getattr(dispatcher, "_cache", None), NullCache):
        return False
    try:  # Numba's own lookup (Dispatcher.compile), without loading
        cache = dispatcher._cache
        key = cache._index_key(sig, dispatcher.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # another Numba: say nothing rather than something wrong
        return True


def _ready(dispatcher: Any, sig: tuple) -> bool:
    """Whether the kernel for sig is compiled in this process or in the disk cache."""
    return sig in dispatcher.overloads or _on_disk(dispatcher, sig)


@contextlib.contextmanager
def _without_loop_vectorizer() -> Iterator[None]:
    """LLVM's loop vectorizer off while a loop is compiled.

    The loops of the physics run over a handful of joints and cuffs, with strided slots
    (joint j's outputs ``JNT_OUT`` apart). Where the CPU has AVX-512, the vectorizer
    turns such loops into masked gathers and scatters: on the paper's single run the
    loop over the Jacobian columns alone took a quarter of the time. The lane kernels
    are vectors already (:mod:`exoarm._simd`). No arithmetic changes (no reassociation
    without fast-math), so every bit of a result is the same either way.

    The switch is Numba's setting, held under Numba's compiler lock, so that another
    thread's compilation neither sees it nor changes it meanwhile. Numba keeps a value
    set in its config module unless a ``NUMBA_*`` environment variable changes during
    the compilation; with ``NUMBA_OPT=max`` its first, cheap pass vectorizes loops all
    the same. A callee already compiled in this process before the loop (called from
    Python first) is linked in as it was compiled.
    """
    with global_compiler_lock:
        before = numba.core.config.LOOP_VECTORIZE
        numba.core.config.LOOP_VECTORIZE = 0
        try:
            yield
        finally:
            numba.core.config.LOOP_VECTORIZE = before


HEARTBEAT = 10.0  # s between the lines of a long compilation


@contextlib.contextmanager
def _heartbeat(text: Callable[[float], str]) -> Iterator[None]:
    """While the block runs, ``exoarm: text(seconds so far)`` on stderr every
    :data:`HEARTBEAT` s (none if :data:`quiet`), so that a log shows a compilation of
    a minute as it goes. Numba's compiler gives the GIL back as any Python code does."""
    if quiet:
        yield
        return
    t0 = time.perf_counter()

    def beat(stop: threading.Event) -> None:
        while not stop.wait(HEARTBEAT):
            print(f"exoarm: {text(time.perf_counter() - t0)}", file=sys.stderr, flush=True)

    with alongside(beat):
        yield


def prepare(dispatcher: Any, args: tuple, what: str, sig: tuple | None = None) -> float:
    """Compile (or load) ``dispatcher`` for ``args``; returns the seconds it took.

    Parameters
    ----------
    dispatcher : numba dispatcher
        The kernel about to run.
    args : tuple
        The arguments it will be called with.
    what : str
        Which kernel, for the notice (``"single run"``, ``"batch"``, ...).
    sig : tuple, optional
        Numba's types of ``args``, if the caller has them.
    """
    sig = tuple(numba.typeof(a) for a in args) if sig is None else sig
    t0 = time.perf_counter()
    if sig in dispatcher.overloads:
        return time.perf_counter() - t0
    defer_blas_check()
    if _on_disk(dispatcher, sig):  # load it now, not in the timed run
        dispatcher.compile(sig)
        return time.perf_counter() - t0
    faster_typing()
    kind = what + (_LATER if _compiled[0] else "")
    t0 = time.perf_counter()
    if not quiet:
        print(f"exoarm: compiling the {what} kernels for these components "
              f"(first run only, about {estimate(kind):.0f} s)", file=sys.stderr,
              flush=True)
    about = estimate(kind)
    with _heartbeat(lambda s: f"compiling the {what} kernels: {s:.0f} s of about "
                    f"{about:.0f} s"), linking_only(dispatcher.py_func), \
            _without_loop_vectorizer():
        dispatcher.compile(sig)
    seconds = time.perf_counter() - t0
    discount(seconds)  # not work: the running phases' time left leaves it out
    _remember(kind, seconds)
    _compiled[0] = True
    if not quiet:
        print(f"exoarm: compiled in {seconds:.1f} s (cached for later runs)", file=sys.stderr,
              flush=True)
    return seconds


_SCALAR_ONLY: dict[Any, str] = {}  # kernel signatures that did not compile -> why


def _user_parts(sys_: Any) -> str:
    """The user-defined components of a Choice (those with a version tag), for messages."""
    parts = [f"{kind} {name!r}" for kind, name, tag in getattr(sys_, "parts", ()) if tag]
    return ", ".join(parts) or "the components"


_WRAPPERS = ("Failed in nopython", "No implementation of function", ">>>", "There are ",
             "- Of which", "Overload in function", "With argument(s)", "Rejected as the",
             "TypingError: Failed", "During:", "File ", "^", "<source", "raised from")


def _first_line(exc: Exception) -> str:
    """The compiler's own complaint inside Numba's nested report, with its place."""
    lines = [line.strip() for line in str(exc).splitlines()]
    for i, line in enumerate(lines):
        if line and not line.startswith(_WRAPPERS):
            where = next((x.split(" at ", 1)[1] for x in lines[i + 1:]
                          if x.startswith("During: typing of") and " at " in x), "")
            return f"{line} ({where})" if where else line
    return type(exc).__name__


def ready(dispatcher: Any, args: tuple) -> bool:
    """Whether ``dispatcher`` is compiled for ``args``, in this process or on disk."""
    return _ready(dispatcher, tuple(numba.typeof(a) for a in args))


_SIMPLE = (float, int, bool, str)
_KEYED = (Choice, type(VECTOR))  # Numba's type of one follows from its type and value


def _cheap_key(args: tuple) -> tuple | None:
    """What Numba's types of ``args`` depend on, read without Numba's ``typeof`` (a few
    microseconds an array, a fifth of a short run's Python time): of a NumPy array its
    dtype, dimensions, layout, writability and alignment, of a float, int, bool or
    string, or an object its type alone defines (a Choice, the lane marker), its type
    and value. None for anything else (an array subclass, say): ask ``typeof``."""
    out = []
    for a in args:
        if type(a) is np.ndarray:
            f = a.flags
            out.append((a.dtype, a.ndim, f.c_contiguous, f.f_contiguous, f.writeable,
                        f.aligned))
        elif type(a) in _SIMPLE or type(a) in _KEYED:
            out.append((type(a), a))
        else:
            return None
    return tuple(out)


_PREPARED: set[tuple] = set()  # (dispatcher, _cheap_key) of kernels loaded in this process


def prepare_any(dispatcher: Any, candidates: Sequence[tuple[tuple, str]]) -> tuple:
    """Compile ``dispatcher`` for the first of ``candidates`` ((args, what), vector
    modes first) that compiles, and return those args.

    A component that does not compile for SIMD vectors (it branches on a value, or
    calls a function with no vector form) makes the vector modes fail to type; the next
    candidate, one run or one instant at a time, is used instead, with a notice once
    per combination. If none compiles, the components' code has an error: a
    :class:`~exoarm.errors.ModelError` names them and the compiler's complaint.
    """
    why = ""
    sys_ = candidates[0][0][0]
    said = False  # the notice comes once a later candidate compiles, naming it: an error
    for args, what in candidates:  # in every mode is not a question of vectors
        cheap = (dispatcher, _cheap_key(args))
        if cheap[1] is not None and cheap in _PREPARED:
            return args
        sig = tuple(numba.typeof(a) for a in args)
        key = (sys_, dispatcher, sig)
        if key in _SCALAR_ONLY:
            why = why or _SCALAR_ONLY[key]
            said = True  # a combination met before was reported then
            continue
        try:
            prepare(dispatcher, args, what, sig)
        except TypingError as exc:
            _SCALAR_ONLY[key] = _first_line(exc)
            why = why or _SCALAR_ONLY[key]
            continue
        if why and not said and not quiet:
            print(f"exoarm: not for SIMD lanes: {_user_parts(sys_)} ({why}); running "
                  f"{what} kernels instead (see exoarm.vec)", file=sys.stderr, flush=True)
        if cheap[1] is not None and sig in dispatcher.overloads:
            _PREPARED.add(cheap)
        return args
    raise ModelError(f"{_user_parts(sys_)}: does not compile: {why}")
