"""Offsets of the packed parameter vector shared by the model and the compiled kernels.

A model is packed into one flat ``float64`` vector (:func:`exoarm.model.pack.pack`) so
that the compiled physics reads plain numbers, one compilation serves every model, and a
batch of parameter sets is a 2-D array. Sizes are bounded (``MAX_*``) so that every
offset is a compile-time constant. Indices of joints, links and cuffs stored in the
vector count from 0.
"""

from __future__ import annotations

from exoarm.model.schema import MAX_CUFFS, MAX_JOINTS, MAX_MASSES, MAX_ROWS

DH_STRIDE = 9      # a, alpha, d, offset, is_joint, cos alpha, sin alpha, cos offset, sin offset
MASS_STRIDE = 5    # link, mass, x, y, z
CUFF_STRIDE = 14   # link, x, y, z, ax, ay, az, joint, lever, K, B, Fmax, K l/Fmax, B l/Fmax

_sizes = [
    ("N_JOINTS", 1), ("N_ROWS", 1), ("N_CUFFS", 1), ("N_MASSES", 1),
    ("VARIANT", 1), ("METHOD", 1), ("BEFORE_SWITCH", 1), ("HAS_INDUCTANCE", 1),
    ("GRAVITY", 3),
    ("DH", MAX_ROWS * DH_STRIDE),
    ("MASSES", MAX_MASSES * MASS_STRIDE),
    ("LINK_INERTIA", MAX_JOINTS), ("MOTOR_INERTIA", MAX_JOINTS), ("FRICTION", MAX_JOINTS),
    ("KT", MAX_JOINTS), ("KE", MAX_JOINTS), ("RA", MAX_JOINTS), ("MU", MAX_JOINTS),
    ("UMAX", MAX_JOINTS), ("LA", MAX_JOINTS),
    ("STALL", MAX_JOINTS), ("MOTOR_GAIN", MAX_JOINTS), ("BACK_EMF", MAX_JOINTS),
    ("THETA_DS", MAX_JOINTS), ("OMEGA_DS", MAX_JOINTS),
    ("THETA0", MAX_JOINTS), ("OMEGA0", MAX_JOINTS),
    ("CUFFS", MAX_CUFFS * CUFF_STRIDE),
    ("H1", 1), ("H2", 1), ("CA", 1), ("CB", 1), ("CC", 1), ("P1", 1), ("P2", 1),
    ("D_AMP", 1), ("D_FREQ", 1), ("D_PHASE", 1), ("D_OFFSET", 1),
    ("T_FINAL", 1), ("T_SWITCH", 1),
    ("RTOL", 1), ("ATOL", 1), ("DT", 1), ("SUBSTEPS", 1), ("MAX_STEPS", 1), ("REFINE", 1),
]
_offsets: dict[str, int] = {}
_pos = 0
for _name, _size in _sizes:
    _offsets[_name] = _pos
    _pos += _size

N_JOINTS = _offsets["N_JOINTS"]
N_ROWS = _offsets["N_ROWS"]
N_CUFFS = _offsets["N_CUFFS"]
N_MASSES = _offsets["N_MASSES"]
VARIANT = _offsets["VARIANT"]
METHOD = _offsets["METHOD"]
BEFORE_SWITCH = _offsets["BEFORE_SWITCH"]
HAS_INDUCTANCE = _offsets["HAS_INDUCTANCE"]
GRAVITY = _offsets["GRAVITY"]
DH = _offsets["DH"]
MASSES = _offsets["MASSES"]
LINK_INERTIA = _offsets["LINK_INERTIA"]
MOTOR_INERTIA = _offsets["MOTOR_INERTIA"]
FRICTION = _offsets["FRICTION"]
KT = _offsets["KT"]
KE = _offsets["KE"]
RA = _offsets["RA"]
MU = _offsets["MU"]
UMAX = _offsets["UMAX"]
LA = _offsets["LA"]
STALL = _offsets["STALL"]            # s = mu U_max k_t / R_a (Eq. 13), N m
MOTOR_GAIN = _offsets["MOTOR_GAIN"]  # mu k_t / R_a (Eq. 16), N m/V
BACK_EMF = _offsets["BACK_EMF"]      # k_e mu (Eq. 15, 16), V s/rad
THETA_DS = _offsets["THETA_DS"]
OMEGA_DS = _offsets["OMEGA_DS"]
THETA0 = _offsets["THETA0"]
OMEGA0 = _offsets["OMEGA0"]
CUFFS = _offsets["CUFFS"]
H1 = _offsets["H1"]
H2 = _offsets["H2"]
CA = _offsets["CA"]
CB = _offsets["CB"]
CC = _offsets["CC"]
P1 = _offsets["P1"]
P2 = _offsets["P2"]
D_AMP = _offsets["D_AMP"]
D_FREQ = _offsets["D_FREQ"]
D_PHASE = _offsets["D_PHASE"]
D_OFFSET = _offsets["D_OFFSET"]
T_FINAL = _offsets["T_FINAL"]
T_SWITCH = _offsets["T_SWITCH"]
RTOL = _offsets["RTOL"]
ATOL = _offsets["ATOL"]
DT = _offsets["DT"]
SUBSTEPS = _offsets["SUBSTEPS"]
MAX_STEPS = _offsets["MAX_STEPS"]
REFINE = _offsets["REFINE"]
SIZE = _pos

VARIANT_CODES = {"paper": 0, "rigid-body": 1}
METHOD_CODES = {"dopri5": 0, "rk4": 1}
BEFORE_SWITCH_CODES = {"open": 0, "shorted": 1}
