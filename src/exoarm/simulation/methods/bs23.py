"""Bogacki-Shampine 3(2), the method of MATLAB's ode23 and SciPy's RK23.

P. Bogacki, L. F. Shampine, "A 3(2) pair of Runge-Kutta formulas", Appl. Math. Lett.
2 (1989). The continuous extension is the cubic Hermite interpolant ode23's ``ntrp23``
uses. With adaptive steps, ode23's error control (exponent 1/3, first shrink at least
0.5).
"""

from __future__ import annotations

from exoarm.simulation.tableau import Tableau, register_method

BS23 = register_method(Tableau(
    name="bs23",
    doc="Bogacki-Shampine 3(2) with ode23's error control (Bogacki & Shampine 1989)",
    c=(0.0, 1.0 / 2.0, 3.0 / 4.0),
    a=((), (1.0 / 2.0,), (0.0, 3.0 / 4.0)),
    b=(2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0),
    order=3,
    e=(-5.0 / 72.0, 1.0 / 12.0, 1.0 / 9.0, -1.0 / 8.0),
    error_order=2,
    shrink_floor=0.5,
    dense=((1.0, -4.0 / 3.0, 5.0 / 9.0),
           (0.0, 1.0, -2.0 / 3.0),
           (0.0, 4.0 / 3.0, -8.0 / 9.0),
           (0.0, -1.0, 1.0)),
))
