"""Sizes, offsets and record fields of the flat vectors the compiled kernels read.

A model is packed into one ``float64`` vector (:func:`exoarm.physics.pack.pack`) so that
the compiled loop reads plain numbers, one compilation serves every model of the same
components, and a batch is a 2-D array of such rows. The compiled physics works in a
second flat vector, the workspace, and the integrator sums its metrics into a third,
the accumulator. This module fixes all three layouts; it imports nothing of exoarm, so
that the model, the physics and the simulation agree on one table of offsets.

Sizes are bounded (``MAX_*``) so that every offset is a constant of the compiled code.
Indices of joints, links and cuffs stored in the vectors count from 0.
"""

from __future__ import annotations

from enum import IntEnum

MAX_JOINTS = 7
MAX_ROWS = 14
MAX_CUFFS = 8
MAX_MASSES = 16
MAX_STATE = 4 * MAX_JOINTS          # angles, speeds, armature currents, controller states
MAX_STAGES = 8                      # Runge-Kutta stages of any shipped method


class Dh(IntEnum):
    """Fields of one D-H row: a (m), alpha (rad), d (m), offset (rad), whether the row
    has a joint, and the cosine and sine of alpha and of the offset."""

    A = 0
    ALPHA = 1
    D = 2
    OFFSET = 3
    IS_JOINT = 4
    COS_ALPHA = 5
    SIN_ALPHA = 6
    COS_OFFSET = 7
    SIN_OFFSET = 8


class Mass(IntEnum):
    """Fields of one point mass: link index, mass (kg), position in the link frame (m)."""

    LINK = 0
    MASS = 1
    X = 2
    Y = 3
    Z = 4


class Cuff(IntEnum):
    """Fields of one cuff's geometry: link index, point of application in the link frame
    (m), unit force direction in the link frame, index of the joint driving it."""

    LINK = 0
    X = 1
    Y = 2
    Z = 3
    AX = 4
    AY = 5
    AZ = 6
    JOINT = 7


DH_STRIDE = len(Dh)
MASS_STRIDE = len(Mass)
CUFF_STRIDE = len(Cuff)

# Component parameter blocks: a scalar parameter takes one slot, a per-joint or per-cuff
# parameter one slot per joint (cuff), MAX_JOINTS (MAX_CUFFS) in all.
BLOCK_SIZE = {"controller": 64, "scenario": 64, "human": 64, "desired_force": 16,
              "force_sensor": 16, "dynamics": 16}


def _offsets(sizes: list[tuple[str, int]]) -> tuple[dict[str, int], int]:
    out, pos = {}, 0
    for name, size in sizes:
        out[name] = pos
        pos += size
    return out, pos


