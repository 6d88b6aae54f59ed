"""Relay-feedback auto-tuning (Åström–Hägglund) in simulation, then Ziegler–Nichols or
Tyreus–Luyben gains — what a flight controller's autotune does, inner loop first.

Roll and pitch, two experiments (a P-only angle loop has no ultimate point in free
flight: the undamped double integrator already sits at −180°, see
:mod:`quadlab.tuning.thesis_procedure`):

1. **rate loop**: a relay on the body rate, ``τ = −h·sign(ω)`` (N·m).  The loop (an
   integrator behind the motor lag and the zero-order hold) settles into a limit cycle
   where its phase is −180°; the describing function gives ``Ku = 4h/(π a)``
   (N·m·s/rad, ``a`` the amplitude of the fundamental) and ``Pu`` is measured.  The
   rate-loop gain is the rule's proportional factor: ``Kr = 0.5 Ku`` (ZN, P) or
   ``Ku/3.2`` (Tyreus–Luyben's PI gain).
2. **angle loop** around the closed rate loop: a relay of ``±h`` rad/s on the rate
   setpoint, ``τ = Kr(ω_sp − ω)``, switching on the angle: ``Ku_a`` (1/s), ``Pu_a``.
   The outer angle PI: ZN ``k_a = 0.45 Ku_a, Ti = Pu_a/1.2``; Tyreus–Luyben
   ``k_a = Ku_a/3.2, Ti = 2.2 Pu_a``.

The cascade (PI angle → P rate) is exactly the thesis's angle PID with derivative on the
measured rate: ``kp = Kr·k_a``, ``ki = Kr·k_a/Ti``, ``kd = Kr``.

Yaw, one experiment: the rotors' reaction torque gives the yaw loop phase lead, so its
P-only *angle* loop has a finite ultimate point (and its rate loop reaches −180° only at
the sampling limit): relay on the yaw angle, then the classic PID rules, ZN
``Kp = 0.6 Ku, Ti = Pu/2, Td = Pu/8``, Tyreus–Luyben ``Kp = Ku/2.2, Ti = 2.2 Pu,
Td = Pu/6.3``.

The loop is stepped from Python with the simulator's own compiled blocks
(:func:`~quadlab.sim.kernel.physics_step`, :func:`~quadlab.control.mixer.mix_k`,
:func:`~quadlab.control.attitude.esc_pulse`) at the controller rate with ZOH.  Limitation
(measured, docs/control.md): at 500 Hz the rate loop's limit cycle lasts only ~12 ticks,
and the sampled relay then overestimates Ku by ~50 % against the linear model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quadlab.constants import G0
from quadlab.control.attitude import esc_pulse
from quadlab.control.mixer import allocation_matrix, mix_k
from quadlab.dynamics import layout as L
from quadlab.dynamics.bench import Bench
from quadlab.dynamics.coefficients import derive
from quadlab.dynamics.motor import steady_speed
from quadlab.errors import ConfigError
from quadlab.params.types import Airframe, PidGains
from quadlab.tuning.common import AXES, GainSet

__all__ = ["RelayExperiment", "RelayTuning", "relay_experiment", "relay_tune", "RULES"]

#: (K/Ku, Ti/Pu, Td/Pu) of each rule, PID form.
RULES = {"zn": (0.6, 0.5, 0.125), "tyreus-luyben": (1 / 2.2, 2.2, 1 / 6.3)}
#: (K/Ku, Ti/Pu), PI form.
RULES_PI = {"zn": (0.45, 1 / 1.2), "tyreus-luyben": (1 / 3.2, 2.2)}
#: K/Ku of the inner rate loop's P gain.
RULES_P = {"zn": 0.5, "tyreus-luyben": 1 / 3.2}


@dataclass(frozen=True, slots=True)
class RelayExperiment:
    """One relay experiment on one axis' rate loop.

    Attributes
    ----------
    axis : str
    loop : str
        ``"rate"`` or ``"angle"``: what the relay switched on.
    relay : float
        Relay amplitude h: N·m, or rad/s of rate setpoint with an inner rate loop.
    inner_rate_gain : float
        P gain of the inner rate loop closed under the relay, N·m·s/rad (0: none).
    hysteresis_rad_s : float
        ε, rad/s (rad for ``loop="angle"``).
    amplitude_rad_s : float
        Amplitude a of the limit cycle's fundamental, rad/s (rad for ``loop="angle"``).
    period_s : float
        Limit-cycle period Pu, s.
    ultimate_gain : float
        Ku = 4h/(π a): N·m·s/rad (rate), N·m/rad (angle), 1/s (angle around a rate loop).
    cycles : int
        Full cycles used for the estimate.
    """

    axis: str
    loop: str
    relay: float
    inner_rate_gain: float
    hysteresis_rad_s: float
    amplitude_rad_s: float
    period_s: float
    ultimate_gain: float
    cycles: int


@dataclass(frozen=True)
class RelayTuning:
    """Gains from :func:`relay_tune`.

    Attributes
    ----------
    rule : str
        ``"zn"`` or ``"tyreus-luyben"``.
    experiments : dict of str to tuple of RelayExperiment
        Per axis: (rate, angle) for roll/pitch, (angle,) for yaw.
    rate_gains : dict of str to PidGains
        Cascade view: the rate-loop P gain, N·m·s/rad (ki = kd = 0).
    angle_kp : tuple of 3 floats
        Cascade view: the outer angle gain, 1/s (its integral is in ``gains``).
    gains : GainSet
        The equivalent angle PID (thesis structure), torque units.
    """

    rule: str
    experiments: dict
    rate_gains: dict
    angle_kp: tuple
    gains: GainSet


def _euler(q):
    w, x, y, z = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - x * z))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def relay_experiment(
    af: Airframe,
    axis: str = "roll",
    *,
    loop: str = "rate",
    relay: float | None = None,
    inner_rate_gain: float | None = None,
    hysteresis_rad_s: float = 0.0,
    duration_s: float = 2.0,
    bench: Bench | None = None,
    physics_hz: float = 1000.0,
) -> RelayExperiment:
    """Run the relay on ``axis``' body rate and estimate ``Ku`` and ``Pu``.

    Parameters
    ----------
    af : Airframe
    axis : str
        ``"roll"``, ``"pitch"`` or ``"yaw"``.
    loop : str
        ``"rate"`` (relay on the body rate) or ``"angle"`` (on the angle; ``ε`` then in rad).
    relay : float, optional
        Relay amplitude: N·m (default 2 % of the axis' torque limit), or rad/s of rate
        setpoint with ``inner_rate_gain`` (default 0.2 rad/s).
    inner_rate_gain : float, optional
        Close a P rate loop ``τ = K(ω_sp − ω)`` (N·m·s/rad) under the relay, which then
        commands the rate setpoint (``loop="angle"`` only).
    hysteresis_rad_s : float
        Relay hysteresis ε, rad/s.  The simulator's measurements are noise-free, so the
        default is 0: with ε comparable to the amplitude the limit cycle moves to where
        the plant's phase is −180° + asin(ε/a), away from the ultimate point.
    duration_s : float
        Length; the first 40 % is discarded as the transient, s.
    bench : Bench, optional
        Mount (default free flight).
    physics_hz : float
        Physics rate, an integer multiple of the controller rate, Hz.
    """
    if axis not in AXES:
        raise ConfigError(f"relay: axis must be one of {', '.join(AXES)}, got {axis!r}")
    if loop not in ("rate", "angle"):
        raise ConfigError(f"relay: loop must be 'rate' or 'angle', got {loop!r}")
    a = AXES.index(axis)
    ctrl_hz = af.controller.rate_hz
    sub = int(round(physics_hz / ctrl_hz))
    if sub < 1 or abs(sub * ctrl_hz - physics_hz) > 1e-6:
        raise ConfigError("relay: physics_hz must be an integer multiple of the controller rate")
    from quadlab.sim.kernel import NAUX, physics_step

    dt = 1.0 / physics_hz
    dtc = 1.0 / ctrl_hz
    c = derive(af, dt, bench)
    cn = derive(af, dt)
    if inner_rate_gain is not None and loop != "angle":
        raise ConfigError("relay: inner_rate_gain needs loop='angle'")
    default = 0.02 * af.controller.torque_limit_Nm[a] if inner_rate_gain is None else 0.2
    h = relay if relay is not None else default
    if not h > 0:
        raise ConfigError(f"relay: relay amplitude must be > 0, got {h}")
    tlim = af.controller.torque_limit_Nm[a]
    g = af.torque_gains()
    ainv = np.ascontiguousarray(np.linalg.inv(allocation_matrix(af.rotors)).ravel())
    x = np.zeros(L.NX)
    x[2] = -1.0
    x[6] = 1.0
    x[L.W] = af.hover_rotor_speed()
    aux = np.zeros(NAUX)
    b = af.battery
    aux[0] = b.cells * (b.nominal_cell_V if b.model == "ideal" else max(b.ocv_cell_V))
    pwm = np.zeros(4)
    w_cmd = np.zeros(4)
    sat = np.zeros(3)
    f_ext = np.zeros(3)
    m_ext = np.zeros(3)
    thrust = af.body.mass_kg * G0
    n = int(round(duration_s / dtc))
    rate = np.empty(n)
    out = h  # kick: start pushing positive
    for k in range(n):
        eul = _euler(x[6:10])
        om = x[10:13]
        tau = [0.0, 0.0, 0.0]
        for j in range(3):
            if j != a:  # hold level: PD on the other axes (their own gains)
                e = eul[j] if j < 2 else math.remainder(eul[j], 2 * math.pi)
                tau[j] = -g[j, 0] * e - g[j, 2] * om[j]
        w = om[a] if loop == "rate" else (eul[a] if a < 2 else math.remainder(eul[a], 2 * math.pi))
        if w > hysteresis_rad_s:
            out = -h
        elif w < -hysteresis_rad_s:
            out = h
        if inner_rate_gain is None:
            tau[a] = out
        else:
            tau[a] = min(tlim, max(-tlim, inner_rate_gain * (out - om[a])))
        rate[k] = w
        wmax = steady_speed(cn, aux[0])
        mix_k(ainv, thrust, tau[0], tau[1], tau[2], wmax * wmax, w_cmd, sat)
        esc_pulse(cn, w_cmd, aux[0], True, pwm)
        for _ in range(sub):
            physics_step(c, x, pwm, f_ext, m_ext, aux)
        if not np.all(np.isfinite(x[:13])):
            raise ConfigError(f"relay: the {axis} experiment diverged (relay {h} N·m too large?)")
    t = np.arange(n) * dtc
    keep = t >= 0.4 * duration_s
    tt, yy = t[keep], rate[keep] - np.mean(rate[keep])
    up = np.flatnonzero((yy[:-1] < 0) & (yy[1:] >= 0))
    if len(up) < 3:
        raise ConfigError(f"relay: no limit cycle on {axis} within {duration_s} s")
    # Interpolated upward zero crossings → period; amplitude from the same whole cycles.
    tc = tt[up] - yy[up] * (tt[up + 1] - tt[up]) / (yy[up + 1] - yy[up])
    pu = float(np.mean(np.diff(tc)))
    # Amplitude of the fundamental (the describing function's a), by projection on
    # sin/cos at the measured period over the whole cycles: the rate waveform is nearly
    # triangular, whose peak overstates the fundamental by π²/8.
    sel = (tt >= tc[0]) & (tt < tc[-1])
    ph = 2 * math.pi * (tt[sel] - tc[0]) / pu
    amp = float(2 * math.hypot(np.mean(yy[sel] * np.sin(ph)), np.mean(yy[sel] * np.cos(ph))))
    ku = 4 * h / (math.pi * math.sqrt(max(amp * amp - hysteresis_rad_s**2, 1e-30)))
    return RelayExperiment(
        axis,
        loop,
        float(h),
        float(inner_rate_gain or 0.0),
        hysteresis_rad_s,
        amp,
        pu,
        float(ku),
        len(up) - 1,
    )


def relay_tune(af: Airframe, rule: str = "tyreus-luyben", **experiment_kw) -> RelayTuning:
    """Relay experiments on all three axes, then the tuning ``rule`` (module docstring).

    Parameters
    ----------
    af : Airframe
    rule : str
        ``"zn"`` (Ziegler–Nichols) or ``"tyreus-luyben"``.
    **experiment_kw
        Passed to every :func:`relay_experiment` (``duration_s``, ``bench``, …).
    """
    if rule not in RULES:
        raise ConfigError(f"relay: rule must be one of {', '.join(RULES)}, got {rule!r}")
    exps, rates, ka, rows = {}, {}, [], []
    for ax in AXES:
        if ax == "yaw":
            ex = relay_experiment(af, ax, loop="angle", **experiment_kw)
            exps[ax] = (ex,)
            fk, fi, fd = RULES[rule]
            kp = fk * ex.ultimate_gain
            rows.append([kp, kp / (fi * ex.period_s), kp * fd * ex.period_s])
            rates[ax] = PidGains(rows[-1][2], 0.0, 0.0)  # cascade view: rate P = kd
            ka.append(rows[-1][0] / rows[-1][2])
            continue
        inner = relay_experiment(af, ax, loop="rate", **experiment_kw)
        kr = RULES_P[rule] * inner.ultimate_gain
        outer = relay_experiment(af, ax, loop="angle", inner_rate_gain=kr, **experiment_kw)
        fk, fi = RULES_PI[rule]
        k_a = fk * outer.ultimate_gain
        ti = fi * outer.period_s
        exps[ax] = (inner, outer)
        rates[ax] = PidGains(kr, 0.0, 0.0)
        ka.append(k_a)
        rows.append([kr * k_a, kr * k_a / ti, kr])
    return RelayTuning(rule, exps, rates, tuple(ka), GainSet.from_array(rows))
