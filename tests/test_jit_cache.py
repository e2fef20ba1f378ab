"""The kernel cache key must cover every file that defines compiled kernels, and no
file of the model layer: editing validation or messages recompiles nothing."""

from __future__ import annotations

import re
from pathlib import Path

from exoarm import _jit


def test_every_kernel_file_is_hashed():
    root = Path(_jit.__file__).parent
    users = {str(p.relative_to(root)) for p in root.rglob("*.py")
             if re.search(r"^@(jit|jit_alloc|jit_call|jit_index|jit_user|numba\.njit|overload|"
                          r"intrinsic)\b",
                          p.read_text(), re.M)
             or re.search(r"^@(controller|wearer|desired_force|force_sensor|intent|arm_dynamics)\(",
                          p.read_text(), re.M)
             or "register_method(" in p.read_text()}
    assert users, "found no kernels: the pattern is wrong"
    hashed = set(_jit.kernel_files())
    assert users <= hashed, users - hashed
    assert not any(f.startswith("model/") for f in hashed)


def test_cache_folder_is_keyed_by_source():
    assert _jit.numba.config.CACHE_DIR.endswith(f"numba-{_jit._source_hash()}")
