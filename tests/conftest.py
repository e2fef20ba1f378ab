"""Shared fixtures. Compiled kernels are cached on disk, so only the first session pays
for compilation."""

from __future__ import annotations

import os
from types import SimpleNamespace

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


@pytest.fixture(autouse=True)
def _no_scheduler_from_the_shell(monkeypatch):
    """Tests run here unless they ask for a cluster: a developer's $EXOARM_SCHEDULER
    (docs/cluster.md suggests exporting it) must not send them elsewhere."""
    monkeypatch.delenv("EXOARM_SCHEDULER", raising=False)


@pytest.fixture(scope="module")
def client():
    """A client of a real Dask cluster started here: a LocalCluster of two one-thread
    worker processes, for the module."""
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


@pytest.fixture
def rng():
    return np.random.default_rng(20231119)


# A 1-DOF pendulum for closed-form checks, built from "planar2": one link of length
# a = 0.3 m swinging in the vertical plane (joint axis horizontal, gravity along -y0,
# hanging down at theta = 0), a point mass m at its tip: G(theta) = m g a sin(theta) and
# I = m a^2 + link_inertia + motor_inertia. The optional cuff sits on the link 0.2 m from
# the joint (a - 0.1) with its force perpendicular to the link, so its lever arm is
# 0.2 m by geometry. La = 0, the disturbance off, U_max large, tight tolerances.
A, MASS, LINK_I, MOTOR_I, GRAV = 0.3, 1.0, 0.02, 0.05, 9.81
KT, KE, RA, MU = 0.002, 0.001, 3.0, 100.0


def _build(overrides=None, cuff=None, friction=0.2, Umax=1.0e4):
    """The pendulum with ``overrides``; ``cuff`` (a dict of the wearer's per-cuff fields)
    adds the cuff, None leaves the arm without one."""
    cuffs = [] if cuff is None else [{"link": 1, "position": [-0.1, 0.0, 0.0], "axis": "y",
                                      "joint": 1, **cuff}]
    return exoarm.load_model("planar2", {
        "arm.dh": [{"a": A, "offset": -np.pi / 2}],
        "masses": [{"link": 1, "mass": MASS, "position": [0.0, 0.0, 0.0]}],
        "arm.link_inertia": [LINK_I], "arm.motor_inertia": [MOTOR_I],
        "arm.friction": [friction], "cuffs": cuffs,
        "motors.kt": [KT], "motors.ke": [KE], "motors.Ra": [RA], "motors.mu": [MU],
        "motors.Umax": [Umax], "motors.La": [0.0], "disturbance.amplitude": 0.0,
        "scenario.theta0": [0.0], "scenario.omega0": [0.0], "scenario.t_switch": 0.0,
        "scenario.T": 2.0, "solver.rtol": 1e-10, "solver.atol": 1e-12,
        **(overrides or {})})


@pytest.fixture(scope="session")
def pendulum():
    """The builder and the pendulum's numbers, for the references."""
    return SimpleNamespace(build=_build, I=MASS * A**2 + LINK_I + MOTOR_I, m=MASS, a=A,
                           g=GRAV, lever=A - 0.1, kt=KT, ke=KE, Ra=RA, mu=MU)
