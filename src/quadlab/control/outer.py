"""Outer loops: altitude hold on the sonar (with a barometer-free fallback on the
vertical velocity) and position hold / waypoint following on GPS-rate fixes.

They run before the attitude controller and turn position setpoints into its inputs:
``altitude`` → thrust, ``north``/``east`` → roll/pitch setpoints (rotated by the measured
yaw).  Measurements are "truth plus noise" at the sensors' rates: the sonar every
1/``sonar_rate_hz`` (lost above ``sonar_max_m``, below 2 cm, or tilted out of its 15° cone),
GPS fixes every 1/``gps_rate_hz`` arriving ``gps_latency_s`` late with a slow correlated
position error.  The noise histories are drawn in Python from the run's seeded generator
(:func:`outer_noise`) and indexed here, so runs are reproducible.

With the estimator in the loop (``[estimator]`` in the scenario) the rows carry the
sensor models' own readings instead (``quadlab.sensors``: HC-SR04 with its cone, range
limits and dropouts; NEO-7M with its rate, latency and correlated error) — ``measured``
mode: sonar range (NaN = no echo), GPS north, east, v_north, v_east, vertical-velocity
estimate, and the two new-sample flags.

Outer state lives in the controller state ``cs[CS_OUT:]``; coefficients in ``cc[CC_OUT:]``.
"""

from __future__ import annotations

import math

import numpy as np

from quadlab._jit import kernel

__all__ = ["CC_OUT", "CS_OUT", "N_OUT_CC", "N_OUT_CS", "NOISE_COLS", "outer_coefficients",
           "outer_noise", "outer_loop"]

CC_OUT = 56
N_OUT_CC = 12   # alt kp ki kd, pos kp kd, tilt max, sonar max, sonar div, gps div, gps lat, mass, g
CS_OUT = 16
N_OUT_CS = 14   # alt integral, h, sonar valid, gps n e vn ve, pending n e vn ve, release, valid, -
NOISE_COLS = 8  # sonar, gps n, gps e, gps vn, gps ve, vz, [measured mode:] sonar new, gps new


def outer_coefficients(op, mass_kg: float, g: float, ctrl_hz: float) -> np.ndarray:
    """The outer-loop block of the controller coefficients (length ``N_OUT_CC``)."""
    return np.array([
        op.alt_kp, op.alt_ki, op.alt_kd, op.pos_kp, op.pos_kd, math.radians(op.tilt_max_deg),
        op.sonar_max_m, max(1, round(ctrl_hz / op.sonar_rate_hz)), max(1, round(ctrl_hz / op.gps_rate_hz)),
        round(op.gps_latency_s * ctrl_hz), mass_kg, g,
    ])


def outer_noise(op, n: int, dt: float, rng: np.random.Generator) -> np.ndarray:
    """Measurement noise per controller tick, shape ``(n, NOISE_COLS)``."""
    from quadlab.sim.scenario import dryden_wind  # first-order Gauss-Markov generator

    out = np.zeros((n, NOISE_COLS))
    out[:, 0] = op.sonar_noise_m * rng.standard_normal(n)
    slow = dryden_wind(n, dt, [op.gps_noise_m, op.gps_noise_m, 0.0], op.gps_noise_time_s, 1.0, rng)
    out[:, 1:3] = slow[:, 0:2]
    out[:, 3:5] = op.gps_vel_noise_m_s * rng.standard_normal((n, 2))
    out[:, 5] = op.vz_noise_m_s * rng.standard_normal(n)
    return out


