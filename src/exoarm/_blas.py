"""Numba's first kernel load without importing SciPy's linear algebra.

When Numba first compiles or loads a kernel in a process it imports its NumPy support,
which asks whether a BLAS is there by importing ``scipy.linalg``, a large share of a
cached start (``docs/performance.md``). exoarm's kernels call no BLAS. Before
that first load, :func:`defer_blas_check` makes Numba's one check at import ask only
whether SciPy's linear algebra is installed; a kernel that does use BLAS (``np.dot`` in
a user's component) still imports it when it is compiled, through Numba's own checks,
which are left as they are.
"""

from __future__ import annotations

import importlib.util
import sys


def defer_blas_check() -> None:
    """Make Numba's import-time BLAS check cheap, once, before its first kernel load."""
    if "numba.np.arraymath" in sys.modules:  # loaded already: nothing left to save
        return
    import numba.np.linalg as linalg

    real = linalg.ensure_blas
    if getattr(real, "_exoarm_deferred", False):
        return

    def ensure_blas() -> None:
        linalg.ensure_blas = real  # only this first call, from arraymath's import
        if importlib.util.find_spec("scipy.linalg") is None:
            raise ImportError("scipy 0.16+ is required for linear algebra")

    ensure_blas._exoarm_deferred = True  # type: ignore[attr-defined]
    linalg.ensure_blas = ensure_blas
