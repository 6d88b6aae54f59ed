"""Motor dynamics: rotor speed from the voltage the ESC applies.

``bldc`` (f450 default): a DC-motor equivalent with quasi-static current (the electrical
time constant L/R is microseconds) driving rotor + propeller inertia ``J_r`` against the
aerodynamic load ``d·ω²`` and friction ``K_t·i0``:

``J_r ω̇ = K_t·(V − K_e ω)/R − d ω² − K_t i0``                    (2.44–2.48, sign fixed)

(friction acts while ω > 0).  Its time constant near hover is ``J_r / (K_t K_e / R + 2 d ω)`` ≈ 22 ms for the F450,
against the thesis's 1.7 ms which ignores the propeller and the load (ERRATA).

``tf2`` (thesis preset): the transfer function 2.61 as printed, advanced exactly by its
zero-order-hold discretisation (see :func:`~quadlab.dynamics.coefficients.tf2_discretization`).

The motors form a cascade upstream of the rigid body (nothing in the body feeds back
into them), so each physics step first advances the motors to ``t + dt/2`` and
``t + dt`` and the rigid body's RK4 stages read the rotor speeds there.
"""

from __future__ import annotations

from quadlab._jit import exp, kernel, sqrt
from quadlab.dynamics import layout as L

__all__ = [
    "bldc_acceleration",
    "motor_advance",
    "steady_speed",
    "voltage_for_speed",
    "motor_currents",
    "lean_vehicle",
]


@kernel
def bldc_acceleration(c, w, v):
    """``ω̇`` (rad/s²) of one bldc motor at speed ``w`` (rad/s) and voltage ``v`` (V).

    ``ω̇ = A − B·ω − D·ω²`` with ``A = (K_e V/R − K_e i0)/J_r``, ``B = K_e²/(R J_r)``,
    ``D = d/J_r`` (friction acts while ω > 0; a stopped rotor stays stopped until the
    drive overcomes it).
    """
    acc = c[L.C_MA] * v - c[L.C_MB] * w - c[L.C_MD] * w * w
    if w > 0.0:
        return acc - c[L.C_MF]
    return max(0.0, acc - c[L.C_MF])


@kernel
def _bldc_rk4(c, w, v, h):
    k1 = bldc_acceleration(c, w, v)
    k2 = bldc_acceleration(c, w + 0.5 * h * k1, v)
    k3 = bldc_acceleration(c, w + 0.5 * h * k2, v)
    k4 = bldc_acceleration(c, w + h * k3, v)
    return max(0.0, w + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4))


@kernel(inline=True)
def _bldc_exact(c, w0, v, dt, lean=False):
    """Exact speeds ``(ω(t + dt/2), ω(t + dt))`` at constant voltage ``v``.

    With ``ω > 0`` the bldc equation is a Riccati equation with constant coefficients,
    ``ω̇ = A − Bω − Dω² = −D(ω − ω₁)(ω − ω₂)``, whose solution is
    ``ω(t) = (ω₁ − ω₂·u₀·e^{−λt}) / (1 − u₀·e^{−λt})``, ``u₀ = (ω₀ − ω₁)/(ω₀ − ω₂)``,
    ``λ = D(ω₁ − ω₂)``.  A stopped rotor that cannot overcome friction stays at 0; the
    rare case with complex roots (a rotor coasting down at almost no voltage) falls back
    to RK4 — unless ``lean`` says it cannot happen (:func:`lean_vehicle`).
    """
    a = c[L.C_MA] * v - c[L.C_MF]
    b = c[L.C_MB]
    d = c[L.C_MD]
    if w0 <= 0.0 and a <= 0.0:
        return 0.0, 0.0
    disc = b * b + 4.0 * a * d
    if not lean and disc <= 0.0:
        wh = _bldc_rk4(c, w0, v, 0.5 * dt)
        return wh, _bldc_rk4(c, wh, v, 0.5 * dt)
    sq = sqrt(disc)
    w1 = (sq - b) * c[L.C_HALF_INV_MD]
    w2 = (-sq - b) * c[L.C_HALF_INV_MD]
    # u0 = n0/d0; (w1 - w2 u0 e)/(1 - u0 e) = (w1 d0 - w2 n0 e)/(d0 - n0 e): two divisions
    n0 = w0 - w1
    d0 = w0 - w2
    eh = exp(-0.5 * sq * dt)  # λ = D (ω₁ − ω₂) = sqrt(disc)
    ef = eh * eh
    return (max(0.0, (w1 * d0 - w2 * n0 * eh) / (d0 - n0 * eh)),
            max(0.0, (w1 * d0 - w2 * n0 * ef) / (d0 - n0 * ef)))


@kernel(inline=True)
def _motor_one(c, w0, wd0, v, dt, lean):
    """One motor over a physics step: ``(ω̇(t), ω(t+dt/2), ω̇(t+dt/2), ω(t+dt), ω̇(t+dt))``."""
    if lean or c[L.C_MOTOR_MODEL] == 0.0:
        wh, wf = _bldc_exact(c, w0, v, dt, lean)
        return (bldc_acceleration(c, w0, v), wh, bldc_acceleration(c, wh, v), wf,
                bldc_acceleration(c, wf, v))
    # tf2: x(t + h) = Phi(h) x(t) + Gamma(h) v, state x = (w, w')
    ph, gh, pf, gf = L.C_PHI_H, L.C_GAM_H, L.C_PHI_F, L.C_GAM_F
    return (wd0,
            c[ph] * w0 + c[ph + 1] * wd0 + c[gh] * v,
            c[ph + 2] * w0 + c[ph + 3] * wd0 + c[gh + 1] * v,
            c[pf] * w0 + c[pf + 1] * wd0 + c[gf] * v,
            c[pf + 2] * w0 + c[pf + 3] * wd0 + c[gf + 1] * v)


