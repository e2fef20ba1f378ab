"""The compiled loop a model needs: its components and method, as a Choice."""

from __future__ import annotations

import functools

import numpy as np

from exoarm import layout as L
from exoarm.model.params import Model
from exoarm.physics.dispatch import LIBRARY, Choice, choice, library, library_name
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
                   "loop": "any", **dict(loop_choice_names(model))})


def single_run_choice(sys: Choice, P: np.ndarray) -> Choice:
    """The Choice of the one-run kernels for the rows of P, whose loop choice is sys.

    A batch's lane kernel serves every built-in controller and scenario (the packed
    vector's code selects one) and both kinds of control loop (its ``DISCRETE`` slot).
    A one-run kernel is compiled for what its rows use only: the controller and
    scenario named by their codes, and ``loop`` ``continuous`` or ``sampled``, so that a
    continuous run compiles no tick of a sampled loop. The rows must agree on those
    codes, as the batches' groups (keyed by ``layout.STRUCTURE``) do.
    """
    if ("system", "closed-loop", "") not in sys.parts:
        return sys
    codes = P[:, _CODES]
    if not (codes == codes[0]).all():
        raise ValueError("single_run_choice: the rows differ in their law, scenario or "
                         "kind of loop")
    return _single(sys, *(float(x) for x in codes[0]))


_CODES = [*L.LIBRARY_CODE.values(), L.DISCRETE]  # what a one-run Choice fixes


@functools.lru_cache(maxsize=256)
def _single(sys: Choice, *codes: float) -> Choice:
    parts = {k: n for k, n, _ in sys.parts}
    for (kind, _), code in zip(L.LIBRARY_CODE.items(), codes, strict=False):
        if parts[kind] == LIBRARY:
            parts[kind] = library(kind)[int(code)]
    parts["loop"] = "sampled" if codes[-1] != 0.0 else "continuous"
    return choice(parts, {k: t for k, _, t in sys.parts if t})


def inertia_angles(n: int) -> np.ndarray:
    """The seeded joint angles (rad) where M(q) must be positive definite, besides the
    initial ones: 32 uniform in [-pi, pi]^n (a fresh copy)."""
    return _inertia_angles(n).copy()


@functools.lru_cache(maxsize=16)
def _inertia_angles(n: int) -> np.ndarray:
    rng = np.random.default_rng(INERTIA_SEED)
    return np.array([rng.uniform(-np.pi, np.pi, n) for _ in range(INERTIA_SAMPLES)])
