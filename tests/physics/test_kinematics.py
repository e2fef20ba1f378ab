"""Kinematics from the D-H table against the paper's appendix, Eq. (23) to (30).

The appendix's closed forms are typed in here independently of the chain code.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from exoarm import dynamics

A2, A3, A4 = 0.30, 0.40, 0.20
L1 = L2 = L3 = L4 = 0.20


def _trig(q):
    t1, t2, t3, t4 = q
    return dict(s1=np.sin(t1), c1=np.cos(t1), s2=np.sin(t2), c2=np.cos(t2),
                s3=np.sin(t3), c3=np.cos(t3), s4=np.sin(t4), c4=np.cos(t4),
                s23=np.sin(t2 + t3), c23=np.cos(t2 + t3), s34=np.sin(t3 + t4),
                c34=np.cos(t3 + t4), s234=np.sin(t2 + t3 + t4), c234=np.cos(t2 + t3 + t4))


def appendix_rotations(q):
    """R_1^0, R_2^0, R_3^0, R_4^0 of Eq. (23), (25), (27), (29)."""
    t = _trig(q)
    s1, c1 = t["s1"], t["c1"]
    R1 = [[-s1, 0, c1], [c1, 0, s1], [0, 1, 0]]
    R2 = [[-s1 * t["s2"], -s1 * t["c2"], c1], [c1 * t["s2"], c1 * t["c2"], s1],
          [-t["c2"], t["s2"], 0]]
    R3 = [[-s1 * t["s23"], -s1 * t["c23"], c1], [c1 * t["s23"], c1 * t["c23"], s1],
          [-t["c23"], t["s23"], 0]]
    R4 = [[c1, -s1 * t["s234"], -s1 * t["c234"]], [s1, c1 * t["s234"], c1 * t["c234"]],
          [0, -t["c234"], t["s234"]]]
    return [np.array(R, dtype=float) for R in (R1, R2, R3, R4)]


def appendix_positions(q):
    """r_1 .. r_4: r_1 as the printed J_1 implies (l_1 along z_1; docs/paper-notes.md item 2)."""
    t = _trig(q)
    s1, c1 = t["s1"], t["c1"]
    r1 = L1 * np.array([c1, s1, 0.0])
    r2 = np.array([-L2 * s1 * t["s2"], L2 * c1 * t["s2"], -L2 * t["c2"]])
    h3 = A2 * t["s2"] + L3 * t["s23"]
    r3 = np.array([-s1 * h3, c1 * h3, -A2 * t["c2"] - L3 * t["c23"]])
    h4 = A2 * t["s2"] + A3 * t["s23"] + L4 * t["s234"]
    r4 = np.array([-s1 * h4, c1 * h4, -A2 * t["c2"] - A3 * t["c23"] - L4 * t["c234"]])
    return [r1, r2, r3, r4]


def appendix_JtR(q):
    """The printed products J_i^T R_i^0 (4 x 3) below Eq. (24), (26), (28), (30)."""
    t = _trig(q)
    s2, s3, c3, s4, c4 = t["s2"], t["s3"], t["c3"], t["s4"], t["c4"]
    s23, s34, c34, s234 = t["s23"], t["s34"], t["c34"], t["s234"]
    P1 = [[L1, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]
    P2 = [[0, 0, -L2 * s2], [0, L2, 0], [0, 0, 0], [0, 0, 0]]
    P3 = [[0, 0, -A2 * s2 - L3 * s23], [A2 * s3, A2 * c3 + L3, 0], [0, L3, 0], [0, 0, 0]]
    P4 = [[-A2 * s2 - A3 * s23 - L4 * s234, 0, 0], [0, A2 * s34 + A3 * s4, L4 + A3 * c4 + A2 * c34],
          [0, A3 * s4, L4 + A3 * c4], [0, 0, L4]]
    return [np.array(P, dtype=float) for P in (P1, P2, P3, P4)]


@pytest.fixture
def configurations(rng):
    return [rng.uniform(-np.pi, np.pi, 4) for _ in range(20)] + [np.zeros(4)]


def test_link_rotations_match_appendix(paper, configurations):
    for q in configurations:
        T = dynamics.forward_kinematics(paper, q)
        for k, R in enumerate(appendix_rotations(q), start=1):
            np.testing.assert_allclose(T[k, :3, :3], R, atol=1e-12)


def test_cuff_points_match_appendix(paper, configurations):
    for q in configurations:
        T = dynamics.forward_kinematics(paper, q)
        for cuff, r in zip(paper.cuffs, appendix_positions(q), strict=True):
            point = T[cuff.link, :3, 3] + T[cuff.link, :3, :3] @ np.array(cuff.position)
            np.testing.assert_allclose(point, r, atol=1e-12)


def test_jacobians_are_derivatives_of_cuff_points(paper, configurations):
    h = 1e-6
    for q in configurations[:5]:
        J, _ = dynamics.cuff_jacobians(paper, q)
        for j in range(4):
            dq = np.zeros(4)
            dq[j] = h
            num = (np.array(appendix_positions(q + dq)) - np.array(appendix_positions(q - dq)))
            np.testing.assert_allclose(J[:, :, j], num / (2 * h), atol=1e-8)


def test_jacobian_transpose_products_match_appendix(paper, configurations):
    for q in configurations:
        J, R = dynamics.cuff_jacobians(paper, q)
        for i, P in enumerate(appendix_JtR(q)):
            np.testing.assert_allclose(J[i].T @ R[i], P, atol=1e-12)


def test_printed_r1_is_not_what_J1_differentiates():
    # docs/paper-notes.md item 2: the printed r1 = [-l1 c1, l1 s1, 0] has derivative
    # [l1 s1, l1 c1, 0], not the printed first column of J1, [-l1 s1, l1 c1, 0].
    t1, h = 0.3, 1e-7
    r1 = lambda a: np.array([-L1 * np.cos(a), L1 * np.sin(a), 0.0])  # noqa: E731
    d = (r1(t1 + h) - r1(t1 - h)) / (2 * h)
    assert not np.allclose(d, [-L1 * np.sin(t1), L1 * np.cos(t1), 0.0], atol=1e-6)


def test_link3_force_axis_readings(paper):
    # docs/paper-notes.md item 3: along z3 the force reaches joint 1 only; along y3 joints 2 and 3.
    q = np.array([0.2, 0.4, 0.6, 0.8])
    J, R = dynamics.cuff_jacobians(paper, q)
    z_torque = J[2].T @ R[2] @ [0, 0, 1]
    y_torque = J[2].T @ R[2] @ [0, 1, 0]
    assert z_torque[1:] == pytest.approx([0, 0, 0], abs=1e-12) and abs(z_torque[0]) > 0.1
    np.testing.assert_allclose(y_torque, [0, A2 * np.cos(0.6) + L3, L3, 0], atol=1e-12)


def test_compose_dh_is_the_matrix_product_of_eq_1():
    """The written-out frame update equals F @ A for the 4x4 D-H matrix of Eq. (1),
    built here with NumPy from the textbook definition."""
    from exoarm.physics.kinematics import compose_dh

    rng = np.random.default_rng(3)
    for _ in range(20):
        q, _r = np.linalg.qr(rng.normal(size=(3, 3)))
        F = np.eye(4)
        F[:3, :3], F[:3, 3] = q, rng.normal(size=3)
        a, alpha, d, theta = rng.normal(size=4)
        A = np.array([
            [np.cos(theta), -np.sin(theta) * np.cos(alpha), np.sin(theta) * np.sin(alpha),
             a * np.cos(theta)],
            [np.sin(theta), np.cos(theta) * np.cos(alpha), -np.cos(theta) * np.sin(alpha),
             a * np.sin(theta)],
            [0.0, np.sin(alpha), np.cos(alpha), d],
            [0.0, 0.0, 0.0, 1.0]])
        want = F @ A
        got = compose_dh(tuple(F[:3, :3].ravel()) + tuple(F[:3, 3]), a, np.cos(alpha),
                         np.sin(alpha), d, np.cos(theta), np.sin(theta))
        np.testing.assert_allclose(got[:9], want[:3, :3].ravel(), atol=1e-12)
        np.testing.assert_allclose(got[9:], want[:3, 3], atol=1e-12)


@functools.cache
def _trig_kernels():
    """joint_trig as a one-run state gets it, and one joint at a time (compiled once)."""
    import numba

    from exoarm.physics.kinematics import _joint_trig_each, joint_trig

    @numba.njit
    def across(y, n, w):
        joint_trig(y, n, w)

    @numba.njit
    def each(y, n, w):
        _joint_trig_each(y, n, w)

    return across, each


@pytest.mark.parametrize("n, ny", [(1, 2), (2, 4), (3, 6), (3, 7), (4, 8), (5, 6), (5, 10),
                                   (6, 7), (6, 12), (7, 14)])
def test_joint_trig_of_one_run_a_vector_of_joints_matches_one_at_a_time(n, ny):
    """One run's joint cos/sin, a vector's width of joints at a time (with a one-by-one
    tail where the state is short), are bit for bit the one-joint-at-a-time values, in
    their slots; an angle beyond the polynomial's range (the C library's) among them
    too."""
    from exoarm.layout import W_CS, W_SIZE

    across, each = _trig_kernels()
    rng = np.random.default_rng(n * 100 + ny)
    y = rng.uniform(-7.0, 7.0, ny)
    y[n - 1] = 3.0e6  # |x| >= 2^19: the C library's sin and cos
    w1, w2 = np.full(W_SIZE, -9.0), np.full(W_SIZE, -9.0)
    across(y, n, w1)
    each(y, n, w2)
    assert w1.tobytes() == w2.tobytes()
    got = w1[W_CS:W_CS + 2 * n].reshape(n, 2)
    np.testing.assert_allclose(got[:, 0], np.cos(y[:n]), rtol=0, atol=4e-16)
    np.testing.assert_allclose(got[:, 1], np.sin(y[:n]), rtol=0, atol=4e-16)
    assert np.all(w1[W_CS + 2 * n:] == -9.0)  # nothing written past joint n - 1
