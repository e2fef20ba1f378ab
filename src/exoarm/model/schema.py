"""Validation of a model-file mapping into a :class:`~exoarm.model.params.Model`.

Every check raises :class:`~exoarm.errors.ModelError` with one line of the form
``"<origin>: <field path>: <what is wrong>"``. Field paths are the ``--set`` paths;
list entries are numbered from 1 (``cuffs.3.K``), as links and joints are in the paper.
Component sections (controller, wearer, desired force, force sensor, scenario) are
validated against the declarations of their selected type; the arm dynamics and the
integrator are selected by name (:mod:`exoarm.model.components`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import fields
from pathlib import Path
from typing import Any

from exoarm.errors import ModelError
from exoarm.layout import MAX_CUFFS, MAX_JOINTS, MAX_MASSES, MAX_ROWS
from exoarm.model import components
from exoarm.model.components import ComponentSpec
from exoarm.model.control_loop import KEYS as CONTROL_LOOP_KEYS
from exoarm.model.control_loop import parse_control_loop
from exoarm.model.params import (
    Arm,
    Component,
    Cuff,
    DHRow,
    Disturbance,
    Model,
    Motors,
    PointMass,
    Scenario,
    Solver,
)

BEFORE_SWITCH = ("open", "shorted")
STEP_CONTROLS = ("adaptive", "fixed")
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}

# Keys of the sections that are not component parameters.
FIXED_KEYS = {
    "model": {"name", "description", "source", "components"},
    "arm": {"gravity", "dh", "link_inertia", "motor_inertia", "friction"},
    "dynamics": {"variant"},
    "motors": {"kt", "ke", "Ra", "mu", "Umax", "La"},
    "human": {"type"},
    "controller": {"type"},
    "desired_force": {"type"},
    "force_sensor": {"type"},
    "disturbance": {"amplitude", "frequency", "phase", "offset"},
    "scenario": {"type", "theta0", "omega0", "T", "t_switch", "before_switch"},
    "solver": {"method", "step_control", "rtol", "atol", "dt", "substeps", "max_steps",
               "refine"},
    "control_loop": set(CONTROL_LOOP_KEYS),
}
ARRAYS = {"masses", "cuffs", "uncertainty"}
DH_KEYS = {"a", "alpha", "d", "offset", "fixed"}
MASS_KEYS = {"link", "mass", "position"}
CUFF_KEYS = {"link", "position", "axis", "joint"}
SOLVER_DEFAULTS = {"rtol": 1e-3, "atol": 1e-6, "dt": 1e-3, "substeps": 10,
                   "max_steps": 5_000_000, "refine": 0}
# Fields of earlier model files that now live elsewhere: path -> where.
MOVED = {"controller.a": "desired_force.a", "controller.b": "desired_force.b",
         "controller.c": "desired_force.c", "controller.P1": "force_sensor.P1",
         "controller.P2": "force_sensor.P2"}
_PI_RE = re.compile(r"^\s*([+-]?\s*\d*\.?\d*)\s*\*?\s*pi\s*(?:/\s*(\d+\.?\d*))?\s*$")


def _written(value: Any) -> str:
    """A value as a model file writes it (TOML's true and false, not Python's)."""
    return str(value).lower() if isinstance(value, bool) else repr(value)


class Checker:
    """Validators that raise one-line errors starting with the origin (file name)."""

    def __init__(self, origin: str) -> None:
        self.origin = origin

    def fail(self, path: str, problem: str) -> ModelError:
        return ModelError(f"{self.origin}: {path}: {problem}")

    def table(self, raw: Any, path: str, keys: set[str] | None) -> Mapping[str, Any]:
        if not isinstance(raw, Mapping):
            raise self.fail(path, f"expected a table, got {type(raw).__name__}")
        if keys is not None:
            unknown = sorted(set(raw) - keys)
            if unknown:
                where = f"{path}.{unknown[0]}" if path else unknown[0]
                if where in MOVED:
                    raise self.fail(where, f"moved: write it as {MOVED[where]}")
                raise self.fail(where, f"unknown key (allowed: {', '.join(sorted(keys))})")
        return raw

    def require(self, raw: Mapping[str, Any], key: str, path: str) -> Any:
        if key not in raw:
            raise self.fail(f"{path}.{key}" if path else key, "missing")
        return raw[key]

    def number(self, value: Any, path: str, *, angle: bool = False) -> float:
        if isinstance(value, bool):
            raise self.fail(path, f"expected a number, got {_written(value)}")
        if angle and isinstance(value, str):
            value = self._parse_pi(value, path)
        if not isinstance(value, int | float):
            raise self.fail(path, f"expected a number, got {value!r}")
        x = float(value)
        if not math.isfinite(x):
            raise self.fail(path, f"must be finite, got {value!r}")
        return x

    def _parse_pi(self, text: str, path: str) -> float:
        m = _PI_RE.match(text)
        wrong = self.fail(path, "expected a number or a multiple of pi like '-pi/2', "
                          f"got {text!r}")
        if not m:
            raise wrong
        coef = m.group(1).replace(" ", "")
        try:
            k = 1.0 if coef in ("", "+") else -1.0 if coef == "-" else float(coef)
            divisor = float(m.group(2)) if m.group(2) else 1.0
        except ValueError:  # a sign or a point without digits ("-.pi")
            raise wrong from None
        if divisor == 0.0:
            raise self.fail(path, f"divides pi by zero: {text!r}")
        return k * math.pi / divisor

    def positive(self, value: Any, path: str) -> float:
        x = self.number(value, path)
        if x <= 0.0:
            raise self.fail(path, f"must be > 0, got {x:g}")
        return x

    def nonnegative(self, value: Any, path: str) -> float:
        x = self.number(value, path)
        if x < 0.0:
            raise self.fail(path, f"must be >= 0, got {x:g}")
        return x

    def checked(self, value: Any, path: str, check: str) -> float:
        """A number passing one of ``components.CHECKS``."""
        if check == "number":
            return self.number(value, path)
        if check == "positive":
            return self.positive(value, path)
        if check == "nonnegative":
            return self.nonnegative(value, path)
        raise KeyError(check)

    def integer(self, value: Any, path: str, lo: int, hi: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(path, f"expected an integer, got {_written(value)}")
        if not lo <= value <= hi:
            raise self.fail(path, f"must be in {lo}..{hi}, got {value}")
        return value

    def choice(self, value: Any, path: str, options: tuple[str, ...]) -> str:
        if value not in options:
            raise self.fail(path, f"must be one of {', '.join(options)}, got {value!r}")
        return value

    def vector(self, value: Any, path: str, n: int, check: str = "number",
               what: str = "joint") -> tuple[float, ...]:
        if isinstance(value, int | float) and not isinstance(value, bool):
            value = [value] * n  # a scalar stands for the same value at every joint
        if not isinstance(value, list | tuple):
            raise self.fail(path, f"expected a list of {n} numbers, got {value!r}")
        if len(value) != n:
            raise self.fail(path, f"expected {n} values (one per {what}), got {len(value)}")
        if all(type(v) is float and _PASSES[check](v) for v in value):
            return tuple(value)  # what the checks below return, without their paths
        return tuple(self.checked(v, f"{path}.{i + 1}", check) for i, v in enumerate(value))

    def vec3(self, value: Any, path: str) -> tuple[float, float, float]:
        if not isinstance(value, list | tuple):
            raise self.fail(path, f"expected a list of 3 numbers, got {value!r}")
        x = self.vector(value, path, 3, what="coordinate")
        return (x[0], x[1], x[2])

    def array_of_tables(self, value: Any, path: str, most: int) -> list[Mapping[str, Any]]:
        if not isinstance(value, list):
            raise self.fail(path, "expected an array of tables")
        if len(value) > most:
            raise self.fail(path, f"at most {most} entries are supported, got {len(value)}")
        return value


# Whether a float passes a check (NaN and the infinities pass none), as Checker.checked
# decides it; a value that does not goes through Checker.checked for its message.
_PASSES: dict[str, Callable[[float], bool]] = {
    "number": math.isfinite,
    "positive": lambda x: math.isfinite(x) and x > 0.0,
    "nonnegative": lambda x: math.isfinite(x) and x >= 0.0,
}


def param_value(ck: Checker, spec: ComponentSpec, name: str, value: Any, path: str,
                n_joints: int) -> float | tuple[float, ...]:
    """Validate one value of a declared parameter of ``spec`` (path: its field path)."""
    p = spec.param(name)
    if p is None:
        raise ck.fail(path, f"not a parameter of {spec.kind.replace('_', ' ')} type "
                      f"{spec.name!r}")
    if p.per == "joint":
        return ck.vector(value, path, n_joints, p.check)
    return ck.checked(value, path, p.check)


def _component(ck: Checker, kind: str, raw: Mapping[str, Any], n: int) -> Component:
    """The component selected in section ``raw`` and its non-per-cuff parameters."""
    section, key, default = components.KINDS[kind]
    spec = components.lookup(kind, raw.get(key, default), ck.origin, f"{section}.{key}")
    own = [p for p in spec.params if p.per != "cuff"]
    ck.table(raw, section, FIXED_KEYS[section] | {p.name for p in own})
    values = []
    for p in own:
        value = raw.get(p.name, p.default)
        if value is None:
            raise ck.fail(f"{section}.{p.name}", f"missing ({spec.name!r} needs it)")
        values.append((p.name, param_value(ck, spec, p.name, value, f"{section}.{p.name}", n)))
    return Component(spec.name, tuple(values))


MAX_NAME = 100


def _is_folder_name(text: str) -> bool:
    """Whether ``text`` names one folder: not empty, at most :data:`MAX_NAME`
    characters, no path separator, drive colon or control character, no leading dot."""
    return (bool(text.strip()) and not text.startswith(".") and len(text) <= MAX_NAME
            and not any(c in "/\\:" or ord(c) < 32 for c in text))


def _model_name(ck: Checker, value: Any) -> str:
    """The model's name: it names the default run folder (``runs/NAME``), so it must be
    one folder name, not a path."""
    if not _is_folder_name(_text(ck, value, "model.name")):
        raise ck.fail("model.name", f"must be a folder name (1 to {MAX_NAME} characters, no "
                      f"'/', '\\', ':' or control character, not starting with '.'), got "
                      f"{value!r}")
    return value


def _default_name(origin: str) -> str:
    """The file's name without ``.toml``, if that is a folder name, else ``"model"``."""
    stem = Path(origin).stem
    return stem if _is_folder_name(stem) else "model"


