"""The classical fourth-order Runge-Kutta method (Kutta 1901), for fixed steps."""

from __future__ import annotations

from exoarm.simulation.tableau import Tableau, register_method

RK4 = register_method(Tableau(
    name="rk4",
    doc="classical Runge-Kutta 4, fixed steps (Kutta 1901)",
    c=(0.0, 0.5, 0.5, 1.0),
    a=((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)),
    b=(1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0),
    order=4,
))
