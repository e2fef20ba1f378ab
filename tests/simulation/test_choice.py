"""Which loop a run compiles: a batch's lane kernel serves every built-in controller and
scenario and both kinds of control loop; a one-run kernel only its rows' own."""

from __future__ import annotations

import numpy as np
import pytest

from exoarm import layout as L
from exoarm.physics.dispatch import LIBRARY, ChoiceType, choice
from exoarm.physics.pack import pack_batch
from exoarm.reports.compare import LIBRARY as CONTROLLERS
from exoarm.simulation import driver, systems
from exoarm.simulation.choice import loop_choice, single_run_choice

SCENARIOS = {"step": {}, "minimum-jerk": {"scenario.target": [0.1] * 4},
             "sinusoid": {"scenario.center": [0.0] * 4, "scenario.amplitude": [0.1] * 4}}


def _parts(sys):
    return {k: n for k, n, _ in sys.parts}


@pytest.mark.parametrize("law", CONTROLLERS)
def test_a_one_run_kernel_names_its_controller(paper, law):
    m = paper.with_overrides({"controller.type": law})
    P = pack_batch(m, [{}, {}])
    lanes = loop_choice(m, P[0])
    one = single_run_choice(lanes, P)
    assert _parts(lanes)["controller"] == LIBRARY and _parts(lanes)["loop"] == "any"
    assert _parts(one)["controller"] == law and _parts(one)["loop"] == "continuous"
    assert {k: v for k, v in _parts(one).items() if k not in ("controller", "scenario",
                                                             "loop")} \
        == {k: v for k, v in _parts(lanes).items() if k not in ("controller", "scenario",
                                                               "loop")}


@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
def test_a_one_run_kernel_names_its_scenario(paper, scenario):
    m = paper.with_overrides({"scenario.type": scenario, **SCENARIOS[scenario]})
    P = pack_batch(m, [{}])
    assert _parts(single_run_choice(loop_choice(m, P[0]), P))["scenario"] == scenario


def test_a_sampled_loop_compiles_its_ticks(paper):
    m = paper.with_overrides({"control_loop.rate_hz": 1000.0})
    P = pack_batch(m, [{}])
    one = single_run_choice(loop_choice(m, P[0]), P)
    assert _parts(one)["loop"] == "sampled"
    continuous = single_run_choice(loop_choice(paper, P[0]), pack_batch(paper, [{}]))
    for sys, ticks in ((one, True), (continuous, False)):
        typ = ChoiceType(sys.parts)
        assert systems.never_ticks(typ) is not ticks
        assert (systems._ov_control_tick(typ, *([None] * 10)) is systems._no_tick) is not ticks
        impl = driver._ov_tick(typ, *([None] * 11))  # the driver's tick: its callee or none
        assert ("_take_tick" in impl.__code__.co_names) is ticks


def test_rows_of_another_structure_are_refused(paper):
    P = pack_batch(paper, [{}, {"controller.type": "pd-gravity"}])
    assert P[0, L.LAW] != P[1, L.LAW]
    with pytest.raises(ValueError, match="law, scenario"):
        single_run_choice(loop_choice(paper, P[0]), P)


def test_a_plain_ode_keeps_its_choice():
    sys = choice({"system": "ode", "ode": "x", "method": "dopri5"})
    assert single_run_choice(sys, np.zeros((1, L.SIZE))) is sys


def test_signals_after_a_single_run_use_its_components_with_the_same_numbers(paper,
                                                                               monkeypatch):
    import exoarm
    from exoarm.simulation import compiled
    from exoarm.simulation import result as R

    m = paper.with_overrides({"scenario.T": 0.3})
    run = exoarm.simulate(m)  # a one-run kernel of hybrid, step, continuous in this process
    p = pack_batch(m, [{}])[0]
    lanes = loop_choice(m, p)
    monkeypatch.setattr(compiled, "ready", lambda d, args: False)  # the batches' not built
    assert R._signals_choice(m, p, ()) == single_run_choice(lanes, p[None, :])
    monkeypatch.setattr(compiled, "ready", lambda d, args: True)
    assert R._signals_choice(m, p, ()) == lanes
    monkeypatch.undo()
    got = {}
    for sys in (lanes, single_run_choice(lanes, p[None, :])):
        monkeypatch.setattr(R, "_signals_choice", lambda model, p, rest, sys=sys: sys)
        got[sys] = R._grid_signals(run)
    a, b = got.values()
    assert set(a) == set(b) and len(a) == 11
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    assert np.all(np.isfinite(a["F_H"])) and np.ptp(a["F_H"]) > 0.0


def test_a_downward_reach_gives_the_same_signals_to_the_sign_of_zero(paper, monkeypatch):
    # minimum-jerk before and after its reach: omega_ds = d * 0.0 with d < 0 is -0.0
    # unless written as the lanes write it; each kernel's signals must match byte for byte
    import exoarm
    from exoarm.simulation import result as R

    m = paper.with_overrides({"scenario.type": "minimum-jerk", "scenario.T": 0.4,
                              "scenario.target": [-0.3, 0.0, -0.2, 0.1],
                              "scenario.start": 0.1, "scenario.duration": 0.2})
    run = exoarm.simulate(m)
    p = pack_batch(m, [{}])[0]
    lanes = loop_choice(m, p)
    got = []
    for sys in (lanes, single_run_choice(lanes, p[None, :])):
        monkeypatch.setattr(R, "_signals_choice", lambda model, p, rest, sys=sys: sys)
        got.append(R._grid_signals(run))
    assert np.signbit(got[0]["omega_ds"]).any()  # the case is there: negative zeros
    for k in got[0]:
        assert got[0][k].tobytes() == got[1][k].tobytes(), k


def test_runs_of_several_laws_in_one_call_share_one_one_run_kernel(paper, monkeypatch):
    import exoarm
    from exoarm._simd import VECTOR
    from exoarm.simulation import simulate as S

    base = paper.with_overrides({"scenario.T": 0.05})
    models = [base, base.with_overrides({"controller.type": "pd-gravity"})]
    monkeypatch.setattr(S, "_lanes_at_hand", lambda *a: False)  # one run each, not lanes
    chosen = []
    real = S.prepare_any
    monkeypatch.setattr(S, "prepare_any", lambda d, c: chosen.append(real(d, c)) or chosen[-1])
    runs = exoarm.simulate_many(models)
    assert [args[1] is VECTOR for args in chosen] == [False, False]
    assert chosen[0][0] == chosen[1][0] == loop_choice(base)  # the lanes' general choice
    monkeypatch.undo()
    for m, r in zip(models, runs, strict=True):
        alone = exoarm.simulate(m)
        assert r.metrics == alone.metrics and r.stats.nfev == alone.stats.nfev
