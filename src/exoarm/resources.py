"""What a request needs of this machine: memory, checked before anything is allocated,
and the cores it may run on.

A scenario of ``scenario.T = 1e12`` s sampled every ``solver.dt = 1e-3`` s would need
petabytes for its output grid; such a request is refused with one line naming the field
and the size, instead of failing deep inside NumPy.
"""

from __future__ import annotations

import os
import posixpath

from exoarm.errors import ModelError

BYTES_PER_ROW = 4096
"""Memory of one run of a batch, bytes: its packed parameters, sums and counters, and the
Python objects of its overrides and metrics (measured: about 2.5 kB)."""


def cores() -> int:
    """The CPU cores this process may run on: its affinity mask where the system has one
    (a container's ``--cpuset-cpus``, ``taskset``), else every core."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not on every platform
        return os.cpu_count() or 1


def available_bytes() -> int:
    """Memory this process may still use, bytes: the least of ``MemAvailable`` of
    ``/proc/meminfo`` (else the physical memory), what its cgroup's limit leaves (a
    container's ``--memory``, a batch system's job) and what its address-space limit
    leaves (``ulimit -v``)."""
    return min(_system_bytes(), _cgroup_bytes(), _rlimit_bytes())


def _read(path: str) -> str | None:
    try:
        with open(path, encoding="ascii") as f:
            return f.read()
    except (OSError, UnicodeDecodeError):
        return None


def _kib_field(text: str | None, name: str) -> int | None:
    """``name:   123 kB`` of a /proc file, bytes."""
    for line in (text or "").splitlines():
        if line.startswith(name + ":"):
            return int(line.split()[1]) * 1024
    return None


def _system_bytes() -> int:
    have = _kib_field(_read("/proc/meminfo"), "MemAvailable")
    if have is not None:
        return have
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 1 << 62


def _cgroup_bytes() -> int:
    """The least room the memory limits of this process's cgroup and its ancestors
    leave (v2: a container, a Slurm job's cgroup), or the v1 controller's, or no limit."""
    rel = next((line[3:].strip() for line in (_read("/proc/self/cgroup") or "").splitlines()
                if line.startswith("0::")), None)
    best = 1 << 62
    if rel is not None:
        parts = [p for p in rel.split("/") if p]
        for k in range(len(parts), -1, -1):
            d = posixpath.join("/sys/fs/cgroup", *parts[:k])
            best = min(best, _room(d, "memory.max", "memory.current", "inactive_file"))
    return min(best, _room("/sys/fs/cgroup/memory", "memory.limit_in_bytes",
                           "memory.usage_in_bytes", "total_inactive_file"))


def _room(folder: str, limit: str, usage: str, cache: str) -> int:
    """A cgroup's limit less its usage, page cache it may reclaim (``cache`` of its
    ``memory.stat``) not counted; no limit where there is none ("max", or v1's huge
    number) or the files are absent."""
    lim, use = _read(posixpath.join(folder, limit)), _read(posixpath.join(folder, usage))
    if lim is None or use is None or not lim.strip().isdigit() or int(lim) >= 1 << 60:
        return 1 << 62
    reclaimable = 0
    for line in (_read(posixpath.join(folder, "memory.stat")) or "").splitlines():
        name, _, value = line.partition(" ")
        if name == cache and value.strip().isdigit():
            reclaimable = int(value)
    used = int(use.strip()) if use.strip().isdigit() else 0
    return max(0, int(lim) - max(0, used - reclaimable))


def _rlimit_bytes() -> int:
    """The soft address-space limit less the address space in use, or no limit."""
    try:
        import resource

        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
    except (ImportError, OSError, ValueError):
        return 1 << 62
    if soft == resource.RLIM_INFINITY or soft < 0:
        return 1 << 62
    used = _kib_field(_read("/proc/self/status"), "VmSize") or 0
    return max(0, soft - used)


def size_text(nbytes: float) -> str:
    """1536 -> '1.5 KiB'."""
    units = ("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB")
    value, k = float(nbytes), 0
    while value >= 1024.0 and k < len(units) - 1:
        value /= 1024.0
        k += 1
    if k == 0:
        return f"{value:.0f} {units[k]}"
    return f"{value:.1f} {units[k]}" if value < 1e4 else f"{value:.3g} {units[k]}"


SMALL = 16 * 1024 * 1024  # bytes that :func:`require` passes without asking the system


def require(nbytes: float, what: str, *, fraction: float = 0.5) -> None:
    """Raise a one-line :class:`ModelError` if ``nbytes`` is more than ``fraction`` of
    the memory available; ``what`` names the fields and the count ("scenario.T /
    solver.dt: 1e+15 output samples"). Up to 16 MiB passes unread: a machine that runs
    exoarm has far more than 16 MiB / ``fraction`` free, and reading the system's
    figure costs tens of microseconds a call."""
    if nbytes <= SMALL:
        return
    have = available_bytes()
    if nbytes > fraction * have:
        raise ModelError(f"{what} would need {size_text(nbytes)} of memory; this machine "
                         f"has {size_text(have)} available, and a request may take "
                         f"{fraction:.0%} of it")


def require_rows(rows: float, what: str) -> None:
    """:func:`require` for a batch of ``rows`` runs."""
    require(float(rows) * BYTES_PER_ROW, f"{what}: {rows:,.0f} runs")
