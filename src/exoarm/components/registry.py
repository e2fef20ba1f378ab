"""Defining a component type: its equations and its parameter declaration, in one place.

::

    from exoarm.components import Param, controller

    @controller("joint-pd", params=[Param("Kp", "N m/rad", "stiffness", per="joint"),
                                    Param("Kd", "N m s/rad", "damping", per="joint")])
    def joint_pd(s, Kp, Kd):
        return Kp * s.theta_err + Kd * s.omega_err + s.gravity

The decorated function receives the signals of its port (:mod:`exoarm.physics.signals`)
followed by its parameters, in the declared order (a per-joint parameter as the value
of the joint in question). It is compiled with Numba and inlined into the loop; in
batches it also runs on SIMD vectors of several runs when it uses only what :mod:`exoarm.vec` lists.
Decorating registers the type for model files (``[controller] type = "joint-pd"``) and
binds the equations to it; nothing else is needed.
"""

from __future__ import annotations

import hashlib
import inspect
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from exoarm._jit import jit, jit_user
from exoarm.model.components import ComponentSpec, Param, register
from exoarm.physics.dispatch import register_kernel

__all__ = ["Param", "arm_dynamics", "component", "controller", "desired_force",
           "force_sensor", "intent", "wearer"]


def _builtin(fn: Callable) -> bool:
    return fn.__module__.startswith("exoarm.")


def _source(fn: Callable) -> bytes:
    try:
        return inspect.getsource(fn).encode()
    except (OSError, TypeError):
        code = fn.__code__
        return code.co_code + repr(code.co_consts).encode() + repr(code.co_names).encode()


def _tag(fn: Callable, seen: set | None = None) -> str:
    """A hash of a user's function and of the compiled functions it calls, so that an
    edited one is compiled anew instead of loaded from the cache; and of the module it
    was imported as: a cached kernel refers to its functions by module, so the same
    file imported another way (``import my_law`` after ``model.components``, or a copy
    in another folder) gets a kernel of its own instead of one that cannot load."""
    seen = seen if seen is not None else set()
    seen.add(id(fn))
    h = hashlib.sha256(_source(fn))
    h.update(f"\0{fn.__module__}.{fn.__qualname__}".encode())
    glob = getattr(fn, "__globals__", {})
    for name in getattr(getattr(fn, "__code__", None), "co_names", ()):
        callee = getattr(glob.get(name), "py_func", None)
        if callee is not None and id(callee) not in seen:
            h.update(_tag(callee, seen).encode())
    return h.hexdigest()[:12]


def component(kind: str, name: str, *, params: Sequence[Param] = (),
              derived: Sequence[Param] = (),
              derive: Callable[[Mapping[str, Any], Any], Mapping[str, Any]] | None = None,
              check: Callable[[Any], tuple[str, str] | None] | None = None,
              settings: Mapping[str, Any] | None = None,
              drive: str = "paper", states: Sequence[Param] = (),
              doc: str | None = None) -> Callable[[Callable], Any]:
    """Register the decorated function as the equations of a component type.

    Parameters
    ----------
    kind : str
        ``"controller"``, ``"human"``, ``"desired_force"``, ``"force_sensor"``,
        ``"scenario"`` or ``"dynamics"``.
    name : str
        The type's name in model files.
    params, derived, derive, check, settings, drive, states
        See :class:`exoarm.model.components.ComponentSpec`.
    doc : str, optional
        One line; default the first line of the function's docstring.
    """
    def decorate(fn: Callable) -> Any:
        builtin = _builtin(fn)
        line = doc or (inspect.getdoc(fn) or name).splitlines()[0]
        spec = ComponentSpec(kind=kind, name=name, doc=line, params=tuple(params),
                             derived=tuple(derived), derive=derive, check=check,
                             settings=dict(settings or {}), drive=drive,
                             states=tuple(states), origin=f"{fn.__module__}.{fn.__qualname__}")
        compiled = (jit if builtin else jit_user)(fn)
        register(spec)
        register_kernel(kind, name, compiled, spec, "" if builtin else _tag(fn))
        return compiled

    return decorate


def controller(name: str, **kw: Any) -> Callable[[Callable], Any]:
    """A controller law: ``law(s: JointSignals, *params) -> u_C`` (N m), per joint.

    ``drive="inverse-static"`` sends u_C to the motor as a torque through its inverse
    static model (the default ``"paper"``: Eq. 13); with ``states=[Param(...)]`` the law
    reads its own state as ``s.state`` and returns ``(u_C, d state/dt)``.
    """
    return component("controller", name, **kw)


def wearer(name: str, **kw: Any) -> Callable[[Callable], Any]:
    """A wearer model: ``law(s: CuffSignals, *params) -> F_H`` (N), per cuff."""
    return component("human", name, **kw)


def desired_force(name: str, **kw: Any) -> Callable[[Callable], Any]:
    """A desired-force generator: ``law(s: CuffSignals, *params) -> F_ds`` (N), per cuff."""
    return component("desired_force", name, **kw)


def force_sensor(name: str, **kw: Any) -> Callable[[Callable], Any]:
    """A force sensor: ``law(s: SensorSignals, *params) -> F_ms`` (N), per cuff."""
    return component("force_sensor", name, **kw)


def intent(name: str, **kw: Any) -> Callable[[Callable], Any]:
    """The wearer's intent (a scenario): ``law(s: IntentSignals, *params) ->
    (theta_ds, omega_ds)`` (rad, rad/s), per joint."""
    return component("scenario", name, **kw)


def arm_dynamics(name: str, **kw: Any) -> Callable[[Callable], Any]:
    """Arm dynamics: ``terms(sys, p, y, w, level, *derived)`` fills G (and, by level,
    the link frames, M and C) into the workspace; see :mod:`exoarm.components.dynamics`."""
    return component("dynamics", name, **kw)
