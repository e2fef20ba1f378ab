"""The sampled loop's sensors against their specification: the counter-based noise is
standard normal, independent across ticks and channels and reproducible; the quantizers
have the step, range and error distribution their parameters say."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit
from scipy import stats

from exoarm.physics.sampled import adc, gaussian, quantize, uniform

N = 20_000


@njit(cache=False)
def _draw(fn_id, seed, k0, n, channel):
    out = np.empty(n)
    for i in range(n):
        out[i] = gaussian(seed, k0 + i, channel) if fn_id == 0 else uniform(seed, k0 + i,
                                                                            channel)
    return out


def test_noise_is_standard_normal_and_uniform_by_kolmogorov_smirnov():
    g = _draw(0, 7, 0, N, 0)
    u = _draw(1, 7, 0, N, 3)
    assert abs(g.mean()) < 4.0 / np.sqrt(N)
    assert abs(g.std() - 1.0) < 0.03
    assert stats.kstest(g, "norm").pvalue > 1e-3
    assert stats.kstest(u, "uniform").pvalue > 1e-3
    assert 0.0 < u.min() and u.max() < 1.0


def test_noise_is_uncorrelated_across_ticks_channels_and_seeds():
    a, b, c = _draw(0, 7, 0, N, 0), _draw(0, 7, 0, N, 1), _draw(0, 8, 0, N, 0)
    bound = 4.0 / np.sqrt(N)
    assert abs(np.corrcoef(a, b)[0, 1]) < bound          # two cuffs at the same ticks
    assert abs(np.corrcoef(a, c)[0, 1]) < bound          # two seeds
    assert abs(np.corrcoef(a[:-1], a[1:])[0, 1]) < bound  # consecutive ticks


def test_noise_of_a_tick_does_not_depend_on_the_ticks_drawn_before():
    whole = _draw(0, 3, 0, 1000, 2)
    part = _draw(0, 3, 500, 500, 2)
    assert np.array_equal(whole[500:], part)
    assert not np.array_equal(whole, _draw(0, 4, 0, 1000, 2))


@njit(cache=False)
def _quantize_all(x, step):
    return np.array([quantize(v, step) for v in x])


@njit(cache=False)
def _adc_all(x, bits, full):
    return np.array([adc(v, bits, full) for v in x])


def test_encoder_quantization_error_is_uniform_over_one_count(rng):
    step = 2 * np.pi / 4096
    x = rng.uniform(-3.0, 3.0, N)
    e = _quantize_all(x, step) - x
    assert np.all(e >= -step / 2) and np.all(e < step / 2)
    assert np.allclose(np.round(_quantize_all(x, step) / step), _quantize_all(x, step) / step,
                       atol=1e-9)
    assert stats.kstest(e / step + 0.5, "uniform").pvalue > 1e-3
    assert np.var(e) == pytest.approx(step**2 / 12, rel=0.05)


@pytest.mark.parametrize("bits, full", [(3, 1.0), (12, 5.0)])
def test_adc_has_its_codes_step_and_clipping(bits, full, rng):
    step = 2 * full / 2**bits
    x = rng.uniform(-2 * full, 2 * full, N)
    y = _adc_all(x, bits, full)
    codes = np.unique(np.round(y / step))
    assert codes.min() == -(2 ** (bits - 1)) and codes.max() == 2 ** (bits - 1) - 1
    assert np.allclose(y / step, np.round(y / step), atol=1e-9)
    inside = (x >= -full) & (x < full - step / 2)
    assert np.all(np.abs(y[inside] - x[inside]) <= step / 2 + 1e-12)
    assert np.all(y[x > full] == full - step) and np.all(y[x < -full] == -full)
