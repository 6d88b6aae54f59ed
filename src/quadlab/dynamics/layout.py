"""The one documented layout of the vehicle state and of the derived coefficients.

State ``x`` (float64, shape ``(NX,)``, or ``(N, NX)`` for a batch of N vehicles):

======  =========  ======================================================  =======
slice   name       meaning                                                  unit
======  =========  ======================================================  =======
0:3     POS        position of the centre of mass in NED, ``p_n``           m
3:6     VEL        velocity in NED, ``v_n``                                 m/s
6:10    QUAT       attitude ``q_nb`` [w, x, y, z], body → NED               –
10:13   OMEGA      body rates ``omega_b`` (p, q, r), FRD                    rad/s
13:17   W          rotor speeds ω1..ω4 (magnitudes, ≥ 0), M1..M4            rad/s
17:21   WD         rotor accelerations (tf2 motor state; bldc: derived)     rad/s²
21      BQ         charge drawn from the battery                            C
22      BVRC       battery polarisation (RC branch) voltage                 V
======  =========  ======================================================  =======

Coefficients ``c`` (float64, shape ``(NC,)``) are derived once from an
:class:`~quadlab.params.Airframe` and the physics step by
:func:`quadlab.dynamics.coefficients.derive`; the index constants below are compile-time
constants for the numba kernels.  Nothing here is mutable state.
"""

from __future__ import annotations

__all__ = ["NX", "POS", "VEL", "QUAT", "OMEGA", "W", "WD", "BQ", "BVRC", "STATE_NAMES", "NC"]

# ----------------------------------------------------------------------------- state
POS = slice(0, 3)
VEL = slice(3, 6)
QUAT = slice(6, 10)
OMEGA = slice(10, 13)
W = slice(13, 17)
WD = slice(17, 21)
BQ = 21
BVRC = 22
NX = 23

STATE_NAMES = (
    ["pos_n_x", "pos_n_y", "pos_n_z", "vel_n_x", "vel_n_y", "vel_n_z"]
    + ["q_w", "q_x", "q_y", "q_z", "omega_b_x", "omega_b_y", "omega_b_z"]
    + [f"w{i}" for i in range(1, 5)]
    + [f"wdot{i}" for i in range(1, 5)]
    + ["batt_charge_C", "batt_vrc_V"]
)