def _text(ck: Checker, value: Any, path: str) -> str:
    if not isinstance(value, str):
        raise ck.fail(path, f"expected a string, got {_written(value)}")
    return value


def build_model(raw: Mapping[str, Any], *, origin: str = "model") -> Model:
    """Validate a model mapping (parsed TOML) and build the frozen model.

    Component types named in the mapping must be registered: the built-in ones are
    when :mod:`exoarm` is imported, a file's own ones by
    :func:`exoarm.model.load.load_plugins` (which :func:`~exoarm.model.load.load_model`
    calls). Whether M(q) is positive definite needs the dynamics, so it is checked as
    the first step of every simulation instead.

    Parameters
    ----------
    raw : mapping
        The parsed model file, overrides already applied.
    origin : str
        Name used at the start of every error message (file or model name).

    Returns
    -------
    Model

    Raises
    ------
    ModelError
        On the first invalid field, naming it.
    """
    ck = Checker(origin)
    ck.table(raw, "", set(FIXED_KEYS) | ARRAYS)
    for name in FIXED_KEYS:
        if name in raw:
            ck.table(raw[name], name, None)
    meta = ck.table(raw.get("model", {}), "model", FIXED_KEYS["model"])
    plugins = meta.get("components", [])
    if not isinstance(plugins, list) or not all(isinstance(p, str) for p in plugins):
        raise ck.fail("model.components", "expected a list of Python file paths")

    arm_raw = ck.table(ck.require(raw, "arm", ""), "arm", FIXED_KEYS["arm"])
    rows = []
    for i, r in enumerate(ck.array_of_tables(ck.require(arm_raw, "dh", "arm"), "arm.dh",
                                             MAX_ROWS)):
        p = f"arm.dh.{i + 1}"
        r = ck.table(r, p, DH_KEYS)
        fixed = r.get("fixed", False)
        if not isinstance(fixed, bool):
            raise ck.fail(f"{p}.fixed", f"expected true or false, got {fixed!r}")
        rows.append(DHRow(a=ck.number(r.get("a", 0.0), f"{p}.a"),
                          alpha=ck.number(r.get("alpha", 0.0), f"{p}.alpha", angle=True),
                          d=ck.number(r.get("d", 0.0), f"{p}.d"),
                          offset=ck.number(r.get("offset", 0.0), f"{p}.offset", angle=True),
                          fixed=fixed))
    n = sum(not r.fixed for r in rows)
    if not 1 <= n <= MAX_JOINTS:
        raise ck.fail("arm.dh", f"needs 1 to {MAX_JOINTS} revolute (non-fixed) rows, got {n}")

    masses = []
    for i, m in enumerate(ck.array_of_tables(raw.get("masses", []), "masses", MAX_MASSES)):
        p = f"masses.{i + 1}"
        m = ck.table(m, p, MASS_KEYS)
        masses.append(PointMass(link=ck.integer(ck.require(m, "link", p), f"{p}.link", 1, n),
                                mass=ck.positive(ck.require(m, "mass", p), f"{p}.mass"),
                                position=ck.vec3(m.get("position", [0.0, 0.0, 0.0]),
                                                 f"{p}.position")))
    arm = Arm(dh=tuple(rows),
              gravity=ck.vec3(arm_raw.get("gravity", [0.0, 0.0, -9.81]), "arm.gravity"),
              masses=tuple(masses),
              link_inertia=ck.vector(arm_raw.get("link_inertia", 0.0), "arm.link_inertia", n,
                                     "nonnegative"),
              motor_inertia=ck.vector(arm_raw.get("motor_inertia", 0.0), "arm.motor_inertia", n,
                                      "nonnegative"),
              friction=ck.vector(arm_raw.get("friction", 0.0), "arm.friction", n, "nonnegative"))

    dyn = ck.table(raw.get("dynamics", {}), "dynamics", FIXED_KEYS["dynamics"])
    variant = components.lookup("dynamics", dyn.get("variant", components.KINDS["dynamics"][2]),
                                origin, "dynamics.variant").name

    mot = ck.table(ck.require(raw, "motors", ""), "motors", FIXED_KEYS["motors"])
    motors = Motors(kt=ck.vector(ck.require(mot, "kt", "motors"), "motors.kt", n, "positive"),
                    ke=ck.vector(ck.require(mot, "ke", "motors"), "motors.ke", n, "nonnegative"),
                    Ra=ck.vector(ck.require(mot, "Ra", "motors"), "motors.Ra", n, "positive"),
                    mu=ck.vector(ck.require(mot, "mu", "motors"), "motors.mu", n, "positive"),
                    Umax=ck.vector(ck.require(mot, "Umax", "motors"), "motors.Umax", n,
                                   "positive"),
                    La=ck.vector(mot.get("La", 0.0), "motors.La", n, "nonnegative"))

    human = _component(ck, "human", raw.get("human", {}), n)
    human_spec = components.lookup("human", human.type, origin, "human.type")
    per_cuff = [p for p in human_spec.params if p.per == "cuff"]
    cuffs = []
    for i, c in enumerate(ck.array_of_tables(raw.get("cuffs", []), "cuffs", MAX_CUFFS)):
        p = f"cuffs.{i + 1}"
        c = ck.table(c, p, CUFF_KEYS | {q.name for q in per_cuff})
        link = ck.require(c, "link", p)
        if isinstance(link, int) and not isinstance(link, bool) and not 1 <= link <= n:
            raise ck.fail(f"{p}.link", f"no link {link}: the arm has links 1..{n}")
        wearer = []
        for q in per_cuff:
            value = c.get(q.name, q.default)
            if value is None:
                raise ck.fail(f"{p}.{q.name}", f"missing (wearer model {human.type!r} "
                              "needs it at every cuff)")
            wearer.append((q.name, ck.checked(value, f"{p}.{q.name}", q.check)))
        cuffs.append(Cuff(link=ck.integer(link, f"{p}.link", 1, n),
                          position=ck.vec3(c.get("position", [0.0, 0.0, 0.0]), f"{p}.position"),
                          axis=_axis(ck, c.get("axis", "z"), f"{p}.axis"),
                          joint=ck.integer(c.get("joint", link), f"{p}.joint", 1, n),
                          wearer=tuple(wearer)))

    controller = _component(ck, "controller", ck.require(raw, "controller", ""), n)
    desired_force = _component(ck, "desired_force", raw.get("desired_force", {}), n)
    force_sensor = _component(ck, "force_sensor", raw.get("force_sensor", {}), n)

    dis = ck.table(raw.get("disturbance", {}), "disturbance", FIXED_KEYS["disturbance"])
    disturbance = Disturbance(**{k: ck.number(dis.get(k, 0.0), f"disturbance.{k}")
                                 for k in ("amplitude", "frequency", "phase", "offset")})

    sc = ck.require(raw, "scenario", "")
    intent = _component(ck, "scenario", ck.table(sc, "scenario", None), n)
    T = ck.positive(ck.require(sc, "T", "scenario"), "scenario.T")
    t_switch = ck.nonnegative(sc.get("t_switch", 0.0), "scenario.t_switch")
    if t_switch > T:
        raise ck.fail("scenario.t_switch", f"must be <= scenario.T = {T:g}, got {t_switch:g}")
    scenario = Scenario(
        intent=intent,
        theta0=ck.vector(sc.get("theta0", 0.0), "scenario.theta0", n),
        omega0=ck.vector(sc.get("omega0", 0.0), "scenario.omega0", n),
        T=T, t_switch=t_switch,
        before_switch=ck.choice(sc.get("before_switch", "open"), "scenario.before_switch",
                                BEFORE_SWITCH))

    so_raw = ck.table(raw.get("solver", {}), "solver", FIXED_KEYS["solver"])
    method = components.lookup("method", so_raw.get("method", components.KINDS["method"][2]),
                               origin, "solver.method")
    so = {**SOLVER_DEFAULTS, **method.settings, **so_raw}
    dt = ck.positive(so["dt"], "solver.dt")
    if dt > T:
        raise ck.fail("solver.dt", f"must be <= scenario.T = {T:g}, got {dt:g}")
    if abs(T / dt - round(T / dt)) > 1e-6 * (T / dt):
        raise ck.fail("solver.dt", f"must divide scenario.T = {T:g} into whole samples")
    solver = Solver(method=method.name,
                    step_control=ck.choice(so.get("step_control", "adaptive"),
                                           "solver.step_control", STEP_CONTROLS),
                    rtol=ck.positive(so["rtol"], "solver.rtol"),
                    atol=ck.positive(so["atol"], "solver.atol"),
                    dt=dt,
                    substeps=ck.integer(so["substeps"], "solver.substeps", 1, 100_000),
                    max_steps=ck.integer(so["max_steps"], "solver.max_steps", 1, 10**9),
                    refine=ck.integer(so["refine"], "solver.refine", 0, 16))

    if solver.rtol >= 1.0:
        raise ck.fail("solver.rtol", f"must be < 1 (a relative error of 100 % or more "
                      f"accepts any step), got {solver.rtol:g}")
    model = Model(name=_model_name(ck, meta.get("name", _default_name(origin))),
                  description=_text(ck, meta.get("description", ""), "model.description"),
                  reference=_text(ck, meta.get("source", ""), "model.source"),
                  plugins=tuple(plugins), arm=arm,
                  variant=variant, motors=motors, human=human, cuffs=tuple(cuffs),
                  controller=controller, desired_force=desired_force,
                  force_sensor=force_sensor, disturbance=disturbance, scenario=scenario,
                  solver=solver,
                  control_loop=parse_control_loop(ck, raw.get("control_loop", {}), T,
                                                  solver.max_steps))
    for kind, name in (("dynamics", variant), ("human", human.type),
                       ("controller", controller.type), ("desired_force", desired_force.type),
                       ("force_sensor", force_sensor.type), ("scenario", intent.type),
                       ("method", method.name)):
        spec = components.lookup(kind, name, origin, kind)
        problem = spec.check(model) if spec.check is not None else None
        if problem is not None:
            raise ck.fail(*problem)
    if raw.get("uncertainty"):
        from dataclasses import replace

        model = replace(model, uncertainty=_uncertainty(raw, model, origin))
    return model


