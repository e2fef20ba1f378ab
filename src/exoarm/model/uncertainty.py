"""Uncertain parameters: the ``[[uncertainty]]`` entries of a model file, and samples.

Each entry names one numeric field of the model (a ``--set`` path, list entries from 1)
and a distribution about its nominal value::

    [[uncertainty]]
    path = "cuffs.1.K"          # N/m
    distribution = "uniform"    # nominal (1 + spread u), u uniform in [-1, 1]
    spread = 0.2
    relative = true

- ``normal``: ``std``; nominal + std z, or with ``relative = true`` nominal (1 + std z),
  z standard normal;
- ``uniform``: ``spread``; nominal + spread u, or nominal (1 + spread u), u in [-1, 1];
- ``lognormal``: ``sigma``; nominal exp(sigma z), always relative (its median is the
  nominal value).

``bounds = [low, high]`` truncates a distribution (a sample outside is drawn again).
A distribution whose values the model would reject somewhere in its range (a normal
mass can be negative) is refused when the model loads, with one line naming the entry:
give it bounds. Samples are seeded and reproducible: :func:`sample` draws the same set
for the same seed, whatever runs them (common random numbers for every controller), and
a larger set extends a smaller one.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from exoarm.errors import ModelError
from exoarm.model.control_loop import MAX_SEED

DISTRIBUTIONS = {"normal": "std", "uniform": "spread", "lognormal": "sigma"}
KEYS = {"path", "distribution", "std", "spread", "sigma", "relative", "bounds"}
MAX_TRIES = 1000  # draws per sample before a truncation is called too narrow


@dataclass(frozen=True)
class Uncertainty:
    """One uncertain field.

    Attributes
    ----------
    path : str
        The field, as a ``--set`` path (``"masses.2.mass"``, ``"arm.friction.3"``).
    distribution : str
        ``"normal"``, ``"uniform"`` or ``"lognormal"``.
    width : float
        Its ``std``, ``spread`` or ``sigma`` (the field's unit when absolute, a fraction
        of the nominal value when relative).
    relative : bool
        Whether ``width`` is relative to the nominal value.
    bounds : tuple of float or None
        Truncation [low, high], in the field's unit.
    nominal : float
        The field's value in the model.
    """

    path: str
    distribution: str
    width: float
    relative: bool
    bounds: tuple[float, float] | None
    nominal: float

    def support(self) -> tuple[float, float]:
        """The range of values it can take (bounds applied)."""
        x, w = self.nominal, self.width
        if self.distribution == "normal":
            lo, hi = -math.inf, math.inf
            if w == 0.0:
                lo = hi = x
        elif self.distribution == "uniform":
            d = w * abs(x) if self.relative else w
            lo, hi = x - d, x + d
        else:  # lognormal: the sign of the nominal value, never 0
            lo, hi = (0.0, math.inf) if x > 0 else (-math.inf, 0.0)
            if w == 0.0:
                lo = hi = x
        if self.bounds is not None:
            lo, hi = max(lo, self.bounds[0]), min(hi, self.bounds[1])
        return lo, hi

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """The first n values of ``rng``'s stream that fall within the bounds (so the
        first k of n draws are the k draws of the same stream)."""
        if self.bounds is None:
            return self._raw(rng, n)
        lo, hi = self.bounds
        kept: list[np.ndarray] = []
        count = 0
        if n <= 0:
            return np.empty(0)
        for _ in range(MAX_TRIES):
            cand = self._raw(rng, max(n, 64))
            ok = cand[(cand >= lo) & (cand <= hi)]
            kept.append(ok)
            count += ok.size
            if count >= n:
                return np.concatenate(kept)[:n]
        raise ModelError(f"uncertainty {self.path}: bounds [{lo:g}, {hi:g}] keep too few "
                         f"of its {self.distribution} values")

    def _raw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        x, w = self.nominal, self.width
        if self.distribution == "lognormal":
            return x * np.exp(w * rng.standard_normal(n))
        z = rng.standard_normal(n) if self.distribution == "normal" else rng.uniform(-1, 1, n)
        return x * (1.0 + w * z) if self.relative else x + w * z


def parse_uncertainty(entries: Any, origin: str, lookup: Callable[[str], Any],
                      accepts: Callable[[str, float], str | None]
                      ) -> tuple[Uncertainty, ...]:
    """Validate the ``[[uncertainty]]`` array of a model file.

    ``lookup(path)`` gives the field's value in the model (or raises KeyError);
    ``accepts(path, value)`` gives None if the model accepts the value there, else the
    model's own complaint. Errors are one line naming ``uncertainty.<k>``.
    """
    if not isinstance(entries, list):
        raise ModelError(f"{origin}: uncertainty: expected an array of tables")
    out = []
    for k, e in enumerate(entries, 1):
        where = f"{origin}: uncertainty.{k}"
        if not isinstance(e, Mapping):
            raise ModelError(f"{where}: expected a table")
        unknown = sorted(set(e) - KEYS)
        if unknown:
            raise ModelError(f"{where}.{unknown[0]}: unknown key (allowed: "
                             f"{', '.join(sorted(KEYS))})")
        path = e.get("path")
        if not isinstance(path, str) or not path:
            raise ModelError(f"{where}.path: expected a field path such as \"cuffs.1.K\"")
        try:
            nominal = lookup(path)
        except (KeyError, IndexError, TypeError, ValueError):
            raise ModelError(f"{where}.path: {path!r} is not a field of the model") from None
        if isinstance(nominal, bool) or not isinstance(nominal, int | float):
            raise ModelError(f"{where}.path: {path!r} is not one number of the model"
                             + (f" (name one entry, e.g. {path}.1)"
                                if isinstance(nominal, list | tuple) else ""))
        if isinstance(nominal, int):
            raise ModelError(f"{where}.path: {path!r} is a whole number (a count, an "
                             "index), and the distributions draw real numbers")
        dist = e.get("distribution")
        if dist not in DISTRIBUTIONS:
            raise ModelError(f"{where}.distribution: expected one of "
                             f"{', '.join(DISTRIBUTIONS)}, got {dist!r}")
        key = DISTRIBUTIONS[dist]
        for other in set(DISTRIBUTIONS.values()) - {key}:
            if other in e:
                raise ModelError(f"{where}.{other}: a {dist} distribution takes {key!r}")
        width = e.get(key)
        if isinstance(width, bool) or not isinstance(width, int | float) \
                or not math.isfinite(width) or width < 0:
            raise ModelError(f"{where}.{key}: expected a number >= 0, got {width!r}")
        relative = e.get("relative", dist == "lognormal")
        if not isinstance(relative, bool):
            raise ModelError(f"{where}.relative: expected true or false")
        if dist == "lognormal" and not relative:
            raise ModelError(f"{where}.relative: a lognormal is relative to the nominal value")
        bounds = e.get("bounds")
        if bounds is not None:
            if (not isinstance(bounds, list) or len(bounds) != 2
                    or not all(isinstance(b, int | float) and not isinstance(b, bool)
                               for b in bounds) or not bounds[0] <= bounds[1]):
                raise ModelError(f"{where}.bounds: expected [low, high] with low <= high")
            bounds = (float(bounds[0]), float(bounds[1]))
        if relative and nominal == 0 and width > 0:
            raise ModelError(f"{where}.relative: the nominal value of {path} is 0, so a "
                             "relative spread is no spread; use an absolute one")
        u = Uncertainty(path=path, distribution=dist, width=float(width), relative=relative,
                        bounds=bounds, nominal=float(nominal))
        lo, hi = u.support()
        if lo > hi:
            raise ModelError(f"{where}.bounds: leave no value of the distribution")
        for end, edge in ((lo, "below"), (hi, "above")):
            probe = end if math.isfinite(end) else math.copysign(
                1e12 * max(1.0, abs(u.nominal)), end)
            if edge == "below" and dist == "lognormal" and end == 0.0:
                probe = 1e-12 * u.nominal
            why = accepts(path, probe)
            if why is not None:
                raise ModelError(f"{where}: a {dist} {path} reaches values the model "
                                 f"rejects ({why}); give bounds")
        out.append(u)
    return tuple(out)


def sample(uncertainty: Sequence[Uncertainty], n: int, seed: int) -> list[dict[str, float]]:
    """n override rows, one value per uncertain field each, from ``seed``. Each entry
    draws from its own stream (spawned from the seed), so sample i depends only on the
    entries, the seed and i: the first k samples of a set of n are the set of k."""
    streams = np.random.SeedSequence(seed).spawn(len(uncertainty))
    columns = {u.path: u.draw(np.random.default_rng(ss), n)
               for u, ss in zip(uncertainty, streams, strict=True)}
    return [{p: float(v[i]) for p, v in columns.items()} for i in range(n)]


def sample_model(model: Any, n: int, seed: int) -> list[dict[str, float]]:
    """:func:`sample` of the model's entries; where the model's sampled loop has sensor
    noise, sample i also draws its own noise (a ``control_loop.seed`` drawn from the
    model's, ``seed`` and i), so that the spread includes the noise's, sets of other
    seeds see other noise, and every controller still sees the same set."""
    rows = sample(model.uncertainty, n, seed)
    cl = model.control_loop
    if cl.discrete and cl.noise_std > 0.0:
        for i, row in enumerate(rows):
            state = np.random.SeedSequence([cl.seed, seed, i]).generate_state(1, np.uint64)
            row["control_loop.seed"] = int(state[0] % np.uint64(MAX_SEED))
    return rows
