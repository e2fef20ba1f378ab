"""The SQLite store of a tuning run: resumable, and never written into another file."""

from __future__ import annotations

import sqlite3

import pytest

from exoarm.errors import ExoarmError
from exoarm.optimization.evaluator import Evaluation
from exoarm.optimization.store import Store


def test_a_database_of_something_else_is_refused_unchanged(tmp_path):
    path = tmp_path / "other.sqlite"
    with sqlite3.connect(path) as db:
        db.execute("CREATE TABLE runs (a)")  # the same table name, not exoarm's
    before = path.read_bytes()
    with pytest.raises(ExoarmError, match="an SQLite file of something else") as exc:
        Store(path, {"seed": 0})
    assert "\n" not in str(exc.value)
    assert path.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == [
        "other.sqlite"]  # no journal, no new tables


def test_a_store_keeps_its_evaluations_for_the_same_configuration(tmp_path):
    path = tmp_path / "run.sqlite"
    db = Store(path, {"seed": 0})
    db.write(0, Evaluation(x=(1.0, 2.0), objective=0.5, metrics=None, status=0, message="",
                           wall_time=0.1))
    db.close()
    again, other = Store(path, {"seed": 0}), Store(path, {"seed": 1})
    assert again.load() == {0: ((1.0, 2.0), 0.5, None, 0, "")} and other.count() == 0
