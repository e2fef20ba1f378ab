"""The study's objective: RMS(e_F4) by simulation, each distinct gain pair simulated once."""

from __future__ import annotations

import numpy as np

import exoarm
from exoarm.reports import optimization_study as study
from exoarm.reports import reproduce
from exoarm.simulation import simulate as sim


def test_repeated_gains_are_answered_without_simulating_again(paper, monkeypatch):
    model = paper.with_overrides({"scenario.T": 0.5})
    rows: list[int] = []
    real = sim.simulate_batches

    def counting(batches, **kw):
        rows.append(sum(len(overrides) for _, overrides in batches))
        return real(batches, **kw)

    monkeypatch.setattr(sim, "simulate_batches", counting)
    f = study.objective_batch(model, workers=1)
    first = f(np.array([[1.0, 500.0], [250.0, 30.0], [1.0, 500.0]]))
    again = f(np.array([[250.0, 30.0], [1.0, 500.0], [7.0, 8.0]]))
    assert rows == [2, 1]  # two distinct pairs, then only the new one
    direct = exoarm.simulate_batch(model, [{"controller.H1": 1.0, "controller.H2": 500.0},
                                           {"controller.H1": 250.0, "controller.H2": 30.0}])
    assert first[0] == first[2] == again[1] == direct.rms_eF[0, 3]
    assert first[1] == again[0] == direct.rms_eF[1, 3]
    assert first[0] != first[1]


def test_new_points_are_simulated_longest_first_as_their_neighbours_predict(paper,
                                                                          monkeypatch):
    model = paper.with_overrides({"scenario.T": 0.5})
    order: list[list[float]] = []
    real = sim.simulate_batches

    def recording(batches, **kw):
        (_, overrides), = batches
        order.append([row["controller.H1"] for row in overrides])
        return real(batches, **kw)

    monkeypatch.setattr(sim, "simulate_batches", recording)
    f = study.objective_batch(model, workers=1)
    pts = np.array([[5.0, 300.0], [480.0, 300.0]])
    first = exoarm.simulate_batch(model, [{"controller.H1": h1, "controller.H2": h2}
                                          for h1, h2 in pts])
    assert first.nfev[1] > first.nfev[0]  # the high force gain takes more evaluations
    f(pts)
    assert order == [[5.0, 480.0]]  # nothing known yet: in the order given
    near = np.array([[10.0, 290.0], [470.0, 310.0], [12.0, 305.0]])
    values = f(near)
    assert order[1] == [470.0, 10.0, 12.0]  # the neighbour of the long run first
    direct = exoarm.simulate_batch(model, [{"controller.H1": h1, "controller.H2": h2}
                                           for h1, h2 in near])
    np.testing.assert_array_equal(values, direct.rms_eF[:, 3])


def test_the_short_study_runs_the_other_optimizers_under_the_first_reading_only(monkeypatch):
    calls = []

    def record(model, size, workers=None, *, with_baselines=True, progress=None, where="",
               client=None):
        calls.append((size.name, with_baselines))
        return {}

    monkeypatch.setattr(study, "study_reading", record)
    readings = list(reproduce.READINGS)
    assert len(readings) == 4
    study.run_study("paper2023", readings, study.SHORT)
    study.run_study("paper2023", readings, study.FULL)
    assert calls == [("short", True)] + [("short", False)] * 3 + [("full", True)] * 4


def test_a_reading_with_bcmo_alone_is_reported():
    class Run:
        def __init__(self, x, fun):
            self.x, self.fun, self.nfev = np.array(x), fun, 550

    def reading(label, methods):
        return {"label": label, "grid_min": 0.57, "grid_argmin": [500.0, 53.0],
                "at_paper_point": 0.61, "paper_point_rank": 567, "grid_size": 900,
                "methods": {m: study._stats([Run([475, 62], 0.576), Run([99, 350], 0.58)])
                            for m in methods}}

    everything = ("BCMO", "differential evolution", "CMA-ES", "random search")
    data = {"size": {"seeds": 2, "np_": 50, "generations": 10}, "near": 25.0,
            "readings": {"printed": reading("as printed", everything),
                         "inplane": reading("in-plane", ("BCMO",))}}
    lines = study.study_table(data)
    rows = [line for line in lines if line.startswith("|")][2:]
    cells = [[c.strip() for c in row.strip("|").split("|")] for row in rows]
    assert [c[3] for c in cells] == [*everything, "BCMO"]
    assert [c[0] for c in cells] == ["as printed", "", "", "", "in-plane"]
    assert rows[4].startswith("| in-plane | 0.5700 N at (500, 53)")
    assert "1 of 2 seeds land within ±25" in lines[-1]  # (99, 350) is near (101, 343)
