"""Batches on a real Dask cluster (a LocalCluster of two worker processes started here):
the same numbers as the local run, bit for bit, also when a worker dies mid-study."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import exoarm
from exoarm.model.schema import build_model
from exoarm.reports.robustness import robustness

distributed = pytest.importorskip("dask.distributed")


def _uncertain(paper, T=0.5):
    raw = paper.with_overrides({"scenario.T": T}).to_mapping()
    raw["uncertainty"] = [
        {"path": "cuffs.4.K", "distribution": "uniform", "spread": 0.2, "relative": True},
        {"path": "masses.3.mass", "distribution": "normal", "std": 0.2, "relative": True,
         "bounds": [0.1, 1.0]}]
    return build_model(raw, origin="test")


def test_a_robustness_study_on_the_cluster_is_the_local_one(paper, client):
    model = _uncertain(paper)
    here = robustness(model, ["hybrid", "admittance"], samples=130, seed=2)
    there = robustness(model, ["hybrid", "admittance"], samples=130, seed=2, client=client)
    assert there == here


def test_a_grid_on_the_cluster_is_the_local_one(paper, client):
    model = paper.with_overrides({"scenario.T": 0.5})
    g = np.linspace(1.0, 500.0, 12)
    rows = {"controller.H1": np.repeat(g, 12), "controller.H2": np.tile(g, 12)}
    seen = []
    here = exoarm.simulate_batch(model, rows)
    there = exoarm.simulate_batch(model, rows, client=client, progress=seen.append)
    assert there.metrics == here.metrics and there.overrides == here.overrides
    np.testing.assert_array_equal(there.nfev, here.nfev)
    assert seen[-1] == 144 and len(seen) >= 2  # 144 runs in chunks of 72 or fewer


def test_a_worker_killed_mid_study_leaves_the_same_results(paper, client):
    # long enough that its tasks are seen running: with 8 lanes the batch at T = 1 s took
    # 48 ms, and it could end between two looks at the scheduler
    model = paper.with_overrides({"scenario.T": 10.0})
    rows = [{"controller.H1": float(h)} for h in np.linspace(1.0, 500.0, 256)]
    here = exoarm.simulate_batch(model, rows)
    result = {}

    def study():
        result["b"] = exoarm.simulate_batch(model, rows, client=client)

    runner = threading.Thread(target=study)
    runner.start()
    deadline = time.monotonic() + 60
    while not client.processing() or not any(client.processing().values()):
        assert time.monotonic() < deadline
        time.sleep(0.01)
    victim = next(addr for addr, tasks in client.processing().items() if tasks)
    try:
        client.run(lambda: __import__("os")._exit(1), workers=[victim])  # dies mid-task
    except (OSError, distributed.comm.core.CommClosedError):
        pass  # the worker did not answer: it is gone
    runner.join(timeout=300)
    assert not runner.is_alive()
    assert result["b"].metrics == here.metrics


def test_chunks_hold_at_least_64_runs_about_two_a_worker():
    from exoarm.simulation.cluster import CHUNK, split

    for n in (1, 63, 64, 65, 127, 128, 130, 300, 4096, 10_001):
        for workers in (1, 2, 3, 16):
            parts = split(list(range(n)), workers)
            sizes = [len(p) for p in parts]
            assert [x for p in parts for x in p] == list(range(n))  # all, in order
            assert min(sizes) >= min(n, CHUNK) and max(sizes) - min(sizes) <= 1
            assert len(parts) <= 2 * workers
    assert [len(p) for p in split(list(range(130)), 2)] == [65, 65]
    assert [len(p) for p in split(list(range(4096)), 2)] == [1024] * 4


@pytest.mark.parametrize("answer", [None, b"HTTP/1.0 200 OK\r\n\r\n<html>" + b"x" * 200])
def test_a_service_that_is_not_dask_is_one_line_in_bounded_time(monkeypatch, answer):
    # one that takes the connection and says nothing, one that answers as a web server
    import socket

    import exoarm.simulation.cluster as C
    from exoarm.errors import ExoarmError

    monkeypatch.setattr(C, "DEADLINE", 3.0)
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()
    held = []

    def serve():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            held.append(conn)
            if answer:
                conn.sendall(answer)

    threading.Thread(target=serve, daemon=True).start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(ExoarmError, match="no Dask scheduler answers there") as err:
            C.connect(f"tcp://127.0.0.1:{server.getsockname()[1]}")
    finally:
        server.close()
    assert time.perf_counter() - t0 < 10.0 and "\n" not in str(err.value)


def test_a_robust_tuning_on_the_cluster_is_the_local_one(paper, client):
    # optimize --scheduler: each generation's candidates on their samples go as one batch
    from dataclasses import replace

    from exoarm.optimization.objectives import parse_objective, parse_variables
    from exoarm.optimization.tune import tune

    model = _uncertain(paper, T=0.3)
    objective = replace(parse_objective("p95(rms_eF4)", 4), samples=8, seed=1)
    variables = parse_variables("controller.H1=1:500,controller.H2=1:500")
    kw = {"np_": 4, "generations": 1, "seed": 0, "progress": lambda line: None}
    here = tune(model, variables, objective, workers=1, **kw)
    there = tune(model, variables, objective, client=client, **kw)
    np.testing.assert_array_equal(here.X, there.X)
    np.testing.assert_array_equal(here.F, there.F)
    assert here.best == there.best and np.isfinite(here.F).all()


def test_optimize_and_reproduce_take_the_scheduler_as_robustness_does(tmp_path):
    import os
    import subprocess
    import sys

    for command, extra, env, said in (
            (["optimize", "--vars", "controller.H1=1:500"], ["--scheduler", "tcp://127.0.0.1:9"],
             {}, "--scheduler"),
            (["optimize", "--vars", "controller.H1=1:500"], [],
             {"EXOARM_SCHEDULER": "tcp://127.0.0.1:9"}, "$EXOARM_SCHEDULER"),
            (["reproduce"], [], {"EXOARM_SCHEDULER": "tcp://127.0.0.1:9"},
             "$EXOARM_SCHEDULER")):
        p = subprocess.run([sys.executable, "-m", "exoarm.cli", *command,
                            "--out", str(tmp_path / "o"), *extra],
                           capture_output=True, text=True, timeout=300, cwd=tmp_path,
                           env={**os.environ, **env})
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1, p.stderr
        assert f"{said} tcp://127.0.0.1:9: no Dask scheduler answers there" in lines[0]
    assert list(tmp_path.iterdir()) == []


def test_points_the_model_rejects_fail_alone_and_the_rest_go_to_the_cluster(paper, client,
                                                                           monkeypatch):
    # a box reaching a lever the model rejects (<= 0): those points score +inf (status
    # -1) as locally, and every other point is still simulated on the cluster, in one go
    import exoarm.simulation.simulate as S
    from exoarm.optimization.evaluator import Evaluator
    from exoarm.optimization.objectives import parse_objective, parse_variables

    model = paper.with_overrides({"scenario.T": 0.2})
    variables = parse_variables("cuffs.4.lever=-0.1:0.3")
    objective = parse_objective("rms_eF4", 4)
    pts = np.array([[0.2], [-0.05], [0.1], [0.0], [0.25]])
    with Evaluator(model, variables, objective, workers=1) as ev:
        here = ev.evaluate(pts)
    batches = []
    real = S.simulate_batch

    def counting(m, rows, **kw):
        batches.append((len(list(rows)), kw.get("client") is not None))
        return real(m, rows, **kw)

    monkeypatch.setattr(S, "simulate_batch", counting)
    with Evaluator(model, variables, objective, client=client) as ev:
        there = ev.evaluate(pts)
    assert [e.status for e in there] == [e.status for e in here] == [0, -1, 0, -1, 0]
    assert [e.objective for e in there] == [e.objective for e in here]
    assert batches == [(3, True)]
