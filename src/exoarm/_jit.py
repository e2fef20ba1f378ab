"""The one decorator every compiled kernel uses, and where its cache lives.

Kernels are compiled by Numba with ``cache=True``, so a second process loads machine
code instead of compiling again. Numba invalidates a cached kernel only when its own
source file changes, not when a kernel it calls (in another file) does; so the cache
folder is keyed by a hash of every kernel source file, and any edit starts a clean one.
The folder is ``numba-<hash>/lanes-<width>`` under ``$EXOARM_CACHE_DIR`` or
``~/.cache/exoarm``: it also fixes :data:`LANE_WIDTH`, how many runs of a batch share a
SIMD vector, since the kernels are compiled for it. Inside it, a kernel's entries are
found by its file's place in the package, so another checkout of the same sources
loads them.
"""

from __future__ import annotations

import hashlib
import os
import sys
from collections.abc import Callable
from pathlib import Path

import numba
from numba.core.codegen import get_host_cpu_features

from exoarm._linkonly import customize as customize_linking

_HERE = Path(__file__).parent
# The files that define compiled kernels or the constants and tableaus they read; the
# model layer (validation, error messages) is not among them, so editing it recompiles
# nothing. Nor are the simulation layer's Python-only modules, which call kernels and
# arrange their arguments (a change of an argument's type is a new signature, compiled
# as such) but define none.
_KERNEL_GLOBS = ("_jit.py", "_linkonly.py", "_llvm.py", "_simd.py", "layout.py", "vec.py",
                 "physics/*.py", "components/**/*.py", "simulation/*.py", "simulation/methods/*.py")
_NOT_KERNELS = frozenset({"simulation/simulate.py", "simulation/result.py",
                          "simulation/cluster.py"})


def kernel_files() -> list[str]:
    """The package files the kernel cache is keyed by, relative to the package."""
    found = {p.relative_to(_HERE).as_posix() for g in _KERNEL_GLOBS for p in _HERE.glob(g)}
    return sorted(found - _NOT_KERNELS)


def _lane_width() -> int:
    """8 where Numba compiles for a CPU with AVX-512 (a register holds 8 float64), else 4;
    ``$EXOARM_SIMD_WIDTH`` (4 or 8) overrides. A lane's numbers do not depend on it.

    With AVX2 alone a vector of 8 takes two of the CPU's sixteen vector registers, and 8
    lanes run slower than 4 (``docs/performance.md``).
    """
    chosen = os.environ.get("EXOARM_SIMD_WIDTH", "").strip()
    if chosen:
        if chosen not in ("4", "8"):
            print(f"exoarm: EXOARM_SIMD_WIDTH must be 4 or 8, not {chosen!r}", file=sys.stderr)
            raise SystemExit(2)
        return int(chosen)
    features = (numba.config.CPU_FEATURES if numba.config.CPU_FEATURES is not None
                else get_host_cpu_features())
    return 8 if "+avx512f" in features.split(",") else 4


LANE_WIDTH = _lane_width()
"""Runs per SIMD vector in a batch (4 or 8): see :func:`_lane_width`."""


def _source_hash() -> str:
    h = hashlib.sha256(numba.__version__.encode())
    for name in kernel_files():
        h.update(name.encode())
        h.update((_HERE / name).read_bytes())
    return h.hexdigest()[:16]


# an empty EXOARM_CACHE_DIR= means unset, not the working folder
CACHE_DIR = Path(os.environ.get("EXOARM_CACHE_DIR") or Path.home() / ".cache" / "exoarm")
# a folder per version of the kernel sources, and in it one per lane width
numba.config.CACHE_DIR = str(CACHE_DIR / f"numba-{_source_hash()}" / f"lanes-{LANE_WIDTH}")


def _cache_by_place_in_package() -> None:
    """Find a kernel's cache entries by its file's place in the package.

    Numba names the cache folder of a source file by a hash of the file's absolute
    path, so another checkout of the same sources (a fresh clone, CI's, a moved one)
    finds none of the kernels compiled in this one and compiles them all again. Inside
    ``numba.config.CACHE_DIR``, which is keyed by every kernel source already, the
    folder is named here by the path inside the package (``exoarm/physics``); Numba
    still stamps each entry with its file's content hash. Files outside the package
    (a user's component, cached inside exoarm's kernels) are located as Numba does.
    """
    from numba.core import caching

    root = _HERE.resolve()

    class PackageCacheLocator(caching.UserProvidedCacheLocator):
        @classmethod
        def get_suitable_cache_subpath(cls, py_file):
            place = Path(py_file).resolve().parent.relative_to(root)
            return "_".join(("exoarm", *place.parts))

        @classmethod
        def from_function(cls, py_func, py_file):
            if not Path(py_file).resolve().is_relative_to(root):
                return None
            return super().from_function(py_func, py_file)

    locators = caching.CacheImpl._locator_classes
    if not any(c.__name__ == PackageCacheLocator.__name__ for c in locators):
        locators.insert(0, PackageCacheLocator)


_cache_by_place_in_package()


