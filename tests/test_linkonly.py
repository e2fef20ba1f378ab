"""A kernel whose callees are compiled for linking only (exoarm._linkonly) computes what
plain Python computes, bit for bit; its callees get no machine code of their own, still
run when called from Python, and the kernel is cached and loads in a new process (in
``prepare``, before the run it is prepared for).

The toy kernels use only +, -, * and / (rounded alike by IEEE 754 in Python and in the
compiled code), so plain Python is the independent reference."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np

from exoarm import _jit, _linkonly
from exoarm.simulation import compiled


@_jit.jit
def _leaf(x, k):
    return (x * x - k) / (1.0 + x * x)


@_jit.jit_call
def _middle(x):
    return _leaf(x, 2.0) * 3.0 - _leaf(x + 0.5, 0.25)


@_jit.jit_call
def _kernel(xs, out):
    for i in range(xs.size):
        out[i] = _middle(xs[i]) + _leaf(xs[i], 7.0) / 3.0
    return 0


def _leaf_py(x: float, k: float) -> float:
    return (x * x - k) / (1.0 + x * x)


def _middle_py(x: float) -> float:
    return _leaf_py(x, 2.0) * 3.0 - _leaf_py(x + 0.5, 0.25)


def _reference(x: float) -> float:
    return _middle_py(x) + _leaf_py(x, 7.0) / 3.0


XS = np.linspace(-3.0, 3.0, 41)


def _run() -> np.ndarray:
    out = np.zeros_like(XS)
    quiet, compiled.quiet = compiled.quiet, True
    try:
        compiled.prepare(_kernel, (XS, out), "test")
    finally:
        compiled.quiet = quiet
    _kernel(XS, out)
    return out


def test_kernel_gives_plain_pythons_bits_and_callees_are_link_only():
    if not _kernel.overloads:  # compile it here: a kernel loaded from an earlier run's
        _kernel._cache.flush()  # cache compiles no callee (this checkout, warm)
    out = _run()
    assert out.tobytes() == np.array([_reference(x) for x in XS]).tobytes()
    sig = (numba.float64,)
    kernel_lib = _kernel.overloads[(numba.float64[::1], numba.float64[::1])].library
    assert not getattr(kernel_lib, _linkonly._MARK, False)
    assert getattr(_middle.overloads[sig].library, _linkonly._MARK, False)
    # no native entry point of its own: the overload is a stand-alone compiler
    assert isinstance(_middle.overloads[sig].entry_point, _linkonly._StandAlone)


def test_a_link_only_callee_runs_from_python():
    _run()
    for x in (-1.25, 0.0, 2.5):
        assert _middle(x) == _middle_py(x)


def test_nested_is_false_outside_a_compilation():
    assert not _linkonly.nested(_middle.py_func)
    with _linkonly.linking_only(_kernel.py_func):
        assert _linkonly.nested(_middle.py_func)
        assert not _linkonly.nested(_kernel.py_func)
    assert not _linkonly.nested(_middle.py_func)


_CHILD = """
import json, sys
import numpy as np
sys.path.insert(0, {here!r})
import test_linkonly as t
from exoarm.simulation import compiled
out = np.zeros_like(t.XS)
ready = compiled.ready(t._kernel, (t.XS, out))
compiled.quiet = True
compiled.prepare(t._kernel, (t.XS, out), "test")
loaded = len(t._kernel.overloads) == 1  # prepare loads a cached kernel, not the run
t._kernel(t.XS, out)
print(json.dumps({{"ready": ready, "loaded": loaded, "out": out.tolist()}}))
"""


def test_the_kernel_is_cached_and_loads_in_a_new_process(tmp_path):
    env = {**os.environ, "EXOARM_CACHE_DIR": str(tmp_path)}
    code = _CHILD.format(here=str(Path(__file__).parent))
    runs = [json.loads(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                      capture_output=True, text=True).stdout)
            for _ in range(2)]
    assert [r["ready"] for r in runs] == [False, True]
    assert [r["loaded"] for r in runs] == [True, True]
    expected = [_reference(x) for x in XS]
    assert runs[0]["out"] == expected and runs[1]["out"] == expected
