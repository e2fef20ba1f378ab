"""Figures: a long signal is drawn thinned, reaching in every short run of samples the
values all of them reach."""

from __future__ import annotations

import numpy as np

from exoarm.figures import BUCKETS, DRAWN, plot_overlay, plot_result, thinned


def test_a_signal_up_to_the_limit_is_drawn_as_it_is():
    t = np.linspace(0.0, 20.0, DRAWN)
    y = np.sin(t)
    tt, yy = thinned(t, y)
    assert tt is t and yy is y


def test_a_long_signal_reaches_in_every_bucket_what_all_its_samples_reach(rng):
    n = 1_000_003  # not a multiple of the buckets: a remainder at the end
    t = np.linspace(0.0, 1000.0, n)
    y = np.sin(0.05 * t) + 0.1 * rng.normal(size=n)
    y[123_457] = 9.0   # a spike of one sample
    y[-2] = -9.0       # and one in the remainder
    tt, yy = thinned(t, y)
    assert len(tt) <= 2 * BUCKETS + 4
    assert np.all(np.diff(tt) > 0) and tt[0] == t[0] and tt[-1] == t[-1]
    assert 9.0 in yy and -9.0 in yy
    # runs of n // BUCKETS samples, the remainder a run of its own: in each the drawn
    # samples reach the smallest and the largest value of all of them (about 4.5 runs a
    # pixel column of a 10-inch figure at 110 dpi)
    size = n // BUCKETS
    bounds = [(k * size, (k + 1) * size) for k in range(BUCKETS)] + [(BUCKETS * size, n)]
    for a, b in bounds[::7] + bounds[-2:]:
        mine = (tt >= t[a]) & (tt <= t[b - 1])
        assert (yy[mine].min(), yy[mine].max()) == (y[a:b].min(), y[a:b].max()), (a, b)


def test_the_figures_of_a_long_run_draw_thinned_lines(paper):
    import matplotlib.pyplot as plt

    import exoarm

    result = exoarm.simulate(paper.with_overrides({"scenario.T": 60.0}))  # 60,001 samples
    for fig in (plot_result(result, "forces"), plot_overlay({"a": result}, "angles")):
        lengths = {len(line.get_xdata()) for a in fig.axes for line in a.get_lines()
                   if len(line.get_xdata()) > 2}   # not the limits' horizontal lines
        assert lengths and max(lengths) <= 2 * BUCKETS + 4
        plt.close(fig)
