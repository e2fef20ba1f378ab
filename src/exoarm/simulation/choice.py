"""The compiled loop a model needs: its components and method, as a Choice."""

from __future__ import annotations

import numpy as np

from exoarm.model.params import Model
from exoarm.physics.dispatch import Choice, choice, library_name
from exoarm.physics.pack import pack
from exoarm.physics.structure import Structure

INERTIA_SEED = 12345
INERTIA_SAMPLES = 32


def loop_choice_names(model: Model) -> tuple[tuple[str, str], ...]:
    """The component types and method of a model, by kind."""
    return (("dynamics", model.variant), ("human", model.human.type),
            ("controller", library_name("controller", model.controller.type)),
            ("desired_force", model.desired_force.type),
            ("force_sensor", model.force_sensor.type),
            ("scenario", library_name("scenario", model.scenario.intent.type)),
            ("method", model.solver.method))


def loop_choice(model: Model, p: np.ndarray | None = None) -> Choice:
    """The components, method and structure of a model, as the compiled loop is keyed
    (``p``: its packed vector, if at hand)."""
    p = pack(model) if p is None else p
    return choice({"system": "closed-loop", "structure": Structure.of(p).key(),
                   **dict(loop_choice_names(model))})


def inertia_angles(n: int) -> np.ndarray:
    """The seeded joint angles (rad) where M(q) must be positive definite, besides the
    initial ones: 32 uniform in [-pi, pi]^n."""
    rng = np.random.default_rng(INERTIA_SEED)
    return np.array([rng.uniform(-np.pi, np.pi, n) for _ in range(INERTIA_SAMPLES)])
