"""One discrete PID axis, as docs/algorithms.md specifies (the firmware twin is
``firmware/core/pid.hpp``).

Derivative on the measurement (from the gyro rate, or the measured angle's difference)
so a setpoint step gives no kick (ERRATA 3.28); the thesis's d(error)/dt is kept as
``DERIV_ERROR`` to show the kick.  Optional first-order low-pass on D; integrator
clamped and frozen while the mixer reports saturation (unless it would unwind); output
clamped.

State per axis (4 floats): ``[integral, prev_meas, prev_err, d_filt]``.
"""

from __future__ import annotations

import math

import numpy as np

from quadlab._jit import kernel

__all__ = [
    "bounded_dt",
    "bumpless_retune",
    "DERIV_RATE",
    "DERIV_MEASUREMENT",
    "DERIV_ERROR",
    "PID_NSTATE",
    "pid_update",
    "pid_values",
    "pid_step",
    "wrap_pi",
]

DERIV_RATE = 0          # d = −ẏ, ẏ measured (gyro)
DERIV_MEASUREMENT = 1   # d = −Δy/Δt
DERIV_ERROR = 2         # d = Δe/Δt (thesis 3.28: kicks on setpoint steps)
PID_NSTATE = 4
_INV_2PI = 0.5 / math.pi  # a product, not a quotient: wrap_pi runs in the batch's SIMD loops


@kernel(inline=True)
def wrap_pi(a):
    """Wrap an angle (rad) into (−π, π]."""
    return a - 2.0 * math.pi * math.ceil((a - math.pi) * _INV_2PI)


@kernel
def pid_values(kp, ki, kd, i_limit, out_limit, alpha, mode, wrap, first, r, y, ydot, dt, saturated,
               integ, y_prev, e_prev, d_prev):
    """One PID axis as values: the state ``(integ, y_prev, e_prev, d_prev)`` in, the output
    and the new state ``(u, integ, y, e, d_filt)`` out.

    No stores and no calls, so the batch's loop over vehicles compiles it to SIMD code;
    :func:`pid_update` is the same step on a state array.  Arguments as there.
    """
    e = r - y
    if wrap:
        e = wrap_pi(e)
    if first:
        y_prev = y
        e_prev = e
    # d = -ẏ (gyro), -Δy/Δt (measurement) or Δe/Δt (error): one difference, one division
    delta = e - e_prev if mode == DERIV_ERROR else y - y_prev
    if wrap:
        delta = wrap_pi(delta)
    slope = delta * (1.0 / dt)  # the batch's three PIDs share one division
    d = -ydot if mode == DERIV_RATE else (slope if mode == DERIV_ERROR else -slope)
    d_filt = d if first else d_prev + alpha * (d - d_prev)
    if (not saturated) or (e * integ < 0.0):
        integ += ki * e * dt
    integ = min(i_limit, max(-i_limit, integ))
    u = kp * e + integ + kd * d_filt
    return min(out_limit, max(-out_limit, u)), integ, y, e, d_filt


@kernel
def pid_update(kp, ki, kd, i_limit, out_limit, alpha, mode, wrap, first,
               r, y, ydot, dt, saturated, st, k):
    """Advance one PID axis whose state is ``st[k:k+4]``; returns the output.

    Parameters
    ----------
    kp, ki, kd : float
        Gains (output/rad, output/(rad·s), output·s/rad).
    i_limit, out_limit : float
        Bounds on the integral term and on the output (output units).
    alpha : float
        Derivative low-pass coefficient ``dt/(dt + 1/(2π fc))``; 1 = no filter.
    mode : int
        ``DERIV_RATE``, ``DERIV_MEASUREMENT`` or ``DERIV_ERROR``.
    wrap : bool
        The axis is an angle that wraps (yaw): errors and differences go to (−π, π].
    first : bool
        First call since reset: differences start from the current values (no kick).
    r, y, ydot : float
        Setpoint, measurement (rad) and measured rate (rad/s).
    dt : float
        Time since the previous call, s (already bounded by the caller).
    saturated : bool
        The actuator reported saturation on this axis: the integrator may only shrink
        (it integrates only when ``e·integral < 0``; from zero it stays at zero).
    st : ndarray
        State array; this axis uses ``st[k:k+4]``.
    k : int
        Offset of this axis in ``st``.
    """
    u, st[k], st[k + 1], st[k + 2], st[k + 3] = pid_values(
        kp, ki, kd, i_limit, out_limit, alpha, mode, wrap, first, r, y, ydot, dt, saturated,
        st[k], st[k + 1], st[k + 2], st[k + 3])
    return u


