"""Where a lane batch's time goes, by function, from Linux ``perf``'s samples.

Numba's compiled kernels have no symbols that ``perf`` can see. This script keeps the
object code of every kernel library it loads from the kernel cache (a child process
compiles them first where they are not cached yet), reads
the functions' names and sizes from it with ``nm``, and writes them with their
addresses in this process to ``/tmp/perf-<pid>.map``, the map that ``perf report``
reads for JIT code. Then it runs batches of 400 random gain pairs of the paper's case
(rtol = atol = 1e-8, the 1 kHz output grid, metrics "forces", as the study's runs) for
about 30 s under ``perf record -p`` (cpu-clock, so it works in a VM without hardware
counters) and prints each part's share of the samples:

- the right-hand side (``physics.loop.evaluate``, compiled as a function of its own);
- the integration loop (``simulation.driver._loop``: the stages' sums, the error norm,
  the per-lane step control, the dense output of the output samples, the metrics' sums);
- the output samples' outputs (``physics.loop.samples``: the cuff forces of a group);
- libm's ``pow`` (the step-size rule) and ``nextafter`` (``np.spacing``, the minimum step);
- everything else (Python, NumPy, the OS kernel, other threads).

With ``--lines`` the kernels are compiled with ``NUMBA_DEBUGINFO=1`` (in a kernel cache
of their own, under the system's temporary folder: the first such run compiles, a few
minutes) and the integration loop's samples are also mapped to source lines with
``addr2line``, innermost (inlined) function first.

Run: ``.venv/bin/python benchmarks/profile_batch.py [--seconds S] [--lines]`` (needs
``perf``, ``nm`` and, for ``--lines``, ``addr2line``; about a minute with the kernels
cached). Shares of one run are comparable with each other however fast the machine is
at the moment.
"""

from __future__ import annotations

import argparse
import collections
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

if "--lines" in sys.argv:  # before Numba is imported: line tables in the kernels
    os.environ["NUMBA_DEBUGINFO"] = "1"
    os.environ["EXOARM_CACHE_DIR"] = str(Path(tempfile.gettempdir())
                                         / "exoarm-debuginfo-cache")

from numba.core.codegen import CPUCodeLibrary  # noqa: E402

_KEPT: list = []
_set = CPUCodeLibrary._set_compiled_object


def _keep(self, value):  # the object code is consumed when loaded: keep a reference
    _set(self, value)
    self._kept_object = value
    _KEPT.append(self)


CPUCodeLibrary._set_compiled_object = _keep

import numba  # noqa: E402
import numpy as np  # noqa: E402

import exoarm  # noqa: E402
from exoarm._simd import WIDTH  # noqa: E402

PARTS = (("right-hand side (loop.evaluate)", ("physics4loop8evaluate",)),
         ("integration loop (driver._loop)", ("driver5_loop",)),
         ("output samples (loop.samples)", ("physics4loop7samples",)),
         ("libm pow (step-size rule)", ("pow",)),
         ("libm nextafter (np.spacing)", ("nextafter",)))


