"""``exoarm robustness``: every sample is the model with that sample's values (bit for
bit a single run), the statistics are those of the runs, and bad input is one line."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

import exoarm
from exoarm.model.schema import build_model
from exoarm.model.uncertainty import sample
from exoarm.reports.robustness import robustness, table

ENTRIES = [{"path": "cuffs.4.K", "distribution": "uniform", "spread": 0.2, "relative": True},
           {"path": "masses.3.mass", "distribution": "normal", "std": 0.2, "relative": True,
            "bounds": [0.1, 1.0]}]


def _model(paper, entries=ENTRIES):
    raw = paper.with_overrides({"scenario.T": 1.0}).to_mapping()
    raw["uncertainty"] = entries
    return build_model(raw, origin="test")


def _count_batches(monkeypatch):
    """The sizes of the batches robustness simulates from now on, and the real
    simulate_batch."""
    import exoarm.reports.robustness as R

    sizes = []
    real = R.simulate_batch

    def counting(m, rows, **kw):
        sizes.append(len(rows))
        return real(m, rows, **kw)

    monkeypatch.setattr(R, "simulate_batch", counting)
    return sizes, real


def test_each_sample_is_a_single_run_and_the_statistics_are_its(paper):
    model = _model(paper)
    result = robustness(model, ["hybrid", "impedance"], samples=9, seed=4)
    rows = sample(model.uncertainty, 9, 4)
    for c in ("hybrid", "impedance"):
        e = result["controllers"][c]
        assert e["failed"] == 0 and len(e["values"]["rms_eF4"]) == 9
        for i in (0, 8):
            single = exoarm.simulate(model.with_overrides({"controller.type": c, **rows[i]}))
            assert e["values"]["rms_eF4"][i] == single.metrics.rms_eF[3]
            assert e["values"]["energy_all"][i] == single.metrics.energy_all
        v = np.array(e["values"]["rms_eF4"])
        assert e["stats"]["rms_eF4"]["median"] == np.median(v)
        assert e["stats"]["rms_eF4"]["worst"] == v.max() and np.ptp(v) > 0


def test_no_spread_gives_the_nominal_run(paper):
    model = _model(paper, [{"path": "cuffs.4.K", "distribution": "normal", "std": 0.0}])
    result = robustness(model, samples=5, seed=0)
    nominal = exoarm.simulate(model).metrics.rms_eF[3]
    s = result["controllers"]["hybrid"]["stats"]["rms_eF4"]
    assert s["median"] == s["q05"] == s["q95"] == s["worst"] == nominal


def test_command_line_and_its_bad_input(tmp_path):
    def cli(*args):
        return subprocess.run([sys.executable, "-m", "exoarm.cli", "robustness", *args],
                              cwd=tmp_path, capture_output=True, text=True, timeout=600)

    out = tmp_path / "rob"
    p = cli("--samples", "4", "--set", "scenario.T=0.5", "--set",
            'uncertainty=[{path="cuffs.1.B", distribution="uniform", spread=10.0}]',
            "--out", str(out), "--json", "--quiet")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout) == json.loads((out / "robustness.json").read_text())
    assert (out / "robustness.png").stat().st_size > 10_000
    for args, field in [((), "no [[uncertainty]]"),
                        (("--set", 'uncertainty=[{path="masses.1.mass", '
                                   'distribution="normal", std=0.1}]'), "uncertainty.1"),
                        (("--samples", "0", "--set", 'uncertainty=[{path="cuffs.1.B", '
                          'distribution="uniform", spread=1.0}]'), "--samples"),
                        (("--scheduler", "tcp://127.0.0.1:9", "--set",
                          'uncertainty=[{path="cuffs.1.B", distribution="uniform", '
                          'spread=1.0}]'), "--scheduler tcp://127.0.0.1:9")]:
        before = sorted(str(f.relative_to(tmp_path)) for f in tmp_path.rglob("*"))
        p = cli(*args, "--out", str(out), "--store", str(tmp_path / "s.sqlite"))
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1 and field in lines[0], p.stderr
        assert (out / "robustness.json").exists()  # the earlier run is kept
        assert sorted(str(f.relative_to(tmp_path)) for f in tmp_path.rglob("*")) == before


def test_a_store_resumes_and_a_larger_set_extends_it(paper, tmp_path, monkeypatch):
    import exoarm.reports.robustness as R

    model = _model(paper)
    db = tmp_path / "r.sqlite"
    first = robustness(model, samples=20, seed=3, store=db)
    simulated, real = _count_batches(monkeypatch)
    again = robustness(model, samples=20, seed=3, store=db)
    assert simulated == [] and again == first  # all 20 from the store
    more = robustness(model, samples=30, seed=3, store=db)
    assert simulated == [10]  # only the 10 new samples
    monkeypatch.setattr(R, "simulate_batch", real)
    assert more == robustness(model, samples=30, seed=3)  # as if run whole, no store


def test_a_sample_the_model_rejects_fails_alone_and_the_store_knows_the_spread(paper, tmp_path):
    # solver.dt must divide T: both ends of T in [0.5, 1.5] s pass the load-time check,
    # a T in between almost never does, and each such sample fails alone
    model = _model(paper, [{"path": "scenario.T", "distribution": "uniform", "spread": 0.5}])
    result = robustness(model, samples=6, seed=1)
    e = result["controllers"]["hybrid"]
    assert 0 < e["failed"] <= 6 and np.isnan(e["values"]["rms_eF4"]).sum() == e["failed"]
    first = e["first_failure"]  # and the report says why
    assert np.isnan(e["values"]["rms_eF4"][first["sample"]])
    assert np.isfinite(e["values"]["rms_eF4"][:first["sample"]]).all()
    assert "solver.dt" in first["message"] and first["message"] in "\n".join(table(result))
    db = tmp_path / "s.sqlite"
    narrow = _model(paper, [{"path": "cuffs.4.K", "distribution": "uniform", "spread": 0.1,
                             "relative": True}])
    wide = _model(paper, [{"path": "cuffs.4.K", "distribution": "uniform", "spread": 0.3,
                           "relative": True}])
    a = robustness(narrow, samples=5, seed=0, store=db)
    b = robustness(wide, samples=5, seed=0, store=db)
    assert a["controllers"]["hybrid"]["values"] != b["controllers"]["hybrid"]["values"]
    assert b == robustness(wide, samples=5, seed=0)


def test_every_controller_is_checked_before_anything_runs(paper, tmp_path, monkeypatch):
    import pytest

    import exoarm.reports.robustness as R
    from exoarm.errors import ModelError

    simulated = []
    monkeypatch.setattr(R, "simulate_batch", lambda *a, **kw: simulated.append(1))
    gains = _model(paper, [{"path": "controller.H1", "distribution": "uniform",
                            "spread": 0.1, "relative": True}])
    db = tmp_path / "r.sqlite"
    with pytest.raises(ModelError, match=r"--controllers pd-gravity: .*controller\.H1"):
        robustness(gains, ["hybrid", "pd-gravity"], samples=4, store=db)
    with pytest.raises(ModelError, match="nosuch"):
        robustness(_model(paper), ["hybrid", "nosuch"], samples=4, store=db)
    assert simulated == [] and not db.exists()


def test_a_short_last_chunk_of_a_store_goes_with_the_one_before(paper, tmp_path, monkeypatch):
    import exoarm.reports.robustness as R

    model = _model(paper.with_overrides({"scenario.T": 0.1}))
    sizes, _ = _count_batches(monkeypatch)
    monkeypatch.setattr(R, "STORE_CHUNK", 8)
    monkeypatch.setattr(R, "CHUNK", 4)
    robustness(model, samples=19, seed=0, store=tmp_path / "a.sqlite")
    robustness(model, samples=20, seed=0, store=tmp_path / "b.sqlite")
    assert sizes == [8, 11, 8, 8, 4]


def test_other_seeds_draw_other_sensor_noise(paper):
    from exoarm.model.uncertainty import sample_model

    noisy = _model(paper.with_overrides({"control_loop.rate_hz": 1000.0,
                                         "control_loop.noise_std": 0.1}))
    seeds = [[r["control_loop.seed"] for r in sample_model(noisy, 6, s)] for s in (0, 1)]
    assert len(set(seeds[0]) | set(seeds[1])) == 12  # no stream shared within or across
    assert [r["control_loop.seed"] for r in sample_model(noisy, 3, 1)] == seeds[1][:3]
