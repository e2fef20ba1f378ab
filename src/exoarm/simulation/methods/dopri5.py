"""Dormand-Prince 5(4), the method of MATLAB's ode45 and SciPy's RK45.

J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta formulae", J. Comput.
Appl. Math. 6 (1980); the continuous extension is Shampine's (1986), the one ode45's
``ntrp45`` and SciPy's RK45 use. With adaptive steps, ode45's error control
(:mod:`exoarm.simulation.step_control`: exponent 1/5, first shrink at least 0.1).
"""

from __future__ import annotations

from exoarm.simulation.tableau import Tableau, register_method

DOPRI5 = register_method(Tableau(
    name="dopri5",
    doc="Dormand-Prince 5(4) with ode45's error control (Dormand & Prince 1980)",
    c=(0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0),
    a=((),
       (1.0 / 5.0,),
       (3.0 / 40.0, 9.0 / 40.0),
       (44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0),
       (19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0),
       (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0)),
    b=(35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0),
    order=5,
    e=(71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
       22.0 / 525.0, -1.0 / 40.0),
    error_order=4,
    shrink_floor=0.1,
    dense=((1.0, -8048581381.0 / 2820520608.0, 8663915743.0 / 2820520608.0,
            -12715105075.0 / 11282082432.0),
           (0.0, 0.0, 0.0, 0.0),
           (0.0, 131558114200.0 / 32700410799.0, -68118460800.0 / 10900136933.0,
            87487479700.0 / 32700410799.0),
           (0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0,
            -10690763975.0 / 1880347072.0),
           (0.0, 127303824393.0 / 49829197408.0, -318862633887.0 / 49829197408.0,
            701980252875.0 / 199316789632.0),
           (0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0,
            -1453857185.0 / 822651844.0),
           (0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0,
            69997945.0 / 29380423.0)),
))
