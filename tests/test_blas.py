"""Loading a kernel does not import SciPy's linear algebra; a kernel that uses BLAS
still gets it."""

from __future__ import annotations

import json
import subprocess
import sys

_CHILD = """
import json, sys
import numpy as np, numba
import exoarm
m = exoarm.load_model("paper2023", {"scenario.T": 0.05})
r = exoarm.simulate(m)
after_run = "scipy.linalg" in sys.modules

@numba.njit
def dot(a, b):
    return np.dot(a, b)

x = np.arange(3.0)
print(json.dumps({"after_run": after_run, "dot": dot(x, x),
                  "after_dot": "scipy.linalg" in sys.modules}))
"""


def test_a_run_leaves_scipy_linalg_unimported_and_blas_still_works():
    out = subprocess.run([sys.executable, "-c", _CHILD], capture_output=True, text=True,
                         timeout=600, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got == {"after_run": False, "dot": 5.0, "after_dot": True}
