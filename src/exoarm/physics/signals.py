"""What a component's equations receive: the signals at one cuff, one joint, one instant.

Each is a named tuple. In a single run every field is a float; in a batch running several runs
side by side in SIMD lanes (:mod:`exoarm._simd`) a field may be a vector instead,
so a component written with arithmetic, comparisons and :mod:`exoarm.vec` runs in both.
Angles rad, speeds rad/s, torques N m, forces N, time s.
"""

from __future__ import annotations

from collections import namedtuple

IntentSignals = namedtuple("IntentSignals", ["t", "theta0", "omega0"])
IntentSignals.__doc__ = """What a scenario's intent law receives for one joint.

Fields: ``t`` time (s); ``theta0``, ``omega0`` the joint's initial angle (rad) and
speed (rad/s) of the scenario. The law returns ``(theta_ds, omega_ds)``."""

CuffSignals = namedtuple("CuffSignals", ["t", "theta", "omega", "theta_ds", "omega_ds",
                                         "theta_err", "omega_err", "gravity"])
CuffSignals.__doc__ = """What the wearer model and the desired-force generator receive at a
cuff, for the joint that drives it.

Fields: ``t`` (s); ``theta``, ``omega`` the joint's angle (rad) and speed (rad/s);
``theta_ds``, ``omega_ds`` the wearer's intended angle and speed; ``theta_err`` =
theta_ds - theta, ``omega_err`` = omega_ds - omega; ``gravity`` G_j(theta), the gravity
torque of the model's dynamics at that joint (N m)."""

SensorSignals = namedtuple("SensorSignals", ["F_H", "F_d"])
SensorSignals.__doc__ = """What a force sensor receives at a cuff.

Fields: ``F_H`` the wearer's force there (N); ``F_d`` the measurement disturbance
F_d(t) of ``[disturbance]`` (N). The sensor returns its reading F_ms (N)."""

JointSignals = namedtuple("JointSignals", ["t", "theta", "omega", "theta_ds", "omega_ds",
                                           "theta_err", "omega_err", "gravity", "friction",
                                           "u_E", "u_F", "state"])
JointSignals.__doc__ = """What a controller law receives for one joint.

Fields: ``t`` (s); ``theta``, ``omega``, ``theta_ds``, ``omega_ds``, ``theta_err``,
``omega_err`` as in :class:`CuffSignals`; ``gravity`` G_j(theta) (N m) and
``friction`` b_j omega (N m) of the model; ``u_E`` the cuff force errors e_F = F_ds -
F_ms mapped to the joint through J^T R (Eq. 11, N m); ``u_F`` the measured cuff forces
F_ms mapped the same way (N m); ``state`` the law's own state at this joint (0.0 for a
law without one). The law returns the joint's command u_C (N m), which its drive turns
into a voltage (Eq. 13, or the motor's inverse static model), and with a state also
that state's rate."""
