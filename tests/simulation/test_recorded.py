"""Recorded values a refactor must keep: the paper's runs under each reading, bit for bit.

``tests/data/recorded_322aec8.json`` holds the metrics (as float hex) and evaluation
counts that exoarm 0.1.0 (commit 322aec8, the scalar kernels and their hand-written lane
copies) computed. The independent checks of these numbers are elsewhere (the NumPy
script, SciPy, Pinocchio); these pin the arithmetic, so that a change which moves any
bit of the reproduction says so here.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import exoarm

RECORDED = json.loads((Path(__file__).parents[1] / "data" / "recorded_322aec8.json")
                      .read_text())
READINGS = {"printed": ("z", "paper"), "inplane": ("y", "paper"),
            "lagrangian": ("z", "rigid-body"), "inplane-lagrangian": ("y", "rigid-body")}
TOLS = {"default": (1e-3, 1e-6), "1e-6": (1e-6, 1e-6), "1e-8": (1e-8, 1e-8)}
EXTRA = {"inductance": {"motors.La": 1e-3, "solver.rtol": 1e-6, "solver.atol": 1e-6},
         "shorted": {"scenario.t_switch": 2.0, "scenario.before_switch": "shorted"},
         "open_switch": {"scenario.t_switch": 2.0}}


def _hex(values):
    return None if values is None else [float(v).hex() for v in values]


def _check(key, r):
    want = RECORDED[key]
    m = r.metrics
    got = {"rms_eF": _hex(m.rms_eF), "final_error": _hex(m.final_error),
           "peak_error": _hex(m.peak_error), "rms_theta": _hex(m.rms_theta_error),
           "rms_eF_steps": _hex(m.rms_eF_steps), "nfev": r.stats.nfev}
    assert {k: got[k] for k in want} == want, key


@pytest.mark.parametrize("reading", list(READINGS))
def test_the_readings_of_the_paper(reading):
    axis3, variant = READINGS[reading]
    for tol, (rtol, atol) in TOLS.items():
        ov = {"cuffs.3.axis": axis3, "dynamics.variant": variant, "solver.rtol": rtol,
              "solver.atol": atol}
        if tol == "default":
            ov["solver.refine"] = 4
        _check(f"{reading}/{tol}", exoarm.simulate(exoarm.load_model("paper2023", ov)))


def test_motor_and_stage_variants_and_the_planar_arm():
    for key, ov in EXTRA.items():
        _check(key, exoarm.simulate(exoarm.load_model("paper2023", ov)))
    _check("planar2", exoarm.simulate(exoarm.load_model("planar2")))


def test_a_lane_batch():
    rng = np.random.default_rng(0)
    g = rng.uniform(1, 500, size=(40, 2))
    m = exoarm.load_model("paper2023", {"solver.rtol": 1e-8, "solver.atol": 1e-8})
    b = exoarm.simulate_batch(m, {"controller.H1": g[:, 0], "controller.H2": g[:, 1]})
    assert b.lanes
    assert _hex(b.rms_eF[:, 3]) == RECORDED["batch40_1e-8"]["rms_eF4"]
    assert [int(v) for v in b.nfev] == RECORDED["batch40_1e-8"]["nfev"]
