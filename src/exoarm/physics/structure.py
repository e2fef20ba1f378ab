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


def n_joints(sys, p):
    """Number of joints n."""


@overload(n_joints, jit_options=INLINE)
def _ov_n_joints(sys, p):
    s = _known(sys)
    if s is None:
        return lambda sys, p: ldi(p, N_JOINTS)
    n = s.joints
    return lambda sys, p: n


def n_rows(sys, p):
    """Number of D-H rows."""


@overload(n_rows, jit_options=INLINE)
def _ov_n_rows(sys, p):
    s = _known(sys)
    if s is None:
        return lambda sys, p: ldi(p, N_ROWS)
    n = len(s.rows)
    return lambda sys, p: n


def row_is_joint(sys, p, r):
    """Whether D-H row r carries a joint."""


@overload(row_is_joint, jit_options=INLINE)
def _ov_row_is_joint(sys, p, r):
    s = _known(sys)
    if s is None:
        return lambda sys, p, r: ldi(p, DH + DH_STRIDE * r + Dh.IS_JOINT) != 0
    rows = _pad(s.rows)
    return lambda sys, p, r: rows[r] != 0


def n_cuffs(sys, p):
    """Number of cuffs."""


@overload(n_cuffs, jit_options=INLINE)
def _ov_n_cuffs(sys, p):
    s = _known(sys)
    if s is None:
        return lambda sys, p: ldi(p, N_CUFFS)
    n = len(s.cuffs)
    return lambda sys, p: n


def cuff_link(sys, p, c):
    """Link frame of cuff c, minus 1 (its link number - 1)."""


@overload(cuff_link, jit_options=INLINE)
def _ov_cuff_link(sys, p, c):
    s = _known(sys)
    if s is None:
        return lambda sys, p, c: ldi(p, CUFFS + CUFF_STRIDE * c + Cuff.LINK)
    links = _pad(tuple(k for k, _ in s.cuffs))
    return lambda sys, p, c: links[c]


def cuff_joint(sys, p, c):
    """Joint (from 0) whose errors drive cuff c."""


@overload(cuff_joint, jit_options=INLINE)
def _ov_cuff_joint(sys, p, c):
    s = _known(sys)
    if s is None:
        return lambda sys, p, c: ldi(p, CUFFS + CUFF_STRIDE * c + Cuff.JOINT)
    joints = _pad(tuple(j for _, j in s.cuffs))
    return lambda sys, p, c: joints[c]


def n_masses(sys, p):
    """Number of point masses."""


@overload(n_masses, jit_options=INLINE)
def _ov_n_masses(sys, p):
    s = _known(sys)
    if s is None:
        return lambda sys, p: ldi(p, N_MASSES)
    n = len(s.masses)
    return lambda sys, p: n


def mass_link(sys, p, b):
    """Link frame of point mass b, minus 1."""


@overload(mass_link, jit_options=INLINE)
def _ov_mass_link(sys, p, b):
    s = _known(sys)
    if s is None:
        return lambda sys, p, b: ldi(p, MASSES + MASS_STRIDE * b + Mass.LINK)
    links = _pad(s.masses)
    return lambda sys, p, b: links[b]


def n_state(sys, p):
    """Length of the state vector."""


@overload(n_state, jit_options=INLINE)
def _ov_n_state(sys, p):
    s = _known(sys)
    if s is None:
        return lambda sys, p: ldi(p, N_STATE)
    n = s.state
    return lambda sys, p: n


def has_inductance(sys, p):
    """Whether the armature currents are states (some L_a > 0)."""


@overload(has_inductance, jit_options=INLINE)
def _ov_has_inductance(sys, p):
    s = _known(sys)
    if s is None:
        return lambda sys, p: ldi(p, HAS_INDUCTANCE) != 0
    yes = s.inductance
    return lambda sys, p: yes