_P, SIZE = _offsets([
    ("N_JOINTS", 1), ("N_ROWS", 1), ("N_CUFFS", 1), ("N_MASSES", 1), ("N_STATE", 1),
    ("BEFORE_SWITCH", 1), ("HAS_INDUCTANCE", 1), ("LAW", 1), ("LAW_DRIVE", 1),
    ("LAW_READS", 1), ("INTENT", 1),
    ("GRAVITY", 3),
    ("DH", MAX_ROWS * DH_STRIDE),
    ("MASSES", MAX_MASSES * MASS_STRIDE),
    ("LINK_INERTIA", MAX_JOINTS), ("MOTOR_INERTIA", MAX_JOINTS), ("FRICTION", MAX_JOINTS),
    ("KT", MAX_JOINTS), ("KE", MAX_JOINTS), ("RA", MAX_JOINTS), ("MU", MAX_JOINTS),
    ("UMAX", MAX_JOINTS), ("LA", MAX_JOINTS),
    ("STALL", MAX_JOINTS), ("MOTOR_GAIN", MAX_JOINTS), ("BACK_EMF", MAX_JOINTS),
    ("THETA0", MAX_JOINTS), ("OMEGA0", MAX_JOINTS),
    ("CUFFS", MAX_CUFFS * CUFF_STRIDE),
    ("D_AMP", 1), ("D_FREQ", 1), ("D_PHASE", 1), ("D_OFFSET", 1),
    *((f"BLOCK_{kind.upper()}", size) for kind, size in BLOCK_SIZE.items()),
    ("T_START", 1), ("T_FINAL", 1), ("T_SWITCH", 1), ("Y0", MAX_STATE),
    ("RTOL", 1), ("ATOL", 1), ("DT", 1), ("SUBSTEPS", 1), ("MAX_STEPS", 1), ("REFINE", 1),
    ("STEP_CONTROL", 1), ("ALL_METRICS", 1),
    ("DISCRETE", 1), ("RATE", 1), ("DELAY", 1), ("NOISE_STD", 1), ("BIAS", 1),
    ("ADC_BITS", 1), ("ADC_RANGE", 1), ("COUNTS", 1), ("NOISE_SEED", 1),
    ("HOLD_U", MAX_JOINTS), ("HOLD_UC", MAX_JOINTS), ("HOLD_RATE", MAX_JOINTS),
])
N_JOINTS = _P["N_JOINTS"]
N_ROWS = _P["N_ROWS"]
N_CUFFS = _P["N_CUFFS"]
N_MASSES = _P["N_MASSES"]
N_STATE = _P["N_STATE"]                # length of the state vector
BEFORE_SWITCH = _P["BEFORE_SWITCH"]    # 0 open, 1 shorted
HAS_INDUCTANCE = _P["HAS_INDUCTANCE"]  # 1 if some L_a > 0: currents are states
LAW = _P["LAW"]                        # code of a built-in controller type (dispatch.library)
LAW_DRIVE = _P["LAW_DRIVE"]            # 1 if u_C goes through the inverse motor model
LAW_READS = _P["LAW_READS"]            # bits: READS_U_E, READS_U_F (signals the law reads)
READS_U_E, READS_U_F = 1, 2
INTENT = _P["INTENT"]                  # code of a built-in scenario type
LIBRARY_CODE = {"controller": LAW, "scenario": INTENT}  # kinds dispatched by a code
GRAVITY = _P["GRAVITY"]                # m/s^2, base frame
DH = _P["DH"]
MASSES = _P["MASSES"]
LINK_INERTIA = _P["LINK_INERTIA"]      # kg m^2
MOTOR_INERTIA = _P["MOTOR_INERTIA"]    # kg m^2
FRICTION = _P["FRICTION"]              # N m s/rad
KT = _P["KT"]                          # N m/A
KE = _P["KE"]                          # V s/rad
RA = _P["RA"]                          # ohm
MU = _P["MU"]                          # gear ratio
UMAX = _P["UMAX"]                      # V
LA = _P["LA"]                          # H
STALL = _P["STALL"]                    # s = mu U_max k_t / R_a (Eq. 13), N m
MOTOR_GAIN = _P["MOTOR_GAIN"]          # mu k_t / R_a (Eq. 16), N m/V
BACK_EMF = _P["BACK_EMF"]              # k_e mu (Eq. 15, 16), V s/rad
THETA0 = _P["THETA0"]                  # rad
OMEGA0 = _P["OMEGA0"]                  # rad/s
CUFFS = _P["CUFFS"]
D_AMP = _P["D_AMP"]                    # N
D_FREQ = _P["D_FREQ"]                  # rad/s
D_PHASE = _P["D_PHASE"]                # rad
D_OFFSET = _P["D_OFFSET"]              # N
BLOCK = {kind: _P[f"BLOCK_{kind.upper()}"] for kind in BLOCK_SIZE}
T_START = _P["T_START"]                # s
T_FINAL = _P["T_FINAL"]                # s
T_SWITCH = _P["T_SWITCH"]              # s; stage 2 (controller on) from here
Y0 = _P["Y0"]                          # initial state
RTOL = _P["RTOL"]
ATOL = _P["ATOL"]
DT = _P["DT"]                          # output grid interval, s
SUBSTEPS = _P["SUBSTEPS"]              # fixed steps per output interval
MAX_STEPS = _P["MAX_STEPS"]
REFINE = _P["REFINE"]                  # ode45 output points per step (0: none)
STEP_CONTROL = _P["STEP_CONTROL"]      # 0 adaptive, 1 fixed steps
ALL_METRICS = _P["ALL_METRICS"]        # 1: every metric; 0: the force and angle errors only
# The sampled control loop ([control_loop]); the HOLD slots are what the loop holds
# between ticks, written by the integrator at each tick (0 when a row starts).
DISCRETE = _P["DISCRETE"]              # 1: the controller runs at ticks; 0: continuous
RATE = _P["RATE"]                      # loop rate, Hz
DELAY = _P["DELAY"]                    # command delay, ticks
NOISE_STD = _P["NOISE_STD"]            # force sensor noise, N
BIAS = _P["BIAS"]                      # force sensor offset, N
ADC_BITS = _P["ADC_BITS"]              # force ADC bits (0: no quantization)
ADC_RANGE = _P["ADC_RANGE"]            # force ADC full scale, N
COUNTS = _P["COUNTS"]                  # encoder counts per revolution (0: exact angles)
NOISE_SEED = _P["NOISE_SEED"]          # seed of the sensor noise
HOLD_U = _P["HOLD_U"]                  # held motor voltage per joint, V
HOLD_UC = _P["HOLD_UC"]                # held control torque per joint, N m
HOLD_RATE = _P["HOLD_RATE"]            # held rate of the law's state per joint

