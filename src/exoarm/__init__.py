"""exoarm: simulate, control and tune upper-limb exoskeletons worn by a human.

The pipeline is model file -> :class:`Model` -> :func:`simulate` -> metrics ->
figures and reports. Every public name is listed in ``__all__``.
"""

from exoarm.errors import ExoarmError, ModelError, SimulationError
from exoarm.metrics import Metrics
from exoarm.model.load import load_model, shipped_models
from exoarm.model.params import Model
from exoarm.simulation.result import BatchResult, SimulationResult, SolverStats
from exoarm.simulation.simulate import simulate, simulate_batch

__version__ = "0.1.0"

__all__ = [
    "BatchResult",
    "ExoarmError",
    "Metrics",
    "Model",
    "ModelError",
    "SimulationError",
    "SimulationResult",
    "SolverStats",
    "load_model",
    "shipped_models",
    "simulate",
    "simulate_batch",
]
