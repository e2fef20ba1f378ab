"""Frozen parameter dataclasses: the validated content of a model file.

Every physical number of a simulation lives here and nowhere else; the classes are
built only by :func:`exoarm.model.schema.build_model` from a TOML mapping, and are
immutable. Vectors are tuples with one entry per joint (joint 1 first). A model turns
back into its model-file mapping with :meth:`Model.to_mapping`, which is what overrides
and worker processes start from.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from exoarm.model.control_loop import ControlLoop

Vec3 = tuple[float, float, float]
Value = float | tuple[float, ...]


@dataclass(frozen=True)
class DHRow:
    """One row of a standard Denavit-Hartenberg table, Eq. (1).

    ``A = Rot(z, theta + offset) Trans(0, 0, d) Rot(x, alpha) Trans(a, 0, 0)``.

    Attributes
    ----------
    a : float
        Link length along x_i, m.
    alpha : float
        Link twist about x_i, rad.
    d : float
        Link offset along z_{i-1}, m.
    offset : float
        Constant added to the joint angle, rad (the whole angle for a fixed row).
    fixed : bool
        True for a row with no joint (e.g. row "4-2" of the paper's Table 1).
    """

    a: float
    alpha: float
    d: float
    offset: float
    fixed: bool = False


@dataclass(frozen=True)
class PointMass:
    """A point mass carried by a link.

    Attributes
    ----------
    link : int
        Link number, 1..n (link k moves with joints 1..k).
    mass : float
        Mass, kg (> 0).
    position : Vec3
        Position in the link's D-H frame k, m.
    """

    link: int
    mass: float
    position: Vec3


@dataclass(frozen=True)
class Arm:
    """Kinematic chain and inertial data.

    Attributes
    ----------
    dh : tuple of DHRow
        D-H table, base to tip; rows with ``fixed`` add no joint.
    gravity : Vec3
        Gravitational acceleration in the base frame, m/s^2.
    masses : tuple of PointMass
        Point masses on the links.
    link_inertia : tuple of float
        Joint-space link inertias I_L (diagonal), kg m^2.
    motor_inertia : tuple of float
        Joint-space motor inertias I_M (diagonal), kg m^2.
    friction : tuple of float
        Viscous joint friction b_i of Eq. (4), N m s/rad.
    """

    dh: tuple[DHRow, ...]
    gravity: Vec3
    masses: tuple[PointMass, ...]
    link_inertia: tuple[float, ...]
    motor_inertia: tuple[float, ...]
    friction: tuple[float, ...]

    @property
    def n_joints(self) -> int:
        """Number of revolute joints."""
        return sum(not r.fixed for r in self.dh)


@dataclass(frozen=True)
class Motors:
    """Permanent-magnet DC motors with gearboxes, one per joint (Eq. 13 to 16).

    Attributes
    ----------
    kt : tuple of float
        Torque constants, N m/A.
    ke : tuple of float
        Back-EMF constants, V s/rad.
    Ra : tuple of float
        Armature resistances, ohm.
    mu : tuple of float
        Gear ratios (motor speed / joint speed).
    Umax : tuple of float
        Supply voltages, V.
    La : tuple of float
        Armature inductances, H; 0 gives the static law Eq. (16), > 0 makes the
        armature current a state of Eq. (15).
    """

    kt: tuple[float, ...]
    ke: tuple[float, ...]
    Ra: tuple[float, ...]
    mu: tuple[float, ...]
    Umax: tuple[float, ...]
    La: tuple[float, ...]

    @property
    def stall_torque(self) -> tuple[float, ...]:
        """Stall torques s_i = mu U_max k_t / R_a of Eq. (13), N m."""
        return tuple(m * u * k / r for m, u, k, r in
                     zip(self.mu, self.Umax, self.kt, self.Ra, strict=True))


@dataclass(frozen=True)
class Component:
    """A selected component: its type and the values of its declared parameters.

    Parameters are read as attributes (``model.controller.H1``) or from :attr:`params`.
    Per-joint values are tuples, one entry per joint.

    Attributes
    ----------
    type : str
        The type name (``"hybrid"``); see :mod:`exoarm.model.components`.
    values : tuple of (str, value)
        Parameter name and value, in the type's declared order.
    """

    type: str
    values: tuple[tuple[str, Value], ...] = ()

    @property
    def params(self) -> dict[str, Value]:
        """Parameter name -> value."""
        return dict(self.values)

    def __getattr__(self, name: str) -> Value:
        fields = object.__getattribute__(self, "__dict__")  # empty while unpickling
        for key, value in fields.get("values", ()):
            if key == name:
                return value
        raise AttributeError(f"{fields.get('type', 'component')!r} has no parameter {name!r}")


@dataclass(frozen=True)
class Cuff:
    """A cuff where the wearer's force acts and is measured (Eq. 5 to 7, 10, 11).

    The geometry belongs to the device; ``wearer`` holds this cuff's parameters of the
    wearer model (``[human] type``), e.g. K, B, Fmax and lever for ``cuff-springs``,
    also readable as attributes (``cuff.K``).

    Attributes
    ----------
    link : int
        Link carrying the cuff, 1..n.
    position : Vec3
        Point of application in the link's D-H frame, m.
    axis : Vec3
        Unit direction of the force in the link's D-H frame.
    joint : int
        Joint whose angle and speed errors drive the cuff, 1..n.
    wearer : tuple of (str, float)
        The wearer model's parameters at this cuff.
    """

    link: int
    position: Vec3
    axis: Vec3
    joint: int
    wearer: tuple[tuple[str, float], ...] = ()

    def __getattr__(self, name: str) -> float:
        for key, value in object.__getattribute__(self, "__dict__").get("wearer", ()):
            if key == name:
                return value
        raise AttributeError(f"cuff has no parameter {name!r}")


@dataclass(frozen=True)
class Disturbance:
    """Measurement disturbance ``F_d(t) = offset + amplitude sin(frequency t + phase)``.

    Attributes
    ----------
    amplitude : float
        N.
    frequency : float
        rad/s.
    phase : float
        rad.
    offset : float
        N.
    """

    amplitude: float
    frequency: float
    phase: float
    offset: float


@dataclass(frozen=True)
class Scenario:
    """The run: the wearer's intent (a component), initial state, duration and stages.

    Attributes
    ----------
    intent : Component
        The wearer's intended motion theta_ds(t), omega_ds(t) (``[scenario] type``);
        its parameters are also readable as attributes (``scenario.theta_ds``).
    theta0, omega0 : tuple of float
        Initial joint angles (rad) and speeds (rad/s), Eq. (18).
    T : float
        Final time, s.
    t_switch : float
        Time the controller and motors start (stage 2), s; 0 means from the start,
        T means never (a passive arm when ``before_switch`` is ``"open"``).
    before_switch : str
        What the motors do before ``t_switch``: ``"open"`` (no current, no torque) or
        ``"shorted"`` (zero voltage; back-EMF brakes the joints).
    """

    intent: Component
    theta0: tuple[float, ...]
    omega0: tuple[float, ...]
    T: float
    t_switch: float
    before_switch: str

    def __getattr__(self, name: str) -> Value:
        intent = object.__getattribute__(self, "__dict__").get("intent")
        if intent is None:
            raise AttributeError(name)
        return getattr(intent, name)


@dataclass(frozen=True)
class Solver:
    """Integrator settings.

    Attributes
    ----------
    method : str
        Runge-Kutta method: ``"dopri5"`` (ode45's Dormand-Prince 5(4)), ``"bs23"``
        (ode23's Bogacki-Shampine 3(2)) or ``"rk4"``.
    step_control : str
        ``"adaptive"`` (MATLAB's error control; methods with an error estimate) or
        ``"fixed"`` (``substeps`` equal steps per output interval).
    rtol, atol : float
        Relative and absolute tolerances of adaptive steps (ode45 defaults 1e-3, 1e-6).
    dt : float
        Output sample interval, s; metrics are computed on this grid.
    substeps : int
        Fixed steps per output interval (``step_control = "fixed"``).
    max_steps : int
        Step budget; exceeding it stops the run with an error.
    refine : int
        If > 0, metrics are also accumulated at ode45's own output points
        (``refine`` points per accepted step, ode45's default is 4).
    """

    method: str
    step_control: str
    rtol: float
    atol: float
    dt: float
    substeps: int
    max_steps: int
    refine: int


@dataclass(frozen=True)
class Model:
    """A complete, validated exoskeleton-and-wearer model.

    Build with :func:`exoarm.load_model`; derive variants with :meth:`with_overrides`.
    Dynamics queries (M, C, G, frames, cuff Jacobians) are functions of a model in
    :mod:`exoarm.dynamics`.

    Attributes
    ----------
    name, description, reference : str
        From the ``[model]`` table (``reference`` is its ``source`` key).
    plugins : tuple of str
        Python files that define the model's own component types (absolute paths),
        imported before the model is validated.
    arm, variant, motors, cuffs, human, controller, desired_force, force_sensor,
    disturbance, scenario, solver
        The sections of the model file; ``variant`` is the arm dynamics type.
    control_loop : ControlLoop
        The sampled loop and its sensors (:mod:`exoarm.model.control_loop`); continuous
        time with exact measurements by default.
    uncertainty : tuple of Uncertainty
        The ``[[uncertainty]]`` entries (:mod:`exoarm.model.uncertainty`).
    """

    name: str
    description: str
    reference: str
    plugins: tuple[str, ...]
    arm: Arm
    variant: str
    motors: Motors
    human: Component
    cuffs: tuple[Cuff, ...]
    controller: Component
    desired_force: Component
    force_sensor: Component
    disturbance: Disturbance
    scenario: Scenario
    solver: Solver
    control_loop: ControlLoop = ControlLoop()
    uncertainty: tuple[Any, ...] = ()

    @property
    def n_joints(self) -> int:
        """Number of revolute joints."""
        return self.arm.n_joints

    def with_overrides(self, overrides: Mapping[str, Any]) -> Model:
        """Return a new, re-validated model with fields replaced.

        Parameters
        ----------
        overrides : mapping
            Field path (as in the model file, e.g. ``"controller.H1"``,
            ``"cuffs.3.axis"``; list indices count from 1) to new value.
        """
        from exoarm.model.load import apply_overrides
        from exoarm.model.schema import build_model

        if not overrides:
            return self
        # to_mapping builds new tables of immutable values: nothing to copy
        return build_model(apply_overrides(self.to_mapping(), overrides, fresh=True),
                           origin=self.name)

    def to_mapping(self) -> dict[str, Any]:
        """The model as a complete model-file mapping (every default written out):
        ``build_model(model.to_mapping())`` gives the same model."""
        arm = self.arm

        def comp(c: Component, **extra: Any) -> dict[str, Any]:
            return {"type": c.type, **{k: _plain(v) for k, v in c.values}, **extra}

        sc = self.scenario
        so = self.solver
        extra = {"uncertainty": [_entry(u) for u in self.uncertainty]} if self.uncertainty \
            else {}
        if self.control_loop.to_mapping():
            extra["control_loop"] = self.control_loop.to_mapping()
        return {
            "model": {"name": self.name, "description": self.description,
                      "source": self.reference, "components": list(self.plugins)},
            "arm": {"gravity": list(arm.gravity),
                    "dh": [{"a": r.a, "alpha": r.alpha, "d": r.d, "offset": r.offset,
                            "fixed": r.fixed} for r in arm.dh],
                    "link_inertia": list(arm.link_inertia),
                    "motor_inertia": list(arm.motor_inertia), "friction": list(arm.friction)},
            "masses": [{"link": m.link, "mass": m.mass, "position": list(m.position)}
                       for m in arm.masses],
            "dynamics": {"variant": self.variant},
            "motors": {k: list(getattr(self.motors, k))
                       for k in ("kt", "ke", "Ra", "mu", "Umax", "La")},
            "human": comp(self.human),
            "cuffs": [{"link": c.link, "position": list(c.position), "axis": list(c.axis),
                       "joint": c.joint, **dict(c.wearer)} for c in self.cuffs],
            "controller": comp(self.controller),
            "desired_force": comp(self.desired_force),
            "force_sensor": comp(self.force_sensor),
            "disturbance": {"amplitude": self.disturbance.amplitude,
                            "frequency": self.disturbance.frequency,
                            "phase": self.disturbance.phase, "offset": self.disturbance.offset},
            "scenario": comp(sc.intent, theta0=list(sc.theta0), omega0=list(sc.omega0), T=sc.T,
                             t_switch=sc.t_switch, before_switch=sc.before_switch),
            "solver": {"method": so.method, "step_control": so.step_control, "rtol": so.rtol,
                       "atol": so.atol, "dt": so.dt, "substeps": so.substeps,
                       "max_steps": so.max_steps, "refine": so.refine},
            **extra,
        }


def _entry(u: Any) -> dict[str, Any]:
    from exoarm.model.uncertainty import DISTRIBUTIONS

    out = {"path": u.path, "distribution": u.distribution,
           DISTRIBUTIONS[u.distribution]: u.width, "relative": u.relative}
    if u.bounds is not None:
        out["bounds"] = list(u.bounds)
    return out


def _plain(v: Value) -> Any:
    return list(v) if isinstance(v, tuple) else v
