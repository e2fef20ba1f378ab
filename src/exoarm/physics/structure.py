"""The model's structure as compile-time constants: joints, D-H rows, cuffs, masses.

How many joints, rows, cuffs and point masses a model has, which rows carry a joint,
which link and joint each cuff and mass belongs to: these decide the loops of the
physics, not its numbers. A :class:`~exoarm.physics.dispatch.Choice` carries them (its
``structure`` part), so the compiler knows every loop's trip count and every index,
unrolls the loops and keeps the workspace in registers: the paper's right-hand side
takes about 0.83 of the time it takes with the structure read from the packed vector.
A model of another structure is compiled once more (and cached).

Each function below reads the structure from the Choice when it has one, else from the
packed vector p (lane 0's, :func:`exoarm._simd.ldi`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba.extending import overload

from exoarm._jit import INLINE
from exoarm._simd import ldi
from exoarm.layout import (
    CUFF_STRIDE,
    CUFFS,
    DH,
    DH_STRIDE,
    HAS_INDUCTANCE,
    MASS_STRIDE,
    MASSES,
    N_CUFFS,
    N_JOINTS,
    N_MASSES,
    N_ROWS,
    N_STATE,
    Cuff,
    Dh,
    Mass,
)
from exoarm.physics.dispatch import ChoiceType


@dataclass(frozen=True)
class Structure:
    """The structure of a packed vector (all indices from 0)."""

    joints: int
    rows: tuple[int, ...]          # 1 for a row with a joint, 0 for a fixed row
    cuffs: tuple[tuple[int, int], ...]  # (link frame - 1, joint) of each cuff
    masses: tuple[int, ...]        # link frame - 1 of each mass
    state: int
    inductance: bool

    @classmethod
    def of(cls, p: np.ndarray) -> Structure:
        """The structure of packed vector p."""
        n_rows, n_cuffs, n_masses = int(p[N_ROWS]), int(p[N_CUFFS]), int(p[N_MASSES])
        return cls(joints=int(p[N_JOINTS]),
                   rows=tuple(int(p[DH + DH_STRIDE * r + Dh.IS_JOINT]) for r in range(n_rows)),
                   cuffs=tuple((int(p[CUFFS + CUFF_STRIDE * c + Cuff.LINK]),
                                int(p[CUFFS + CUFF_STRIDE * c + Cuff.JOINT]))
                               for c in range(n_cuffs)),
                   masses=tuple(int(p[MASSES + MASS_STRIDE * b + Mass.LINK])
                                for b in range(n_masses)),
                   state=int(p[N_STATE]), inductance=bool(p[HAS_INDUCTANCE]))

    def key(self) -> str:
        """A short, canonical name (the Choice's ``structure`` part)."""
        rows = "".join(str(r) for r in self.rows)
        cuffs = ",".join(f"{k}:{j}" for k, j in self.cuffs)
        masses = ",".join(str(m) for m in self.masses)
        return (f"j{self.joints}r{rows}c{cuffs}m{masses}s{self.state}"
                + ("L" if self.inductance else ""))

    @classmethod
    def parse(cls, key: str) -> Structure:
        """The inverse of :meth:`key`."""
        import re

        m = re.fullmatch(r"j(\d+)r([01]*)c([\d:,]*)m([\d,]*)s(\d+)(L?)", key)
        if m is None:
            raise ValueError(f"not a structure key: {key!r}")
        cuffs = tuple(tuple(int(x) for x in c.split(":")) for c in m.group(3).split(",") if c)
        return cls(joints=int(m.group(1)), rows=tuple(int(r) for r in m.group(2)),
                   cuffs=cuffs, masses=tuple(int(x) for x in m.group(4).split(",") if x),
                   state=int(m.group(5)), inductance=m.group(6) == "L")


_PARSED: dict[str, Structure] = {}


def _known(sys: Any) -> Structure | None:
    """The structure a Choice fixes, or None (then it is read from p)."""
    if not isinstance(sys, ChoiceType):
        return None
    for kind, name, _ in sys.parts:
        if kind == "structure":
            if name not in _PARSED:
                _PARSED[name] = Structure.parse(name)
            return _PARSED[name]
    return None


def _pad(values: tuple[int, ...]) -> tuple[int, ...]:
    return values if values else (0,)


def _constant(name: str, doc: str, read: Any, value: Any) -> Any:
    """``name(sys, p)``: ``value(structure)`` when the Choice fixes the structure, else
    ``read(sys, p)`` from the packed vector."""
    def accessor(sys, p):
        raise NotImplementedError("a structure accessor is called from compiled code only")

    accessor.__name__ = accessor.__qualname__ = name
    accessor.__doc__ = doc

    @overload(accessor, jit_options=INLINE)
    def _ov_accessor(sys, p):
        s = _known(sys)
        if s is None:
            return read
        v = value(s)
        return lambda sys, p: v

    return accessor


def _indexed(name: str, doc: str, read: Any, values: Any) -> Any:
    """``name(sys, p, i)``: entry i of ``values(structure)``, or ``read(sys, p, i)``."""
    def accessor(sys, p, i):
        raise NotImplementedError("a structure accessor is called from compiled code only")

    accessor.__name__ = accessor.__qualname__ = name
    accessor.__doc__ = doc

    @overload(accessor, jit_options=INLINE)
    def _ov_accessor(sys, p, i):
        s = _known(sys)
        if s is None:
            return read
        vs = _pad(values(s))
        return lambda sys, p, i: vs[i]

    return accessor


n_joints = _constant("n_joints", "Number of joints n.",
                     lambda sys, p: ldi(p, N_JOINTS), lambda s: s.joints)
n_rows = _constant("n_rows", "Number of D-H rows.",
                   lambda sys, p: ldi(p, N_ROWS), lambda s: len(s.rows))
n_cuffs = _constant("n_cuffs", "Number of cuffs.",
                    lambda sys, p: ldi(p, N_CUFFS), lambda s: len(s.cuffs))
n_masses = _constant("n_masses", "Number of point masses.",
                     lambda sys, p: ldi(p, N_MASSES), lambda s: len(s.masses))
n_state = _constant("n_state", "Length of the state vector.",
                    lambda sys, p: ldi(p, N_STATE), lambda s: s.state)
has_inductance = _constant("has_inductance", "Whether the armature currents are states.",
                           lambda sys, p: ldi(p, HAS_INDUCTANCE) != 0,
                           lambda s: s.inductance)
row_is_joint = _indexed("row_is_joint", "Whether D-H row r carries a joint.",
                        lambda sys, p, r: ldi(p, DH + DH_STRIDE * r + Dh.IS_JOINT) != 0,
                        lambda s: tuple(bool(r) for r in s.rows))
cuff_link = _indexed("cuff_link", "Link frame of cuff c, minus 1.",
                     lambda sys, p, c: ldi(p, CUFFS + CUFF_STRIDE * c + Cuff.LINK),
                     lambda s: tuple(k for k, _ in s.cuffs))
cuff_joint = _indexed("cuff_joint", "Joint (from 0) whose errors drive cuff c.",
                      lambda sys, p, c: ldi(p, CUFFS + CUFF_STRIDE * c + Cuff.JOINT),
                      lambda s: tuple(j for _, j in s.cuffs))
mass_link = _indexed("mass_link", "Link frame of point mass b, minus 1.",
                     lambda sys, p, b: ldi(p, MASSES + MASS_STRIDE * b + Mass.LINK),
                     lambda s: s.masses)
