"""Validation of a model-file mapping into a :class:`~exoarm.model.params.Model`.

Every check raises :class:`~exoarm.errors.ModelError` with one line of the form
``"<origin>: <field path>: <what is wrong>"``. Field paths are the ``--set`` paths;
list entries are numbered from 1 (``cuffs.3.K``), as links and joints are in the paper.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

from exoarm.errors import ModelError
from exoarm.model.params import (
    Arm,
    Controller,
    Cuff,
    DHRow,
    Disturbance,
    Model,
    Motors,
    PointMass,
    Scenario,
    Solver,
)

MAX_JOINTS = 7
MAX_ROWS = 14
MAX_CUFFS = 8
MAX_MASSES = 16

VARIANTS = ("paper", "rigid-body")
METHODS = ("dopri5", "rk4")
BEFORE_SWITCH = ("open", "shorted")
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}

SECTIONS = {
    "model": {"name", "description", "source"},
    "arm": {"gravity", "dh", "link_inertia", "motor_inertia", "friction"},
    "masses": None,
    "dynamics": {"variant"},
    "motors": {"kt", "ke", "Ra", "mu", "Umax", "La"},
    "cuffs": None,
    "controller": {"H1", "H2", "a", "b", "c", "P1", "P2"},
    "disturbance": {"amplitude", "frequency", "phase", "offset"},
    "scenario": {"theta_ds", "omega_ds", "theta0", "omega0", "T", "t_switch", "before_switch"},
    "solver": {"method", "rtol", "atol", "dt", "substeps", "max_steps", "refine"},
}
DH_KEYS = {"a", "alpha", "d", "offset", "fixed"}
MASS_KEYS = {"link", "mass", "position"}
CUFF_KEYS = {"link", "position", "axis", "joint", "lever", "K", "B", "Fmax"}
SOLVER_DEFAULTS = {
    "method": "dopri5",
    "rtol": 1e-3,
    "atol": 1e-6,
    "dt": 1e-3,
    "substeps": 10,
    "max_steps": 5_000_000,
    "refine": 0,
}
_PI_RE = re.compile(r"^\s*([+-]?\s*\d*\.?\d*)\s*\*?\s*pi\s*(?:/\s*(\d+\.?\d*))?\s*$")


class _Checker:
    """Collects the origin (file name) so every message starts the same way."""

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
                raise self.fail(f"{path}.{unknown[0]}" if path else unknown[0],
                                f"unknown key (allowed: {', '.join(sorted(keys))})")
        return raw

    def require(self, raw: Mapping[str, Any], key: str, path: str) -> Any:
        if key not in raw:
            raise self.fail(f"{path}.{key}", "missing")
        return raw[key]

    def number(self, value: Any, path: str, *, angle: bool = False) -> float:
        if isinstance(value, bool):
            raise self.fail(path, f"expected a number, got {value!r}")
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
        if not m:
            raise self.fail(path, "expected a number or a multiple of pi like '-pi/2', "
                            f"got {text!r}")
        coef = m.group(1).replace(" ", "")
        k = 1.0 if coef in ("", "+") else -1.0 if coef == "-" else float(coef)
        return k * math.pi / (float(m.group(2)) if m.group(2) else 1.0)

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

    def integer(self, value: Any, path: str, lo: int, hi: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(path, f"expected an integer, got {value!r}")
        if not lo <= value <= hi:
            raise self.fail(path, f"must be in {lo}..{hi}, got {value}")
        return value

    def choice(self, value: Any, path: str, options: tuple[str, ...]) -> str:
        if value not in options:
            raise self.fail(path, f"must be one of {', '.join(options)}, got {value!r}")
        return value

    def vector(self, value: Any, path: str, n: int, kind: str = "number") -> tuple[float, ...]:
        if isinstance(value, int | float) and not isinstance(value, bool):
            value = [value] * n  # a scalar stands for the same value at every joint
        if not isinstance(value, list | tuple):
            raise self.fail(path, f"expected a list of {n} numbers, got {value!r}")
        if len(value) != n:
            raise self.fail(path, f"expected {n} values (one per joint), got {len(value)}")
        check = {"number": self.number, "positive": self.positive,
                 "nonnegative": self.nonnegative}[kind]
        return tuple(check(v, f"{path}.{i + 1}") for i, v in enumerate(value))

    def vec3(self, value: Any, path: str) -> tuple[float, float, float]:
        x = self.vector(value, path, 3) if isinstance(value, list | tuple) else None
        if x is None:
            raise self.fail(path, f"expected a list of 3 numbers, got {value!r}")
        return (x[0], x[1], x[2])

    def array_of_tables(self, value: Any, path: str, most: int) -> list[Mapping[str, Any]]:
        if not isinstance(value, list):
            raise self.fail(path, "expected an array of tables")
        if len(value) > most:
            raise self.fail(path, f"at most {most} entries are supported, got {len(value)}")
        return value


def check_controller_value(origin: str, path: str, value: Any) -> float:
    """Validate a new value of one controller field (``"controller.H1"``, ...) exactly as
    :func:`build_model` does: a finite number. For batches that vary only gains."""
    return _Checker(origin).number(value, path)


def build_model(raw: Mapping[str, Any], *, origin: str = "model",
                check_inertia: bool = True) -> Model:
    """Validate a model mapping (parsed TOML) and build the frozen model.

    Parameters
    ----------
    raw : mapping
        The parsed model file, overrides already applied.
    origin : str
        Name used at the start of every error message (file or model name).
    check_inertia : bool
        Check that M(q) is positive definite (at theta0 and 32 random angles). Callers
        that change only fields M does not depend on may skip it.

    Returns
    -------
    Model

    Raises
    ------
    ModelError
        On the first invalid field, naming it.
    """
    ck = _Checker(origin)
    ck.table(raw, "", set(SECTIONS))
    for name, keys in SECTIONS.items():
        if name in raw and keys is not None:
            ck.table(raw[name], name, keys)
    meta = raw.get("model", {})

    arm_raw = ck.table(ck.require(raw, "arm", ""), "arm", SECTIONS["arm"])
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

    variant = ck.choice(raw.get("dynamics", {}).get("variant", "rigid-body"),
                        "dynamics.variant", VARIANTS)
    if variant == "paper":
        _check_paper_variant(ck, arm)

    mot = ck.table(ck.require(raw, "motors", ""), "motors", SECTIONS["motors"])
    motors = Motors(kt=ck.vector(ck.require(mot, "kt", "motors"), "motors.kt", n, "positive"),
                    ke=ck.vector(ck.require(mot, "ke", "motors"), "motors.ke", n, "nonnegative"),
                    Ra=ck.vector(ck.require(mot, "Ra", "motors"), "motors.Ra", n, "positive"),
                    mu=ck.vector(ck.require(mot, "mu", "motors"), "motors.mu", n, "positive"),
                    Umax=ck.vector(ck.require(mot, "Umax", "motors"), "motors.Umax", n,
                                   "positive"),
                    La=ck.vector(mot.get("La", 0.0), "motors.La", n, "nonnegative"))

    cuffs = []
    for i, c in enumerate(ck.array_of_tables(raw.get("cuffs", []), "cuffs", MAX_CUFFS)):
        p = f"cuffs.{i + 1}"
        c = ck.table(c, p, CUFF_KEYS)
        link = ck.require(c, "link", p)
        if isinstance(link, int) and not isinstance(link, bool) and not 1 <= link <= n:
            raise ck.fail(f"{p}.link", f"no link {link}: the arm has links 1..{n}")
        axis = c.get("axis", "z")
        if isinstance(axis, str):
            if axis not in AXES:
                raise ck.fail(f"{p}.axis", f"must be x, y, z or a 3-vector, got {axis!r}")
            axis_v = AXES[axis]
        else:
            axis_v = ck.vec3(axis, f"{p}.axis")
            norm = math.sqrt(sum(v * v for v in axis_v))
            if norm == 0.0:
                raise ck.fail(f"{p}.axis", "must not be the zero vector")
            axis_v = (axis_v[0] / norm, axis_v[1] / norm, axis_v[2] / norm)
        cuffs.append(Cuff(link=ck.integer(link, f"{p}.link", 1, n),
                          position=ck.vec3(c.get("position", [0.0, 0.0, 0.0]), f"{p}.position"),
                          axis=axis_v,
                          joint=ck.integer(c.get("joint", link), f"{p}.joint", 1, n),
                          lever=ck.number(ck.require(c, "lever", p), f"{p}.lever"),
                          K=ck.nonnegative(ck.require(c, "K", p), f"{p}.K"),
                          B=ck.nonnegative(ck.require(c, "B", p), f"{p}.B"),
                          Fmax=ck.positive(ck.require(c, "Fmax", p), f"{p}.Fmax")))

    con = ck.table(ck.require(raw, "controller", ""), "controller", SECTIONS["controller"])
    controller = Controller(**{k: ck.number(ck.require(con, k, "controller"), f"controller.{k}")
                               for k in ("H1", "H2", "a", "b", "c", "P1", "P2")})

    dis = ck.table(raw.get("disturbance", {}), "disturbance", SECTIONS["disturbance"])
    disturbance = Disturbance(**{k: ck.number(dis.get(k, 0.0), f"disturbance.{k}")
                                 for k in ("amplitude", "frequency", "phase", "offset")})

    sc = ck.table(ck.require(raw, "scenario", ""), "scenario", SECTIONS["scenario"])
    T = ck.positive(ck.require(sc, "T", "scenario"), "scenario.T")
    t_switch = ck.nonnegative(sc.get("t_switch", 0.0), "scenario.t_switch")
    if t_switch > T:
        raise ck.fail("scenario.t_switch", f"must be <= scenario.T = {T:g}, got {t_switch:g}")
    scenario = Scenario(
        theta_ds=ck.vector(ck.require(sc, "theta_ds", "scenario"), "scenario.theta_ds", n),
        omega_ds=ck.vector(sc.get("omega_ds", 0.0), "scenario.omega_ds", n),
        theta0=ck.vector(sc.get("theta0", 0.0), "scenario.theta0", n),
        omega0=ck.vector(sc.get("omega0", 0.0), "scenario.omega0", n),
        T=T, t_switch=t_switch,
        before_switch=ck.choice(sc.get("before_switch", "open"), "scenario.before_switch",
                                BEFORE_SWITCH))

    so = {**SOLVER_DEFAULTS, **ck.table(raw.get("solver", {}), "solver", SECTIONS["solver"])}
    dt = ck.positive(so["dt"], "solver.dt")
    if dt > T:
        raise ck.fail("solver.dt", f"must be <= scenario.T = {T:g}, got {dt:g}")
    if abs(T / dt - round(T / dt)) > 1e-6 * (T / dt):
        raise ck.fail("solver.dt", f"must divide scenario.T = {T:g} into whole samples")
    solver = Solver(method=ck.choice(so["method"], "solver.method", METHODS),
                    rtol=ck.positive(so["rtol"], "solver.rtol"),
                    atol=ck.positive(so["atol"], "solver.atol"),
                    dt=dt,
                    substeps=ck.integer(so["substeps"], "solver.substeps", 1, 100_000),
                    max_steps=ck.integer(so["max_steps"], "solver.max_steps", 1, 10**9),
                    refine=ck.integer(so["refine"], "solver.refine", 0, 16))

    model = Model(name=str(meta.get("name", origin)), description=str(meta.get("description", "")),
                  arm=arm, variant=variant, motors=motors, cuffs=tuple(cuffs),
                  controller=controller, disturbance=disturbance, scenario=scenario,
                  solver=solver, source=raw)
    if check_inertia:
        _check_positive_definite(ck, model)
    return model


def _check_paper_variant(ck: _Checker, arm: Arm) -> None:
    """The printed Eq. (20) to (22) only describe the paper's 4-DOF arm."""
    if arm.n_joints != 4:
        raise ck.fail("dynamics.variant", f"'paper' needs the paper's 4-joint arm, "
                      f"this arm has {arm.n_joints} joints")
    links = sorted(m.link for m in arm.masses)
    if links != [2, 3, 4] or any(m.position != (0.0, 0.0, 0.0) for m in arm.masses):
        raise ck.fail("dynamics.variant", "'paper' needs point masses on links 2, 3, 4 at "
                      "their frame origins (the distal ends), as Eq. (20) to (22) assume")
    gx, gy, gz = arm.gravity
    if gx != 0.0 or gy != 0.0 or gz >= 0.0:
        raise ck.fail("dynamics.variant", "'paper' needs gravity along -z of the base frame")


def _check_positive_definite(ck: _Checker, model: Model) -> None:
    """M(q) must be positive definite: checked at theta0 and at 32 seeded random angles."""
    rng = np.random.default_rng(12345)
    n = model.n_joints
    samples = [np.array(model.scenario.theta0)] + [rng.uniform(-np.pi, np.pi, n)
                                                     for _ in range(32)]
    from exoarm.physics.evaluate import mass_matrices

    for q, M in zip(samples, mass_matrices(model, samples), strict=True):
        if not np.all(np.isfinite(M)) or np.linalg.eigvalsh(0.5 * (M + M.T))[0] <= 0.0:
            raise ck.fail("arm", "the inertia matrix M(q) is not positive definite at "
                          f"q = {np.array2string(q, precision=3)} rad (add link or motor "
                          "inertia, or masses that move with every joint)")
