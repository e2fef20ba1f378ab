"""Kernels compiled by ``prepare`` get no loop vectorization: a loop over strided slots,
as the physics writes them (joint j's outputs a stride apart), stays scalar code instead
of masked gathers and scatters, and computes what plain Python computes, bit for bit
(only + and *, rounded alike by IEEE 754 in Python and in compiled code)."""

from __future__ import annotations

from pathlib import Path

import numba
import numpy as np
import pytest

from exoarm.simulation import compiled


def _strided(w, n, f):
    for j in range(n):
        o = 3 + 7 * j
        w[o] = w[o] + f * w[o + 1]
        w[o + 2] = w[o + 2] + f * w[o + 3]
    return w[3]


def _asm(dispatcher) -> str:
    return "\n".join(dispatcher.inspect_asm().values())


def _avx512() -> bool:
    try:
        return "avx512f" in Path("/proc/cpuinfo").read_text()
    except OSError:
        return False


def _reference(w: np.ndarray, n: int, f: float) -> np.ndarray:
    w = w.copy()
    for j in range(n):
        o = 3 + 7 * j
        w[o] = w[o] + f * w[o + 1]
        w[o + 2] = w[o + 2] + f * w[o + 3]
    return w


def test_prepare_compiles_strided_loops_without_gathers_and_keeps_the_bits(tmp_path,
                                                                           monkeypatch):
    monkeypatch.setattr(compiled, "_TIMES", tmp_path / "compile_seconds.json")
    monkeypatch.setattr(compiled, "_compiled", [True])  # remember nothing of this one
    monkeypatch.setattr(compiled, "quiet", True)
    kernel = numba.njit(_strided)
    w0 = np.random.default_rng(1).normal(size=64)
    w = w0.copy()
    before = numba.config.LOOP_VECTORIZE
    compiled.prepare(kernel, (w, 7, 0.3), "test")
    assert numba.config.LOOP_VECTORIZE == before  # restored for other Numba code
    asm = _asm(kernel)
    assert "vgather" not in asm and "vscatter" not in asm
    kernel(w, 7, 0.3)
    assert w.tobytes() == _reference(w0, 7, 0.3).tobytes()


@pytest.mark.skipif(not _avx512(), reason="gathers are what the vectorizer makes with AVX-512")
def test_numbas_default_makes_gathers_of_the_same_loop():
    """The control: the same function compiled by Numba as it comes."""
    plain = numba.njit(_strided)
    plain(np.ones(64), 7, 0.3)
    asm = _asm(plain)
    assert "vgather" in asm or "vscatter" in asm


def test_the_notice_says_this_machines_last_time_else_the_default(tmp_path, monkeypatch):
    monkeypatch.setattr(compiled, "_TIMES", tmp_path / "compile_seconds.json")
    default = compiled._DEFAULT_SECONDS["single run"]
    assert compiled.estimate("single run") == pytest.approx(default)
    # a measurement of this machine replaces the default, for its kind only
    compiled._remember("single run", 30.0)
    assert compiled.estimate("single run") == pytest.approx(30.0)
    assert compiled.estimate("batch") == pytest.approx(compiled._DEFAULT_SECONDS["batch"])
    compiled._remember("single run", 21.04)
    assert compiled.estimate("single run") == pytest.approx(21.0)
    compiled._remember("batch", 0.004)  # a toy kernel: still remembered
    assert compiled.estimate("batch") == pytest.approx(0.1)
    # an older file's [seconds, probe] pairs still give their seconds
    compiled._TIMES.write_text('{"single run": [11.4, 0.01]}')
    assert compiled.estimate("single run") == pytest.approx(11.4)
    # a damaged file, or nonsense in it, is not used
    for text in ('{"single run": [null, 1]}', '{"single run": -3}', '{"single run": true}',
                 '{"single run": 1e400}', '{"single run": 0}', '[1, 2]', '{'):
        compiled._TIMES.write_text(text)
        assert compiled.estimate("single run") == pytest.approx(default)


def test_a_later_compilation_in_a_process_is_estimated_apart(tmp_path, monkeypatch):
    monkeypatch.setattr(compiled, "_TIMES", tmp_path / "compile_seconds.json")
    later = "single run" + compiled._LATER
    compiled._remember("single run", 50.0)
    # not measured yet: a share of the first one's time
    assert compiled.estimate(later) == pytest.approx(compiled._LATER_SHARE * 50.0)
    compiled._remember(later, 20.0)
    assert compiled.estimate(later) == pytest.approx(20.0)
    assert compiled.estimate("single run") == pytest.approx(50.0)


def test_prepare_remembers_each_compilation_under_its_kind(tmp_path, monkeypatch):
    monkeypatch.setattr(compiled, "_TIMES", tmp_path / "compile_seconds.json")
    monkeypatch.setattr(compiled, "_compiled", [False])
    monkeypatch.setattr(compiled, "quiet", True)
    for n in (3, 4):  # two kernels: the process's first compilation, then a later one
        compiled.prepare(numba.njit(_strided), (np.ones(64), n, 0.5), "toy")
    known = compiled._known()
    assert set(known) == {"toy", "toy" + compiled._LATER}
    assert all(seconds > 0 for seconds in known.values())


def test_the_cheap_key_of_arguments_tells_apart_what_numba_types_apart():
    base = np.zeros((3, 4))
    readonly = np.zeros((3, 4))
    readonly.setflags(write=False)
    unaligned = np.frombuffer(bytearray(8 * 12 + 1), dtype=np.float64, count=12,
                              offset=1).reshape(3, 4)
    values = [base, np.zeros((5, 2)), np.asfortranarray(base), base[:, ::2], readonly,
              unaligned, np.zeros(12), np.zeros((3, 4), dtype=np.int64),
              np.zeros((3, 4), dtype=np.float32), np.zeros((3, 4), dtype=np.complex128),
              np.zeros(()), np.zeros(3, dtype=[("a", "<f8"), ("b", "<i8")]),
              np.zeros(3, dtype=[("x", "<f8"), ("y", "<f8")]), 0.0, 1.5, True, 3]
    for a in values:
        for b in values:
            same_type = numba.typeof(a) == numba.typeof(b)
            same_key = compiled._cheap_key((a,)) == compiled._cheap_key((b,))
            assert same_key <= same_type, (numba.typeof(a), numba.typeof(b))
    assert compiled._cheap_key((base,)) == compiled._cheap_key((np.ones((7, 9)),))
    # what the key cannot vouch for goes to Numba's typeof
    assert compiled._cheap_key((base, base.view(np.matrix))) is None
    assert compiled._cheap_key((np.float64(1.0),)) is None


def test_a_long_compilation_says_every_few_seconds_how_far_it_is(monkeypatch, capsys):
    import time

    import exoarm.simulation.compiled as C

    monkeypatch.setattr(C, "HEARTBEAT", 0.05)
    monkeypatch.setattr(C, "quiet", False)
    with C._heartbeat(lambda s: f"compiling the batch kernels: {s:.2f} s of about 40 s"):
        time.sleep(0.33)
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) >= 2 and all(line.startswith("exoarm: compiling the batch kernels: ")
                                   for line in lines)
    seconds = [float(line.split(": ")[2].split()[0]) for line in lines]
    assert seconds == sorted(seconds) and seconds[0] >= 0.05
    time.sleep(0.12)  # and nothing once the compilation is over
    monkeypatch.setattr(C, "quiet", True)
    with C._heartbeat(lambda s: "never"):
        time.sleep(0.12)
    assert capsys.readouterr().err == ""
