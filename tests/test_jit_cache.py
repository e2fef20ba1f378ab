"""The kernel cache key must cover every file that defines compiled kernels, and no
file of the model layer: editing validation or messages recompiles nothing; processes
that write one kernel's cache entries at once must keep each other's."""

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
    # the Python-only modules left out are there (no stale name); that they define no
    # kernel is the check above
    assert all((root / f).is_file() for f in _jit._NOT_KERNELS)


def test_cache_folder_is_keyed_by_source():
    assert Path(_jit.numba.config.CACHE_DIR) == (_jit.CACHE_DIR / f"numba-{_jit._source_hash()}"
                                                 / f"lanes-{_jit.LANE_WIDTH}")


def test_each_lane_width_has_a_cache_folder_of_its_own():
    import os
    import subprocess
    import sys

    code = "import exoarm._jit as j; print(j.LANE_WIDTH, j.numba.config.CACHE_DIR)"
    seen = {}
    for width in ("4", "8"):
        env = {**os.environ, "EXOARM_SIMD_WIDTH": width}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True).stdout.split()
        assert out[0] == width
        seen[width] = out[1]
    assert seen["4"] != seen["8"]
    # one folder of the sources holds both widths, so clearing other sources keeps both
    assert Path(seen["4"]).parent == Path(seen["8"]).parent
    assert (Path(seen["4"]).name, Path(seen["8"]).name) == ("lanes-4", "lanes-8")
    assert _jit.numba.config.CACHE_DIR == seen[str(_jit.LANE_WIDTH)]


def test_an_empty_cache_variable_means_the_default_folder(tmp_path):
    import os
    import subprocess
    import sys

    code = "import exoarm._jit as j; print(j.CACHE_DIR)"
    env = {**os.environ, "EXOARM_CACHE_DIR": "", "HOME": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path,
                         capture_output=True, text=True, check=True)
    assert Path(out.stdout.strip()) == tmp_path / ".cache" / "exoarm"


def _save_many(args: tuple) -> None:
    from numba.core.caching import IndexDataCacheFile

    import exoarm._jit  # noqa: F401 (the spawned process installs the lock, as exoarm does)

    folder, worker, count, start = args
    cache = IndexDataCacheFile(folder, "kernel", "stamp")
    start.wait()  # all at once
    for i in range(count):
        cache.save((worker, i), f"code of {worker}/{i}")


def test_processes_saving_one_kernels_entries_keep_every_entry(tmp_path):
    # Numba's index update is read-modify-write: unlocked, two processes saving entries of
    # one kernel at once drop each other's, or write into the same data file
    import multiprocessing as mp

    from numba.core.caching import IndexDataCacheFile

    workers, count = 4, 40
    ctx = mp.get_context("spawn")
    with ctx.Manager() as manager, ctx.Pool(workers) as pool:
        start = manager.Barrier(workers)
        pool.map(_save_many, [(str(tmp_path), w, count, start) for w in range(workers)],
                 chunksize=1)
    cache = IndexDataCacheFile(str(tmp_path), "kernel", "stamp")
    index = cache._load_index()
    assert len(index) == workers * count
    assert len(set(index.values())) == workers * count  # a data file each
    for w in range(workers):
        for i in range(count):
            assert cache.load((w, i)) == f"code of {w}/{i}"


def test_another_checkout_of_the_same_sources_loads_the_kernels(tmp_path):
    """A fresh clone elsewhere (CI's, say) finds what this one compiled; one with an
    edited kernel file does not."""
    import os
    import shutil
    import subprocess
    import sys

    src = Path(_jit.__file__).parent
    for name in ("a", "b", "c"):  # new modification times, as in a clone
        shutil.copytree(src, tmp_path / name / "exoarm", copy_function=shutil.copy,
                        ignore=shutil.ignore_patterns("__pycache__"))
    trig = tmp_path / "c" / "exoarm" / "physics" / "trig.py"
    trig.write_text(trig.read_text() + "\n# another source\n")
    code = ("import exoarm.physics.trig as t; t.sincos(0.5); s = t.sincos.stats; "
            "print(t.__file__, sum(s.cache_hits.values()), sum(s.cache_misses.values()))")
    env = {**os.environ, "EXOARM_CACHE_DIR": str(tmp_path / "cache")}
    out = [subprocess.run([sys.executable, "-c", code],
                          env={**env, "PYTHONPATH": str(tmp_path / n)},
                          capture_output=True, text=True, check=True).stdout.split()
           for n in ("a", "b", "c")]
    assert out[0][0].startswith(str(tmp_path / "a")) and out[0][1:] == ["0", "1"]  # compiled
    assert out[1][0].startswith(str(tmp_path / "b")) and out[1][1:] == ["1", "0"]  # loaded
    assert out[2][0].startswith(str(tmp_path / "c")) and out[2][1:] == ["0", "1"]  # edited