def _serialize_cache_writes() -> None:
    """Make Numba's cache writes safe between processes.

    A kernel's cache entries (one per signature: every combination of components, one
    lane or a vector) share one index file, which Numba updates by reading it, adding the
    new entry and writing it back, and it names the new data file by the first number
    that index does not use. Two processes that compile two signatures of one kernel
    at once (``exoarm reproduce`` and its warm-up child, the test suite's workers, a
    cluster's workers on one machine) can each drop the other's entry, or write their
    machine code into the same data file: a later run then finds no entry, or the other
    signature's code, and compiles again without a notice, for tens of seconds. An
    exclusive lock on a file beside the index (POSIX ``flock``) makes each write one
    step; where ``fcntl`` is missing (Windows), or the lock cannot be taken (a file
    system without locks), Numba saves as it does without it.
    """
    try:
        import fcntl
    except ImportError:
        return
    from numba.core.caching import IndexDataCacheFile

    save = IndexDataCacheFile.save
    if getattr(save, "_exoarm_locked", False):
        return

    def locked_save(self, key, data):
        try:  # a read-only descriptor can hold the lock
            fd = os.open(self._index_path + ".lock", os.O_RDONLY | os.O_CREAT, 0o666)
        except OSError:  # a lock file we may not open: save as Numba does
            return save(self, key, data)
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX)
            except OSError:
                pass  # a file system without locks: save as Numba does
            return save(self, key, data)
        finally:
            os.close(fd)  # closing releases the lock

    locked_save._exoarm_locked = True
    IndexDataCacheFile.save = locked_save


_serialize_cache_writes()

_OPTIONS = {"cache": True, "error_model": "numpy", "nogil": True, "_nrt": False,
            "fastmath": False}


def _flags(py_func: Callable) -> Callable:
    """The compiler hook of a kernel: ``noalias`` array arguments, and no wrappers when
    it is compiled as a callee for linking only (:mod:`exoarm._linkonly`)."""

    def customize(flags):  # numba.core.compiler.Flags -> Flags
        flags.noalias = True
        return customize_linking(flags, py_func)

    return customize


def _unliteral_calls(disp: numba.core.registry.CPUDispatcher) -> None:
    """Compile ``disp`` for plain types when compiled code calls it with constants.

    Numba specializes a jitted callee on every constant argument it is called with
    (``f(x, True)`` and ``f(x, False)`` are two compilations). For the kernels that are
    functions of their own (:func:`jit_call`) one compilation per argument type is
    enough; inlined ones keep the specialization, which lets the structure's constants
    (the number of joints) shape their loops.
    """
    from numba.core import types

    template = disp.get_call_template

    def get_call_template(args, kws):
        return template(tuple(types.unliteral(a) for a in args),
                        {k: types.unliteral(v) for k, v in kws.items()})

    disp.get_call_template = get_call_template


def _kernel(func: Callable, *, inline: bool,
            cache: bool = True) -> numba.core.registry.CPUDispatcher:
    disp = numba.njit(**{**_OPTIONS, "cache": cache}, forceinline=inline)(func)
    # Numba's own switch for LLVM ``noalias`` on array arguments (what it uses for
    # ufunc kernels) has no decorator option; the dispatcher's compiler hook sets it.
    disp._compiler._customize_flags = _flags(func)
    if not inline:
        _unliteral_calls(disp)
    return disp


def jit(func: Callable) -> numba.core.registry.CPUDispatcher:
    """Compile a kernel that allocates nothing; it is inlined into its callers.

    On-disk caching, NumPy error semantics, no GIL; no reference counting of array
    arguments (Numba's runtime would otherwise increment and decrement the count of
    every array passed to every call, which cost more than the physics itself); LLVM
    ``alwaysinline``; no fast-math freedom at all, so every operation is rounded as
    written: results do not depend on whether the CPU has fused multiply-add, and the
    lane kernels of :mod:`exoarm._simd` reproduce the scalar kernels' bits (letting
    LLVM contract ``a * b + c`` made a scalar batch ~10 % faster, but it contracts
    scalar and vector code differently: lane and scalar runs then differed in the last
    bit, and through step-size control by ~1e-5 N in RMS(e_F4) at 1e-8); and array
    arguments marked ``noalias``: a kernel must never be given two views of overlapping
    memory (every caller passes distinct arrays or disjoint rows of one buffer).
    """
    return _kernel(func, inline=True)


def jit_index(func: Callable) -> numba.core.registry.CPUDispatcher:
    """As :func:`jit`, for a small accessor called with constant indices
    (``rot(w, k, 0, 2)``): compiled once per argument type rather than once per
    constant (the constants are folded after inlining all the same)."""
    disp = _kernel(func, inline=True)
    _unliteral_calls(disp)
    return disp


def jit_call(func: Callable) -> numba.core.registry.CPUDispatcher:
    """As :func:`jit`, but compiled as a function of its own, not inlined: for the
    right-hand side and the solver loops, which are called from several places (inlining
    those multiplied compile time for no gain)."""
    return _kernel(func, inline=False)


INLINE = {"forceinline": True, "_nrt": False, "error_model": "numpy"}
"""``jit_options`` of every ``@overload`` implementation (accessors, ports): inlined into
the caller like :func:`jit` kernels, no reference counting."""


def jit_user(func: Callable) -> numba.core.registry.CPUDispatcher:
    """As :func:`jit`, for a user's component: not cached on its own (it may come from
    a notebook, with no file), since it is compiled into exoarm's cached kernels."""
    return _kernel(func, inline=True, cache=False)


jit_alloc = numba.njit(cache=True, error_model="numpy", nogil=True)
"""``numba.njit`` for the few kernels that create arrays (integrator set-up)."""
