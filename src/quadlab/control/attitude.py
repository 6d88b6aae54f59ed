"""The thesis's attitude controller (3.28, with the ERRATA corrections): three angle PIDs
straight to body torque, hover thrust, the geometric mixer and the ESC output map.

This block is replaceable: the simulator calls :func:`controller_tick` with the measured
attitude and body rates and gets four ESC pulses back; everything it needs is in its own
coefficient array ``cc`` (from :func:`controller_coefficients`) plus the *nominal*
airframe's plant coefficients ``cn`` for the ESC map, so a Monte Carlo plant can differ
from what the controller believes.

Two structures (``[controller] structure``): the thesis's ``angle_pid`` (angle error →
PID → torque) and ``cascade`` (angle error × P → body-rate setpoint → rate PID →
torque, as PX4, Betaflight and dRehmFlight do).  Either works on ZYX Euler-angle errors
(the thesis) or on the quaternion error ``q*⊗q_sp`` (``attitude_error = "quaternion"``).

Controller coefficient layout (``cc``; the ``CC_*`` constants below): angle gains,
limits, flags, hover thrust, ``A⁻¹``, period, D low-pass α, thrust cap, structure,
error type, cascade P gains, rate gains and limits, integrator-reset thrust, the outer
loops, and the gains and derivative mode the three torque PIDs run with (a copy of the
angle or the rate gains, by structure).
Controller state (``cs``): the three torque PIDs' states (4 each, :mod:`quadlab.control.pid`;
the angle PIDs, or the cascade's rate PIDs), first-call flag, the mixer's last saturation
flags, the outer loops' states.
"""

from __future__ import annotations

import math

import numpy as np

from quadlab._jit import asin, atan2, kernel, sqrt
from quadlab.constants import G0
from quadlab.control.mixer import allocation_matrix, mix_values
from quadlab.control.outer import CC_OUT, CS_OUT, N_OUT_CC, N_OUT_CS, outer_coefficients
from quadlab.control.pid import DERIV_ERROR, DERIV_MEASUREMENT, DERIV_RATE, pid_update, wrap_pi
from quadlab.dynamics import layout as L
from quadlab.dynamics.motor import steady_speed, voltage_for_speed
from quadlab.params.types import Airframe

__all__ = [
    "NCC",
    "NCS",
    "controller_coefficients",
    "controller_reset",
    "controller_tick",
    "euler_rates",
    "esc_pulse",
    "esc_pulse_value",
    "lean_controller",
    "d_filter_alpha",
]

CC_GAINS = 0
CC_ILIM = 9
CC_TLIM = 10
CC_TILT = 13
CC_DERIV = 14
CC_HOVER = 15
CC_AINV = 16
CC_DT = 32
CC_ALPHA = 33
CC_TMAX = 34
CC_STRUCT = 35      # 0 angle_pid, 1 cascade
CC_QERR = 36        # 1: quaternion attitude error
CC_ANGLE_KP = 37    # 3: cascade outer P, 1/s
CC_RATE_GAINS = 40  # 9: cascade rate PIDs (kp, ki, kd per axis), N m s/rad
CC_RATE_LIM = 49    # 3: rate setpoint limits, rad/s
CC_IRESET = 52      # thrust (N) below which the integrators are held at zero
CC_PID = 68         # 9: the gains the three torque PIDs run with (angle or rate gains, by structure)
CC_PID_DERIV = 77   # the torque PIDs' derivative mode (the cascade's rate PIDs: on the measurement)
NCC = 78            # 56:68 the outer loops (quadlab.control.outer), 68:78 the torque PIDs
# CC_PID and CC_PID_DERIV are derived (like CC_AINV): controller_coefficients copies them from
# CC_GAINS / CC_RATE_GAINS / CC_DERIV by CC_STRUCT.  Change the airframe and derive again;
# editing those source entries of an existing array does not reach the torque PIDs.

CS_PID = 0          # 12: the three torque PIDs' states (angle PIDs, or the cascade's rate PIDs)
CS_FIRST = 12
CS_SAT = 13
NCS = CS_OUT + N_OUT_CS  # 16:30 the outer loops