@kernel
def outer_loop(cc, cs, x, q, sp, noise, k, sp_out, measured=False):
    """Turn position/altitude setpoints ``sp[4:7]`` into attitude/thrust setpoints.

    Parameters
    ----------
    cc, cs : ndarray
        Controller coefficients and state (outer blocks at ``CC_OUT``/``CS_OUT``).
    x : ndarray (NX,)
        True plant state (the measurements are made from it, plus noise).
    q : ndarray (4,)
        The attitude the controller believes (truth or the estimate): used for the yaw
        rotation and the sonar's tilt correction.
    sp : ndarray (7,)
        Scheduled roll, pitch, yaw (rad), thrust (N), north, east (m), altitude (m, up);
        NaN in 4:7 means "not commanded".
    noise : ndarray (NOISE_COLS,)
        This tick's measurement noise (or, with ``measured``, the sensor readings).
    k : int
        Tick index.
    sp_out : ndarray (4,)
        Roll, pitch, yaw setpoints (rad) and thrust (N) for the attitude controller.
    measured : bool
        ``noise`` holds the sensor models' readings, not noise to add to the truth.
    """
    o = CC_OUT
    s = CS_OUT
    for i in range(4):
        sp_out[i] = sp[i]
    qw, qx, qy, qz = q[0], q[1], q[2], q[3]
    tilt = (1.0 - 2.0 * (qx * qx + qy * qy))  # cos(roll) cos(pitch) = R[2,2]
    yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    mass, g = cc[o + 10], cc[o + 11]
    dt = cc[32]
    # --- altitude hold (sonar), fallback: vertical velocity hold -------------------------
    if not math.isnan(sp[6]):
        if measured:
            if noise[6] != 0.0:  # a new HC-SR04 cycle: a range, or NaN for no echo
                ok = not math.isnan(noise[0]) and noise[0] <= cc[o + 6]
                cs[s + 2] = 1.0 if ok else 0.0
                if ok:
                    cs[s + 1] = noise[0] * tilt
            v_up = noise[5]
        else:
            if k % int(cc[o + 7]) == 0:
                h_true = -x[2]
                true_tilt = 1.0 - 2.0 * (x[7] * x[7] + x[8] * x[8])
                rng_m = h_true / true_tilt + noise[0] if true_tilt > math.cos(math.radians(7.5)) else -1.0
                ok = 0.02 <= rng_m <= cc[o + 6]
                cs[s + 2] = 1.0 if ok else 0.0
                if ok:
                    cs[s + 1] = rng_m * tilt  # tilt-corrected with the believed attitude
            v_up = -x[5] + noise[5]
        if cs[s + 2] != 0.0:
            e = sp[6] - cs[s + 1]
            if abs(e) < 0.3:  # conditional integration: no wind-up during climbs/descents
                cs[s] += cc[o + 1] * e * dt
            lim = 0.3 * g
            cs[s] = min(lim, max(-lim, cs[s]))
            a_up = cc[o] * e + cs[s] - cc[o + 2] * v_up
        else:  # sonar lost: hold the vertical speed at zero, keep the integrator
            a_up = cs[s] - cc[o + 2] * v_up
        a_up = min(0.5 * g, max(-0.5 * g, a_up))
        sp_out[3] = mass * (g + a_up)
    # --- position hold / waypoints (GPS) ---------------------------------------------------
    if not (math.isnan(sp[4]) or math.isnan(sp[5])):
        div = int(cc[o + 8])
        lat = int(cc[o + 9])
        if measured:  # the NEO-7M model applies its own rate and latency
            if noise[7] != 0.0:
                for j in range(4):
                    cs[s + 3 + j] = noise[1 + j]
                cs[s + 12] = 1.0
        elif k % div == 0:  # a fix is taken now, arrives `lat` ticks later
            cs[s + 7] = x[0] + noise[1]
            cs[s + 8] = x[1] + noise[2]
            cs[s + 9] = x[3] + noise[3]
            cs[s + 10] = x[4] + noise[4]
            cs[s + 11] = k + lat
        if (not measured) and cs[s + 11] >= 0.0 and k >= cs[s + 11]:
            for j in range(4):
                cs[s + 3 + j] = cs[s + 7 + j]
            cs[s + 11] = -1.0
            cs[s + 12] = 1.0
        if cs[s + 12] != 0.0:
            an = cc[o + 3] * (sp[4] - cs[s + 3]) - cc[o + 4] * cs[s + 5]
            ae = cc[o + 3] * (sp[5] - cs[s + 4]) - cc[o + 4] * cs[s + 6]
            amax = g * math.tan(cc[o + 5])
            a = math.sqrt(an * an + ae * ae)
            if a > amax:
                an *= amax / a
                ae *= amax / a
            cy, sy = math.cos(yaw), math.sin(yaw)
            ax = cy * an + sy * ae     # heading frame: forward
            ay = -sy * an + cy * ae    # right
            sp_out[1] = -math.atan2(ax, g)  # nose down (negative pitch) to go forward
            sp_out[0] = math.atan2(ay * math.cos(sp_out[1]), g)
