"""``exoarm compare``: the scenarios it makes from a step, its tuning (each controller's
best point rerun alone gives the value the optimizer saw), and the command line."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import exoarm
from exoarm.model.components import registered
from exoarm.reports.compare import REACH, SWING, compare, table, with_scenario

SHORT = {"scenario.T": 1.0}


def test_minimum_jerk_and_sinusoid_are_made_from_the_step(paper):
    target = np.array(paper.scenario.intent.params["theta_ds"])
    reach = exoarm.simulate(with_scenario(paper, "minimum-jerk"),
                            overrides={"scenario.T": REACH + 0.5})
    np.testing.assert_allclose(reach.theta_ds[0], paper.scenario.theta0, atol=1e-15)
    np.testing.assert_allclose(reach.theta_ds[reach.t >= REACH], np.tile(target, (501, 1)),
                               atol=1e-15)
    swing = exoarm.simulate(with_scenario(paper, "sinusoid"), overrides={"scenario.T": 4.0})
    half = int(round(0.5 / SWING / paper.solver.dt))  # half a period: at the target
    np.testing.assert_allclose(swing.theta_ds[0], paper.scenario.theta0, atol=1e-15)
    np.testing.assert_allclose(swing.omega_ds[0], 0.0, atol=1e-15)
    np.testing.assert_allclose(swing.theta_ds[half], target, rtol=1e-12)
    with pytest.raises(exoarm.ModelError, match="--scenario"):
        with_scenario(with_scenario(paper, "sinusoid"), "minimum-jerk")


def test_shipped_gains_are_the_models_or_the_declared_defaults(paper):
    result, runs = compare(paper.with_overrides(SHORT), ["hybrid", "pd-gravity"])
    assert result["controllers"]["hybrid"]["gains"] == {"H1": 101.0, "H2": 343.0}
    spec = registered("controller", "pd-gravity")
    assert result["controllers"]["pd-gravity"]["gains"] == {p.name: p.default
                                                            for p in spec.params}
    values = [result["controllers"][c]["objective"] for c in result["ranking"]]
    assert values == sorted(values)
    assert values[0] == min(r.metrics.rms_eF[3] for r in runs.values())
    assert len(table(result)) == 4


def test_tuned_gains_rerun_alone_give_the_value_the_optimizer_saw(paper):
    names = ["hybrid", "transparent", "admittance"]
    result, runs = compare(paper.with_overrides(SHORT), names, tune=True, budget=100, seed=3)
    for c in names:
        e = result["controllers"][c]
        bcmo, cma = e["tuning"]["BCMO"], e["tuning"]["CMA-ES"]
        assert bcmo["nfev"] == cma["nfev"] == 100
        assert e["gains"] == bcmo["gains"]
        assert e["objective"] == bcmo["objective"] == runs[c].metrics.rms_eF[3]
        spec = registered("controller", c)
        for p in spec.params:
            assert p.tune[0] <= e["gains"][p.name] <= p.tune[1]
            assert p.tune[0] <= cma["gains"][p.name] <= p.tune[1]


def test_a_tuning_on_a_dask_cluster_is_the_local_one(paper, client, monkeypatch):
    # compare --tune --scheduler: every round of the tunings goes to the cluster as a
    # batch, and gives the local numbers bit for bit
    import exoarm.simulation.cluster as cluster

    model = paper.with_overrides({"scenario.T": 0.3})
    names = ["hybrid", "pd-gravity"]
    here, _ = compare(model, names, tune=True, budget=100, seed=1)
    sent = []
    real = cluster.run_batch

    def counting(c, m, rows, metrics, progress=None):
        rows = list(rows)
        sent.append((m.controller.type, len(rows)))
        return real(c, m, rows, metrics, progress)

    monkeypatch.setattr(cluster, "run_batch", counting)
    there, _ = compare(model, names, tune=True, budget=100, seed=1, client=client)
    assert {c for c, _ in sent} == set(names)
    # BCMO's first population (50) and CMA-ES's first (10) of each law pool into a round
    assert sum(n for _, n in sent) >= 2 * 60
    for c in names:
        assert there["controllers"][c] == here["controllers"][c]
    assert there["ranking"] == here["ranking"]


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "exoarm.cli", "compare", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def test_command_writes_the_table_json_and_figures(tmp_path):
    out = tmp_path / "cmp"
    p = _cli("--controllers", "hybrid,impedance", "--set", "scenario.T=0.5",
             "--scenario", "minimum-jerk", "--out", str(out), "--json", "--quiet",
             cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    printed = json.loads(p.stdout)
    assert printed == json.loads((out / "compare.json").read_text())
    assert printed["scenario"] == "minimum-jerk" and set(printed["ranking"]) == {
        "hybrid", "impedance"}
    assert "| impedance |" in (out / "compare.md").read_text()
    for name in ("compare_angles.png", "compare_forces.png", "compare_voltages.png"):
        assert (out / name).stat().st_size > 1000


@pytest.mark.parametrize("args, field", [
    (("--controllers", "hybrid,nope"), "--controllers"),
    (("--controllers", "hybrid,hybrid"), "--controllers"),
    (("--tune", "--budget", "10"), "--budget"),
    (("--budget", "600"), "--budget: the evaluations of tuning, so only with --tune"),
    (("--scheduler", "tcp://127.0.0.1:9"), "--scheduler: runs the tuning's simulations, so "
     "only with --tune"),
    (("--tune", "--scheduler", "tcp://127.0.0.1:9"),
     "--scheduler tcp://127.0.0.1:9: no Dask scheduler answers there"),
    (("--objective", "rms_eF9"), "--objective"),
])
def test_bad_input_is_one_line(tmp_path, args, field):
    out = tmp_path / "cmp"
    out.mkdir()  # an earlier run
    (out / ".exoarm-run").touch()
    (out / "keep.txt").write_text("earlier")
    p = _cli(*args, "--out", str(out), cwd=tmp_path)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in p.stderr
    assert (out / "keep.txt").read_text() == "earlier"


def test_verdicts_name_the_winner_and_survive_failed_runs():
    from exoarm.reports.reproduce import _verdict

    def cmp(values):
        ranking = sorted(values, key=values.get)
        return {"ranking": ranking, "controllers": {c: {"objective": v}
                                                    for c, v in values.items()}}

    text = _verdict(cmp({"hybrid": 0.4, "pd-gravity": 0.1, "impedance": 0.2}))
    assert text.startswith("pd-gravity wins with 0.1000 N") and "3 of 3" in text
    assert "0.3000 N more, 300 % above it" in text
    assert "ahead of impedance (0.2000 N)" in _verdict(cmp({"hybrid": 0.1, "impedance": 0.2}))
    assert "failed" in _verdict(cmp({"hybrid": float("inf"), "impedance": 0.2}))
    assert _verdict(cmp({"hybrid": float("inf")})) == "every run failed"
    assert _verdict(cmp({"impedance": 0.2})) == "impedance wins with 0.2000 N"


def test_comparisons_tuned_together_are_each_tuned_alone(paper, monkeypatch):
    # the full study tunes every reading and scenario at once: each comparison must be
    # the one it gets alone, while the rounds' points go to one call together
    from exoarm.reports.compare import compare_many
    from exoarm.simulation import simulate as S

    model = paper.with_overrides({"scenario.T": 0.3})
    cases = [(model, None), (model.with_overrides({"cuffs.3.axis": "y"}), None),
             (model, "minimum-jerk")]
    names = ["hybrid", "pd-gravity"]
    calls = []
    real = S.simulate_batches
    monkeypatch.setattr(S, "simulate_batches",
                        lambda b, **kw: calls.append(len(b)) or real(b, **kw))
    together = compare_many(cases, names, tune=True, budget=100, seed=1)
    assert max(calls) == len(cases) * len(names)  # a round asks for every tuning's points
    monkeypatch.undo()
    for (m, sc), (got, runs) in zip(cases, together, strict=True):
        alone, runs_alone = compare(m, names, scenario=sc, tune=True, budget=100, seed=1)
        assert got["controllers"] == alone["controllers"] and got["ranking"] == alone["ranking"]
        assert got["scenario"] == alone["scenario"]
        for c in names:
            np.testing.assert_array_equal(runs[c].states, runs_alone[c].states)
    assert (together[0][0]["controllers"]["hybrid"]["gains"]
            != together[1][0]["controllers"]["hybrid"]["gains"])