def controller_coefficients(af: Airframe) -> np.ndarray:
    """Controller coefficient array ``cc`` (shape ``(NCC,)``) for airframe ``af``."""
    c = af.controller
    cc = np.zeros(NCC)
    cc[CC_GAINS : CC_GAINS + 9] = af.torque_gains().ravel()
    cc[CC_ILIM] = c.integrator_limit
    cc[CC_TLIM : CC_TLIM + 3] = c.torque_limit_Nm
    cc[CC_TILT] = 1.0 if c.tilt_compensation else 0.0
    cc[CC_DERIV] = DERIV_ERROR if c.derivative == "error" else DERIV_RATE
    cc[CC_HOVER] = af.body.mass_kg * G0
    cc[CC_AINV : CC_AINV + 16] = np.linalg.inv(allocation_matrix(af.rotors)).ravel()
    cc[CC_DT] = 1.0 / c.rate_hz
    cc[CC_ALPHA] = d_filter_alpha(c.d_cutoff_hz, 1.0 / c.rate_hz)
    cc[CC_TMAX] = 2.0 * af.body.mass_kg * G0
    cc[CC_STRUCT] = 0.0 if c.structure == "angle_pid" else 1.0
    cc[CC_QERR] = 1.0 if c.attitude_error == "quaternion" else 0.0
    cc[CC_ANGLE_KP : CC_ANGLE_KP + 3] = c.angle_kp
    cc[CC_RATE_GAINS : CC_RATE_GAINS + 9] = af.torque_gains("rate").ravel()
    cc[CC_RATE_LIM : CC_RATE_LIM + 3] = np.radians(c.rate_limit_dps)
    cc[CC_IRESET] = c.i_reset_thrust * af.body.mass_kg * G0
    cascade = c.structure == "cascade"
    cc[CC_PID : CC_PID + 9] = cc[CC_RATE_GAINS : CC_RATE_GAINS + 9] if cascade else cc[CC_GAINS : CC_GAINS + 9]
    cc[CC_PID_DERIV] = DERIV_MEASUREMENT if cascade else cc[CC_DERIV]
    cc[CC_OUT : CC_OUT + N_OUT_CC] = outer_coefficients(c.outer, af.body.mass_kg, G0, c.rate_hz)
    return cc


def d_filter_alpha(cutoff_hz: float, dt: float) -> float:
    """First-order low-pass coefficient ``dt / (dt + 1/(2π fc))`` (1 = no filter)."""
    if cutoff_hz <= 0:
        return 1.0
    return dt / (dt + 1.0 / (2.0 * math.pi * cutoff_hz))


@kernel
def controller_reset(cs):
    """Zero the controller state and mark the next tick as the first."""
    for i in range(cs.shape[0]):
        cs[i] = 0.0
    cs[CS_FIRST] = 1.0
    cs[CS_OUT + 11] = -1.0  # outer loop: no GPS fix pending


@kernel(inline=True)
def euler_rates(sr, cr, sp, cp, p, q, r):
    """ZYX Euler angle rates (rad/s) from body rates (thesis 2.6), given the sines and
    cosines of roll (``sr, cr``) and pitch (``sp, cp``)."""
    if abs(cp) < 1e-6:
        cp = 1e-6 if cp >= 0.0 else -1e-6
    icp = 1.0 / cp
    tp = sp * icp
    return p + sr * tp * q + cr * tp * r, cr * q - sr * r, (sr * q + cr * r) * icp


@kernel
def esc_pulse_value(cn, w, inv_v):
    """The ESC pulse (µs) of one armed motor that holds ``w`` (rad/s), given 1/(battery
    voltage) ``inv_v``: inverts the nominal steady-state motor model (docs/algorithms.md,
    ESC mapping)."""
    lo = cn[L.C_PWM_MIN]
    duty = min(1.0, max(0.0, voltage_for_speed(cn, w) * inv_v))
    return max(cn[L.C_PWM_IDLE], lo + duty * (cn[L.C_PWM_MAX] - lo))


@kernel
def esc_pulse(cn, w_cmd, v_batt, armed, pwm_out):
    """ESC pulses (µs) that hold ``w_cmd`` (4, rad/s) at battery voltage ``v_batt`` (V);
    the minimum pulse when not ``armed`` (:func:`esc_pulse_value` per motor)."""
    inv_v = 1.0 / max(v_batt, 1e-3)
    for i in range(4):
        pwm_out[i] = esc_pulse_value(cn, w_cmd[i], inv_v) if armed else cn[L.C_PWM_MIN]


