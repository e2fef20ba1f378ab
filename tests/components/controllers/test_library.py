"""The six built-in controllers as a library: a batch in SIMD lanes gives each row the
very metrics of its single run (==, as simulate_batch promises), and every parameter
declares tuning bounds that its own check admits."""

from __future__ import annotations

import pytest

import exoarm
from exoarm.model.components import lookup, types_of

GAINS = {  # five rows each: more rows than the 2 threads, so they go through lanes
    "hybrid": [{"H1": h1, "H2": h2} for h1, h2 in
               ((101.0, 343.0), (20.0, 450.0), (300.0, 10.0), (5.0, 100.0), (60.0, 60.0))],
    "force-velocity": [{"H1": h1, "H3": h3} for h1, h3 in
                       ((101.0, 20.0), (10.0, 5.0), (250.0, 60.0), (3.0, 1.0), (50.0, 150.0))],
    "pd-gravity": [{"Kp": kp, "Kd": kd} for kp, kd in
                   ((20.0, 2.0), (5.0, 0.5), (150.0, 10.0), (1.0, 0.1), (60.0, 15.0))],
    "impedance": [{"K": k, "D": d} for k, d in
                  ((5.0, 1.0), (50.0, 5.0), (0.5, 0.1), (150.0, 15.0), (20.0, 0.02))],
    "transparent": [{"Kf": kf, "Dt": dt} for kf, dt in
                    ((10.0, 0.0), (0.0, 1.0), (1.0, 0.1), (30.0, 2.0), (3.0, 0.0))],
    "admittance": [{"Mv": mv, "Dv": dv, "Kv": kv} for mv, dv, kv in
                   ((0.1, 0.5, 20.0), (1.0, 2.0, 5.0), (0.02, 0.1, 100.0), (3.0, 10.0, 1.0),
                    (0.3, 0.05, 50.0))],
}


@pytest.mark.parametrize("law", sorted(GAINS))
def test_batch_in_lanes_equals_single_runs(paper, law):
    model = paper.with_overrides({"controller.type": law, "scenario.T": 0.5})
    rows = [{f"controller.{k}": v for k, v in row.items()} for row in GAINS[law]]
    b = exoarm.simulate_batch(model, rows, workers=2)
    assert b.lanes and all(b.status == 0)
    for i, row in enumerate(rows):
        single = exoarm.simulate(model, overrides=row)
        assert b.metrics[i] == single.metrics and b.nfev[i] == single.stats.nfev
    assert len({m.rms_eF_all for m in b.metrics}) == len(rows)  # the gains act


def test_every_parameter_declares_admissible_tuning_bounds():
    assert set(GAINS) <= set(types_of("controller"))
    for law in GAINS:
        spec = lookup("controller", law, "test", "controller.type")
        assert {p.name for p in spec.params} == set(GAINS[law][0])  # GAINS covers them
        for p in spec.params:
            assert p.tune is not None, f"{law}.{p.name}"
            lo, hi = p.tune
            assert lo < hi
            assert lo > 0.0 if p.check == "positive" else True
            assert lo >= 0.0 if p.check == "nonnegative" else True
            if p.default is not None:
                assert lo <= p.default <= hi, f"{law}.{p.name}"