# The columns that define a batch's structure: rows that agree on them can share SIMD
# lanes (one loop over joints, rows, cuffs and masses for all lanes).
STRUCTURE = ([N_JOINTS, N_ROWS, N_CUFFS, N_MASSES, N_STATE, BEFORE_SWITCH, HAS_INDUCTANCE,
              LAW, LAW_DRIVE, LAW_READS, INTENT, DISCRETE]
             + [DH + DH_STRIDE * r + Dh.IS_JOINT for r in range(MAX_ROWS)]
             + [CUFFS + CUFF_STRIDE * c + f for c in range(MAX_CUFFS)
                for f in (Cuff.LINK, Cuff.JOINT)]
             + [MASSES + MASS_STRIDE * b + Mass.LINK for b in range(MAX_MASSES)])

BEFORE_SWITCH_CODES = {"open": 0, "shorted": 1}
STEP_CONTROL_CODES = {"adaptive": 0, "fixed": 1}

# How much of the closed loop an evaluation computes: the cuff forces only (what the
# metrics need), also the joint torques and motor outputs, or also M and C (Eq. 3).
# SENSED: the controller computer's view at a tick (measured angles, speeds and cuff
# forces, the forces from the workspace's MEAS slots), up to the command.
FORCES, OUTPUTS, FULL, SENSED = 0, 1, 2, 3

# ---------------------------------------------------------------------------------------
# Workspace: the scratch vector one trajectory's physics works in.
NF = MAX_JOINTS + 1                     # link frames 0..n
_W, W_SIZE = _offsets([
    ("R", 9 * NF),                      # link-frame rotations R_k^0, row-major
    ("O", 3 * NF),                      # link-frame origins, m
    ("M", MAX_JOINTS * MAX_JOINTS),     # inertia matrix (row-major), kg m^2
    ("C", MAX_JOINTS),                  # Coriolis/centrifugal vector, N m
    ("G", MAX_JOINTS),                  # gravity vector, N m
    ("S", 6 * MAX_JOINTS),              # axis angular velocities, origin velocities
    ("J", 3 * MAX_JOINTS),              # one point's position-Jacobian columns, m/rad
    ("CS", 2 * MAX_JOINTS),             # cos, sin of the joint angles
    ("INTENT", 2 * MAX_JOINTS),         # wearer's intended angle (rad) and speed (rad/s)
    ("CUFF", 4 * MAX_CUFFS),            # per cuff: F_H, F_ds, F_ms, e_F (N)
    ("JNT", 7 * MAX_JOINTS),            # per joint: see Jnt
    ("MEAS", MAX_CUFFS),                # measured cuff force at a tick (SENSED), N
])
W_R, W_O, W_M, W_C, W_G = _W["R"], _W["O"], _W["M"], _W["C"], _W["G"]
W_S, W_CS, W_INTENT, W_CUFF, W_JNT = _W["S"], _W["CS"], _W["INTENT"], _W["CUFF"], _W["JNT"]
W_MEAS, W_J = _W["MEAS"], _W["J"]


class CuffOut(IntEnum):
    """Per-cuff outputs in the workspace, N."""

    F_H = 0     # wearer's force (Eq. 5, 6)
    F_DS = 1    # desired force (Eq. 8)
    F_MS = 2    # measured force (Eq. 10)
    E_F = 3     # force error (Eq. 9)


