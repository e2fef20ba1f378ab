"""Packing a :class:`~exoarm.model.params.Model` into the flat parameter vector.

Offsets come from :mod:`exoarm.layout`; each component's parameters go into its kind's
block in the order its type declares them (:func:`exoarm.physics.dispatch.block_layout`),
followed by the values its type derives from them once per model.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from exoarm import layout as L
from exoarm.model import components
from exoarm.model.params import Component, Model
from exoarm.model.schema import Checker, param_value
from exoarm.physics.dispatch import block_layout, law_codes, library_code

_SCALAR_KINDS = ("controller", "desired_force", "force_sensor", "scenario")


def _selected(model: Model) -> list[tuple[str, Component, dict[str, Any]]]:
    """(kind, component, values) of every component with a parameter block."""
    human: dict[str, Any] = dict(model.human.values)
    spec = components.lookup("human", model.human.type, model.name, "human.type")
    for param in spec.params:
        if param.per == "cuff":
            human[param.name] = tuple(dict(c.wearer)[param.name] for c in model.cuffs)
    return [("controller", model.controller, model.controller.params),
            ("desired_force", model.desired_force, model.desired_force.params),
            ("force_sensor", model.force_sensor, model.force_sensor.params),
            ("scenario", model.scenario.intent, model.scenario.intent.params),
            ("human", model.human, human), ("dynamics", Component(model.variant), {})]


def pack(model: Model) -> np.ndarray:
    """Return the model as a ``float64`` vector of length ``layout.SIZE``.

    Parameters
    ----------
    model : Model
        A validated model.

    Returns
    -------
    numpy.ndarray
        The packed parameters; unused slots are 0.
    """
    p = np.zeros(L.SIZE)
    arm, mot, sc, so, dis = model.arm, model.motors, model.scenario, model.solver, \
        model.disturbance
    n = model.n_joints
    has_L = any(x > 0.0 for x in mot.La)
    p[L.N_JOINTS] = n
    p[L.N_ROWS] = len(arm.dh)
    p[L.N_CUFFS] = len(model.cuffs)
    p[L.N_MASSES] = len(arm.masses)
    law = components.lookup("controller", model.controller.type, model.name,
                            "controller.type")
    p[L.N_STATE] = (2 + has_L + len(law.states)) * n
    p[L.LAW], p[L.LAW_DRIVE], p[L.LAW_READS] = law_codes(law.name)
    p[L.INTENT] = library_code("scenario", sc.intent.type)
    p[L.BEFORE_SWITCH] = L.BEFORE_SWITCH_CODES[sc.before_switch]
    p[L.HAS_INDUCTANCE] = float(has_L)
    p[L.GRAVITY:L.GRAVITY + 3] = arm.gravity
    for i, r in enumerate(arm.dh):
        p[L.DH + L.DH_STRIDE * i: L.DH + L.DH_STRIDE * (i + 1)] = (
            r.a, r.alpha, r.d, r.offset, 0.0 if r.fixed else 1.0,
            np.cos(r.alpha), np.sin(r.alpha), np.cos(r.offset), np.sin(r.offset))
    for i, m in enumerate(arm.masses):
        p[L.MASSES + L.MASS_STRIDE * i: L.MASSES + L.MASS_STRIDE * (i + 1)] = (
            m.link - 1, m.mass, *m.position)
    for off, vec in ((L.LINK_INERTIA, arm.link_inertia), (L.MOTOR_INERTIA, arm.motor_inertia),
                     (L.FRICTION, arm.friction), (L.KT, mot.kt), (L.KE, mot.ke),
                     (L.RA, mot.Ra), (L.MU, mot.mu), (L.UMAX, mot.Umax), (L.LA, mot.La),
                     (L.THETA0, sc.theta0), (L.OMEGA0, sc.omega0),
                     (L.STALL, mot.stall_torque)):
        p[off:off + n] = vec
    # per-joint motor constants the kernels would otherwise divide out at every step
    p[L.MOTOR_GAIN:L.MOTOR_GAIN + n] = [m * k / r for m, k, r in zip(mot.mu, mot.kt, mot.Ra,
                                                                      strict=True)]
    p[L.BACK_EMF:L.BACK_EMF + n] = [e * m for e, m in zip(mot.ke, mot.mu, strict=True)]
    for i, c in enumerate(model.cuffs):
        p[L.CUFFS + L.CUFF_STRIDE * i: L.CUFFS + L.CUFF_STRIDE * (i + 1)] = (
            c.link - 1, *c.position, *c.axis, c.joint - 1)
    p[L.D_AMP], p[L.D_FREQ], p[L.D_PHASE], p[L.D_OFFSET] = (
        dis.amplitude, dis.frequency, dis.phase, dis.offset)
    for kind, comp, values in _selected(model):
        spec = components.lookup(kind, comp.type, model.name, kind)
        derived = spec.derive(values, model) if spec.derive is not None else {}
        base = L.BLOCK[kind]
        for name, off, _per in block_layout(spec):
            value = values[name] if name in values else derived[name]
            if isinstance(value, tuple):
                p[base + off: base + off + len(value)] = value
            else:
                p[base + off] = value
    p[L.T_START], p[L.T_FINAL], p[L.T_SWITCH] = 0.0, sc.T, sc.t_switch
    p[L.Y0:L.Y0 + n] = sc.theta0
    p[L.Y0 + n:L.Y0 + 2 * n] = sc.omega0
    p[L.RTOL], p[L.ATOL], p[L.DT] = so.rtol, so.atol, so.dt
    p[L.SUBSTEPS], p[L.MAX_STEPS], p[L.REFINE] = so.substeps, so.max_steps, so.refine
    p[L.STEP_CONTROL] = L.STEP_CONTROL_CODES[so.step_control]
    p[L.ALL_METRICS] = 1.0
    cl = model.control_loop
    if cl.discrete:
        p[L.DISCRETE], p[L.RATE], p[L.DELAY] = 1.0, cl.rate_hz, cl.delay_samples
        p[L.NOISE_STD], p[L.BIAS], p[L.NOISE_SEED] = cl.noise_std, cl.bias, cl.seed
        p[L.ADC_BITS] = cl.adc_bits or 0
        p[L.ADC_RANGE] = cl.adc_range or 0.0
        p[L.COUNTS] = cl.counts_per_rev or 0
    return p


def value_slot(model: Model, path: str) -> tuple[int, Any] | None:
    """(slot, spec) of a field that is one number in one slot and enters nothing else
    (a scalar parameter of a component type that derives nothing), else None."""
    parts = path.split(".")
    if len(parts) != 2 or parts[0] not in _SCALAR_KINDS:
        return None
    kind, name = parts
    comp = model.scenario.intent if kind == "scenario" else getattr(model, kind)
    spec = components.lookup(kind, comp.type, model.name, kind)
    param = spec.param(name)
    if param is None or param.per != "scalar" or spec.derived or spec.check is not None:
        return None
    for pname, off, _per in block_layout(spec):
        if pname == name:
            return L.BLOCK[kind] + off, spec
    return None


def pack_batch(model: Model, rows: Sequence[Mapping[str, Any]]) -> np.ndarray:
    """One packed vector per override mapping, shape (len(rows), ``layout.SIZE``).

    Rows that override only single-slot fields (an optimizer's gains, see
    :func:`value_slot`) are the model's packed vector with those slots set, after the
    check :func:`~exoarm.model.schema.build_model` would apply; any other row is a
    re-validated ``model.with_overrides(row)`` packed anew. Both give the same vector
    (``tests/physics/test_pack.py``).
    """
    base = pack(model)
    P = np.empty((len(rows), L.SIZE))
    slots: dict[str, Any] = {}
    ck = Checker(model.name)
    for b, row in enumerate(rows):
        for path in row:
            if path not in slots:
                slots[path] = value_slot(model, path)
        if all(slots[path] is not None for path in row):
            P[b] = base
            for path, value in row.items():
                slot, spec = slots[path]
                P[b, slot] = param_value(ck, spec, path.split(".")[1], value, path,
                                         model.n_joints)
        else:
            P[b] = pack(model.with_overrides(row))
    return P
