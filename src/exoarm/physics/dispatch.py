"""Which equations a compiled loop calls: the selected components, bound at compile time.

A :class:`Choice` names one type per component kind (controller, wearer, scenario, ...).
Numba sees it as a type of its own (:class:`ChoiceType`, keyed by the names), so the
loop is compiled once per choice, each component's equations inlined where the loop
calls one of the *ports* below, and the machine code is cached on disk under that key
like any other signature. Nothing is looked up at run time, and a combination that a
run does not use is never compiled.

Each port reads the component's parameters from its block of the packed vector
(:data:`exoarm.layout.BLOCK`) in the order the type declares them, and passes them to
its equation after the signals: a per-joint parameter as the entry of the joint in
question, a per-cuff one as that cuff's. Callers are generated from the declaration, so
no offset is written by hand.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from numba.core import types
from numba.core.errors import TypingError
from numba.extending import NativeValue, models, overload, register_model, typeof_impl, unbox

from exoarm._jit import INLINE, jit_user
from exoarm._simd import ld, ldi
from exoarm.layout import (
    BLOCK,
    BLOCK_SIZE,
    DISCRETE,
    LAW_DRIVE,
    LAW_READS,
    LIBRARY_CODE,
    MAX_CUFFS,
    MAX_JOINTS,
    READS_U_E,
    READS_U_F,
)
from exoarm.model.components import ComponentSpec

_SLOTS = {"scalar": 1, "joint": MAX_JOINTS, "cuff": MAX_CUFFS}


@dataclass(frozen=True)
class Choice:
    """The component types of one compiled loop.

    Attributes
    ----------
    parts : tuple of (kind, type name, tag)
        Sorted by kind. ``tag`` changes when a user's component changes (a hash of its
        source), so that an edited law is compiled anew instead of loaded from cache.
    """

    parts: tuple[tuple[str, str, str], ...]

    def name(self, kind: str) -> str:
        """The type chosen for ``kind``."""
        for k, name, _ in self.parts:
            if k == kind:
                return name
        raise KeyError(kind)


class ChoiceType(types.Type):
    """Numba's type of a :class:`Choice`: one per combination of component types."""

    def __init__(self, parts: tuple[tuple[str, str, str], ...]) -> None:
        self.parts = parts
        text = ", ".join(f"{k}={n}" + (f"@{t}" if t else "") for k, n, t in parts)
        super().__init__(name=f"Choice({text})")

    def name_of(self, kind: str) -> str:
        """The type chosen for ``kind``."""
        for k, name, _ in self.parts:
            if k == kind:
                return name
        raise TypingError(f"{self}: no {kind} chosen")


register_model(ChoiceType)(models.OpaqueModel)


@typeof_impl.register(Choice)
def _typeof_choice(val: Choice, c: Any) -> ChoiceType:
    return ChoiceType(val.parts)


@unbox(ChoiceType)
def _unbox_choice(typ: ChoiceType, obj: Any, c: Any) -> NativeValue:
    return NativeValue(c.context.get_dummy_value())


@dataclass
class Kernel:
    """The compiled equations of one component type, and how to call them."""

    kind: str
    name: str
    fn: Any                       # a Numba dispatcher
    spec: ComponentSpec
    tag: str = ""
    callers: dict[tuple, Any] = field(default_factory=dict)


_KERNELS: dict[tuple[str, str], Kernel] = {}


def register_kernel(kind: str, name: str, fn: Any, spec: ComponentSpec, tag: str = "") -> None:
    """Bind the compiled equations ``fn`` to the component type (kind, name)."""
    if kind in BLOCK:
        block_layout(spec)  # fails early if the parameters do not fit the block
    _KERNELS[(kind, name)] = Kernel(kind, name, fn, spec, tag)


def kernel(kind: str, name: str) -> Kernel:
    """The registered equations of a component type."""
    try:
        return _KERNELS[(kind, name)]
    except KeyError:
        raise KeyError(f"no equations registered for {kind} type {name!r}") from None


def choice(names: dict[str, str], tags: dict[str, str] | None = None) -> Choice:
    """The :class:`Choice` of the given kind -> type names; a component's tag is its
    registered one, other parts' (the system, the method) from ``tags``."""
    tags = tags or {}

    def tag(k: str, n: str) -> str:
        known = _KERNELS.get((k, n))
        return known.tag if known is not None else tags.get(k, "")

    return Choice(tuple(sorted((k, n, tag(k, n)) for k, n in names.items())))


def block_layout(spec: ComponentSpec) -> tuple[tuple[str, int, str], ...]:
    """(name, offset in its kind's block, per) of each parameter, then each derived value."""
    out, offset = [], 0
    for p in spec.params + spec.derived:
        out.append((p.name, offset, p.per))
        offset += _SLOTS[p.per]
    if offset > BLOCK_SIZE[spec.kind]:
        raise ValueError(f"{spec.kind} type {spec.name!r}: its parameters need {offset} "
                         f"slots, the block has {BLOCK_SIZE[spec.kind]}")
    return tuple(out)


