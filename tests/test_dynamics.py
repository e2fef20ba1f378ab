"""Dynamics queries (exoarm.dynamics): the rigid-body type against Pinocchio, the paper
type against the corrected closed forms of ``docs/paper-notes.md`` (item 1), and
Lagrangian identities by finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from exoarm import dynamics

pin = pytest.importorskip("pinocchio")


def _dh(a, ca, sa, d, ct, st):
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]])


def _rz(angle):
    c, s = np.cos(angle), np.sin(angle)
    return _dh(0.0, 1.0, 0.0, 0.0, c, s)


def pinocchio_model(model):
    """Build the chain in Pinocchio from the model's D-H table, independently of exoarm.

    A D-H row is Rz(theta + offset) Tz(d) Tx(a) Rx(alpha); a Pinocchio revolute-Z joint
    is placed so that its rotation is Rz(q), and what follows it up to the next joint
    (the rest of the row and any fixed rows) becomes the next joint's placement.
    """
    pm = pin.Model()
    pm.gravity = pin.Motion(np.array(model.arm.gravity, dtype=float), np.zeros(3))
    pending = np.eye(4)       # transform from the last joint frame to the next joint
    joint_ids, link_tail = [0], []
    for row in model.arm.dh:
        ca, sa = np.cos(row.alpha), np.sin(row.alpha)
        rest = _dh(row.a, ca, sa, row.d, 1.0, 0.0)  # Tz(d) Tx(a) Rx(alpha)
        if row.fixed:
            pending = pending @ _rz(row.offset) @ rest
            if link_tail:
                link_tail[-1] = link_tail[-1] @ _rz(row.offset) @ rest
            continue
        placement = pending @ _rz(row.offset)
        jid = pm.addJoint(joint_ids[-1], pin.JointModelRZ(),
                          pin.SE3(placement[:3, :3], placement[:3, 3]), f"j{len(joint_ids)}")
        joint_ids.append(jid)
        pending = rest
        link_tail.append(rest.copy())
    for pmass in model.arm.masses:
        tail = link_tail[pmass.link - 1]  # joint frame -> link D-H frame
        lever = tail[:3, :3] @ np.array(pmass.position) + tail[:3, 3]
        pm.appendBodyToJoint(joint_ids[pmass.link], pin.Inertia(pmass.mass, lever,
                                                                 np.zeros((3, 3))),
                             pin.SE3.Identity())
    pm.armature = np.array(model.arm.link_inertia) + np.array(model.arm.motor_inertia)
    return pm


def pinocchio_terms(pm, q, v):
    data = pm.createData()
    M = pin.crba(pm, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    G = pin.computeGeneralizedGravity(pm, data, q).copy()
    C = pin.nonLinearEffects(pm, data, q, v) - G
    return M, C, G


def _rel(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


@pytest.mark.parametrize("name", ["paper2023", "planar2"])
def test_rigid_body_matches_pinocchio(name, rng):
    import exoarm

    model = exoarm.load_model(name, {"dynamics.variant": "rigid-body"})
    pm = pinocchio_model(model)
    n = model.n_joints
    for _ in range(25):
        q, v = rng.uniform(-np.pi, np.pi, n), rng.uniform(-3, 3, n)
        M, C, G = pinocchio_terms(pm, q, v)
        assert _rel(dynamics.mass_matrix(model, q), M) < 1e-9
        assert _rel(dynamics.coriolis(model, q, v), C) < 1e-9
        assert _rel(dynamics.gravity(model, q), G) < 1e-9


def test_pinocchio_model_reproduces_the_chain(paper):
    # guards the test's own D-H translation: link-4 tip position from Pinocchio's frames
    pm = pinocchio_model(paper.with_overrides({"dynamics.variant": "rigid-body"}))
    data = pm.createData()
    q = np.array([0.3, -0.5, 0.7, 0.2])
    pin.forwardKinematics(pm, data, q)
    wrist = data.oMi[4].translation
    np.testing.assert_allclose(wrist, dynamics.forward_kinematics(paper, q)[3, :3, 3], atol=1e-12)


def test_paper_variant_differs_only_by_the_printed_typo(paper, rng):
    """docs/paper-notes.md item 1: printed a23, a24, a34 lack m3 a3^2 + m4 (a3^2 + a4^2),
    m4 a4^2, m4 a4^2; C and G agree with the Lagrangian."""
    rb = paper.with_overrides({"dynamics.variant": "rigid-body"})
    a3, a4, m3, m4 = 0.40, 0.20, 0.3, 0.5
    D = np.zeros((4, 4))
    D[1, 2] = D[2, 1] = m3 * a3**2 + m4 * (a3**2 + a4**2)
    D[1, 3] = D[3, 1] = m4 * a4**2
    D[2, 3] = D[3, 2] = m4 * a4**2
    for _ in range(25):
        q, v = rng.uniform(-np.pi, np.pi, 4), rng.uniform(-3, 3, 4)
        M, C, G = dynamics.dynamics_terms(paper, q, v)
        M_rb, C_rb, G_rb = dynamics.dynamics_terms(rb, q, v)
        np.testing.assert_allclose(M + D, M_rb, atol=1e-13)
        np.testing.assert_allclose(C, C_rb, atol=1e-12)
        np.testing.assert_allclose(G, G_rb, atol=1e-12)


@pytest.mark.parametrize("variant", ["paper", "rigid-body"])
def test_coriolis_is_the_christoffel_form(paper, variant, rng):
    """C = dM/dt qd - 1/2 d(qd^T M qd)/dq, by central differences of M."""
    model = paper.with_overrides({"dynamics.variant": variant})
    h = 1e-6
    for _ in range(5):
        q, v = rng.uniform(-np.pi, np.pi, 4), rng.uniform(-2, 2, 4)
        dM = [(dynamics.mass_matrix(model, q + h * e)
               - dynamics.mass_matrix(model, q - h * e)) / (2 * h)
              for e in np.eye(4)]
        Mdot = sum(vk * dMk for vk, dMk in zip(v, dM, strict=True))
        expected = Mdot @ v - 0.5 * np.array([v @ dMk @ v for dMk in dM])
        np.testing.assert_allclose(dynamics.coriolis(model, q, v), expected, atol=1e-7)


def test_gravity_is_the_gradient_of_potential_energy(planar, rng):
    """G = dV/dq with V = -sum m g . p (planar arm, masses off the frame origins)."""
    def potential(q):
        T = dynamics.forward_kinematics(planar, q)
        g = np.array(planar.arm.gravity)
        return -sum(pm.mass * g @ (T[pm.link, :3, 3] + T[pm.link, :3, :3] @ pm.position)
                    for pm in planar.arm.masses)

    h = 1e-6
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, 2)
        grad = [(potential(q + h * e) - potential(q - h * e)) / (2 * h) for e in np.eye(2)]
        np.testing.assert_allclose(dynamics.gravity(planar, q), grad, atol=1e-7)


def test_mass_matrix_is_symmetric_positive_definite(paper, rng):
    for variant in ("paper", "rigid-body"):
        model = paper.with_overrides({"dynamics.variant": variant})
        for _ in range(10):
            M = dynamics.mass_matrix(model, rng.uniform(-np.pi, np.pi, 4))
            np.testing.assert_allclose(M, M.T, atol=1e-14)
            assert np.linalg.eigvalsh(M)[0] > 0
