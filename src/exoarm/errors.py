"""Exceptions raised by exoarm.

Every error a user can cause carries a one-line message that names the field
(or the time and joint) and what is wrong; the CLI prints it without a traceback.
"""

from __future__ import annotations


class ExoarmError(Exception):
    """Base class of every error exoarm raises on purpose."""


class ModelError(ExoarmError, ValueError):
    """A model file, or an override of one of its fields, is invalid."""


class SimulationError(ExoarmError, RuntimeError):
    """A simulation did not reach its final time (blow-up or step-size collapse)."""


class OutputError(ExoarmError, ValueError):
    """A run folder cannot be written where asked (checked before the work starts)."""