def _caller(k: Kernel, args: tuple[str, ...], first: tuple[str, ...] = ()) -> Any:
    """A compiled ``call(p, j, c, *args)`` that reads the parameters of joint j and cuff c
    from p and returns ``fn(*first, *args, *parameters)`` (``first``: names among
    ``p`` and ``args`` that come before the signals, as ``sys, p`` for arm dynamics).
    A controller's call returns ``(u_C, rate of its state)``, the rate 0.0 for a law
    without a state."""
    key = (args, first)
    if key not in k.callers:
        base = BLOCK[k.kind]
        values = [f"ld(p, {base + off}" + {"scalar": ")", "joint": " + j)", "cuff": " + c)"}[per]
                  for _, off, per in block_layout(k.spec)]
        sig = ", ".join(args)
        passed = [*first, *(a for a in args if a not in first)]
        rate = ", 0.0" if k.kind == "controller" and not k.spec.states else ""
        src = (f"def call(p, j, c, {sig}):\n"
               f"    return fn({', '.join([*passed, *values])}){rate}\n")
        namespace = {"fn": k.fn, "ld": ld}
        exec(src, namespace)  # noqa: S102 (generated from the declaration, no user text)
        k.callers[key] = jit_user(namespace["call"])
    return k.callers[key]


# The built-in controllers (and scenarios) share one compiled lane loop, as MuJoCo's
# actuators share one step: the Choice names LIBRARY, the packed vector the type's code
# (layout.LIBRARY_CODE), and the port switches on it. A one-run kernel names the type
# itself (simulation.choice.single_run_choice), and a user's type is compiled into a
# loop of its own.
LIBRARY = "library"


def library(kind: str = "controller") -> list[str]:
    """The built-in types of ``kind``, in the order of their codes."""
    return sorted(n for (k, n), kern in _KERNELS.items() if k == kind and not kern.tag)


def library_name(kind: str, name: str) -> str:
    """The ``kind`` part of a Choice for type ``name``: LIBRARY for a built-in type of a
    kind dispatched by code, else the type itself."""
    return LIBRARY if kind in LIBRARY_CODE and name in library(kind) else name


def library_code(kind: str, name: str) -> int:
    """The code of built-in type ``name`` of ``kind`` (0 for a user's type)."""
    names = library(kind)
    return names.index(name) if name in names else 0


def law_codes(name: str) -> tuple[int, int, int]:
    """(code, drive, reads) of controller type ``name`` for the packed vector: its index
    in :func:`library` (0 for a user's law), 1 for the inverse-static drive, and the
    ``READS_*`` bits of the signals it reads (every bit for a user's law)."""
    k = kernel("controller", name)
    code = library_code("controller", name)
    bits = (READS_U_E if k.tag or reads(k.fn, "u_E") else 0) | \
        (READS_U_F if k.tag or reads(k.fn, "u_F") else 0)
    return code, int(k.spec.drive == "inverse-static"), bits


def _library_caller(kind: str, only: str | None = None) -> Any:
    """``call(p, j, c, s)`` switching on the code of the built-in type of ``kind``: a
    controller's ``(u_C, rate)``, a scenario's ``(theta_ds, omega_ds)``. With ``only``,
    the branch of that one type without the switch (a one-run kernel's), the same
    expressions to the bit (a signed zero included)."""
    if (kind, only) not in _LIBRARY:
        lines = ["def call(p, j, c, s):"]
        if only is None:
            lines.append(f"    code = ldi(p, {LIBRARY_CODE[kind]})")
        namespace: dict[str, Any] = {"ld": ld, "ldi": ldi}
        for code, name in enumerate(library(kind)):
            if only is not None and name != only:
                continue
            k = kernel(kind, name)
            base = BLOCK[kind]
            values = [f"ld(p, {base + off}" + {"scalar": ")", "joint": " + j)"}[per]
                      for _, off, per in block_layout(k.spec)]
            namespace[f"fn{code}"] = k.fn
            call = f"fn{code}({', '.join(['s', *values])})"
            pad = "    "
            if only is None:
                lines.append(f"    if code == {code}:")
                pad = "        "
            if kind == "scenario":  # as vectors where the time is one (instants in lanes)
                lines += [f"{pad}a, b = {call}", f"{pad}return a + s.t * 0.0, b + s.t * 0.0"]
            elif k.spec.states:
                lines.append(f"{pad}return {call}")
            else:
                lines.append(f"{pad}return {call}, s.theta * 0.0")
        if only is None:
            lines.append("    return s.theta * 0.0, s.theta * 0.0" if kind == "controller"
                         else "    return s.theta0 + s.t * 0.0, s.omega0 + s.t * 0.0")
        exec("\n".join(lines) + "\n", namespace)  # noqa: S102 (from the declarations)
        _LIBRARY[(kind, only)] = jit_user(namespace["call"])
    return _LIBRARY[(kind, only)]


_LIBRARY: dict[tuple[str, str | None], Any] = {}


