"""Solving any ODE with exoarm's integrators: the same loop the closed loop runs on.

::

    import numba, numpy as np
    from exoarm.simulation.ode import solve

    @numba.njit
    def oscillator(t, y, dy):
        dy[0] = y[1]
        dy[1] = -y[0]

    sol = solve(oscillator, (0.0, 10.0), [1.0, 0.0], method="dopri5", rtol=1e-9,
                atol=1e-12, dt=0.01)
    sol.y[-1], sol.nfev

``f(t, y, dy)`` is a Numba-compiled function that writes dy/dt into ``dy``. The method
is any of :mod:`exoarm.simulation.methods` with adaptive steps (MATLAB's error control)
or fixed steps (``substeps`` per output interval ``dt``). Outputs are on the uniform
grid ``t0 + k dt``, by the method's dense output between steps.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from exoarm import layout as L
from exoarm.physics.dispatch import choice
from exoarm.simulation import driver
from exoarm.simulation.compiled import prepare
from exoarm.simulation.result import SolverStats
from exoarm.simulation.systems import register_ode
from exoarm.simulation.tableau import tableau


@dataclass(frozen=True)
class OdeSolution:
    """The solution on the output grid, with the integrator's counters (as SciPy's).

    Attributes
    ----------
    t : numpy.ndarray
        Output times, s.
    y : numpy.ndarray
        (len(t), n) states.
    stats : SolverStats
        Evaluations, steps, outcome and time; ``nfev``, ``naccept``, ``nreject`` and
        ``status`` are also attributes of the solution.
    """

    t: np.ndarray
    y: np.ndarray
    stats: SolverStats

    def __getattr__(self, name: str) -> Any:
        if name in ("nfev", "naccept", "nreject", "status", "message", "wall_time"):
            return getattr(object.__getattribute__(self, "stats"), name)
        raise AttributeError(name)

    @property
    def success(self) -> bool:
        """Whether the final time was reached."""
        return self.stats.status == L.OK


def solve(f: Any, t_span: tuple[float, float], y0: Any, *, method: str = "dopri5",
          step_control: str | None = None, rtol: float = 1e-3, atol: float = 1e-6,
          dt: float | None = None, substeps: int = 10,
          max_steps: int = 10_000_000) -> OdeSolution:
    """Integrate dy/dt = f(t, y) from t_span[0] to t_span[1].

    Parameters
    ----------
    f : numba dispatcher
        ``f(t, y, dy)``, compiled with ``numba.njit``; writes dy/dt into dy.
    t_span : (float, float)
        Start and end time, s.
    y0 : array_like
        Initial state (at most ``layout.MAX_STATE`` entries).
    method : str
        ``"dopri5"``, ``"bs23"`` or ``"rk4"``.
    step_control : str, optional
        ``"adaptive"`` (default for methods with an error estimate) or ``"fixed"``.
    rtol, atol : float
        Tolerances of adaptive steps.
    dt : float, optional
        Output interval, s; default (t1 - t0) / 100. Must divide the span.
    substeps : int
        Fixed steps per output interval.
    max_steps : int
        Step budget.

    Returns
    -------
    OdeSolution
    """
    tab = tableau(method)
    control = step_control or ("adaptive" if tab.e is not None else "fixed")
    if control == "adaptive" and tab.e is None:
        raise ValueError(f"{method} has no error estimate: use step_control='fixed'")
    y0 = np.asarray(y0, dtype=float).ravel()
    t0, t1 = float(t_span[0]), float(t_span[1])
    if not t1 > t0:
        raise ValueError("t_span: the end must be after the start")
    if not 1 <= y0.size <= L.MAX_STATE:
        raise ValueError(f"y0: 1 to {L.MAX_STATE} entries, got {y0.size}")
    dt = (t1 - t0) / 100 if dt is None else float(dt)
    N = int(round((t1 - t0) / dt))
    if N < 1 or abs((t1 - t0) / dt - N) > 1e-6 * N:
        raise ValueError("dt must divide t_span into whole output intervals")
    name, tag = register_ode(f)
    sys = choice({"system": "ode", "ode": name, "method": method}, {"ode": tag})
    p = np.zeros(L.SIZE)
    p[L.N_STATE] = y0.size
    p[L.Y0:L.Y0 + y0.size] = y0
    p[L.T_START], p[L.T_FINAL], p[L.T_SWITCH] = t0, t1, t0
    p[L.RTOL], p[L.ATOL], p[L.DT] = rtol, atol, dt
    p[L.SUBSTEPS], p[L.MAX_STEPS] = substeps, max_steps
    p[L.STEP_CONTROL] = L.STEP_CONTROL_CODES[control]
    Y = np.full((1, N + 1, y0.size), np.nan)
    acc = np.zeros((1, L.ACC_SIZE))
    cnt = np.zeros((1, L.CNT_SIZE), dtype=np.int64)
    info = np.zeros((1, 2))
    status = np.full(1, -1, dtype=np.int64)
    args = (sys, 0.0, 0.0, p[None, :], True, Y, acc, cnt, info, status,
            np.zeros(1, dtype=np.int64), np.zeros((0, 1)))
    prepare(driver.run_rows, args, "ode")
    start = time.perf_counter()
    driver.run_rows(*args)
    wall = time.perf_counter() - start
    st = int(status[0])
    message = L.STATUS_TEXT[st] + ("" if st == L.OK else f" at t = {info[0, 0]:.6g} s")
    return OdeSolution(t=np.linspace(t0, t1, N + 1), y=Y[0], stats=SolverStats(
        method=method, nfev=int(cnt[0, L.CNT_NFEV]), naccept=int(cnt[0, L.CNT_NACCEPT]),
        nreject=int(cnt[0, L.CNT_NREJECT]), status=st, message=message, wall_time=wall))
