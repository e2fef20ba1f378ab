"""Explicit Runge-Kutta methods as data: Butcher tableaus with error and dense weights.

A method is a :class:`Tableau`; one loop (:mod:`exoarm.simulation.rk`) takes a step of
any of them, and a step-size controller (:mod:`exoarm.simulation.step_control`) decides
what to do with it. Each shipped method is one file in :mod:`exoarm.simulation.methods`
that declares its tableau and registers it, which makes it selectable as
``solver.method`` in model files and in :func:`exoarm.simulation.ode.solve`.

Conventions (as SciPy's ``RungeKutta`` and MATLAB's ode45): ``s`` stages
k_1..k_s at ``t + c_i h``; ``y_new = y + h sum b_i k_i``; then k_{s+1} = f(t + h, y_new),
which is the next step's k_1 (for a method whose last stage is not at y_new this costs
the same evaluation the next step would make anyway). The error estimate is
``h sum e_i k_i`` over all s + 1 values, the dense output between steps
``y + h sum_i b_i(theta) k_i`` with ``b_i(theta) = sum_m P[i, m] theta^(m + 1)``.
"""

from __future__ import annotations

from dataclasses import dataclass

from numba.extending import overload

from exoarm._jit import INLINE
from exoarm.layout import MAX_STAGES
from exoarm.model.components import ComponentSpec, register
from exoarm.physics.dispatch import ChoiceType


@dataclass(frozen=True)
class Tableau:
    """An explicit Runge-Kutta method.

    Attributes
    ----------
    name : str
        Its name as ``solver.method``.
    doc : str
        One line: the method and its source.
    c : tuple of float
        Nodes, one per stage (c_1 = 0).
    a : tuple of tuple of float
        The strictly lower triangular matrix, row i holding a_i1..a_i(i-1).
    b : tuple of float
        Weights of y_new.
    order : int
        Order of y_new.
    e : tuple of float, optional
        Error weights over k_1..k_(s+1) (b - b_hat, padded); None for a method without
        an error estimate (fixed steps only).
    error_order : int
        Order of the embedded solution (the step-size law uses 1 / (error_order + 1)).
    shrink_floor : float
        Smallest factor of the first shrink after a rejected step (ode45 0.1, ode23 0.5).
    dense : tuple of tuple of float, optional
        P[i, m] of the continuous extension over k_1..k_(s+1); None if the method has
        none (its output grid must then fall on step ends).
    """

    name: str
    doc: str
    c: tuple[float, ...]
    a: tuple[tuple[float, ...], ...]
    b: tuple[float, ...]
    order: int
    e: tuple[float, ...] | None = None
    error_order: int = 0
    shrink_floor: float = 0.5
    dense: tuple[tuple[float, ...], ...] | None = None

    @property
    def stages(self) -> int:
        """s, the stages of a step (not counting k_(s+1) = f(t + h, y_new))."""
        return len(self.c)


_TABLEAUS: dict[str, Tableau] = {}


def register_method(tab: Tableau) -> Tableau:
    """Make a method selectable as ``solver.method`` and by the compiled step."""
    if len(tab.a) != tab.stages or len(tab.b) != tab.stages or tab.stages > MAX_STAGES:
        raise ValueError(f"method {tab.name!r}: c, a and b need one entry per stage "
                         f"(at most {MAX_STAGES})")

    if tab.e is not None and tab.dense is None:
        raise ValueError(f"method {tab.name!r}: adaptive steps need a continuous extension "
                         "(dense) for the output grid")

    def check(model) -> tuple[str, str] | None:
        if tab.e is None and model.solver.step_control == "adaptive":
            return ("solver.step_control", f"{tab.name} has no error estimate: "
                    "use fixed steps")
        if tab.dense is None and model.solver.refine > 0:
            return ("solver.refine", f"{tab.name} has no continuous extension to "
                    "sample within its steps: use 0")
        return None

    settings = {} if tab.e is not None else {"step_control": "fixed"}
    register(ComponentSpec(kind="method", name=tab.name, doc=tab.doc, check=check,
                           settings=settings, origin=f"exoarm.simulation.methods.{tab.name}"))
    _TABLEAUS[tab.name] = tab
    return tab


def tableau(name: str) -> Tableau:
    """The registered method called ``name``."""
    try:
        return _TABLEAUS[name]
    except KeyError:
        raise KeyError(f"no method {name!r} (methods: {', '.join(sorted(_TABLEAUS))})") from None


def method_constants(sys):
    """(s, pow, shrink_floor, has_dense) of the chosen method, compile-time constants:
    its stages, the exponent of its step-size law, the floor of its first shrink, and
    whether it has a continuous extension."""


@overload(method_constants, jit_options=INLINE)
def _ov_method_constants(sys):
    if not isinstance(sys, ChoiceType):
        return None
    tab = tableau(sys.name_of("method"))
    s = tab.stages
    pw = 1.0 / (tab.error_order + 1) if tab.e is not None else 0.0
    floor = tab.shrink_floor
    dense = tab.dense is not None
    return lambda sys: (s, pw, floor, dense)
