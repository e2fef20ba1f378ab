"""The compiled-kernel cache on disk: what it holds, and clearing what no longer serves.

Kernels are cached in one folder per version of the kernel sources
(``numba-<hash>``, :mod:`exoarm._jit`; in it a folder per lane width) under ``$EXOARM_CACHE_DIR`` or
``~/.cache/exoarm``. A new exoarm (or an edited checkout) starts a folder of its own
and leaves the older ones, tens of MB each, which nothing removes by itself:
``exoarm cache`` lists them and ``exoarm cache --clear`` removes those of other
sources. Nothing else in the cache folder is touched.
"""

from __future__ import annotations

import re
import shutil
import stat
from dataclasses import dataclass
from pathlib import Path

import numba

from exoarm._jit import CACHE_DIR
from exoarm.errors import OutputError

_FOLDER = re.compile(r"numba-[0-9a-f]{16}")


@dataclass(frozen=True)
class Folder:
    """One folder of cached kernels."""

    path: Path
    bytes: int        #: size of its files, bytes
    modified: float   #: newest file's modification time, s since the epoch (0: none)
    current: bool     #: whether it holds the kernels of this exoarm's sources


def current() -> Path:
    """The folder of this exoarm's kernel sources, for every lane width (it may not
    exist yet)."""
    return Path(numba.config.CACHE_DIR).parent


def folders(root: Path = CACHE_DIR) -> list[Folder]:
    """The kernel folders under ``root``, the current one first, then newest first.

    Only direct subfolders named ``numba-<16 hex digits>`` count; links are not
    followed. A file that goes while it is counted (a compilation elsewhere renames its
    index files) is left out.

    Raises
    ------
    OutputError
        ``root`` or a folder in it cannot be read.
    """
    if not root.is_dir():
        return []
    mine = current().name
    out = []
    try:
        for p in sorted(root.iterdir()):
            if not _FOLDER.fullmatch(p.name) or p.is_symlink() or not p.is_dir():
                continue
            size, newest = 0, 0.0
            for f in p.rglob("*"):
                try:
                    st = f.lstat()
                except FileNotFoundError:
                    continue
                if stat.S_ISREG(st.st_mode):
                    size += st.st_size
                    newest = max(newest, st.st_mtime)
            out.append(Folder(p, size, newest, p.name == mine))
    except OSError as exc:
        raise OutputError(f"{exc.filename or root}: cannot read it "
                          f"({exc.strerror or exc})") from None
    return sorted(out, key=lambda f: (not f.current, -f.modified))


def clear_others(root: Path = CACHE_DIR) -> list[Folder]:
    """Remove every kernel folder under ``root`` but the current one; returns those
    removed. Run it while no process of another exoarm version uses the cache.

    Raises
    ------
    OutputError
        A folder could not be removed (the ones before it are gone).
    """
    removed = []
    for f in folders(root):
        if f.current:
            continue
        try:
            shutil.rmtree(f.path)
        except OSError as exc:
            raise OutputError(f"{f.path}: could not remove it ({exc.strerror or exc})") \
                from None
        removed.append(f)
    return removed