def _uncertainty(raw: Mapping[str, Any], model: Model, origin: str) -> tuple[Any, ...]:
    """The ``[[uncertainty]]`` entries, each path checked against the model itself."""
    from exoarm.model.load import apply_overrides
    from exoarm.model.uncertainty import parse_uncertainty

    certain = {k: v for k, v in raw.items() if k != "uncertainty"}
    mapping = model.to_mapping()
    cl = model.control_loop
    if cl.discrete:  # the file leaves its defaults out; a sampled loop has every field
        mapping["control_loop"] = {f.name: getattr(cl, f.name) for f in fields(cl)}

    def lookup(path: str) -> Any:
        node: Any = mapping
        for part in path.split("."):
            node = node[int(part) - 1] if isinstance(node, list) else node[part]
        return node

    def accepts(path: str, value: float) -> str | None:
        try:
            build_model(apply_overrides(certain, {path: value}), origin=origin)
        except ModelError as exc:
            return str(exc).split(": ", 1)[-1]
        return None

    out = parse_uncertainty(raw["uncertainty"], origin, lookup, accepts)
    paths = [u.path for u in out]
    for k, p in enumerate(paths, 1):
        if p in paths[:k - 1]:
            raise ModelError(f"{origin}: uncertainty.{k}.path: {p!r} is uncertain twice")
    return out


def _axis(ck: Checker, axis: Any, path: str) -> tuple[float, float, float]:
    if isinstance(axis, str):
        if axis not in AXES:
            raise ck.fail(path, f"must be x, y, z or a 3-vector, got {axis!r}")
        return AXES[axis]
    v = ck.vec3(axis, path)
    norm = math.sqrt(sum(x * x for x in v))
    if norm == 0.0:
        raise ck.fail(path, "must not be the zero vector")
    if abs(norm - 1.0) <= 4e-16:  # already a unit vector: keep its bits
        return v
    return (v[0] / norm, v[1] / norm, v[2] / norm)