# ----------------------------------------------------------------------- coefficients
C_MASS = 0            # kg
C_G = 1               # m/s^2
C_J = 2               # 9: inertia tensor, row-major, kg m^2
C_JINV = 11           # 9: its inverse
C_KFT = 20            # 3: translational drag, N s/m (world axes, 2.24)
C_KFA = 23            # 3: aerodynamic friction, N m s^2 (body axes, 2.27 corrected)
C_B = 26              # thrust coefficient, N s^2
C_D = 27              # torque coefficient, N m s^2
C_JR = 28             # rotor + propeller inertia, kg m^2
C_RX = 29             # 4: rotor x positions (FRD), m
C_RY = 33             # 4: rotor y positions (FRD), m
C_SPIN = 37           # 4: spin sign s_i (FRD z of the spin direction)
C_MOTOR_MODEL = 41    # 0 = bldc, 1 = tf2
C_KE = 42             # back-EMF constant = torque constant, V s/rad
C_RM = 43             # winding resistance, ohm
C_I0 = 44             # no-load current, A
C_KTF = 45            # tf2 gain K, rad/s/V
C_EFF = 46            # tf2 efficiency (current estimate)
C_PHI_H = 47          # 4: tf2 transition matrix over dt/2, row-major
C_GAM_H = 51          # 2: tf2 input vector over dt/2
C_PHI_F = 53          # 4: tf2 transition matrix over dt
C_GAM_F = 57          # 2: tf2 input vector over dt
C_PWM_MIN = 59        # us
C_PWM_MAX = 60        # us
C_PWM_IDLE = 61       # us
C_BATT_MODEL = 62     # 0 = lipo, 1 = ideal
C_CELLS = 63          # series cells
C_CAP = 64            # capacity, C
C_R0 = 65             # ohm
C_R1 = 66             # ohm
C_TAU1 = 67           # s
C_CUTOFF = 68         # V per cell
C_AVIONICS = 69       # A
C_NOMINAL = 70        # V per cell (ideal source)
C_SOC0 = 71           # initial state of charge
C_DT = 72             # physics step, s
C_OCV_N = 73          # number of OCV points (<= OCV_MAX)
C_OCV_SOC = 74        # 16: state-of-charge break points
C_OCV_V = 90          # 16: V per cell
# Derived once so the hot loop divides by nothing:
C_MA = 106            # bldc: K_e/(R J_r), rad/s^2 per V
C_MB = 107            # bldc: K_e^2/(R J_r), 1/s
C_MD = 108            # bldc: d/J_r, 1/rad
C_MF = 109            # bldc: K_e i0/J_r, rad/s^2 (friction)
C_INV_CAP = 110       # 1/capacity, 1/C
C_RC_DECAY = 111      # exp(-dt/tau1)
C_OCV_TAB = 112       # 101: OCV per cell on the uniform grid soc = 0, 0.01, ..., 1 (V)
C_INV_MASS = 213      # 1/m, 1/kg
C_INV_RM = 214        # 1/R, 1/ohm
C_INV_KE = 215        # 1/K_e, rad/(V s)
C_INV_EFF = 216       # 1/efficiency
C_BENCH_MODE = 217    # 0 free flight, 1 single-axis hinge, 2 3-DoF gimbal, 3 bifilar suspension
C_BENCH_AXIS = 218    # single-axis bench: 0 roll (hinge along x_b), 1 pitch (along y_b)
C_BENCH_FRIC = 219    # 3: viscous bench friction per body axis, N m s/rad
C_BIFILAR_K = 222     # bifilar restoring stiffness m g r^2 / L, N m/rad
C_THRUST_SCALE = 223  # 4: per-rotor thrust factor of the plant (1 = healthy; a weak motor < 1)
C_HALF_INV_MD = 227   # bldc: J_r/(2 d) = 1/(2 C_MD), rad
C_INV_PWM_SPAN = 228  # 1/(pwm_max - pwm_min), 1/us
NC = 229
OCV_MAX = 16
OCV_GRID = 100        # intervals of the uniform OCV table

#: Size of each coefficient block (checked against the offsets by the tests).
COEFF_SIZES = {
    "C_MASS": 1,
    "C_G": 1,
    "C_J": 9,
    "C_JINV": 9,
    "C_KFT": 3,
    "C_KFA": 3,
    "C_B": 1,
    "C_D": 1,
    "C_JR": 1,
    "C_RX": 4,
    "C_RY": 4,
    "C_SPIN": 4,
    "C_MOTOR_MODEL": 1,
    "C_KE": 1,
    "C_RM": 1,
    "C_I0": 1,
    "C_KTF": 1,
    "C_EFF": 1,
    "C_PHI_H": 4,
    "C_GAM_H": 2,
    "C_PHI_F": 4,
    "C_GAM_F": 2,
    "C_PWM_MIN": 1,
    "C_PWM_MAX": 1,
    "C_PWM_IDLE": 1,
    "C_BATT_MODEL": 1,
    "C_CELLS": 1,
    "C_CAP": 1,
    "C_R0": 1,
    "C_R1": 1,
    "C_TAU1": 1,
    "C_CUTOFF": 1,
    "C_AVIONICS": 1,
    "C_NOMINAL": 1,
    "C_SOC0": 1,
    "C_DT": 1,
    "C_OCV_N": 1,
    "C_OCV_SOC": 16,
    "C_OCV_V": 16,
    "C_MA": 1,
    "C_MB": 1,
    "C_MD": 1,
    "C_MF": 1,
    "C_INV_CAP": 1,
    "C_RC_DECAY": 1,
    "C_OCV_TAB": 101,
    "C_INV_MASS": 1,
    "C_INV_RM": 1,
    "C_INV_KE": 1,
    "C_INV_EFF": 1,
    "C_BENCH_MODE": 1,
    "C_BENCH_AXIS": 1,
    "C_BENCH_FRIC": 3,
    "C_BIFILAR_K": 1,
    "C_THRUST_SCALE": 4,
    "C_HALF_INV_MD": 1,
    "C_INV_PWM_SPAN": 1,
}
