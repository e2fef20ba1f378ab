"""An SQLite store of every evaluation of a tuning run, written as each completes.

A run is keyed by a hash of its full configuration (model, variables, objective,
optimizer settings, seed). Starting the same command again finds the run and its
evaluations; the optimizer, replayed with the same seed, asks the same points, and
stored values are used instead of simulating again, so the resumed run ends exactly as an
uninterrupted one would. Each evaluation is one committed transaction (WAL journal), so
a kill at any moment loses at most the simulations in flight.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
import time
from pathlib import Path
from typing import Any

from exoarm.errors import ExoarmError
from exoarm.optimization.evaluator import Evaluation

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    run_key TEXT PRIMARY KEY, config TEXT NOT NULL, created REAL NOT NULL);
CREATE TABLE IF NOT EXISTS evaluations (
    run_key TEXT NOT NULL, idx INTEGER NOT NULL, x TEXT NOT NULL, objective REAL NOT NULL,
    metrics TEXT, status INTEGER NOT NULL, message TEXT NOT NULL, wall_time REAL NOT NULL,
    written REAL NOT NULL, PRIMARY KEY (run_key, idx));
"""


COLUMNS = {"runs": {"run_key", "config", "created"},
           "evaluations": {"run_key", "idx", "x", "objective", "metrics", "status", "message",
                           "wall_time", "written"}}


def run_key(config: dict[str, Any]) -> str:
    """Stable hash of a run configuration."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


class Store:
    """Evaluations of one run in an SQLite file (created if missing)."""

    def __init__(self, path: str | Path, config: dict[str, Any]) -> None:
        self.path = Path(path)
        self.key = run_key(config)
        try:
            self.db = sqlite3.connect(self.path, timeout=30.0)
            self._check_tables()  # before anything is written into another program's file
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.executescript(SCHEMA)
            self.db.execute("INSERT OR IGNORE INTO runs VALUES (?, ?, ?)",
                            (self.key, json.dumps(config, sort_keys=True, default=str),
                             time.time()))
            self.db.commit()
        except sqlite3.DatabaseError as exc:
            raise ExoarmError(f"--store {self.path}: not a usable SQLite file ({exc})") from None

    def _check_tables(self) -> None:
        tables = {name for (name,) in self.db.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}
        if not tables:
            return
        for table, columns in COLUMNS.items():
            found = {row[1] for row in self.db.execute(f"PRAGMA table_info({table})")}
            if found != columns:
                self.db.close()
                raise ExoarmError(f"--store {self.path}: an SQLite file of something else "
                                  f"(no exoarm table {table!r} with its columns); it is left "
                                  "as it was, give another file")

    def close(self) -> None:
        """Close the connection."""
        self.db.close()

    def load(self) -> dict[int, tuple[tuple[float, ...], float, dict | None, int, str]]:
        """Stored evaluations of this run by index: (x, objective, metrics, status, message)."""
        rows = self.db.execute("SELECT idx, x, objective, metrics, status, message FROM "
                               "evaluations WHERE run_key = ?", (self.key,)).fetchall()
        return {i: (tuple(json.loads(x)), float(f), json.loads(m) if m else None, s, msg)
                for i, x, f, m, s, msg in rows}

    def write(self, idx: int, ev: Evaluation) -> None:
        """Commit one evaluation."""
        self.db.execute("INSERT OR REPLACE INTO evaluations VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                        (self.key, idx, json.dumps(list(ev.x)), ev.objective,
                         json.dumps(ev.metrics) if ev.metrics is not None else None,
                         ev.status, ev.message, ev.wall_time, time.time()))
        self.db.commit()

    def count(self) -> int:
        """Number of stored evaluations of this run."""
        return int(self.db.execute("SELECT COUNT(*) FROM evaluations WHERE run_key = ?",
                                   (self.key,)).fetchone()[0])