def reads(fn: Any, name: str, _seen: set | None = None) -> bool:
    """Whether a component's function reads signal ``name`` (``s.<name>``), in its own
    code or in a compiled function it calls."""
    py = getattr(fn, "py_func", fn)
    seen = _seen if _seen is not None else set()
    if id(py) in seen or not hasattr(py, "__code__"):
        return False
    seen.add(id(py))
    code = py.__code__
    if name in code.co_names:
        return True
    glob = getattr(py, "__globals__", {})
    return any(reads(glob[n], name, seen) for n in code.co_names
               if hasattr(glob.get(n), "py_func"))


def uses(sys, p, name):
    """Whether the chosen controller may read the joint signal ``name`` (``"u_E"`` or
    ``"u_F"``, a string constant): the loop maps the cuff forces to the joints only for
    what it reads. A built-in law is read for ``s.<name>`` (from the packed vector p's
    ``LAW_READS``); a user's law always gets every signal."""


@overload(uses, jit_options=INLINE, prefer_literal=True)
def _ov_uses(sys, p, name):
    if not isinstance(sys, ChoiceType) or not isinstance(name, types.StringLiteral):
        return None
    bit = {"u_E": READS_U_E, "u_F": READS_U_F}[name.literal_value]
    if sys.name_of("controller") == LIBRARY:
        return lambda sys, p, name: (ldi(p, LAW_READS) & bit) != 0
    k = kernel("controller", sys.name_of("controller"))
    read = bool(k.tag) or reads(k.fn, name.literal_value)
    return lambda sys, p, name: read


def sampled_loop(sys, p):
    """Whether the controller acts at the ticks of a sampled control loop
    (``[control_loop] rate_hz``): fixed where the Choice's ``loop`` part says
    ``continuous`` or ``sampled`` (a one-run kernel), else read from p's ``DISCRETE``."""


@overload(sampled_loop, jit_options=INLINE)
def _ov_sampled_loop(sys, p):
    if not isinstance(sys, ChoiceType):
        return None
    loop = sys.name_of("loop")
    if loop == "any":
        return lambda sys, p: ldi(p, DISCRETE) != 0
    fixed = loop == "sampled"
    return lambda sys, p: fixed


def inverse_drive(sys, p):
    """Whether the chosen controller's u_C reaches the motors as a torque through their
    inverse static model (else through Eq. 13)."""


@overload(inverse_drive, jit_options=INLINE)
def _ov_inverse_drive(sys, p):
    if not isinstance(sys, ChoiceType):
        return None
    if sys.name_of("controller") == LIBRARY:
        return lambda sys, p: ldi(p, LAW_DRIVE) != 0
    inverse = kernel("controller", sys.name_of("controller")).spec.drive == "inverse-static"
    return lambda sys, p: inverse


def _bound(sys: Any, kind: str, args: tuple[str, ...]) -> Any:
    if not isinstance(sys, ChoiceType):
        return None
    return _caller(kernel(kind, sys.name_of(kind)), args)


# --- the ports: one per component kind -------------------------------------------------

def arm_terms(sys, p, y, w, level):
    """Fill the arm dynamics' G (and, by level, the link frames, M and C) into w."""


@overload(arm_terms, jit_options=INLINE)
def _ov_arm_terms(sys, p, y, w, level):
    if not isinstance(sys, ChoiceType):
        return None
    k = kernel("dynamics", sys.name_of("dynamics"))
    call = _caller(k, ("sys", "y", "w", "level"), first=("sys", "p"))
    return lambda sys, p, y, w, level: call(p, 0, 0, sys, y, w, level)


def _port(kind: str, doc: str) -> Any:
    """The port to the equations of the chosen ``kind``: ``port(sys, p, j, c, s)`` calls
    them with the signals s and the parameters of joint j and cuff c."""
    def port(sys, p, j, c, s):
        raise NotImplementedError("a port is called from compiled code only")

    port.__name__ = port.__qualname__ = f"port_{kind}"
    port.__doc__ = doc

    @overload(port, jit_options=INLINE)
    def _ov_port(sys, p, j, c, s):
        if kind in LIBRARY_CODE and isinstance(sys, ChoiceType):
            name = sys.name_of(kind)
            if name == LIBRARY or name in library(kind):  # a built-in type, or all of them
                law = _library_caller(kind, None if name == LIBRARY else name)
                return lambda sys, p, j, c, s: law(p, j, c, s)
        call = _bound(sys, kind, ("s",))
        if call is None:
            return None
        return lambda sys, p, j, c, s: call(p, j, c, s)

    return port


wearer_force = _port("human", "F_H (N) at cuff c, driven by joint j, from its CuffSignals.")
desired_force = _port("desired_force", "F_ds (N) at cuff c from its CuffSignals.")
sensor_force = _port("force_sensor", "F_ms (N), the reading at cuff c, from SensorSignals.")
intent = _port("scenario", "(theta_ds, omega_ds) of joint j from its IntentSignals.")
control_law = _port("controller", "(u_C (N m), rate of the law's state) of joint j from "
                    "its JointSignals.")
