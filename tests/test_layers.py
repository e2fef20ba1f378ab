"""The layers: the contract in pyproject.toml holds, and it would catch a violation."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
LINT = Path(sys.executable).with_name("lint-imports")


@pytest.mark.skipif(not LINT.exists(), reason="import-linter is not installed")
def test_an_upward_import_breaks_the_contract(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(ROOT / "src" / "exoarm", src / "exoarm",
                    ignore=shutil.ignore_patterns("__pycache__", "models"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path)

    def lint() -> subprocess.CompletedProcess:
        return subprocess.run([str(LINT)], cwd=tmp_path, capture_output=True, text=True,
                              env={"PYTHONPATH": str(src), "PATH": "/usr/bin:/bin"})

    kept = lint()
    assert kept.returncode == 0 and "KEPT" in kept.stdout, kept.stdout + kept.stderr
    (src / "exoarm" / "model" / "_upward.py").write_text("from exoarm.physics import loop\n")
    broken = lint()
    assert broken.returncode != 0 and "exoarm.model._upward -> exoarm.physics.loop" in \
        broken.stdout
