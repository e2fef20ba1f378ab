"""``[[uncertainty]]``: validation with one-line errors, and samples that follow their
distributions (Kolmogorov-Smirnov against SciPy's), reproducibly."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

import exoarm
from exoarm.model.schema import build_model
from exoarm.model.uncertainty import sample


def _with(paper, *entries):
    raw = paper.to_mapping()
    raw["uncertainty"] = list(entries)
    return build_model(raw, origin="test")


def test_samples_follow_their_distributions(paper):
    m = _with(paper,
              {"path": "cuffs.1.K", "distribution": "uniform", "spread": 0.2, "relative": True},
              {"path": "masses.2.mass", "distribution": "normal", "std": 0.1,
               "bounds": [0.2, 0.45]},
              {"path": "arm.friction.2", "distribution": "lognormal", "sigma": 0.3})
    rows = sample(m.uncertainty, 4000, seed=7)
    K = np.array([r["cuffs.1.K"] for r in rows])
    mass = np.array([r["masses.2.mass"] for r in rows])
    b = np.array([r["arm.friction.2"] for r in rows])
    assert stats.kstest(K, stats.uniform(loc=8000.0, scale=4000.0).cdf).pvalue > 1e-3
    lo, hi = (0.2 - 0.3) / 0.1, (0.45 - 0.3) / 0.1  # truncated normal about 0.3 kg
    assert stats.kstest(mass, stats.truncnorm(lo, hi, loc=0.3, scale=0.1).cdf).pvalue > 1e-3
    assert mass.min() >= 0.2 and mass.max() <= 0.45
    assert stats.kstest(b, stats.lognorm(s=0.3, scale=0.3).cdf).pvalue > 1e-3
    # the same seed gives the same set; another seed another
    assert sample(m.uncertainty, 50, seed=7) == rows[:50]
    assert sample(m.uncertainty, 50, seed=8) != rows[:50]
    # the entries survive overrides and the model file round trip
    assert m.with_overrides({"controller.H1": 50.0}).uncertainty == m.uncertainty
    assert build_model(m.to_mapping(), origin="test").uncertainty == m.uncertainty


@pytest.mark.parametrize("entry, field", [
    ({"path": "masses.2.mass", "distribution": "normal", "std": 0.1}, "uncertainty.1: a normal"),
    ({"path": "cuffs.9.K", "distribution": "normal", "std": 1.0}, "uncertainty.1.path"),
    ({"path": "solver.substeps", "distribution": "uniform", "spread": 1.0},
     "uncertainty.1.path: 'solver.substeps' is a whole number"),
    ({"path": "cuffs.4.lever", "distribution": "normal", "std": 1.0, "relative": True},
     "uncertainty.1: a normal cuffs.4.lever reaches values the model rejects"),
    ({"path": "arm.friction", "distribution": "normal", "std": 0.1}, "uncertainty.1.path"),
    ({"path": "controller.type", "distribution": "normal", "std": 0.1}, "uncertainty.1.path"),
    ({"path": "cuffs.1.K", "distribution": "gamma", "std": 0.1}, "uncertainty.1.distribution"),
    ({"path": "cuffs.1.K", "distribution": "normal", "spread": 0.1}, "uncertainty.1.spread"),
    ({"path": "cuffs.1.K", "distribution": "normal", "std": -1.0}, "uncertainty.1.std"),
    ({"path": "cuffs.1.K", "distribution": "lognormal", "sigma": 0.1, "relative": False},
     "uncertainty.1.relative"),
    ({"path": "cuffs.1.K", "distribution": "uniform", "spread": 2.0, "relative": True},
     "uncertainty.1: a uniform"),
    ({"path": "cuffs.1.K", "distribution": "uniform", "spread": 0.1, "bounds": [5, 1]},
     "uncertainty.1.bounds"),
    ({"path": "cuffs.1.K", "distribution": "uniform", "spread": 0.1, "seed": 3},
     "uncertainty.1.seed"),
])
def test_bad_entries_are_one_line_naming_the_field(paper, entry, field):
    with pytest.raises(exoarm.ModelError) as err:
        _with(paper, entry)
    text = str(err.value)
    assert field in text and "\n" not in text


def test_a_field_uncertain_twice_is_refused(paper):
    e = {"path": "cuffs.1.K", "distribution": "uniform", "spread": 0.1, "relative": True}
    with pytest.raises(exoarm.ModelError, match="uncertainty.2.path: 'cuffs.1.K' is uncertain"):
        _with(paper, e, e)


def test_a_field_of_the_sampled_loop_left_at_its_default_can_be_uncertain(paper):
    raw = paper.with_overrides({"control_loop.rate_hz": 1000.0}).to_mapping()
    assert "bias" not in raw["control_loop"]  # the file leaves defaults out
    raw["uncertainty"] = [{"path": "control_loop.bias", "distribution": "normal",
                           "std": 0.1}]
    model = build_model(raw, origin="test")
    assert model.uncertainty[0].nominal == 0.0