def _write_map(folder: str, perf_map: Path) -> dict[str, tuple[int, int, str]]:
    """The perf map (``perf_map``) of every kept library's functions, their object files
    written into ``folder``; returns name -> (address here, offset in its object's text,
    object)."""
    rows, where = [], {}
    for n, lib in enumerate(_KEPT):
        path = f"{folder}/kernel{n}.o"
        Path(path).write_bytes(lib._kept_object)
        out = subprocess.run(["nm", "-S", "--defined-only", path],
                             capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            parts = line.split()
            if len(parts) != 4 or parts[2] not in "tTwW" or parts[3] in where:
                continue
            try:
                address = lib.get_pointer_to_function(parts[3])
            except Exception:  # a symbol the engine does not export
                continue
            if address:
                where[parts[3]] = (address, int(parts[0], 16), path)
                rows.append((address, int(parts[1], 16), parts[3]))
    perf_map.write_text("".join(f"{address:x} {size:x} {name}\n"
                                for address, size, name in sorted(rows)))
    return where


def _lines(samples: list[tuple[int, str]], where: dict[str, tuple[int, int, str]],
           key: str, top: int = 15) -> None:
    """Print the source lines of the samples in the function (of those whose name has
    ``key``, the one with the most samples)."""
    counts = collections.Counter(sym for _, sym in samples if key in sym and sym in where)
    if not counts:
        print(f"  no samples in a function named like {key}")
        return
    name = counts.most_common(1)[0][0]
    address, offset, path = where[name]
    hits = collections.Counter(ip - address + offset for ip, sym in samples if sym == name)
    out = subprocess.run(["addr2line", "-a", "-i", "-e", path, "-j", ".ltext"],
                         input="\n".join(hex(a) for a in hits), capture_output=True,
                         text=True).stdout.splitlines()
    lines: collections.Counter = collections.Counter()
    current = None
    for line in out:
        if line.startswith("0x"):
            current = int(line, 16)
            continue
        if current is not None:  # the innermost location only
            lines[line.split(" (")[0].split("/src/")[-1]] += hits[current]
            current = None
    total = sum(hits.values())
    if lines.get("??:0", 0) == total:
        print("  no line information: the kernels' code is not in section .ltext here")
        return
    print(f"  {key}'s samples by source line (innermost inlined function first):")
    for loc, count in lines.most_common(top):
        text = ""
        file, _, number = loc.rpartition(":")
        source = Path("src") / file
        if number.isdigit() and source.exists():
            text = source.read_text().splitlines()[int(number) - 1].strip()[:60]
        print(f"    {100 * count / total:5.1f} %  {loc:40s} {text}")


def _fail(text: str) -> None:
    print(f"profile_batch: {text}", file=sys.stderr)
    raise SystemExit(2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--lines", action="store_true")
    args = parser.parse_args()
    if not (math.isfinite(args.seconds) and args.seconds > 0):
        _fail(f"--seconds must be a positive number, not {args.seconds:g}")
    tools = ("perf", "nm") + (("addr2line",) if args.lines else ())
    if not all(shutil.which(t) for t in tools):
        _fail(f"needs {', '.join(tools)} on PATH")
    model = exoarm.load_model("paper2023").with_overrides(
        {"solver.rtol": 1e-8, "solver.atol": 1e-8})
    rng = np.random.default_rng(0)
    rows = [{"controller.H1": a, "controller.H2": b}
            for a, b in rng.uniform(1.0, 500.0, (400, 2))]
    print("profile_batch: compiling the batch kernel in a child process if it is not "
          "cached yet", file=sys.stderr)
    warm = ("import exoarm; exoarm.simulate_batch(exoarm.load_model('paper2023')"
            ".with_overrides({'solver.rtol': 1e-8, 'solver.atol': 1e-8}), "
            "[{'controller.H1': 100.0}] * 20, metrics='forces')")
    if subprocess.run([sys.executable, "-W", "ignore", "-c", warm]).returncode != 0:
        _fail("the child process that compiles the kernel failed (its error is above)")
    exoarm.simulate_batch(model, rows[:20], metrics="forces")  # loaded from the cache
    data = tempfile.mkdtemp(prefix="exoarm-perf-")
    perf_map = Path(f"/tmp/perf-{os.getpid()}.map")
    record = None
    try:
        where = _write_map(data, perf_map)
        if not any(k in n for n in where for _, keys in PARTS[:3] for k in keys):
            _fail("no kernel was loaded from the kernel cache (is its folder writable?)")
        record = subprocess.Popen(["perf", "record", "-q", "-F", "999", "-e", "cpu-clock",
                                   "-p", str(os.getpid()), "-o", f"{data}/perf.data"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                  text=True)
        time.sleep(1.0)
        if record.poll() is not None:
            error = (record.stderr.read().strip().splitlines() or ["no message"])[0]
            _fail(f"perf record stopped: {error}")
        print(f"profile_batch: {len(where)} kernel functions mapped; batches of 400 for "
              f"{args.seconds:g} s under perf", file=sys.stderr)
        start, batches = time.perf_counter(), 0
        while time.perf_counter() - start < args.seconds:
            exoarm.simulate_batch(model, rows, metrics="forces")
            batches += 1
        record.send_signal(signal.SIGINT)
        record.wait()
        record = None
        report = subprocess.run(["perf", "report", "-i", f"{data}/perf.data", "--stdio",
                                 "--sort", "sym", "--percent-limit", "0"],
                                capture_output=True, text=True).stdout
        shares = [0.0] * (len(PARTS) + 1)
        for line in report.splitlines():
            fields = line.split()
            if len(fields) < 3 or not fields[0].endswith("%"):
                continue
            share, name = float(fields[0].rstrip("%")), fields[-1]
            hit = next((i for i, (_, keys) in enumerate(PARTS)
                        if any(k in name for k in keys)), len(PARTS))
            shares[hit] += share
        if sum(shares) == 0.0:
            _fail("perf recorded no samples (see kernel.perf_event_paranoid)")
        print(f"{WIDTH} runs to a vector, {numba.get_num_threads()} threads, {batches} "
              f"batches of 400 at 1e-8; share of perf's samples:")
        for (label, _), share in zip((*PARTS, ("everything else", ())), shares,
                                     strict=True):
            print(f"  {label:34s} {share:5.1f} %")
        if args.lines:
            script = subprocess.run(["perf", "script", "-i", f"{data}/perf.data", "-F",
                                     "ip,sym"], capture_output=True, text=True).stdout
            samples = [(int(f[0], 16), f[1]) for f in map(str.split, script.splitlines())
                       if len(f) >= 2]
            _lines(samples, where, "driver5_loop")
    finally:
        if record is not None:
            record.kill()
            record.wait()
        shutil.rmtree(data, ignore_errors=True)
        perf_map.unlink(missing_ok=True)


if __name__ == "__main__":
    main()
