"""Figures: a saved figure draws a long signal thinned, reaching in every short run of
samples what all of them reach, starting and ending each run where they do."""

from __future__ import annotations

import numpy as np

from exoarm.figures import BUCKETS, DRAWN, plot_overlay, plot_result, thinned


def test_a_signal_up_to_the_limit_is_drawn_as_it_is():
    t = np.linspace(0.0, 20.0, DRAWN)
    y = np.sin(t)
    tt, yy = thinned(t, y)
    assert tt is t and yy is y


def _runs(n):
    """The runs of samples, (first, end) each: n // BUCKETS or one more samples."""
    size, extra = divmod(n, BUCKETS)
    ends = np.cumsum([0] + [size + (k >= BUCKETS - extra) for k in range(BUCKETS)])
    return list(zip(ends[:-1], ends[1:], strict=True))


def test_a_long_signal_reaches_in_every_run_what_all_its_samples_reach(rng):
    n = 200 * BUCKETS + BUCKETS - 1  # runs of 200 and 201 samples
    t = np.sort(rng.uniform(0.0, 1000.0, n))  # unevenly spaced
    y = np.sin(0.05 * t) + 0.1 * rng.normal(size=n)
    y[123_457] = 9.0   # a spike of one sample
    y[-2] = -9.0       # and one in the last run
    tt, yy = thinned(t, y)
    assert len(tt) <= 4 * BUCKETS
    assert np.all(np.diff(tt) > 0) and tt[0] == t[0] and tt[-1] == t[-1]
    assert 9.0 in yy and -9.0 in yy
    runs = _runs(n)
    assert {b - a for a, b in runs} == {200, 201}
    for a, b in runs:
        i, j = np.searchsorted(tt, [t[a], t[b - 1]])
        mine = yy[i:j + 1]
        assert tt[i] == t[a] and tt[j] == t[b - 1]        # where the run starts and ends
        assert mine[0] == y[a] and mine[-1] == y[b - 1]
        assert (mine.min(), mine.max()) == (y[a:b].min(), y[a:b].max())


def test_a_nan_stays_a_gap_and_keeps_its_runs_extremes():
    n = 10 * DRAWN
    t = np.arange(n) * 1e-3
    y = np.sin(t)
    y[::150] = np.nan      # a gap every 150 samples: in every run
    y[2_001] = 50.0        # a spike beside the gap at 2,100 in the same run
    tt, yy = thinned(t, y)
    assert 50.0 in yy
    finite = np.isfinite(yy)
    # every run has finite samples, and its smallest and largest are drawn; a run with
    # a gap draws one nan of it
    gaps = sum(bool(np.isnan(y[a:b]).any()) for a, b in _runs(n))
    assert finite.sum() >= 2 * BUCKETS and (~finite).sum() == gaps > BUCKETS / 2
    for a, b in _runs(n)[::97]:
        i, j = np.searchsorted(tt, [t[a], t[b - 1]])
        mine = yy[i:j + 1]
        assert np.nanmax(mine) == np.nanmax(y[a:b]) and np.nanmin(mine) == np.nanmin(y[a:b])
        assert np.isnan(mine).any() == np.isnan(y[a:b]).any()


def test_saved_figures_of_a_long_run_draw_thinned_lines_and_a_plot_every_sample(paper):
    import matplotlib.pyplot as plt

    import exoarm

    result = exoarm.simulate(paper.with_overrides({"scenario.T": 60.0}))  # 60,001 samples

    def lengths(fig):
        out = {len(line.get_xdata()) for a in fig.axes for line in a.get_lines()
               if len(line.get_xdata()) > 2}   # not the limits' horizontal lines
        plt.close(fig)
        return out

    for thin in (True, False):
        for fig in (plot_result(result, "forces", thin=thin),
                    plot_overlay({"a": result}, "angles", thin=thin)):
            seen = lengths(fig)
            assert seen and (max(seen) <= 4 * BUCKETS if thin else seen == {60_001})