@kernel(inline=True)
def _quat_error(qw, qx, qy, qz, roll_sp, pitch_sp, yaw_sp):
    """Rotation vector (rad, body axes) of ``q*⊗q_sp``, the shorter way round."""
    cr, sr = math.cos(0.5 * roll_sp), math.sin(0.5 * roll_sp)
    cp, sp_ = math.cos(0.5 * pitch_sp), math.sin(0.5 * pitch_sp)
    cy, sy = math.cos(0.5 * yaw_sp), math.sin(0.5 * yaw_sp)
    dw = cr * cp * cy + sr * sp_ * sy
    dx = sr * cp * cy - cr * sp_ * sy
    dy = cr * sp_ * cy + sr * cp * sy
    dz = cr * cp * sy - sr * sp_ * cy
    # conj(q) ⊗ q_sp
    ew = qw * dw + qx * dx + qy * dy + qz * dz
    ex = qw * dx - qx * dw - qy * dz + qz * dy
    ey = qw * dy + qx * dz - qy * dw - qz * dx
    ez = qw * dz - qx * dy + qy * dx - qz * dw
    if ew < 0.0:  # q and -q are one attitude: take the shorter rotation
        ew, ex, ey, ez = -ew, -ex, -ey, -ez
    n = sqrt(ex * ex + ey * ey + ez * ez)
    k = 2.0 * math.atan2(n, ew) / n if n > 1e-12 else 2.0
    return k * ex, k * ey, k * ez


@kernel(inline=True)
def lean_controller(cc):
    """True if the controller ``cc`` needs no library calls (Euler-angle errors; the
    quaternion error takes sines, cosines and an atan2 of the setpoint): the batch then
    runs its ticks as one SIMD loop over a block of vehicles, ``controller_tick(...,
    lean=True)``."""
    return cc[CC_QERR] == 0.0


