"""Robust objectives: statistics of a metric over one seeded sample set of the model's
uncertain fields, the same set for every candidate."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import exoarm
from exoarm.model.schema import build_model
from exoarm.model.uncertainty import sample
from exoarm.optimization.evaluator import Evaluator
from exoarm.optimization.objectives import Objective, Variable, parse_objective

UNCERTAIN = 'uncertainty=[{path="cuffs.4.K", distribution="uniform", spread=0.3, relative=true}]'


def test_parsing_and_the_statistics():
    o = parse_objective("2*p95(rms_eF4)", 4)
    assert o.robust and o.terms == ((2.0, "rms_eF4"),) and o.aggregates == ("p95",)
    assert not parse_objective("rms_eF4", 4).robust
    for bad in ("p95(rms_eF4) + theta_error", "p95(nothing)", "p999(rms_eF4)"):
        with pytest.raises(exoarm.ModelError, match="--objective"):
            parse_objective(bad, 4)
    runs = [{"rms_eF": [0, 0, 0, float(v)]} for v in range(1, 101)]  # 1..100 N
    p95 = Objective("", ((1.0, "rms_eF4"),), ("p95",))
    assert p95.over_samples(runs)[0] == np.quantile(np.arange(1.0, 101.0), 0.95) == 95.05
    # four failed of 100 (+inf): the 95 % point still lies between finite ones; five: no
    assert p95.over_samples([*runs[:96], *[None] * 4])[0] == 95.05
    assert p95.over_samples([*runs[:95], *[None] * 5])[0] == np.inf
    # (n - 1) q on an order statistic whose next one is a failed run: that statistic
    assert p95.over_samples([*runs[:20], None])[0] == 20.0
    assert Objective("", ((1.0, "rms_eF4"),), ("p50",)).over_samples(
        [*runs[:2], None])[0] == 2.0
    assert Objective("", ((1.0, "rms_eF4"),), ("median",)).over_samples(runs)[0] == 50.5
    assert Objective("", ((1.0, "rms_eF4"),), ("worst",)).over_samples(runs)[0] == 100.0
    assert Objective("", ((1.0, "rms_eF4"),), ("mean",)).over_samples(
        [*runs[:3], None])[0] == np.inf  # a failed sample counts as +inf


def test_each_candidate_is_scored_on_the_same_samples(paper):
    raw = paper.with_overrides({"scenario.T": 0.5}).to_mapping()
    raw["uncertainty"] = [{"path": "cuffs.4.K", "distribution": "uniform", "spread": 0.3,
                           "relative": True}]
    model = build_model(raw, origin="test")
    goal = Objective("worst(rms_eF4)", ((1.0, "rms_eF4"),), ("worst",), samples=6, seed=5)
    variables = (Variable("controller.H1", 1.0, 500.0),)
    with Evaluator(model, variables, goal, workers=1) as ev:
        got = ev.evaluate(np.array([[50.0], [300.0]]))
    rows = sample(model.uncertainty, 6, 5)
    for e, h1 in zip(got, (50.0, 300.0), strict=True):
        each = [exoarm.simulate(model.with_overrides({**r, "controller.H1": h1})
                                ).metrics.rms_eF[3] for r in rows]
        assert e.objective == max(each) and e.metrics["samples"] == 6
    assert got[0].objective != got[1].objective


def test_optimize_takes_a_robust_objective(tmp_path):
    def cli(*args):
        return subprocess.run([sys.executable, "-m", "exoarm.cli", "optimize", *args],
                              cwd=tmp_path, capture_output=True, text=True, timeout=600)

    common = ("--vars", "controller.H1=1:500", "--np", "4", "--generations", "1",
              "--set", "scenario.T=0.5", "--landscape", "0", "--quiet")
    p = cli(*common, "--objective", "p95(rms_eF4)", "--samples", "3", "--set", UNCERTAIN,
            "--out", str(tmp_path / "o"), "--json")
    assert p.returncode == 0, p.stderr
    best = json.loads(p.stdout)
    assert best["objective"] == "p95(rms_eF4)" and np.isfinite(best["best_objective"])
    p = cli(*common, "--objective", "p95(rms_eF4)", "--out", str(tmp_path / "o2"))
    assert p.returncode == 2 and "[[uncertainty]]" in p.stderr.strip().splitlines()[-1]