@kernel(inline=True)
def motor_advance(c, w0, wd0, v, lean=False):
    """Advance four motors by dt/2 and dt under constant voltages ``v`` (4, V).

    Parameters
    ----------
    c : ndarray (NC,)
    w0, wd0 : tuple or array of 4 floats
        Rotor speeds (rad/s) and accelerations (rad/s²) at t (``wd0`` is the tf2 model's
        second state; the bldc model derives it).
    v : tuple or array of 4 floats
        Motor voltages, V.
    lean : bool
        The caller guarantees bldc motors whose Riccati roots are real at every voltage
        (:func:`lean_vehicle`): the code for the other cases is left out.

    Returns
    -------
    wd0, w_half, wd_half, w_full, wd_full : tuples of 4 floats
        The accelerations at t, and speeds and accelerations at ``t + dt/2`` and ``t + dt``.
        Both models are advanced exactly (bldc: closed-form Riccati solution; tf2: matrix
        exponential), so the rigid body's RK4 sees the true rotor speeds at its stages.
    """
    dt = c[L.C_DT]
    m0 = _motor_one(c, w0[0], wd0[0], v[0], dt, lean)
    m1 = _motor_one(c, w0[1], wd0[1], v[1], dt, lean)
    m2 = _motor_one(c, w0[2], wd0[2], v[2], dt, lean)
    m3 = _motor_one(c, w0[3], wd0[3], v[3], dt, lean)
    return ((m0[0], m1[0], m2[0], m3[0]), (m0[1], m1[1], m2[1], m3[1]), (m0[2], m1[2], m2[2], m3[2]),
            (m0[3], m1[3], m2[3], m3[3]), (m0[4], m1[4], m2[4], m3[4]))


@kernel(inline=True)
def lean_vehicle(c):
    """True if the plant ``c`` needs none of the physics' rarer branches: free flight (no
    bench), bldc motors, and real roots of the Riccati equation at every voltage ≥ 0
    (``B² − 4·D·F > 0``: the motor's friction is too small to stop it against the
    back-EMF damping, true of every real motor).  The batch then runs
    ``physics_step_at(..., lean=True)``, whose SIMD loop computes less in every lane."""
    return (c[L.C_BENCH_MODE] == 0.0 and c[L.C_MOTOR_MODEL] == 0.0
            and c[L.C_MB] * c[L.C_MB] - 4.0 * c[L.C_MD] * c[L.C_MF] > 0.0)


@kernel
def steady_speed(c, v):
    """Steady-state rotor speed (rad/s) at a constant motor voltage ``v`` (V).

    Both motor models are evaluated and one is selected (no branch around a load or a
    library call), so the batch's SIMD controller loop can use it."""
    # bldc: K_e (v - K_e w)/R = d w^2 + K_e i0  ->  d w^2 + (K_e^2/R) w + K_e (i0 - v/R) = 0
    ke, inv_r, d = c[L.C_KE], c[L.C_INV_RM], c[L.C_D]
    bq = ke * ke * inv_r
    cq = ke * (c[L.C_I0] - v * inv_r)
    w_bldc = 0.0 if cq >= 0.0 else (-bq + sqrt(bq * bq - 4.0 * d * cq)) / (2.0 * d)
    w = c[L.C_KTF] * v if c[L.C_MOTOR_MODEL] != 0.0 else w_bldc
    return 0.0 if v <= 0.0 else w


@kernel
def voltage_for_speed(c, w):
    """Motor voltage (V) that holds rotor speed ``w`` (rad/s) in steady state (both
    models evaluated, one selected, as in :func:`steady_speed`)."""
    v_bldc = c[L.C_KE] * w + c[L.C_RM] * (c[L.C_D] * w * w * c[L.C_INV_KE] + c[L.C_I0])
    v = w * c[L.C_KE] if c[L.C_MOTOR_MODEL] != 0.0 else v_bldc  # tf2: C_KE holds 1/K
    return 0.0 if w <= 0.0 else v


@kernel
def motor_currents(c, w, wd, v, lean=False):
    """Motor currents (A, a 4-tuple) at speeds ``w``, accelerations ``wd``, voltages ``v``.

    bldc: ``(V − K_e ω)/R``.  tf2 (no electrical model of its own): shaft power
    ``(d ω² + J_r ω̇)·ω`` over ``efficiency·V``.
    """
    return (_motor_current(c, w[0], wd[0], v[0], lean), _motor_current(c, w[1], wd[1], v[1], lean),
            _motor_current(c, w[2], wd[2], v[2], lean), _motor_current(c, w[3], wd[3], v[3], lean))


@kernel
def _motor_current(c, w, wd, v, lean):
    if lean or c[L.C_MOTOR_MODEL] == 0.0:
        return (v - c[L.C_KE] * w) * c[L.C_INV_RM]
    shaft = (c[L.C_D] * w * w + c[L.C_JR] * wd) * w
    return shaft / (c[L.C_EFF] * v) if v > 0.1 else 0.0