@kernel(inline=True)
def controller_tick(cc, cn, cs, q, omega, sp, v_batt, dt, pwm_out, cmd_out, lean=False):
    """One tick of the attitude controller (``angle_pid`` or ``cascade``).

    Parameters
    ----------
    cc : ndarray (NCC,)
        Controller coefficients.
    cn : ndarray (NC,)
        Nominal plant coefficients (for the ESC map).
    cs : ndarray (NCS,)
        Controller state (updated).
    q : ndarray (4,)
        Measured attitude q_nb.
    omega : ndarray (3,)
        Measured body rates, rad/s.
    sp : ndarray (4,)
        Setpoint: roll, pitch, yaw (rad, ZYX), thrust (N; NaN = hover m·g).
    v_batt : float
        Battery voltage the ESC map assumes, V.
    dt : float
        Time since the previous tick, s.
    pwm_out : ndarray (4,)
        ESC pulses, µs (output).
    cmd_out : ndarray (≥17,)
        Thrust (N), torque (3, N·m), rotor speed command (4, rad/s), saturation (3),
        the measured roll, pitch, yaw (rad), the body-rate setpoint (3, rad/s; cascade).
    lean : bool
        The controller is a :func:`lean_controller` (a compile-time constant in the
        batch's SIMD loop: the quaternion-error code is compiled out).

    The structure is selected per vehicle with values only (no stores or loads under a
    branch), so a block of vehicles' ticks compiles to one SIMD loop.  The quaternion
    error is a real branch with library calls (``_quat_error``): ``lean=True`` compiles it
    out, and the batch runs such controllers one vehicle at a time.
    """
    qw, qx, qy, qz = q[0], q[1], q[2], q[3]
    # ZYX Euler angles and their sines/cosines straight from q (no extra trig calls).
    r_y = 2.0 * (qw * qx + qy * qz)
    r_x = 1.0 - 2.0 * (qx * qx + qy * qy)
    s_pitch = min(1.0, max(-1.0, 2.0 * (qw * qy - qx * qz)))
    roll = atan2(r_y, r_x)  # quadlab._jit's: no library calls (2 ulp)
    pitch = asin(s_pitch)
    yaw = atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    c_pitch = sqrt(max(0.0, 1.0 - s_pitch * s_pitch))
    hr = sqrt(r_y * r_y + r_x * r_x)  # = cos(pitch) away from gimbal lock
    inv_hr = 1.0 / hr
    s_roll, c_roll = (r_y * inv_hr, r_x * inv_hr) if hr > 1e-12 else (0.0, 1.0)
    p, q_, r = omega[0], omega[1], omega[2]

    first = cs[CS_FIRST] != 0.0
    quat = (not lean) and cc[CC_QERR] != 0.0
    cascade = cc[CC_STRUCT] != 0.0
    if quat:
        e0, e1, e2 = _quat_error(qw, qx, qy, qz, sp[0], sp[1], sp[2])
    else:
        e0, e1, e2 = sp[0] - roll, sp[1] - pitch, wrap_pi(sp[2] - yaw)

    thrust = cc[CC_HOVER] if math.isnan(sp[3]) else sp[3]
    if cc[CC_TILT] != 0.0:
        tilt = c_roll * c_pitch
        thrust = thrust / tilt if tilt > 0.5 else thrust / 0.5
    thrust = min(thrust, cc[CC_TMAX])

    # Cascade: attitude error × P → body-rate setpoint (Euler-rate setpoints → body rates,
    # thesis 2.5 with row 3 corrected, unless the error is already a body-axis rotation).
    k = CC_ANGLE_KP
    ed0, ed1, ed2 = cc[k] * e0, cc[k + 1] * e1, cc[k + 2] * e2
    if not quat:
        ed0, ed1, ed2 = (ed0 - s_pitch * ed2, c_roll * ed1 + s_roll * c_pitch * ed2,
                         -s_roll * ed1 + c_roll * c_pitch * ed2)
    lim = CC_RATE_LIM
    rsp0 = min(cc[lim], max(-cc[lim], ed0))
    rsp1 = min(cc[lim + 1], max(-cc[lim + 1], ed1))
    rsp2 = min(cc[lim + 2], max(-cc[lim + 2], ed2))
    # The three torque PIDs' inputs: setpoint, measurement, measured rate of each axis.
    if cascade:  # rate PIDs (D on the gyro's measurement)
        r0, r1, r2, y0, y1, y2, d0, d1, d2 = rsp0, rsp1, rsp2, p, q_, r, 0.0, 0.0, 0.0
    elif quat:  # thesis 3.28 on the body-axis error; D on the body rates
        r0, r1, r2, y0, y1, y2 = e0, e1, e2, 0.0, 0.0, 0.0
        d0, d1, d2 = p, q_, r
    else:  # thesis 3.28: angle PIDs; D from the Euler rates of the measured body rates
        r0, r1, r2, y0, y1, y2 = sp[0], sp[1], sp[2], roll, pitch, yaw
        d0, d1, d2 = euler_rates(s_roll, c_roll, s_pitch, c_pitch, p, q_, r)
    if not cascade:
        rsp0, rsp1, rsp2 = 0.0, 0.0, 0.0
    mode = int(cc[CC_PID_DERIV])
    ilim = cc[CC_ILIM]
    alpha = cc[CC_ALPHA]
    sat_rp = cs[CS_SAT] != 0.0
    sat_y = cs[CS_SAT + 2] != 0.0
    g = CC_PID
    tx = pid_update(cc[g], cc[g + 1], cc[g + 2], ilim, cc[CC_TLIM], alpha, mode, False, first,
                    r0, y0, d0, dt, sat_rp, cs, CS_PID)
    ty = pid_update(cc[g + 3], cc[g + 4], cc[g + 5], ilim, cc[CC_TLIM + 1], alpha, mode, False, first,
                    r1, y1, d1, dt, sat_rp, cs, CS_PID + 4)
    tz = pid_update(cc[g + 6], cc[g + 7], cc[g + 8], ilim, cc[CC_TLIM + 2], alpha, mode,
                    not (quat or cascade), first, r2, y2, d2, dt, sat_y, cs, CS_PID + 8)
    cs[CS_FIRST] = 0.0
    low = thrust < cc[CC_IRESET]  # on the ground / low throttle: no integrator build-up
    for i in range(3):
        cs[CS_PID + 4 * i] = 0.0 if low else cs[CS_PID + 4 * i]

    w_max = steady_speed(cn, v_batt)
    w0, w1, w2, w3, sat0, sat1, sat2 = mix_values(cc, CC_AINV, thrust, tx, ty, tz, w_max * w_max)
    cs[CS_SAT] = sat0
    cs[CS_SAT + 1] = sat1
    cs[CS_SAT + 2] = sat2
    inv_v = 1.0 / max(v_batt, 1e-3)
    pwm_out[0] = esc_pulse_value(cn, w0, inv_v)
    pwm_out[1] = esc_pulse_value(cn, w1, inv_v)
    pwm_out[2] = esc_pulse_value(cn, w2, inv_v)
    pwm_out[3] = esc_pulse_value(cn, w3, inv_v)
    cmd_out[0] = thrust
    cmd_out[1] = tx
    cmd_out[2] = ty
    cmd_out[3] = tz
    cmd_out[4] = w0
    cmd_out[5] = w1
    cmd_out[6] = w2
    cmd_out[7] = w3
    cmd_out[8] = sat0
    cmd_out[9] = sat1
    cmd_out[10] = sat2
    cmd_out[11] = roll
    cmd_out[12] = pitch
    cmd_out[13] = yaw
    cmd_out[14] = rsp0
    cmd_out[15] = rsp1
    cmd_out[16] = rsp2
