"""The command line, run as a user runs it: a subprocess, exit codes, files on disk."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path


def run(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "exoarm.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def test_simulate_json_and_run_folder(tmp_path):
    out = tmp_path / "run"
    p = run("simulate", "paper2023", "--set", "controller.H1=120", "--set", "scenario.T=2",
            "--out", str(out), "--json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    assert len(summary["metrics"]["rms_eF"]) == 4 and summary["solver"]["nfev"] > 0
    assert summary["wall_time_s"] > 0
    assert json.loads((out / "model.json").read_text())["controller"]["H1"] == 120
    for name in ("fig3_joint_angles.png", "fig4_joint_velocities.png",
                 "fig5_interaction_forces.png", "summary.json"):
        assert (out / name).stat().st_size > 1000 or name == "summary.json"


def test_simulate_writes_its_signals_as_csv_to_the_last_digit(tmp_path):
    import numpy as np
    import pandas as pd

    import exoarm

    out = tmp_path / "run"
    p = run("simulate", "paper2023", "--set", "scenario.T=0.5", "--csv", "--no-figures",
            "--out", str(out), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert sorted(x.name for x in out.iterdir()) == [".exoarm-run", "model.json",
                                                     "signals.csv", "summary.json"]
    table = pd.read_csv(out / "signals.csv", index_col="t")  # pandas reads back every bit
    ref = exoarm.simulate(exoarm.load_model("paper2023", {"scenario.T": 0.5})).to_pandas()
    assert list(table.columns) == list(ref.columns) and len(table) == 501
    np.testing.assert_array_equal(table.index.to_numpy(), ref.index.to_numpy())
    np.testing.assert_array_equal(table.to_numpy(), ref.to_numpy())


def test_bad_input_is_one_line_no_traceback_nothing_lost(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("earlier result")
    for args, field in [(("--set", "cuffs.3.link=9"), "cuffs.3.link"),
                        (("--set", "controller.H1=nan"), "controller.H1"),
                        (("--set", "scenario.T=-1"), "scenario.T"),
                        (("--set", "cuffs.4.lever=-0.2"), "cuffs.4.lever: must be > 0"),
                        (("--set", "control_loop.rate_hz=0"), "control_loop.rate_hz"),
                        (("--set", "control_loop.rate_hz=100",
                          "--set", "control_loop.delay_samples=5000"),
                         "control_loop.delay_samples"),
                        (("--set", "nonsense"), "nonsense")]:
        p = run("simulate", *args, "--out", str(out), cwd=tmp_path)
        assert p.returncode == 2
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("exoarm: error:") and field in lines[0]
        assert "Traceback" not in p.stderr
    p = run("simulate", str(tmp_path / "missing.toml"), cwd=tmp_path)
    assert p.returncode == 2 and "no such file" in p.stderr
    assert (out / "keep.txt").read_text() == "earlier result"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["run"]  # no temp folder left


def test_simulate_replaces_a_previous_run_whole(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / ".exoarm-run").touch()  # a run folder
    (out / "stale.txt").write_text("old")
    p = run("simulate", "planar2", "--set", "scenario.T=1", "--out", str(out), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert not (out / "stale.txt").exists() and (out / "summary.json").exists()


def test_a_folder_of_something_else_is_refused_before_any_work(tmp_path):
    (tmp_path / "mydocs").mkdir()
    (tmp_path / "mydocs" / "thesis.txt").write_text("months of work")
    for args, field in [(("simulate", "--out", "mydocs"), "--out mydocs: exists and is not a"),
                        (("optimize", "--vars", "controller.H1=1:500", "--out", "mydocs"),
                         "--out mydocs"),
                        (("compare", "--out", "mydocs"), "--out mydocs"),
                        (("robustness", "--out", "mydocs"), "--out mydocs"),
                        (("reproduce", "--out", "mydocs"), "--out mydocs"),
                        (("simulate", "--out", "."), "--out '.': names no folder"),
                        (("simulate", "--set", 'model.name="../mydocs"'), "model.name"),
                        (("optimize", "--vars", "controller.H1=1:5", "--seed", "-1"), "--seed"),
                        (("robustness", "--workers", "0"), "--workers"),
                        (("robustness", "--controllers", ","), "--controllers"),
                        (("reproduce", "--study", "none", "--scheduler", "tcp://h:1"),
                         "--scheduler: runs the study's simulations, so not with --study"),
                        (("optimize", "--vars", "controller.H1=1:5", "--out", "run",
                          "--store", "run/s.sqlite"), "--store run/s.sqlite: inside"),
                        (("optimize", "--vars", "cuffs.9.K=1:5"), "--vars cuffs.9.K"),
                        (("optimize", "--np", "abc", "--vars", "x"),
                         "exoarm optimize: error: argument --np"),
                        (("nosuch",), "exoarm: error: argument command")]:
        p = run(*args, cwd=tmp_path)
        assert p.returncode == 2, (args, p.stderr)
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and field in lines[0], (args, p.stderr)
        assert "Traceback" not in p.stderr and "compiling" not in p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["mydocs"]
    assert [x.name for x in (tmp_path / "mydocs").iterdir()] == ["thesis.txt"]


def test_huge_requests_are_one_line_errors(tmp_path):
    for args, field in [(("simulate", "--set", "scenario.T=1e12"), "scenario.T / solver.dt"),
                        (("optimize", "--vars", "controller.H1=1:500,controller.H2=1:500",
                          "--landscape", "100000000"), "--landscape 100000000"),
                        (("optimize", "--vars", "controller.H1=1:500", "--np", "1000000000"),
                         "--np x (--generations + 1)"),
                        # the figures' signals are counted before the run (30,000 s: 24
                        # GiB with them), and the comparison's final runs before tuning
                        (("simulate", "--set", "scenario.T=3e5"),
                         "scenario.T / solver.dt: 300,000,001 output samples and their"),
                        (("compare", "--tune", "--budget", "100", "--controllers", "hybrid",
                          "--set", "scenario.T=1e9"),
                         "scenario.T / solver.dt: 1,000,000,000,001 output samples and"),
                        (("compare", "--set", "scenario.T=1e9"), "scenario.T / solver.dt: 6 "
                         "runs of 1,000,000,000,001 output samples and their signals")]:
        p = run(*args, cwd=tmp_path)
        assert p.returncode == 2, p.stderr
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"exoarm: error: {field}")
        assert "would need" in lines[0] and "Traceback" not in p.stderr
    assert list(tmp_path.iterdir()) == []
    # an option that would be ignored is refused: a landscape needs two variables
    p = run("optimize", "--vars", "controller.H1=1:500", "--landscape", "10", cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.strip().splitlines() == [
        "exoarm: error: --landscape: a landscape is drawn over two variables; --vars names 1"]


def test_version_and_every_help_ends_with_an_example(tmp_path):
    import exoarm

    p = run("--version", cwd=tmp_path)
    assert p.returncode == 0 and p.stdout.strip() == f"exoarm {exoarm.__version__}"
    for command in ((), ("simulate",), ("optimize",), ("compare",), ("robustness",),
                    ("reproduce",), ("cache",)):
        p = run(*command, "--help", cwd=tmp_path)
        assert p.returncode == 0
        lines = [ln.strip() for ln in p.stdout.rstrip().splitlines()]
        heading = max(i for i, ln in enumerate(lines) if ln in ("example:", "examples:"))
        assert lines[heading + 1:] and all(ln.startswith(("exoarm ", "--"))
                                           for ln in lines[heading + 1:]), (command, lines)


def test_the_version_is_the_projects():
    import tomllib

    import exoarm

    project = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    assert exoarm.__version__ == project["project"]["version"]


def test_sigterm_while_the_run_folder_is_written_leaves_the_old_one(tmp_path, monkeypatch,
                                                                    capsys):
    # ``timeout`` or a batch system's limit sends SIGTERM; the half-written folder goes
    import os
    import signal

    import exoarm.figures
    from exoarm.cli import main

    out = tmp_path / "run"
    assert main(["simulate", "--set", "scenario.T=0.2", "--no-figures", "--out",
                 str(out)]) == 0
    before = (out / "summary.json").read_text()

    def killed(result, folder):
        (folder / "fig3.png").write_text("half")
        os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(exoarm.figures, "save_figures", killed)
    assert main(["simulate", "--set", "scenario.T=0.2", "--out", str(out)]) == 143
    assert capsys.readouterr().err.strip().splitlines()[-1] == "exoarm: terminated"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["run"]  # no temp folder left
    assert (out / "summary.json").read_text() == before
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # as it was


def test_running_out_of_memory_anyway_is_one_line(tmp_path, monkeypatch, capsys):
    import exoarm.simulation.simulate as S
    from exoarm.cli import main

    def short_of_memory(model, **kw):
        raise MemoryError("Unable to allocate 1.79 GiB")

    monkeypatch.setattr(S, "simulate", short_of_memory)
    assert main(["simulate", "--out", str(tmp_path / "run")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("exoarm: error: out of memory")
    assert "1.79 GiB" in lines[0] and not (tmp_path / "run").exists()


def test_simulate_shows_the_csv_phase_and_quiet_silences_it(tmp_path, monkeypatch, capsys):
    import exoarm.runfolder as R
    from exoarm.cli import main

    monkeypatch.delenv("EXOARM_PROGRESS", raising=False)
    real = R.write_csv
    # 501 rows in chunks of 10: long enough for a phase
    monkeypatch.setattr(R, "write_csv", lambda path, frame, progress=None: real(
        path, frame, progress, chunk=10))
    args = ["simulate", "--set", "scenario.T=0.5", "--csv", "--no-figures", "--out"]
    assert main([*args, str(tmp_path / "a")]) == 0
    assert "exoarm: writing signals.csv: 501 of 501 rows" in capsys.readouterr().err
    assert main([*args, str(tmp_path / "b"), "--quiet"]) == 0
    assert capsys.readouterr().err == ""
    assert (tmp_path / "a" / "signals.csv").read_bytes() == \
        (tmp_path / "b" / "signals.csv").read_bytes()


def test_bad_input_is_found_before_the_scheduler_is_asked(tmp_path):
    # $EXOARM_SCHEDULER names a port where nothing listens: the input's own error comes
    # first, at once, not the scheduler's after Dask's 10 s of retries
    import os
    import time

    (tmp_path / "mydocs").mkdir()
    (tmp_path / "mydocs" / "thesis.txt").write_text("months of work")
    env = {**os.environ, "EXOARM_SCHEDULER": "tcp://127.0.0.1:9"}
    for args, field in [(("compare", "--tune", "--budget", "10"), "--budget"),
                        (("compare", "--tune", "--controllers", "hybrid,nope"),
                         "--controllers"),
                        (("robustness", "--controllers", "hybrid"), "no [[uncertainty]]"),
                        (("reproduce", "--out", "mydocs"), "--out mydocs"),
                        (("optimize", "--vars", "cuffs.9.K=1:5"), "--vars cuffs.9.K")]:
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-m", "exoarm.cli", *args], cwd=tmp_path,
                           capture_output=True, text=True, timeout=120, env=env)
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1 and field in lines[0], (args, p.stderr)
        assert time.perf_counter() - t0 < 8.0, args
    assert [x.name for x in (tmp_path / "mydocs").iterdir()] == ["thesis.txt"]
