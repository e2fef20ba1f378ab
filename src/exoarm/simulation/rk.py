"""One explicit Runge-Kutta step of any tableau, its error estimate and dense output.

The step is written once, here, as a template; for each method its tableau's nonzero
coefficients are filled in as constants (:func:`compile_method`), so the compiled step
is straight-line arithmetic, as a hand-written one would be. Sums run over the nonzero
coefficients in order: a stage with one coefficient is ``y + (h a) k``, one with more
``y + h (a_1 k_1 + a_2 k_2 + ...)`` (MATLAB's ode45 and SciPy's RK45 round so).

Generic over the runs it advances (:mod:`exoarm._simd`): with 1-D arrays one run, with
2-D slot arrays a vector's runs side by side, each lane with its own time and step size, the
right-hand side evaluated for all lanes at once. The right-hand side is the chosen
system's (:mod:`exoarm.simulation.systems`).
"""

from __future__ import annotations

from typing import Any

from numba.extending import overload

from exoarm._jit import INLINE, jit, jit_user
from exoarm._simd import ld, lget, select, st, zero_like
from exoarm.layout import ATOL, RTOL
from exoarm.physics.dispatch import ChoiceType
from exoarm.simulation.systems import rhs
from exoarm.simulation.tableau import Tableau, tableau

# lane-vector slots of one attempt: start time, step, end time (s), stage, OK flag, the
# error estimate per unit step (MATLAB's max norm)
V_T0, V_H, V_TNEW, V_STAGE2, V_OK, V_ERR = 0, 1, 2, 3, 4, 5
NV = 6


@jit
def bigger(a, b):
    """Python's max(a, b) of a float, lane by lane for vectors: b where b > a, else a
    (so a nan in b is passed over, as max does)."""
    return select(b > a, b, a)


def _sum(terms: list[tuple[float, str]]) -> str:
    return " + ".join(f"{c!r} * {x}" for c, x in terms)


def _increment(coefs: tuple[float, ...], value: str) -> str:
    """The step's increment of component i from stages with these coefficients."""
    terms = [(c, value.format(j=j)) for j, c in enumerate(coefs) if c != 0.0]
    if len(terms) == 1:
        c, x = terms[0]
        return f"h * {c!r} * {x}"
    return f"h * ({_sum(terms)})"


def _source(tab: Tableau) -> str:
    s = tab.stages
    lines = ["def attempt(sys, Y, K, Ytmp, Ynew, P, W, V, ny):",
             "    t, h = ld(V, V_T0), ld(V, V_H)",
             "    stage2 = ld(V, V_STAGE2) != 0.0"]
    for m in range(1, s):
        lines += ["    for i in range(ny):",
                  f"        st(Ytmp, i, ld(Y, i) + {_increment(tab.a[m], 'ld(K[{j}], i)')})",
                  f"    rhs(sys, t + {tab.c[m]!r} * h, Ytmp, P, W, K[{m}], stage2)"]
    lines += ["    for i in range(ny):",
              f"        st(Ynew, i, ld(Y, i) + {_increment(tab.b, 'ld(K[{j}], i)')})",
              f"    ok = rhs(sys, ld(V, V_TNEW), Ynew, P, W, K[{s}], stage2)",
              "    st(V, V_OK, select(ok, 1.0, 0.0))",
              "    err = zero_like(Y)"]
    if tab.e is not None:  # MATLAB's max norm, every lane at once
        e = [(c, f"ld(K[{j}], i)") for j, c in enumerate(tab.e) if c != 0.0]
        lines += ["    threshold = ld(P, ATOL) / ld(P, RTOL)",
                  "    for i in range(ny):",
                  f"        e = {_sum(e)}",
                  "        y, yn = ld(Y, i), ld(Ynew, i)",
                  "        err = bigger(err, abs(e) / bigger(bigger(abs(y), abs(yn)), threshold))"]
    lines += ["    st(V, V_ERR, err)", ""]
    rows = [(j, row) for j, row in enumerate(tab.dense or ()) if any(c != 0.0 for c in row)]
    degree = max((len(row) for _, row in rows), default=1)
    lines += ["def weights(theta):", "    th1 = theta"]
    lines += [f"    th{d} = th{d - 1} * theta" for d in range(2, degree + 1)]
    weights = [_sum([(c, f"th{d + 1}") for d, c in enumerate(row) if c != 0.0])
               for _, row in rows]
    lines += [f"    return ({', '.join(weights)}{',' if len(weights) == 1 else ''})", ""]
    lines += ["def dense(b, K, i, l):"]
    if rows:
        terms = [f"b[{n}] * lget(K[{j}], i, l)" for n, (j, _) in enumerate(rows)]
        lines += [f"    return {' + '.join(terms)}"]
    else:
        lines += ["    return 0.0"]
    return "\n".join(lines) + "\n"


def compile_method(tab: Tableau) -> dict[str, Any]:
    """The compiled step of one method: ``attempt``, ``weights``, ``dense`` (see
    :func:`attempt` and the sampler), from the template above."""
    namespace = {"ld": ld, "lget": lget, "st": st, "select": select, "rhs": rhs,
                 "zero_like": zero_like, "bigger": bigger, "ATOL": ATOL, "RTOL": RTOL,
                 "V_T0": V_T0, "V_H": V_H, "V_STAGE2": V_STAGE2, "V_TNEW": V_TNEW,
                 "V_OK": V_OK, "V_ERR": V_ERR}
    exec(_source(tab), namespace)  # noqa: S102 (generated from the tableau's numbers)
    return {name: jit_user(namespace[name]) for name in ("attempt", "weights", "dense")}


_COMPILED: dict[str, dict[str, Any]] = {}


def _method(sys: Any, part: str) -> Any:
    if not isinstance(sys, ChoiceType):
        return None
    name = sys.name_of("method")
    if name not in _COMPILED:
        _COMPILED[name] = compile_method(tableau(name))
    return _COMPILED[name][part]


def attempt(sys, Y, K, Ytmp, Ynew, P, W, V, ny):
    """One step attempt from (V[V_T0], Y) with step V[V_H]: the stages into K[1..s-1],
    y_new into Ynew, f(V[V_TNEW], y_new) into K[s], in V[V_OK] whether the system
    accepted that last state (1.0) or not (0.0), and in V[V_ERR] the error estimate
    max_i |sum_j e_j K[j][i]| / max(|y_i|, |ynew_i|, atol/rtol) (0 for a method without
    one). K[0] holds f at the start."""


@overload(attempt, jit_options=INLINE)
def _ov_attempt(sys, Y, K, Ytmp, Ynew, P, W, V, ny):
    fn = _method(sys, "attempt")
    if fn is None:
        return None
    return lambda sys, Y, K, Ytmp, Ynew, P, W, V, ny: fn(sys, Y, K, Ytmp, Ynew, P, W, V, ny)


def dense_weights(sys, theta):
    """b_j(theta) of the method's nonzero dense-output rows (a float or a vector each)."""


@overload(dense_weights, jit_options=INLINE)
def _ov_dense_weights(sys, theta):
    fn = _method(sys, "weights")
    if fn is None:
        return None
    return lambda sys, theta: fn(theta)


def dense_sum(sys, b, K, i, l):
    """sum_j b_j K[j][i] of lane l over the nonzero dense rows, in order."""


@overload(dense_sum, jit_options=INLINE)
def _ov_dense_sum(sys, b, K, i, l):
    fn = _method(sys, "dense")
    if fn is None:
        return None
    return lambda sys, b, K, i, l: fn(b, K, i, l)
