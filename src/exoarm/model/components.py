"""What a model file can select: component kinds, their types and parameter schemas.

A model file selects each part of the closed loop by type, as MuJoCo selects an
actuator's gain and bias types: ``[controller] type = "hybrid"``. Each type declares its
parameters (name, unit, default, allowed values, and where they live in the file); the
model layer validates a file against these declarations and nothing else. The equations
of a type live with its declaration in one file of :mod:`exoarm.components` (or in a
user's own file), which registers both when it is imported; this module only holds the
declarations, so that reading and validating a model needs no compiled code.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from exoarm.errors import ModelError

# kind -> (model-file section holding the ``type`` key, that key, default type)
KINDS: dict[str, tuple[str, str, str]] = {
    "controller": ("controller", "type", "hybrid"),
    "human": ("human", "type", "cuff-springs"),
    "desired_force": ("desired_force", "type", "paper"),
    "force_sensor": ("force_sensor", "type", "paper"),
    "scenario": ("scenario", "type", "step"),
    "dynamics": ("dynamics", "variant", "rigid-body"),
    "method": ("solver", "method", "dopri5"),
}
PER = ("scalar", "joint", "cuff")
# Keys a type's parameters may not take: the section's own keys and the fields of what
# the parameters are read from (``model.controller.type``, ``cuff.link``, ...).
RESERVED = {
    "controller": ("type", "values", "params"),
    "desired_force": ("type", "values", "params"),
    "force_sensor": ("type", "values", "params"),
    "human": ("type", "values", "params", "link", "position", "axis", "joint", "wearer"),
    "scenario": ("type", "values", "params", "intent", "theta0", "omega0", "T", "t_switch",
                 "before_switch"),
}
CHECKS = ("number", "positive", "nonnegative")
# How a controller's output u_C reaches the motors: through the paper's saturated
# voltage map U = U_max f(u_C / s) (Eq. 13), or as a joint torque through the motor's
# inverse static model U = R_a u_C / (k_t mu) + k_e mu omega, clipped at +-U_max.
DRIVES = ("paper", "inverse-static")


@dataclass(frozen=True)
class Param:
    """One parameter of a component type.

    Attributes
    ----------
    name : str
        Key in the model file (and in ``--set`` paths).
    unit : str
        SI unit, as written in the docs (``"N m/rad"``; ``""`` if dimensionless).
    doc : str
        What it is, in one line.
    default : float or tuple of float or None
        Value when the file leaves it out; None makes it required.
    per : str
        ``"scalar"``, ``"joint"`` (one value per joint) or ``"cuff"`` (one per cuff,
        written in each ``[[cuffs]]`` entry).
    check : str
        ``"number"`` (any finite number), ``"positive"`` or ``"nonnegative"``.
    symbol : str
        The paper's symbol and equation, for the docs (``"H1, Eq. 12"``).
    tune : tuple of float, optional
        Default bounds when the parameter is tuned.
    """

    name: str
    unit: str
    doc: str
    default: float | tuple[float, ...] | None = None
    per: str = "scalar"
    check: str = "number"
    symbol: str = ""
    tune: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if self.per not in PER:
            raise ValueError(f"Param {self.name!r}: per must be one of {PER}")
        if self.check not in CHECKS:
            raise ValueError(f"Param {self.name!r}: check must be one of {CHECKS}")


@dataclass(frozen=True)
class ComponentSpec:
    """A component type: its kind, name, parameters and model-level checks.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    name : str
        The value of the type key that selects it.
    doc : str
        One line: what it models, and its source.
    params : tuple of Param
        Declared parameters, in the order its equations receive them.
    derived : tuple of Param
        Values computed from the parameters once per model (not in the file); the
        equations receive them after the parameters.
    derive : callable, optional
        ``derive(values, model) -> {name: value}`` for :attr:`derived`; ``values`` maps
        each parameter to its number (a tuple for per-joint and per-cuff ones).
    check : callable, optional
        ``check(model) -> (field path, problem) or None``: a condition on the rest of
        the model that this type needs.
    settings : mapping
        Defaults this type sets for other keys of its section (``rk4`` makes
        ``solver.step_control`` default to ``"fixed"``).
    drive : str
        Controllers only: how u_C reaches the motors, one of :data:`DRIVES`.
    states : tuple of Param
        Controllers only: the law's own state, one value per joint (at most one such
        state), integrated with the arm's from 0; the law then returns (u_C, its rate).
    origin : str
        Where it was defined (module or file), for error messages.
    """

    kind: str
    name: str
    doc: str
    params: tuple[Param, ...] = ()
    derived: tuple[Param, ...] = ()
    derive: Callable[[Mapping[str, Any], Any], Mapping[str, Any]] | None = field(
        default=None, compare=False)
    check: Callable[[Any], tuple[str, str] | None] | None = field(default=None, compare=False)
    settings: Mapping[str, Any] = field(default_factory=dict, compare=False)
    drive: str = "paper"
    states: tuple[Param, ...] = ()
    origin: str = ""

    def param(self, name: str) -> Param | None:
        """The declared parameter called ``name``, or None."""
        for p in self.params:
            if p.name == name:
                return p
        return None


_REGISTRY: dict[tuple[str, str], ComponentSpec] = {}


def register(spec: ComponentSpec) -> ComponentSpec:
    """Make a component type selectable in model files.

    Registering the same name again from the same origin replaces it (a module loaded
    twice); a different origin with a taken name is an error.
    """
    if spec.kind not in KINDS:
        raise ValueError(f"unknown component kind {spec.kind!r} (kinds: {', '.join(KINDS)})")
    old = _REGISTRY.get((spec.kind, spec.name))
    if old is not None and old.origin != spec.origin:
        raise ValueError(f"{spec.kind} type {spec.name!r} is already defined in {old.origin}")
    names = [p.name for p in spec.params + spec.derived]
    if len(set(names)) != len(names):
        raise ValueError(f"{spec.kind} type {spec.name!r}: a parameter name appears twice")
    if spec.kind in ("dynamics", "method") and spec.params:
        raise ValueError(f"{spec.kind} type {spec.name!r}: this kind takes no parameters "
                         "from the model file (derived values only)")
    if spec.kind != "controller" and (spec.states or spec.drive != "paper"):
        raise ValueError(f"{spec.kind} type {spec.name!r}: only controllers have a drive "
                         "and states")
    if spec.drive not in DRIVES:
        raise ValueError(f"controller type {spec.name!r}: drive must be one of {DRIVES}")
    if len(spec.states) > 1 or any(p.per != "joint" for p in spec.states):
        raise ValueError(f"controller type {spec.name!r}: at most one state, per joint")
    taken = set(RESERVED.get(spec.kind, ())) & set(names)
    if taken:
        raise ValueError(f"{spec.kind} type {spec.name!r}: {sorted(taken)[0]!r} is a key "
                         "the model file already uses there")
    _REGISTRY[(spec.kind, spec.name)] = spec
    return spec


def registered(kind: str, name: Any) -> ComponentSpec | None:
    """The spec of type ``name`` of ``kind``, or None."""
    return _REGISTRY.get((kind, name)) if isinstance(name, str) else None


def types_of(kind: str) -> list[str]:
    """Names of the registered types of one kind, sorted."""
    return sorted(name for k, name in _REGISTRY if k == kind)


def lookup(kind: str, name: Any, origin: str, path: str) -> ComponentSpec:
    """The spec of type ``name``; a :class:`ModelError` naming ``path`` and the types
    that exist if there is none."""
    spec = _REGISTRY.get((kind, name)) if isinstance(name, str) else None
    if spec is None:
        raise ModelError(f"{origin}: {path}: unknown {kind.replace('_', ' ')} type "
                         f"{name!r} (types: {', '.join(types_of(kind)) or 'none registered'})")
    return spec
