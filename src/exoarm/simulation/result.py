"""Result objects of :func:`exoarm.simulate` and :func:`exoarm.simulate_batch`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from exoarm.metrics import Metrics

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from exoarm.model.params import Model


@dataclass(frozen=True)
class SolverStats:
    """Work counters and outcome of an integration (as SciPy's ``OdeResult``).

    Attributes
    ----------
    method : str
        Integrator used.
    nfev : int
        Right-hand-side evaluations of the integration (the output samples' evaluations
        not counted, except one at the start time, as ode45 counts f(t0, y0)).
    naccept, nreject : int
        Accepted and rejected steps.
    status : int
        0 on success; the failure codes and texts are in :mod:`exoarm.layout`.
    message : str
        Human-readable outcome.
    wall_time : float
        Seconds spent in the compiled integrator (compilation not included).
    compile_time : float
        Seconds spent compiling or loading the kernels before the run.
    """

    method: str
    nfev: int
    naccept: int
    nreject: int
    status: int
    message: str
    wall_time: float
    compile_time: float = 0.0


@dataclass(frozen=True)
class SimulationResult:
    """A simulated trajectory on the uniform output grid.

    Arrays have one row per sample (``t``, s). Joint arrays have one column per joint,
    cuff arrays one per cuff. Angles rad, speeds rad/s, forces N, torques N m,
    voltages V, currents A. The metrics were accumulated during the integration; the
    force and torque signals are computed from the stored states on first access.

    Attributes
    ----------
    model : Model
        The model that ran (overrides applied).
    t : numpy.ndarray
        (N + 1,) sample times, s.
    states : numpy.ndarray
        (N + 1, n_state) states at the samples: joint angles (rad), joint speeds
        (rad/s), then armature currents (A) if some L_a > 0, then the controller's own
        state per joint if its law has one.
    metrics : Metrics
        The run's metrics (:class:`~exoarm.metrics.Metrics`).
    stats : SolverStats
        The integrator's counters, status and the wall time (s).
    held : numpy.ndarray or None
        For a sampled loop (``[control_loop]``), (N + 1, 3 n) the command held at each
        sample: per joint U (V), then u_C (N m), then the law state's rate; else None.
    """

    model: Model = field(repr=False)
    t: np.ndarray
    states: np.ndarray = field(repr=False)
    metrics: Metrics
    stats: SolverStats
    held: np.ndarray | None = field(default=None, repr=False)
    _signals: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def theta(self) -> np.ndarray:
        """Joint angles, rad."""
        return self.states[:, :self.model.n_joints]

    @property
    def omega(self) -> np.ndarray:
        """Joint speeds, rad/s."""
        n = self.model.n_joints
        return self.states[:, n:2 * n]

    @property
    def current(self) -> np.ndarray | None:
        """Armature currents, A (None when every L_a is 0)."""
        n = self.model.n_joints
        if not any(x > 0.0 for x in self.model.motors.La):
            return None
        return self.states[:, 2 * n:3 * n]

    @property
    def law_state(self) -> np.ndarray | None:
        """The controller's own state per joint (its unit as the law declares), or None
        for a law without one."""
        n = self.model.n_joints
        return self.states[:, -n:] if self.states.shape[1] > (
            2 + (self.current is not None)) * n else None

    def _signal(self, name: str) -> np.ndarray:
        if not self._signals:
            self._signals.update(_grid_signals(self))
        return self._signals[name]

    F_H = property(lambda self: self._signal("F_H"), doc="Wearer's cuff forces, N.")
    F_ds = property(lambda self: self._signal("F_ds"), doc="Desired forces (Eq. 8), N.")
    F_ms = property(lambda self: self._signal("F_ms"), doc="Measured forces (Eq. 10), N.")
    e_F = property(lambda self: self._signal("e_F"), doc="Force errors (Eq. 9), N.")
    u_H = property(lambda self: self._signal("u_H"), doc="Wearer's joint torques (Eq. 7), N m.")
    u_E = property(lambda self: self._signal("u_E"), doc="Mapped force errors (Eq. 11), N m.")
    u_C = property(lambda self: self._signal("u_C"), doc="Control torques (Eq. 12), N m.")
    U_s = property(lambda self: self._signal("U_s"), doc="Motor voltages (Eq. 13), V.")
    u_M = property(lambda self: self._signal("u_M"), doc="Motor torques (Eq. 14, 16), N m.")

    theta_ds = property(lambda self: self._signal("theta_ds"),
                        doc="The wearer's intended joint angles, rad.")
    omega_ds = property(lambda self: self._signal("omega_ds"),
                        doc="The wearer's intended joint speeds, rad/s.")

    def summary(self) -> dict[str, Any]:
        """Metrics and solver counters as a JSON-ready dict."""
        return {"model": self.model.name, "variant": self.model.variant,
                "metrics": self.metrics.to_dict(),
                "solver": {"method": self.stats.method, "rtol": self.model.solver.rtol,
                           "atol": self.model.solver.atol, "nfev": self.stats.nfev,
                           "naccept": self.stats.naccept, "nreject": self.stats.nreject,
                           "status": self.stats.status, "message": self.stats.message},
                "wall_time_s": self.stats.wall_time,
                "compile_time_s": self.stats.compile_time}

    def to_pandas(self) -> pd.DataFrame:
        """The sampled signals as a DataFrame indexed by time ``t`` (s).

        Returns
        -------
        pandas.DataFrame
            Per joint (numbered from 1 as in the paper): ``theta_j`` (rad), ``omega_j``
            (rad/s), ``theta_ds_j`` (rad), ``omega_ds_j`` (rad/s), ``u_H_j``, ``u_E_j``,
            ``u_C_j``, ``u_M_j`` (N m), ``U_s_j`` (V), ``I_a_j`` (A, if some L_a > 0),
            ``law_state_j`` (if the law has a state); per cuff: ``F_H_c``, ``F_ds_c``,
            ``F_ms_c``, ``e_F_c`` (N).
        """
        import pandas as pd

        cols: dict[str, np.ndarray] = {}
        joint = {"theta": self.theta, "omega": self.omega, "theta_ds": self.theta_ds,
                 "omega_ds": self.omega_ds, "u_H": self.u_H, "u_E": self.u_E,
                 "u_C": self.u_C, "U_s": self.U_s, "u_M": self.u_M}
        if self.current is not None:
            joint["I_a"] = self.current
        if self.law_state is not None:
            joint["law_state"] = self.law_state
        for name, arr in joint.items():
            for j in range(arr.shape[1]):
                cols[f"{name}_{j + 1}"] = arr[:, j]
        for name, arr in {"F_H": self.F_H, "F_ds": self.F_ds, "F_ms": self.F_ms,
                          "e_F": self.e_F}.items():
            for c in range(arr.shape[1]):
                cols[f"{name}_{c + 1}"] = arr[:, c]
        return pd.DataFrame(cols, index=pd.Index(self.t, name="t"))

    def plot(self, kind: str = "angles", ax: Any = None) -> Figure:
        """Plot one of the paper's figures.

        Parameters
        ----------
        kind : str
            ``"angles"`` (Fig. 3, rad), ``"velocities"`` (Fig. 4, rad/s) or
            ``"forces"`` (Fig. 5, N).
        ax : matplotlib Axes or sequence of Axes, optional
            Where to draw (see :func:`exoarm.figures.plot_result`); default a new
            figure.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from exoarm.figures import plot_result

        return plot_result(self, kind, ax=ax)


def _signals_choice(model: Any, p: np.ndarray, rest: tuple) -> Any:
    """The Choice of the output signals kernel for a run of ``model`` (packed ``p``;
    ``rest``: the kernel's arguments after it): the batches' one, which serves every
    built-in law, unless it is not compiled while this process holds a one-run kernel
    of the run's own components (an ``exoarm.simulate`` just before): then that choice,
    whose functions are typed already. The numbers are the same either way."""
    from exoarm.simulation.choice import loop_choice, single_run_choice
    from exoarm.simulation.compiled import ready
    from exoarm.simulation.signals import signals
    from exoarm.simulation.simulate import one_run_loaded

    sys = loop_choice(model, p)
    if ready(signals, (sys, *rest)):
        return sys
    one = single_run_choice(sys, p[None, :])
    return one if one_run_loaded(one) else sys


def _grid_signals(result: SimulationResult) -> dict[str, np.ndarray]:
    from exoarm._simd import VECTOR
    from exoarm.physics.pack import pack
    from exoarm.resources import require
    from exoarm.simulation.compiled import prepare_any
    from exoarm.simulation.signals import (
        CUFF_SIGNALS,
        JOINT_SIGNALS,
        N_CUFF_SIGNALS,
        N_JOINT_SIGNALS,
        signals,
    )

    p = pack(result.model)
    N = result.t.shape[0]
    n, nc = result.model.n_joints, len(result.model.cuffs)
    width = N_CUFF_SIGNALS * nc + N_JOINT_SIGNALS * n
    require(16.0 * N * width, f"scenario.T / solver.dt: output signals of {N:,} samples")
    O = np.full((N, width), np.nan)
    rows = np.flatnonzero(np.all(np.isfinite(result.states), axis=1))
    O_ok = np.empty((rows.size, width))
    if rows.size:
        H = (np.zeros((0, 3 * n)) if result.held is None
             else np.ascontiguousarray(result.held[rows]))
        rest = (p, np.ascontiguousarray(result.t[rows]),
                np.ascontiguousarray(result.states[rows]), H, O_ok)
        # a sampled loop's command changes from sample to sample: one instant at a time
        zs = 0.0 if result.held is not None else VECTOR
        sys = _signals_choice(result.model, p, (zs, *rest))
        candidates = [((sys, 0.0, *rest), "one-instant")]
        if result.held is None:
            candidates.insert(0, ((sys, VECTOR, *rest), "output signals"))
        signals(*prepare_any(signals, candidates))
    O[rows] = O_ok
    cuff = O[:, :N_CUFF_SIGNALS * nc].reshape(N, nc, N_CUFF_SIGNALS)
    jnt = O[:, N_CUFF_SIGNALS * nc:].reshape(N, n, N_JOINT_SIGNALS)
    out = {k: cuff[:, :, i] for i, k in enumerate(CUFF_SIGNALS)}
    out.update({k: jnt[:, :, i] for i, k in enumerate(JOINT_SIGNALS)})
    return out


_MORE = ("rms_F_H", "rms_F_H_all", "peak_F_H", "peak_F_H_all", "settling_time", "overshoot",
         "peak_U", "time_at_limit", "energy", "energy_all", "work")
_PER_CUFF = ("rms_F_H", "peak_F_H")


@dataclass(frozen=True)
class BatchResult:
    """Metrics of many runs from :func:`exoarm.simulate_batch` (no trajectories).

    Attributes
    ----------
    overrides : list of dict
        The field overrides of each run.
    rms_eF : numpy.ndarray
        (runs, cuffs) RMS force errors, N; +inf for a failed run.
    rms_eF_all : numpy.ndarray
        (runs,) RMS over all cuffs, N.
    rms_theta_error, final_error, peak_error : numpy.ndarray
        (runs, joints), rad.
    status : numpy.ndarray
        (runs,) status codes, 0 = success.
    messages : list of str
        Outcome of each run.
    nfev : numpy.ndarray
        (runs,) right-hand-side evaluations.
    wall_time : float
        Seconds for the whole batch in the compiled kernel (from
        :func:`exoarm.simulate_batches`, for the whole call, shared by its batches).
    metrics : list of Metrics
        The full metrics of each run.
    lanes : bool
        Whether the runs went through SIMD lanes, a vector at a time (their numbers are the
        same either way).
    """

    overrides: list[dict[str, Any]]
    rms_eF: np.ndarray
    rms_eF_all: np.ndarray
    rms_theta_error: np.ndarray
    final_error: np.ndarray
    peak_error: np.ndarray
    status: np.ndarray
    messages: list[str]
    nfev: np.ndarray
    wall_time: float
    metrics: list[Metrics] = field(repr=False, default_factory=list)
    lanes: bool = False

    def __len__(self) -> int:
        return len(self.overrides)

    @classmethod
    def concat(cls, parts: list[BatchResult]) -> BatchResult:
        """The runs of several batches, in order, as one (wall times added: batches of one
        :func:`exoarm.simulate_batches` call share theirs)."""
        return cls(
            overrides=[r for p in parts for r in p.overrides],
            rms_eF=np.vstack([p.rms_eF for p in parts]),
            rms_eF_all=np.concatenate([p.rms_eF_all for p in parts]),
            rms_theta_error=np.vstack([p.rms_theta_error for p in parts]),
            final_error=np.vstack([p.final_error for p in parts]),
            peak_error=np.vstack([p.peak_error for p in parts]),
            status=np.concatenate([p.status for p in parts]),
            messages=[m for p in parts for m in p.messages],
            nfev=np.concatenate([p.nfev for p in parts]),
            wall_time=float(sum(p.wall_time for p in parts)),
            metrics=[m for p in parts for m in p.metrics],
            lanes=all(p.lanes for p in parts))

    def to_pandas(self) -> pd.DataFrame:
        """One row per run: its overrides, metrics (cuffs and joints from 1), status."""
        import pandas as pd

        df = pd.DataFrame(self.overrides)
        for c in range(self.rms_eF.shape[1]):
            df[f"rms_eF{c + 1}"] = self.rms_eF[:, c]
        df["rms_eF_all"] = self.rms_eF_all
        for j in range(self.final_error.shape[1]):
            df[f"final_error_{j + 1}"] = self.final_error[:, j]
        for name in _MORE:  # the metrics of metrics="all" (NaN where not reported)
            values = [getattr(m, name) for m in self.metrics]
            known = [v for v in values if v is not None]
            if not known:
                continue
            if not isinstance(known[0], tuple):
                df[name] = [np.nan if v is None else v for v in values]
                continue
            for k in range(len(known[0])):
                col = f"{name}{k + 1}" if name in _PER_CUFF else f"{name}_{k + 1}"
                df[col] = [np.nan if v is None else v[k] for v in values]
        df["status"] = self.status
        df["nfev"] = self.nfev
        return df
