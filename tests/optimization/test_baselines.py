"""The baseline optimizers: CMA-ES gives the same points on every CPU."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from exoarm.optimization import baselines

BOX = ((1.0, 500.0), (1.0, 500.0))
# a polynomial (no exp, log or sin, whose NumPy code differs by CPU) with a flat valley
# in H2, like the paper's RMS(e_F4) near H1 = 500
RUN = """
import hashlib, sys
import numpy as np
from exoarm.optimization import baselines

def f(P):
    x, y = (P[:, 0] - 1) / 499, (P[:, 1] - 1) / 499
    return (x - 0.9) ** 2 * (x + 0.2) ** 2 + 1e-4 * (y - 0.3) ** 2 * (y + 0.4) ** 2

h = hashlib.sha256()
for seed in range(8):
    r = baselines.cma_es(f, ((1.0, 500.0), (1.0, 500.0)), 550, seed)
    h.update(r.X.tobytes())
    h.update(r.F.tobytes())
print(h.hexdigest())
"""


def _avx512() -> bool:
    from numpy._core._multiarray_umath import __cpu_features__

    return bool(__cpu_features__.get("AVX512F")) and bool(__cpu_features__.get("AVX512_SKX"))


@pytest.mark.skipif(not _avx512(), reason="needs a CPU with AVX-512 to compare with AVX2 code")
def test_cma_es_evaluates_the_same_points_with_numpys_avx512_or_avx2_code():
    # Without the grid, the two hashes differ on an AVX-512 CPU (checked by hand: the
    # paper's CMA-ES runs ended at H2 = 57.4 and 53.4 against 52.8 and 53.0).
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    native = subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True,
                            text=True, check=True).stdout
    avx2 = subprocess.run([sys.executable, "-c", RUN], capture_output=True, text=True,
                          check=True, env={**env, "NPY_DISABLE_CPU_FEATURES":
                                           "X86_V4 AVX512_ICL AVX512_SPR"}).stdout
    assert len(native.strip()) == 64
    assert native == avx2


def test_cma_es_points_lie_on_its_grid_and_in_the_box():
    seen: list[np.ndarray] = []

    def f(P: np.ndarray) -> np.ndarray:
        seen.append(P.copy())
        return np.sum((P - 123.4) ** 2, axis=1)

    r = baselines.cma_es(f, BOX, 60, 0)
    P = np.vstack(seen)
    U = (P - 1.0) / 499.0 * baselines.CMA_GRID
    assert np.all((P >= 1.0) & (P <= 500.0))
    assert np.max(np.abs(U - np.round(U))) < 1e-6  # grid steps, up to the mapping's rounding
    assert r.nfev == 60 and np.allclose(r.x, 123.4, atol=30.0)
