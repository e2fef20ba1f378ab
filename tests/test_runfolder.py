"""Run folders: written whole or not at all, and only ever in place of a run folder."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from exoarm.errors import OutputError
from exoarm.runfolder import MARKER, check_target, run_folder


def _snapshot(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() if p.is_file() else None
            for p in sorted(folder.rglob("*"))}


def test_what_is_not_a_run_folder_is_refused_and_left_as_it_was(tmp_path):
    (tmp_path / "thesis").mkdir()
    (tmp_path / "thesis" / "chapter1.tex").write_text("months of work")
    (tmp_path / "result.txt").write_text("a file")
    before = _snapshot(tmp_path)
    for target, problem in [(tmp_path / "thesis", "is not a run folder"),
                            (tmp_path / "result.txt", "is not a folder"),
                            (tmp_path / "result.txt" / "sub", "cannot write a folder there"),
                            (".", "names no folder of its own"),
                            ("", "names no folder of its own"),
                            ("..", "names no folder of its own"),
                            (tmp_path / "thesis" / "..", "is not a run folder"),  # tmp_path
                            # a folder that does not exist yet, then "..": the kernel
                            # reads it once the folder is made, and reaches thesis/
                            (tmp_path / "new" / ".." / "thesis", "is not a run folder")]:
        with pytest.raises(OutputError, match=problem) as exc:
            check_target(target, "--out")
        assert str(exc.value).startswith("--out ") and "\n" not in str(exc.value)
        with pytest.raises(OutputError), run_folder(target):
            pytest.fail("the work must not start")
    assert _snapshot(tmp_path) == before


def test_a_run_folder_an_empty_one_or_a_new_path_is_accepted(tmp_path):
    (tmp_path / "empty").mkdir()
    (tmp_path / "old").mkdir()  # written before the marker existed
    (tmp_path / "old" / "summary.json").write_text("{}")
    for name in ("empty", "old", "new/deeper"):
        assert check_target(tmp_path / name) == tmp_path / name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty", "old"]  # nothing made


def test_a_run_replaces_the_previous_run_whole_and_is_marked(tmp_path):
    target = tmp_path / "run"
    with run_folder(target) as tmp:
        (tmp / "a.txt").write_text("first")
    assert (target / MARKER).is_file() and (target / "a.txt").read_text() == "first"
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o777 & ~umask  # as mkdir makes it
    with run_folder(target) as tmp:
        (tmp / "b.txt").write_text("second")
    assert sorted(p.name for p in target.iterdir()) == [MARKER, "b.txt"]
    with pytest.raises(RuntimeError), run_folder(target) as tmp:
        (tmp / "c.txt").write_text("half")
        raise RuntimeError("the work failed")
    assert sorted(p.name for p in target.iterdir()) == [MARKER, "b.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no temporary left


def test_an_old_run_folder_holds_only_what_exoarm_wrote(tmp_path):
    (tmp_path / "run").mkdir()
    for name in ("report.md", "summary.json", "fig3_joint_angles.png"):
        (tmp_path / "run" / name).write_text("x")
    (tmp_path / "run" / "readings").mkdir()
    assert check_target(tmp_path / "run") == tmp_path / "run"
    (tmp_path / "project").mkdir()  # a folder of the user's with a report.md of its own
    (tmp_path / "project" / "report.md").write_text("notes")
    (tmp_path / "project" / "main.c").write_text("int main;")
    with pytest.raises(OutputError, match="is not a run folder"):
        check_target(tmp_path / "project")


def test_a_target_taken_while_the_work_ran_keeps_both(tmp_path):
    target = tmp_path / "run"
    with pytest.raises(OutputError, match="no longer a run folder.*the results are in") as exc:
        with run_folder(target) as tmp:
            (tmp / "result.txt").write_text("hours of work")
            target.mkdir()  # meanwhile, someone else's folder appears there
            (target / "theirs.txt").write_text("theirs")
    kept = str(exc.value).rsplit("the results are in ", 1)[1]
    assert (Path(kept) / "result.txt").read_text() == "hours of work"
    assert [p.name for p in target.iterdir()] == ["theirs.txt"]


def test_a_csv_written_in_chunks_is_the_file_pandas_writes_whole(tmp_path):
    import io

    import numpy as np
    import pandas as pd

    from exoarm.progress import Progress
    from exoarm.runfolder import write_csv

    values = np.random.default_rng(3).normal(size=(53, 3)) * 10.0 ** np.arange(-8, 10, 6)
    values[4, 1], values[9, 2] = np.nan, np.inf
    frame = pd.DataFrame(values, columns=["a_1", "b_1", "e_F_1"],
                         index=pd.Index(np.arange(53) / 1000.0, name="t"))
    frame.to_csv(tmp_path / "whole.csv", float_format="%.17g")
    log = io.StringIO()
    write_csv(tmp_path / "chunks.csv", frame, Progress(log, enabled=True), chunk=7)
    assert (tmp_path / "chunks.csv").read_bytes() == (tmp_path / "whole.csv").read_bytes()
    back = pd.read_csv(tmp_path / "chunks.csv", index_col="t")
    np.testing.assert_array_equal(back.to_numpy(), values)   # every digit
    assert "writing chunks.csv" in log.getvalue() and "53 of 53 rows" in log.getvalue()
    quiet = io.StringIO()   # five chunks or fewer: no phase
    write_csv(tmp_path / "short.csv", frame, Progress(quiet, enabled=True), chunk=11)
    assert quiet.getvalue() == ""
    assert (tmp_path / "short.csv").read_bytes() == (tmp_path / "whole.csv").read_bytes()
