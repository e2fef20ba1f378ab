import os
import time

import pytest

from exoarm.reports.drawing import draw_all


def test_every_job_runs_once_here_and_in_another_process():
    ticks = []
    # this process starts at the front, the worker at the back (the sleeps keep each
    # side busy while the other starts)
    jobs = ([(time.sleep, (0.2,))] + [(os.getpid, ())] * 5 + [(str.upper, ("abc",))]
            + [(time.sleep, (0.5,)), (os.getpid, ())])
    out = draw_all(jobs, lambda: ticks.append(1), workers=2)
    assert len(ticks) == len(jobs)
    assert out[0] is None and out[6] == "ABC" and out[7] is None  # in the order of the jobs
    pids = {p for i, p in enumerate(out) if jobs[i][0] is os.getpid}
    assert os.getpid() in pids and len(pids) == 2  # this process drew some, a worker the rest


def test_one_worker_draws_everything_here():
    assert draw_all([(os.getpid, ())] * 3, workers=1) == [os.getpid()] * 3


def test_a_failing_job_raises_its_error():
    jobs = [(os.getpid, ())] * 4 + [(int, ("not a number",))]
    with pytest.raises(ValueError, match="not a number"):
        draw_all(jobs, workers=2)


def test_a_worker_is_handed_one_job_at_a_time():
    # the worker takes the last job, a long one; every other job is drawn here at once
    # (a pool that queued several jobs for its worker would keep the one before it)
    jobs = [(os.getpid, ())] * 6 + [(time.sleep, (1.5,))]
    out = draw_all(jobs, workers=2)
    assert out[:6] == [os.getpid()] * 6 and out[6] is None


def test_a_failing_worker_job_stops_the_others():
    ticks = []
    # the worker fails on the last job within a few seconds (a spawn and a raise); this
    # process would need 16 s for its share, and stops after the job in hand
    jobs = [(time.sleep, (0.2,))] * 80 + [(int, ("x",))]
    with pytest.raises(ValueError, match="x"):
        draw_all(jobs, lambda: ticks.append(1), workers=2)
    assert 0 < len(ticks) < 80