def pid_step(gains, state, r, y, ydot, dt, *, saturated=False, i_limit=math.inf,
             out_limit=math.inf, d_cutoff_hz=0.0, mode=DERIV_RATE, wrap=False, first=False):
    """Pure-function form of :func:`pid_update`: returns ``(u, new_state)``.

    Parameters
    ----------
    gains : tuple (kp, ki, kd)
    state : array_like (4,)
        ``[integral, prev_meas, prev_err, d_filt]``; zeros with ``first=True`` to start.
    r, y, ydot, dt : float
        Setpoint, measurement, measured rate, time step (s).

    Examples
    --------
    >>> u, s = pid_step((2.0, 1.0, 0.0), np.zeros(4), 1.0, 0.0, 0.0, 0.1, first=True)
    >>> round(u, 6), round(float(s[0]), 6)   # P = 2, I = 1 * 1 * 0.1
    (2.1, 0.1)
    """
    st = np.array(state, dtype=float)
    alpha = 1.0 if d_cutoff_hz <= 0 else dt / (dt + 1.0 / (2.0 * math.pi * d_cutoff_hz))
    kp, ki, kd = (float(g) for g in gains)
    u = pid_update(kp, ki, kd, float(i_limit), float(out_limit), alpha, int(mode), bool(wrap),
                   bool(first), float(r), float(y), float(ydot), float(dt), bool(saturated), st, 0)
    return u, st


def bounded_dt(dt_measured: float, dt_nominal: float) -> float:
    """The time step a PID may use: the measured one, bounded to [0.2, 5] × nominal
    (docs/algorithms.md); a non-finite or non-positive measurement gives the nominal.

    A loop that stalled (a blocking I2C read, a debugger) must not integrate or
    differentiate over a huge or zero interval.

    Examples
    --------
    >>> bounded_dt(0.0021, 0.002), bounded_dt(1.0, 0.002), bounded_dt(0.0, 0.002)
    (0.0021, 0.01, 0.002)
    """
    if not (math.isfinite(dt_measured) and dt_measured > 0.0):
        return dt_nominal
    return min(5.0 * dt_nominal, max(0.2 * dt_nominal, dt_measured))


def bumpless_retune(state, old_gains, new_gains, *, i_limit=math.inf):
    """Integrator value that keeps the PID output continuous across a gain change.

    The integrator stores ``Σ ki·e·dt`` (not ``Σ e·dt``), so a new ``ki`` never bumps the
    output.  A new ``kp`` or ``kd`` would: the integrator absorbs the jump,
    ``I ← I + (kp_old − kp_new)·e + (kd_old − kd_new)·d``, with the last error and
    filtered derivative held in the state — the thesis retunes with potentiometers in
    flight (IV.6), this keeps the quadrotor from kicking when a knob moves.

    Parameters
    ----------
    state : array_like (4,)
        ``[integral, prev_meas, prev_err, d_filt]`` after the last update.
    old_gains, new_gains : tuple (kp, ki, kd)
    i_limit : float
        The integrator bound (the absorbed jump is clamped to it).

    Returns
    -------
    numpy.ndarray (4,)
        The state to continue with.
    """
    st = np.array(state, dtype=float)
    (kp0, _, kd0), (kp1, _, kd1) = old_gains, new_gains
    st[0] = min(i_limit, max(-i_limit, st[0] + (kp0 - kp1) * st[2] + (kd0 - kd1) * st[3]))
    return st
