"""Frozen parameter dataclasses: the validated content of a model file.

Every physical number of a simulation lives here and nowhere else; the classes are
built only by :func:`exoarm.model.schema.build_model` from a TOML mapping, and are
immutable. Vectors are tuples with one entry per joint (joint 1 first).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

Vec3 = tuple[float, float, float]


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
    def stall_torque(self) -> np.ndarray:
        """Maximum allowed (stall) torques s_i = mu U_max k_t / R_a of Eq. (13), N m."""
        return np.array(self.mu) * np.array(self.Umax) * np.array(self.kt) / np.array(self.Ra)


@dataclass(frozen=True)
class Cuff:
    """A cuff where the wearer's force acts and is measured (Eq. 5 to 7, 10, 11).

    Attributes
    ----------
    link : int
        Link carrying the cuff, 1..n.
    position : Vec3
        Point of application in the link's D-H frame, m.
    axis : Vec3
        Unit direction of the force in the link's D-H frame.
    joint : int
        Joint whose angle and speed errors drive the cuff's spring-damper, 1..n.
    lever : float
        Lever l_i between the force line and the joint axis, m.
    K : float
        Stiffness of the wearer's virtual spring, N/m.
    B : float
        Damping of the wearer's virtual damper, N s/m.
    Fmax : float
        Saturation force F_max,i, N (> 0).
    """

    link: int
    position: Vec3
    axis: Vec3
    joint: int
    lever: float
    K: float
    B: float
    Fmax: float


@dataclass(frozen=True)
class Controller:
    """Feedback hybrid force/position controller, Eq. (8) and (12).

    Attributes
    ----------
    H1 : float
        Force-feedback gain (dimensionless).
    H2 : float
        Position gain, N m/rad.
    a : float
        Desired-force speed coefficient, N s/rad.
    b : float
        Desired-force angle coefficient, N/rad.
    c : float
        Desired-force gravity coefficient (Table 2 prints N; it multiplies G_i, N m).
    P1 : float
        Weight of the disturbance in the measured force, Eq. (10).
    P2 : float
        Weight of the wearer's force in the measured force, Eq. (10).
    """

    H1: float
    H2: float
    a: float
    b: float
    c: float
    P1: float
    P2: float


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
    """The two-stage scenario, Eq. (17) and (18).

    Attributes
    ----------
    theta_ds, omega_ds : tuple of float
        Desired joint angles (rad) and speeds (rad/s).
    theta0, omega0 : tuple of float
        Initial joint angles (rad) and speeds (rad/s).
    T : float
        Final time, s.
    t_switch : float
        Time the controller and motors start (stage 2), s; 0 means from the start,
        T means never (a passive arm when ``before_switch`` is ``"open"``).
    before_switch : str
        What the motors do before ``t_switch``: ``"open"`` (no current, no torque) or
        ``"shorted"`` (zero voltage; back-EMF brakes the joints).
    """

    theta_ds: tuple[float, ...]
    omega_ds: tuple[float, ...]
    theta0: tuple[float, ...]
    omega0: tuple[float, ...]
    T: float
    t_switch: float
    before_switch: str


@dataclass(frozen=True)
class Solver:
    """Integrator settings.

    Attributes
    ----------
    method : str
        ``"dopri5"`` (adaptive Dormand-Prince 5(4), ode45's error control) or ``"rk4"``.
    rtol, atol : float
        Relative and absolute tolerances of ``dopri5`` (ode45 defaults 1e-3, 1e-6).
    dt : float
        Output sample interval, s; metrics are computed on this grid.
    substeps : int
        ``rk4`` steps per output interval (fixed step ``dt / substeps``).
    max_steps : int
        Step budget; exceeding it stops the run with an error.
    refine : int
        If > 0, metrics are also accumulated at ode45's own output points
        (``refine`` points per accepted step, ode45's default is 4).
    """

    method: str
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
    """

    name: str
    description: str
    arm: Arm
    variant: str
    motors: Motors
    cuffs: tuple[Cuff, ...]
    controller: Controller
    disturbance: Disturbance
    scenario: Scenario
    solver: Solver
    source: Mapping[str, Any] = field(repr=False, compare=False, hash=False)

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

        inertia = any(k.split(".")[0] in ("arm", "masses", "dynamics") for k in overrides)
        return build_model(apply_overrides(self.source, overrides), origin=self.name,
                           check_inertia=inertia)

    # Physics accessors (compiled kernels behind them) ---------------------------------
    def mass_matrix(self, q: Any) -> np.ndarray:
        """Joint-space inertia matrix M(q) of Eq. (3), kg m^2, for the model's variant."""
        from exoarm.physics.evaluate import dynamics_terms

        return dynamics_terms(self, q, np.zeros(self.n_joints))[0]

    def coriolis(self, q: Any, qd: Any) -> np.ndarray:
        """Coriolis and centrifugal vector C(q, qd) of Eq. (3), N m."""
        from exoarm.physics.evaluate import dynamics_terms

        return dynamics_terms(self, q, qd)[1]

    def gravity(self, q: Any) -> np.ndarray:
        """Gravity vector G(q) of Eq. (3), N m."""
        from exoarm.physics.evaluate import dynamics_terms

        return dynamics_terms(self, q, np.zeros(self.n_joints))[2]

    def forward_kinematics(self, q: Any) -> np.ndarray:
        """Homogeneous transforms of the link frames, shape (n + 1, 4, 4).

        Entry 0 is the base frame {0}, entry k the D-H frame of link k, Eq. (2).
        """
        from exoarm.physics.evaluate import link_transforms

        return link_transforms(self, q)

    def cuff_jacobians(self, q: Any) -> tuple[np.ndarray, np.ndarray]:
        """Position Jacobians J_i (3 x n, m/rad) and rotations R_i^0 of every cuff's link."""
        from exoarm.physics.evaluate import cuff_jacobians

        return cuff_jacobians(self, q)
