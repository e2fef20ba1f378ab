"""The output grid: every sample is recorded once, whichever way samples are grouped.

Samples wait in their lane's group over several steps (exoarm.simulation.sampling); a
run that stops early, or that samples one instant at a time, must still record each of
its samples, and only those.
"""

import numpy as np

import exoarm


def test_a_stopped_run_keeps_every_sample_up_to_its_stop(paper):
    # the run stops after 5 steps, at t = 0.046 s, with samples still waiting in its group
    model = paper.with_overrides({"scenario.T": 1.0, "scenario.t_switch": 0.2,
                                  "solver.max_steps": 5})
    stopped = exoarm.simulate(model, check=False)
    assert stopped.stats.status == 3 and stopped.stats.naccept == 5
    t_stop = float(stopped.stats.message.split("t = ")[1].split(" s")[0])  # 6 digits
    kept = np.isfinite(stopped.states).all(axis=1)
    # every sample up to the stop, none after it: a prefix of the grid that ends in the
    # 1 ms before the stop
    n = int(kept.sum())
    assert n == 47 and kept[:n].all()
    assert stopped.t[n - 1] <= t_stop + 1e-6 < stopped.t[n] + 1e-6
    # the same steps as the run that goes on: the same states, bit for bit
    full = exoarm.simulate(model.with_overrides({"solver.max_steps": 100000}))
    assert np.array_equal(full.states[kept], stopped.states[kept])


def test_a_sampled_loop_stores_each_sample_with_the_command_held_then(paper):
    # ticks every 10 ms, samples every 1 ms: a step ends at each tick and covers about
    # ten samples; the command taken at the tick at 10 j ms is held from then on, so the
    # stored command changes only between the samples at 10 j and 10 j + 1 ms
    model = paper.with_overrides({"scenario.T": 0.5, "control_loop.rate_hz": 100.0,
                                  "control_loop.delay_samples": 1})
    r = exoarm.simulate(model)
    assert r.stats.naccept < 2 * 50  # about one step a tick: samples wait in a group
    changed = np.nonzero(np.any(r.held[1:] != r.held[:-1], axis=1))[0]
    assert len(changed) >= 40
    assert np.all(changed % 10 == 0)


@exoarm.controller("test-sampling-bang", params=[exoarm.Param("U", "N m", "torque",
                                                                 default=2.0)])
def bang(s, U):
    """A law that branches on a value: no vector form, so samples go one at a time."""
    if s.theta_err > 0.0:
        return U + s.gravity
    return -U + s.gravity


def test_one_instant_at_a_time_with_refine_records_the_start_sample(paper, capfd):
    model = paper.with_overrides({"controller.type": "test-sampling-bang",
                                  "scenario.T": 0.3, "solver.refine": 4})
    r = exoarm.simulate(model)
    assert "one-instant kernels" in capfd.readouterr().err
    # 301 grid samples over [0, 0.3] s at 1 ms, the start's among them; ode45's own
    # output points: the start's, then 4 per accepted step
    assert r.metrics.n_samples == 301
    assert r.metrics.n_step_samples == 4 * r.stats.naccept + 1
    assert np.isfinite(r.states).all()
    y0 = np.concatenate([model.scenario.theta0, model.scenario.omega0])
    assert np.array_equal(r.states[0], y0)
