"""The paper's closed loop as a researcher would script it: NumPy + SciPy's solve_ivp.

This file is deliberately independent of exoarm: it types in the printed equations
(Eq. 3 to 16, the appendix's M, C, G and J_i^T R_i^0 products, Table 2) directly. It is
the speed baseline of ``benchmarks/run.py`` and an independent check of exoarm's
right-hand side in the tests. ``axis3`` selects the link-3 force axis ("z" as printed,
"y" in-plane); ``lagrangian`` adds the constant inertia terms the printed M lacks.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

a2, a3, a4 = 0.30, 0.40, 0.20
m2, m3, m4 = 0.50, 0.3, 0.5
l1 = l2 = l3 = l4 = 0.20
g = 9.81
a_, b_, c_ = 0.5, 0.5, 0.5
fric = np.array([0.3, 0.3, 0.3, 0.3])
IL = np.diag([0.00, 0.30, 0.40, 0.20])
IM = np.diag([0.80, 0.50, 0.40, 0.60])
Umax = np.array([12.0, 12.0, 12.0, 12.0])
K = np.array([1.0e4, 1.0e4, 1.0e4, 1.0e4])
B = np.array([1.0e2, 1.0e2, 1.0e2, 1.0e2])
Fmax = np.array([2.0, 3.0, 2.0, 1.0])
lever = np.array([l1, l2, l3, l4])
kt = np.array([0.002, 0.003, 0.002, 0.001])
ke = np.array([0.001, 0.001, 0.001, 0.001])
Ra = np.array([3.0, 3.0, 3.0, 3.0])
mu = np.array([250.0, 250.0, 250.0, 250.0])
P1, P2 = 1.0, -1.0
theta_ds = np.full(4, 0.25)
omega_ds = np.zeros(4)


def make_rhs(H1=101.0, H2=343.0, axis3="z", lagrangian=False):
    """Return f(t, y) for y = [theta (4), omega (4)]."""
    s_stall = mu * Umax * kt / Ra

    def rhs(t, y):
        th, w = y[:4], y[4:]
        s2, c2 = np.sin(th[1]), np.cos(th[1])
        s3, c3 = np.sin(th[2]), np.cos(th[2])
        s4, c4 = np.sin(th[3]), np.cos(th[3])
        s23, c23 = np.sin(th[1] + th[2]), np.cos(th[1] + th[2])
        s34, c34 = np.sin(th[2] + th[3]), np.cos(th[2] + th[3])
        s234, c234 = np.sin(th[1] + th[2] + th[3]), np.cos(th[1] + th[2] + th[3])
        A2, B2, A3, B3, A4, B4 = a2 * s2, a2 * c2, a3 * s23, a3 * c23, a4 * s234, a4 * c234
        SA, SB = A2 + A3 + A4, B2 + B3 + B4
        # Eq. (20)
        a11 = m2 * A2**2 + m3 * (A2 + A3)**2 + m4 * SA**2
        a22 = (m2 * a2**2 + m3 * (a2**2 + a3**2 + 2 * a2 * a3 * c3)
               + m4 * (a2**2 + a3**2 + a4**2 + 2 * a2 * a3 * c3 + 2 * a2 * a4 * c34
                       + 2 * a3 * a4 * c4))
        a33 = m3 * a3**2 + m4 * (a3**2 + a4**2 + 2 * a3 * a4 * c4)
        a44 = m4 * a4**2
        a23 = m3 * a2 * a3 * c3 + m4 * (a2 * a3 * c3 + a2 * a4 * c34 + 2 * a3 * a4 * c4)
        a24 = m4 * a2 * a4 * c34 + m4 * a3 * a4 * c4
        a34 = m4 * a3 * a4 * c4
        if lagrangian:
            a23 += m3 * a3**2 + m4 * (a3**2 + a4**2)
            a24 += m4 * a4**2
            a34 += m4 * a4**2
        M = np.array([[a11, 0, 0, 0], [0, a22, a23, a24], [0, a23, a33, a34],
                      [0, a24, a34, a44]]) + IL + IM
        # Eq. (21)
        w1, w2, w3, w4 = w
        k23 = m3 * a2 * a3 * s3 + m4 * a2 * a3 * s3 + m4 * a2 * a4 * s34
        k24 = m4 * a2 * a4 * s34 + m4 * a3 * a4 * s4
        k34 = m4 * a3 * a4 * s4
        e2 = m2 * A2 * B2 + m3 * (A2 + A3) * (B2 + B3) + m4 * SA * SB
        e3 = m3 * (A2 + A3) * B3 + m4 * SA * (B3 + B4)
        e4 = m4 * SA * B4
        C = np.array([
            2 * e2 * w1 * w2 + 2 * e3 * w1 * w3 + 2 * e4 * w1 * w4,
            -k23 * (2 * w2 * w3 + w3**2) - k24 * (2 * w2 * w4 + 2 * w3 * w4 + w4**2) - e2 * w1**2,
            -k34 * (2 * w2 * w4 + 2 * w3 * w4 + w4**2) - e3 * w1**2 + k23 * w2**2,
            -e4 * w1**2 + k24 * w2**2 + 2 * k34 * w2 * w3 + k34 * w3**2])
        # Eq. (22)
        G = np.array([0.0, (m2 + m3 + m4) * g * A2 + (m3 + m4) * g * A3 + m4 * g * A4,
                      (m3 + m4) * g * A3 + m4 * g * A4, m4 * g * A4])
        # Appendix J_i^T R_i^0 products
        JR1 = np.array([[l1, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]])
        JR2 = np.array([[0, 0, -l2 * s2], [0, l2, 0], [0, 0, 0], [0, 0, 0]])
        JR3 = np.array([[0, 0, -a2 * s2 - l3 * s23], [a2 * s3, a2 * c3 + l3, 0], [0, l3, 0],
                        [0, 0, 0]])
        JR4 = np.array([[-a2 * s2 - a3 * s23 - l4 * s234, 0, 0],
                        [0, a2 * s34 + a3 * s4, l4 + a3 * c4 + a2 * c34],
                        [0, a3 * s4, l4 + a3 * c4], [0, 0, l4]])
        col3 = 2 if axis3 == "z" else 1
        maps = np.column_stack([JR1[:, 0], JR2[:, 1], JR3[:, col3], JR4[:, 2]])
        # Eq. (5), (6), (7)
        eta = (K * lever * (theta_ds - th) + B * lever * (omega_ds - w)) / Fmax
        FH = Fmax * eta / np.sqrt(1 + eta**2)
        uH = maps @ FH
        # Eq. (8) to (12)
        Fds = a_ * (omega_ds - w) + b_ * (theta_ds - th) + c_ * G
        Fms = P1 * 0.01 * np.sin(100 * t) + P2 * FH
        uE = maps @ (Fds - Fms)
        uC = H1 * uE + H2 * (theta_ds - th)
        # Eq. (13) and (16)
        eta_m = uC / s_stall
        Us = Umax * eta_m / np.sqrt(1 + eta_m**2)
        uM = mu * (Us - ke * mu * w) * kt / Ra
        xi = np.linalg.solve(M, uM + uH - C - G - fric * w)
        return np.concatenate([w, xi])

    return rhs


def simulate(H1=101.0, H2=343.0, rtol=1e-6, atol=1e-6, T=20.0, dt=1e-3, **kw):
    """solve_ivp(RK45) on the 1 kHz grid; returns the OdeResult."""
    t_eval = np.linspace(0.0, T, int(round(T / dt)) + 1)
    return solve_ivp(make_rhs(H1, H2, **kw), (0.0, T), np.zeros(8), method="RK45",
                     rtol=rtol, atol=atol, t_eval=t_eval)


if __name__ == "__main__":
    import time

    t0 = time.perf_counter()
    sol = simulate()
    print(f"{sol.message} nfev={sol.nfev} in {time.perf_counter() - t0:.2f} s; "
          f"theta(T) = {np.round(sol.y[:4, -1], 4)}")
