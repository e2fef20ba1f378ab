"""Shared fixtures. Compiled kernels are cached on disk, so only the first session pays
for compilation."""

from __future__ import annotations

import os

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

import exoarm  # noqa: E402


@pytest.fixture(scope="session")
def paper():
    """The paper's model as shipped (as printed)."""
    return exoarm.load_model("paper2023")


@pytest.fixture(scope="session")
def planar():
    """The shipped 2-DOF planar arm."""
    return exoarm.load_model("planar2")


@pytest.fixture
def rng():
    return np.random.default_rng(20231119)
