"""The kernel cache key must cover every file that defines compiled kernels."""

from __future__ import annotations

import re
from pathlib import Path

from exoarm import _jit


def test_every_kernel_file_is_hashed():
    root = Path(_jit.__file__).parent
    users = {str(p.relative_to(root)) for p in root.rglob("*.py")
             if re.search(r"^@(jit|jit_alloc|numba\.njit)\b", p.read_text(), re.M)}
    assert users, "found no kernels: the pattern is wrong"
    assert users <= set(_jit._KERNEL_FILES), users - set(_jit._KERNEL_FILES)


def test_cache_folder_is_keyed_by_source():
    assert _jit.numba.config.CACHE_DIR.endswith(f"numba-{_jit._source_hash()}")