class Jnt(IntEnum):
    """Per-joint outputs in the workspace."""

    U_H = 0     # wearer's torque J^T F_H (Eq. 7), N m
    U_E = 1     # mapped force error J^T e_F (Eq. 11), N m
    U_C = 2     # control torque (Eq. 12), N m
    U_S = 3     # motor voltage (Eq. 13), V
    U_M = 4     # motor torque (Eq. 14, 16), N m
    TAU = 5     # generalized force u_M + u_H - C - G - b omega, N m
    U_F = 6     # mapped measured force J^T F_ms, N m


CUFF_OUT = len(CuffOut)
JNT_OUT = len(Jnt)

# ---------------------------------------------------------------------------------------
# Accumulator: sums over the output grid, from which the metrics are computed.
_A, ACC_SIZE = _offsets([
    ("SUM_EF2", MAX_CUFFS),             # sum of e_F^2 per cuff, N^2
    ("COUNT", 1),                       # number of grid samples
    ("PEAK_ERR", MAX_JOINTS),           # max |theta_ds - theta| per joint, rad
    ("FINAL_ERR", MAX_JOINTS),          # theta_ds - theta at the last sample, rad
    ("SUM_TH2", MAX_JOINTS),            # sum of (theta_ds - theta)^2, rad^2
    ("REF_SUM_EF2", MAX_CUFFS),         # e_F^2 sums at ode45's refined points
    ("REF_COUNT", 1),
    # with ALL_METRICS only:
    ("SUM_FH2", MAX_CUFFS),             # sum of F_H^2 per cuff, N^2
    ("PEAK_FH", MAX_CUFFS),             # max |F_H| per cuff, N
    ("TARGET", MAX_JOINTS),             # theta_ds at the final time, rad
    ("LAST_OUT", MAX_JOINTS),           # last sample time outside the 2 % band, s (-1: none)
    ("OVER", MAX_JOINTS),               # max excursion beyond TARGET, away from theta0, rad
    ("PEAK_U", MAX_JOINTS),             # max |U| per joint, V
    ("AT_LIMIT", MAX_JOINTS),           # samples with |U| >= LIMIT_FRACTION U_max
    ("SUM_PE", MAX_JOINTS),             # sum of U I per joint, W
    ("EDGE_PE", MAX_JOINTS),            # U I at the first plus the last sample, W
    ("SUM_PM", MAX_JOINTS),             # sum of u_M omega per joint, W
    ("EDGE_PM", MAX_JOINTS),            # u_M omega at the first plus the last sample, W
])
ACC_SUM_EF2, ACC_COUNT, ACC_PEAK_ERR = _A["SUM_EF2"], _A["COUNT"], _A["PEAK_ERR"]
ACC_FINAL_ERR, ACC_SUM_TH2 = _A["FINAL_ERR"], _A["SUM_TH2"]
ACC_REF_SUM_EF2, ACC_REF_COUNT = _A["REF_SUM_EF2"], _A["REF_COUNT"]
ACC_SUM_FH2, ACC_PEAK_FH, ACC_TARGET = _A["SUM_FH2"], _A["PEAK_FH"], _A["TARGET"]
ACC_LAST_OUT, ACC_OVER, ACC_PEAK_U = _A["LAST_OUT"], _A["OVER"], _A["PEAK_U"]
ACC_AT_LIMIT, ACC_SUM_PE, ACC_EDGE_PE = _A["AT_LIMIT"], _A["SUM_PE"], _A["EDGE_PE"]
ACC_SUM_PM, ACC_EDGE_PM = _A["SUM_PM"], _A["EDGE_PM"]
SETTLING_BAND = 0.02                    # settling band, fraction of the step
LIMIT_FRACTION = 0.99                   # |U| from this fraction of U_max is "at the limit"

# Work counters (int64): evaluations, accepted and rejected steps, next grid index.
CNT_NFEV, CNT_NACCEPT, CNT_NREJECT, CNT_NEXT = 0, 1, 2, 3
CNT_SIZE = 4


# How an integration ended (status codes).
OK, BLOWUP, STEP_TOO_SMALL, TOO_MANY_STEPS, NOT_POSITIVE_DEFINITE = 0, 1, 2, 3, 4
STATUS_TEXT = {
    OK: "reached the final time",
    BLOWUP: "state became non-finite (blow-up)",
    STEP_TOO_SMALL: "step size fell below the minimum",
    TOO_MANY_STEPS: "exceeded solver.max_steps",
    NOT_POSITIVE_DEFINITE: "inertia matrix not positive definite",
}
