"""Validation of [control_loop]: one line naming the field for each bad value."""

from __future__ import annotations

import pytest

import exoarm
from exoarm.errors import ModelError
from exoarm.model.schema import build_model


def test_absent_block_is_continuous_and_round_trips(paper):
    assert not paper.control_loop.discrete
    assert "control_loop" not in paper.to_mapping()
    m = paper.with_overrides({"control_loop.rate_hz": 500.0, "control_loop.delay_samples": 2,
                              "control_loop.adc_bits": 12, "control_loop.adc_range": 10.0})
    again = build_model(m.to_mapping())
    assert again.control_loop == m.control_loop
    assert m.to_mapping()["control_loop"] == {"rate_hz": 500.0, "delay_samples": 2,
                                              "adc_bits": 12, "adc_range": 10.0}
    assert m.control_loop.rate_hz == 500.0 and m.control_loop.delay_samples == 2


@pytest.mark.parametrize("overrides, field, words", [
    ({"control_loop.rate_hz": 0.0}, "control_loop.rate_hz", "must be > 0"),
    ({"control_loop.rate_hz": -10.0}, "control_loop.rate_hz", "must be > 0"),
    ({"control_loop.delay_samples": 1}, "control_loop.delay_samples", "needs control_loop.rate_hz"),
    ({"control_loop.rate_hz": 100.0, "control_loop.delay_samples": 2000},
     "control_loop.delay_samples", "not shorter than the run"),
    ({"control_loop.rate_hz": 100.0, "control_loop.delay_samples": 1.5},
     "control_loop.delay_samples", "expected an integer"),
    ({"control_loop.rate_hz": 100.0, "control_loop.adc_bits": 12}, "control_loop.adc_bits",
     "needs control_loop.adc_range"),
    ({"control_loop.rate_hz": 100.0, "control_loop.adc_bits": 0, "control_loop.adc_range": 1.0},
     "control_loop.adc_bits", "must be in 1..32"),
    ({"control_loop.rate_hz": 100.0, "control_loop.noise_std": -1.0}, "control_loop.noise_std",
     "must be >= 0"),
    ({"control_loop.rate_hz": 100.0, "control_loop.counts_per_rev": 0},
     "control_loop.counts_per_rev", "must be in"),
    ({"control_loop.rate_hz": 1e6, "solver.max_steps": 1000}, "control_loop.rate_hz",
     "more than solver.max_steps"),
    ({"control_loop.rate": 100.0}, "control_loop.rate", "unknown key"),
])
def test_bad_control_loop_fields_name_the_field(overrides, field, words):
    with pytest.raises(ModelError) as err:
        exoarm.load_model("paper2023", overrides)
    text = str(err.value)
    assert "\n" not in text and f"{field}:" in text and words in text
