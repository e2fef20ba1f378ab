"""The Runge-Kutta methods exoarm ships, one file each (importing registers them)."""

from exoarm.simulation.methods import bs23, dopri5, rk4  # noqa: F401
