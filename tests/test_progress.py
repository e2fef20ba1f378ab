"""Progress on stderr: lines in a log, with counts and time left; a bar on a terminal."""

from __future__ import annotations

import io
import re

import pytest

from exoarm.progress import Progress


class Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_a_log_gets_a_line_every_few_seconds_with_counts_and_time_left(monkeypatch):
    clock = Clock()
    monkeypatch.setattr("exoarm.progress.time.perf_counter", clock)
    out = io.StringIO()
    p = Progress(out, every=5.0, enabled=True)
    with p.phase("grid 3/4 (printed)", 10_000) as ph:
        clock.t += 2.0
        ph.update(1_000)          # too soon after the start: no line; the rate counts
        clock.t += 8.0            # from here (what came before may be a compilation)
        ph.update(6_200)          # 8 s for 5,200: 3,800 more take about 6 s
        clock.t += 1.0
        ph.advance(100)           # too soon after the last line
        clock.t += 30.0
        ph.update(10_000)
    lines = out.getvalue().splitlines()
    assert lines == ["exoarm: grid 3/4 (printed): 10,000 runs",
                     "exoarm: grid 3/4 (printed): 6,200 of 10,000 runs, 6 s left",
                     "exoarm: grid 3/4 (printed): 10,000 of 10,000 runs in 41 s"]


def test_counts_never_go_back_and_silence_is_silent():
    out = io.StringIO()
    p = Progress(out, enabled=True)
    with p.phase("x", 10, "evaluations") as ph:
        ph.update(7)
        ph.update(3)
        assert ph.done == 7
    q = Progress(out := io.StringIO(), enabled=False)
    with q.phase("x", 10) as ph:
        ph.update(10)
    assert out.getvalue() == ""


def test_environment_switches_it_off(monkeypatch):
    monkeypatch.setenv("EXOARM_PROGRESS", "0")
    assert not Progress(io.StringIO()).enabled


class Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_terminal_gets_a_bar_with_counts():
    out = Tty()
    p = Progress(out, enabled=True)
    assert p.terminal
    with p.phase("BCMO 1/4", 550, "evaluations") as ph:
        ph.update(550)
    text = out.getvalue()
    assert "BCMO 1/4" in text and re.search(r"550/550", text)


@pytest.mark.parametrize("seconds, text", [(41.2, "41 s"), (600, "10 min"), (7200, "2.0 h")])
def test_durations(seconds, text):
    from exoarm.progress import _duration

    assert _duration(seconds) == text


def test_a_compilation_inside_a_phase_is_left_out_of_its_time_left(monkeypatch):
    import io

    from exoarm import progress as P

    clock = [100.0]
    monkeypatch.setattr(P.time, "perf_counter", lambda: clock[0])
    prog = P.Progress(io.StringIO(), every=1e9)
    prog.terminal = False
    with prog.phase("work", 100) as phase:
        phase.update(10)       # the rate counts from here
        clock[0] += 40.0       # a compilation of 40 s ...
        P.discount(40.0)
        clock[0] += 10.0       # ... then 10 s for 10 runs: 1 run/s
        phase.update(20)
        assert phase.line().endswith(", 80 s left")  # not 400 s: 10 runs in 50 s


def test_a_note_is_a_line_of_its_own_in_a_log_and_nothing_when_quiet():
    out = io.StringIO()
    with Progress(out, enabled=True).phase("BCMO", 10, "evaluations") as ph:
        ph.note("BCMO generation 1/3: best 0.5 at controller.H1 = 101")
    assert out.getvalue().splitlines() == [
        "exoarm: BCMO: 10 evaluations",
        "exoarm: BCMO generation 1/3: best 0.5 at controller.H1 = 101",
        "exoarm: BCMO: 0 of 10 evaluations"]
    quiet = io.StringIO()
    with Progress(quiet, enabled=False).phase("BCMO", 10) as ph:
        ph.note("anything")
    assert quiet.getvalue() == ""


def test_a_watcher_runs_beside_the_block_and_is_gone_after_it():
    import threading
    import time

    from exoarm.progress import alongside

    looks, seen = [], []

    def work(stop):
        seen.append(threading.current_thread())
        while not stop.wait(0.01):
            looks.append(1)

    with alongside(work):
        time.sleep(0.2)
    n = len(looks)
    time.sleep(0.05)
    assert n >= 3 and len(looks) == n  # it looked meanwhile, and not once after
    assert seen[0] is not threading.main_thread() and not seen[0].is_alive()
