"""exoarm: simulate, control and tune upper-limb exoskeletons worn by a human.

The pipeline is model file -> :class:`Model` -> :func:`simulate` -> metrics ->
figures and reports. Every public name is listed in ``__all__``.
"""

from importlib import metadata as _metadata

from exoarm import components as _components  # noqa: F401 (registers the built-in types)
from exoarm import vec
from exoarm.components.registry import (
    Param,
    controller,
    desired_force,
    force_sensor,
    intent,
    wearer,
)
from exoarm.errors import ExoarmError, ModelError, SimulationError
from exoarm.metrics import Metrics
from exoarm.model.load import load_model, shipped_models
from exoarm.model.params import Model
from exoarm.physics.signals import CuffSignals, IntentSignals, JointSignals, SensorSignals
from exoarm.simulation import methods as _methods  # noqa: F401 (registers the methods)
from exoarm.simulation.result import BatchResult, SimulationResult, SolverStats
from exoarm.simulation.simulate import simulate, simulate_batch, simulate_batches, simulate_many

try:  # the one version is pyproject.toml's, as installed
    __version__ = _metadata.version("exoarm")
except _metadata.PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"

__all__ = [
    "BatchResult",
    "CuffSignals",
    "ExoarmError",
    "IntentSignals",
    "JointSignals",
    "Metrics",
    "Model",
    "ModelError",
    "Param",
    "SensorSignals",
    "SimulationError",
    "SimulationResult",
    "SolverStats",
    "controller",
    "desired_force",
    "force_sensor",
    "intent",
    "load_model",
    "shipped_models",
    "simulate",
    "simulate_batch",
    "simulate_batches",
    "simulate_many",
    "vec",
    "wearer",
]
