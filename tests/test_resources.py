"""Requests that would not fit in memory are refused before anything is allocated;
the cores are those this process may use."""

from __future__ import annotations

import numpy as np
import pytest

import exoarm
from exoarm.resources import available_bytes, require, size_text


def test_sizes_read_as_a_person_writes_them():
    assert size_text(512) == "512 B"
    assert size_text(1536) == "1.5 KiB"
    assert size_text(56 * 2**50) == "56.0 PiB"
    assert size_text(3e300) == "2.6e+282 EiB"  # scenario.T = 1e300: no 280 digits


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


def test_only_requests_over_16_mib_ask_the_system(monkeypatch):
    import exoarm.resources as res

    asked = []
    monkeypatch.setattr(res, "available_bytes", lambda: asked.append(1) or 30 * 2**20)
    require(16 * 2**20, "sixteen")
    assert asked == []
    with pytest.raises(exoarm.ModelError, match="^twenty would need 20.0 MiB of memory; "
                                                "this machine has 30.0 MiB available, "
                                                "and a request may take 50% of it$"):
        require(20 * 2**20, "twenty")
    assert asked == [1]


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


def test_cores_are_those_this_process_may_run_on():
    import os
    import subprocess
    import sys

    if not hasattr(os, "sched_setaffinity") or (os.cpu_count() or 1) < 2:
        pytest.skip("needs an affinity mask and two cores")
    code = ("import os; os.sched_setaffinity(0, {min(os.sched_getaffinity(0))}); "
            "from exoarm.resources import cores; print(cores(), os.cpu_count())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert int(out[0]) == 1 < int(out[1])  # a container's or taskset's one core


def test_the_tightest_cgroup_limit_above_the_process_counts(monkeypatch):
    # a batch job's cgroup (v2) with a step below it: the job's limit of 1 GiB, half of
    # it used, a quarter of it page cache the kernel may reclaim; the step has none
    import exoarm.resources as res

    files = {"/proc/self/cgroup": "0::/job_7/step_0\n",
             "/sys/fs/cgroup/job_7/step_0/memory.max": "max\n",
             "/sys/fs/cgroup/job_7/step_0/memory.current": "100\n",
             "/sys/fs/cgroup/job_7/memory.max": f"{2**30}\n",
             "/sys/fs/cgroup/job_7/memory.current": f"{2**29}\n",
             "/sys/fs/cgroup/job_7/memory.stat": f"anon 5\ninactive_file {2**28}\n"}
    monkeypatch.setattr(res, "_read", files.get)
    assert res._cgroup_bytes() == 3 * 2**28
    assert res.available_bytes() <= 3 * 2**28
    files["/sys/fs/cgroup/job_7/memory.max"] = "max\n"
    assert res._cgroup_bytes() == 1 << 62
    files["/sys/fs/cgroup/memory/memory.limit_in_bytes"] = f"{2**31}\n"  # v1's view
    files["/sys/fs/cgroup/memory/memory.usage_in_bytes"] = f"{2**30}\n"
    assert res._cgroup_bytes() == 2**30


def test_an_address_space_limit_refuses_what_would_not_fit_in_it(tmp_path):
    # under ``ulimit -v`` a grid that the machine's free memory would hold is refused
    # before it is allocated, as one line, instead of a MemoryError traceback
    import resource
    import subprocess
    import sys

    def limit():
        # 2.1 GiB: where the grid's 1.79 GiB array failed with a traceback before
        resource.setrlimit(resource.RLIMIT_AS, (int(2.1 * 2**30),) * 2)

    p = subprocess.run([sys.executable, "-m", "exoarm.cli", "simulate", "--no-figures",
                        "--set", "scenario.T=30000", "--out", str(tmp_path / "r")],
                       capture_output=True, text=True, timeout=300, preexec_fn=limit)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1, p.stderr
    assert "scenario.T / solver.dt" in lines[0] and "would need" in lines[0]
    assert not (tmp_path / "r").exists()


def test_an_endless_iterator_of_rows_is_refused_as_far_as_memory_goes(paper, monkeypatch):
    import itertools

    import exoarm.simulation.simulate as S

    monkeypatch.setattr(S, "available_bytes", lambda: 64 * 2**20)  # room: 8,192 rows
    with pytest.raises(exoarm.ModelError, match=r"^simulate_batch: more than 8,192 runs"):
        exoarm.simulate_batch(paper, itertools.repeat({"controller.H1": 90.0}))
    rows = iter([{"controller.H1": 90.0}, {"controller.H1": 100.0}])  # a short one runs
    b = exoarm.simulate_batch(paper.with_overrides({"scenario.T": 0.1}), rows)
    assert list(b.status) == [0, 0]
