"""exoarm cache: the kernel folders listed, and only those of other sources removed."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from exoarm import kernel_cache


def _cache(*args: str, root: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "exoarm.cli", "cache", *args],
                          env={**os.environ, "EXOARM_CACHE_DIR": str(root)},
                          cwd=root if root.is_dir() else root.parent,
                          capture_output=True, text=True, timeout=120)


def _folder(root: Path, name: str, sizes: list[int]) -> Path:
    p = root / name
    (p / "exoarm_physics").mkdir(parents=True)
    for k, n in enumerate(sizes):
        (p / "exoarm_physics" / f"f{k}.nbc").write_bytes(b"x" * n)
    return p


def test_cache_lists_and_clears_only_other_sources_kernel_folders(tmp_path):
    mine = _folder(tmp_path, kernel_cache.current().name, [2_000_000])
    old = _folder(tmp_path, "numba-0123456789abcdef", [3_000_000, 1_000_000])
    other = _folder(tmp_path, "numba-fedcba9876543210", [600_000])
    os.utime(other / "exoarm_physics" / "f0.nbc", (1e9, 1e9))  # 2001: the oldest
    keep = [_folder(tmp_path, "numba-notahash", [10]), tmp_path / "compile_seconds.json",
            tmp_path / "numba-0000000000000000", tmp_path / "numba-aaaaaaaaaaaaaaaa"]
    keep[1].write_text("{}")
    keep[2].write_text("a file, not a kernel folder")
    outside = tmp_path.parent / f"{tmp_path.name}-elsewhere"
    outside.mkdir()
    (outside / "precious").write_text("x")
    keep[3].symlink_to(outside)  # a link to a folder elsewhere: not followed

    p = _cache(root=tmp_path)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0] == f"kernel cache: {tmp_path} (3 folders, 6.6 MB)"
    assert lines[1].split()[:3] == [mine.name, "2.0", "MB"] and "this exoarm's" in lines[1]
    assert [ln.split()[0] for ln in lines[2:4]] == [old.name, other.name]  # newest first
    assert "last written 2001-" in lines[3]
    assert lines[4] == "exoarm cache --clear removes the 2 of other sources (4.6 MB)"

    p = _cache("--clear", root=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("removed 2 kernel folders of other sources (4.6 MB); kept ")
    assert mine.is_dir() and not old.exists() and not other.exists()
    assert all(k.exists() or k.is_symlink() for k in keep) and keep[3].is_symlink()
    assert (outside / "precious").exists()
    assert _cache(root=tmp_path).stdout.splitlines()[0].endswith("(1 folder, 2.0 MB)")


def test_cache_of_a_folder_not_made_yet(tmp_path):
    p = _cache(root=tmp_path / "nothing")
    lines = p.stdout.splitlines()
    assert p.returncode == 0 and "--clear" not in p.stdout
    assert len(lines) <= 2 and all("this exoarm's sources" in ln for ln in lines[1:])
    assert lines[0].endswith(("(0 folders, 0.0 MB)", "(1 folder, 0.0 MB)"))  # its own, if made


def test_an_unreadable_cache_is_one_line_error(tmp_path, monkeypatch):
    import pytest

    from exoarm.errors import OutputError

    _folder(tmp_path, "numba-0123456789abcdef", [10])

    def refuse(self):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "iterdir", refuse)
    with pytest.raises(OutputError, match=r": cannot read it \(Permission denied\)$"):
        kernel_cache.folders(tmp_path)
    with pytest.raises(OutputError):
        kernel_cache.clear_others(tmp_path)
    assert (tmp_path / "numba-0123456789abcdef").is_dir()
