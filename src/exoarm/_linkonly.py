"""Compiling a kernel's callees for linking only.

Numba compiles every function a kernel calls as a library of its own and makes each one
ready to call from Python: a CPython wrapper, a C wrapper, and machine code for the
library with all of its own callees linked in. A kernel's callees are inlined into it,
so that work is thrown away, and it grows with the depth of the call tree (each level
emits machine code for everything below it again), a large share of a first
compilation of the paper's loop (``docs/performance.md``, Compilation).

Inside :func:`linking_only` (which :func:`exoarm.simulation.compiled.prepare` enters
around the one kernel it compiles), every function compiled on the way is lowered to
LLVM IR, optimized and kept for linking, but gets no wrappers, no machine code and no
entry in the on-disk cache; the kernel itself is compiled, emitted and cached as
usual and contains all of them. The generated code, and so every result, is the same:
the same IR is linked into the kernel and optimized there, as before.

A function compiled this way can still be called from Python later: the call compiles
a stand-alone copy (with its dispatcher's options) the first time.

This reaches into Numba's compiler (the version pinned in ``requirements.lock``);
``tests/test_linkonly.py`` checks that a kernel built this way gives the same bits.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterator
from typing import Any

from numba.core import caching, codegen, cpu, dispatcher, event

_state = threading.local()
_lock = threading.Lock()
_MARK = "_exoarm_link_only"


def _key(module: str, qualname: str) -> tuple[str, str]:
    return module, qualname


def _top() -> tuple[str, str] | None:
    return getattr(_state, "top", None)


def nested(py_func: Callable) -> bool:
    """Whether ``py_func`` is being compiled as a callee inside :func:`linking_only`."""
    top = _top()
    return top is not None and _key(py_func.__module__, py_func.__qualname__) != top


def customize(flags: Any, py_func: Callable) -> Any:
    """Numba compile flags for ``py_func``: no Python or C wrapper for a nested callee."""
    if nested(py_func):
        flags.no_cpython_wrapper = True
        flags.no_cfunc_wrapper = True
    return flags


class _StandAlone:
    """The entry point of a function compiled for linking only: called from Python, it
    compiles the function again as usual (once, with its dispatcher's options) and calls
    that."""

    def __init__(self, module: str, qualname: str) -> None:
        self.module, self.qualname = module, qualname
        self._compiled: Any = None

    def __call__(self, *args: Any) -> Any:
        if self._compiled is None:
            import importlib

            import numba

            obj: Any = importlib.import_module(self.module)
            for part in self.qualname.split("."):
                obj = getattr(obj, part)
            cache = not isinstance(getattr(obj, "_cache", None), (caching.NullCache, type(None)))
            options = {k: v for k, v in getattr(obj, "targetoptions", {}).items()
                       if k != "nopython"}  # njit's own
            self._compiled = numba.njit(cache=cache, **options)(getattr(obj, "py_func", obj))
        return self._compiled(*args)


_ORIGINAL: dict[str, Any] = {}


def _get_executable(self: Any, library: Any, fndesc: Any, env: Any) -> Any:
    if _top() is None or _key(fndesc.modname, fndesc.qualname) == _top():
        return _ORIGINAL["get_executable"](self, library, fndesc, env)
    setattr(library, _MARK, True)
    return _StandAlone(fndesc.modname, fndesc.qualname)


def _finalize_final_module(self: Any) -> None:
    if not getattr(self, _MARK, False):
        return _ORIGINAL["finalize_final_module"](self)
    # Everything but emitting machine code: the module is only ever linked into others.
    self._finalize_dynamic_globals()
    self._verify_declare_only_symbols()
    self._finalized = True
    return None


def _optimize_final_module(self: Any) -> None:
    if not getattr(self, _MARK, False):
        return _ORIGINAL["optimize_final_module"](self)
    return None  # optimized once, in the kernel it is linked into


def _add_overload(self: Any, cres: Any) -> None:
    if getattr(cres.library, _MARK, False):  # no native entry point to register
        self.overloads[tuple(cres.signature.args)] = cres
        return None
    return _ORIGINAL["add_overload"](self, cres)


def _save_overload(self: Any, sig: Any, data: Any) -> None:
    if getattr(getattr(data, "library", None), _MARK, False):
        return None
    return _ORIGINAL["save_overload"](self, sig, data)


@contextlib.contextmanager
def _install_timer(kind: str, callback: Callable) -> Iterator[Any]:
    # Numba times its locks for each function it compiles by a listener on every LLVM
    # call, one per level of the call tree, so each call notifies them all; inside a
    # linking-only compilation nothing reads those timings.
    if _top() is None:
        with _ORIGINAL["install_timer"](kind, callback) as timer:
            yield timer
    else:
        yield None


def _class_customize_flags(self: Any, flags: Any) -> Any:
    return customize(_ORIGINAL["customize_flags"](self, flags), self.py_func)


_PATCHES = (
    ("get_executable", cpu.CPUContext, "get_executable", _get_executable),
    ("finalize_final_module", codegen.CPUCodeLibrary, "_finalize_final_module",
     _finalize_final_module),
    ("optimize_final_module", codegen.CPUCodeLibrary, "_optimize_final_module",
     _optimize_final_module),
    ("add_overload", dispatcher.Dispatcher, "add_overload", _add_overload),
    ("save_overload", caching.Cache, "save_overload", _save_overload),
    ("install_timer", event, "install_timer", _install_timer),
    ("customize_flags", dispatcher._FunctionCompiler, "_customize_flags",
     _class_customize_flags),
)


def _install() -> None:
    with _lock:
        if _ORIGINAL:
            return
        for name, cls, attr, _new in _PATCHES:
            _ORIGINAL[name] = getattr(cls, attr)
        for _name, cls, attr, new in _PATCHES:
            setattr(cls, attr, new)


@contextlib.contextmanager
def linking_only(py_func: Callable) -> Iterator[None]:
    """Compile what ``py_func`` calls for linking only, while the block runs.

    Parameters
    ----------
    py_func : callable
        The Python function of the kernel about to be compiled; it alone is emitted.
    """
    _install()
    previous = _top()
    _state.top = _key(py_func.__module__, py_func.__qualname__)
    try:
        yield
    finally:
        _state.top = previous
