"""Requests that would not fit in memory are refused before anything is allocated."""

from __future__ import annotations

import numpy as np
import pytest

import exoarm
from exoarm.resources import available_bytes, require, size_text


def test_sizes_read_as_a_person_writes_them():
    assert size_text(512) == "512 B"
    assert size_text(1536) == "1.5 KiB"
    assert size_text(56 * 2**50) == "56.0 PiB"


def test_available_memory_is_plausible():
    have = available_bytes()
    assert 2**27 < have < 2**50  # between 128 MiB and 1 PiB


def test_require_names_the_field_and_the_size():
    require(1024, "small")
    with pytest.raises(exoarm.ModelError) as exc:
        require(2.0**60, "scenario.T / solver.dt: 1e15 output samples")
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("scenario.T / solver.dt: 1e15 output samples "
                                              "would need 1.0 EiB of memory")


def test_a_huge_scenario_is_refused_before_allocating(paper, monkeypatch):
    def no_alloc(*a, **k):
        raise AssertionError("allocated")

    monkeypatch.setattr("exoarm.simulation.simulate.np.full", no_alloc)
    with pytest.raises(exoarm.ModelError, match=r"^scenario.T / solver.dt: 1e\+15 output "
                                                r"samples would need [0-9.]+ [PE]iB of memory; "):
        exoarm.simulate(paper, overrides={"scenario.T": 1e12})


def test_a_huge_batch_is_refused_before_building_its_rows(paper):
    class Huge:
        def __len__(self):
            return 10**15

        def __getitem__(self, i):
            raise AssertionError("rows were built")

    with pytest.raises(exoarm.ModelError, match="simulate_batch: 1,000,000,000,000,000 runs"):
        exoarm.simulate_batch(paper, {"controller.H1": Huge()})
    assert np.isfinite(exoarm.simulate_batch(paper.with_overrides({"scenario.T": 0.1}),
                                             {"controller.H1": [90.0]}).rms_eF).all()
