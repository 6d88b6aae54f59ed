"""Newton–Euler rigid-body dynamics of an X quadrotor (thesis 2.20, corrected).

``ṗ_n = v_n``
``m·v̇_n = R_nb·[0, 0, −Σ b ω_i²] + m·g·e_z − K_ft∘v_n + F_ext``               (2.20, 2.23–2.25)
``q̇ = ½ q ⊗ [0, Ω]``                                                           (replaces Ṙ = R S(Ω))
``J·Ω̇ = M_f − Ω × (J Ω) − Ω × h_r − ḣ_r − K_fa∘Ω∘|Ω| + M_ext``                (2.20, 2.31)

with the rotor moments from geometry ``M_f = Σ r_i × [0, 0, −b ω_i²] − Σ s_i d ω_i² e_z``
(2.14–2.16, 2.26), rotor angular momentum ``h_r = J_r Σ s_i ω_i e_z`` (its gyroscopic
moment −Ω × h_r replaces 2.18/2.33 whose signs are flipped, ERRATA), and the reaction
of spinning the rotors up, ``−ḣ_r`` (absent from the thesis; it is the physical yaw
reaction to a speed change).  Ω is the body angular velocity; no small-angle model.

The kernel works on one vehicle; :func:`state_derivative` is the batch-friendly NumPy
entry point with python-control's ``f(t, x, u, params)`` contract.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from quadlab._jit import kernel, parallel_kernel, sqrt
from quadlab.dynamics import layout as L

__all__ = ["body_rates", "body_state", "store_body", "rk4_stage", "rk4_combine", "rigid_body_derivative",
           "state_derivative", "rotor_wrench"]


@kernel
def _rotor(c, i, w):
    """Thrust (N, up) and the moments ``r_i × [0, 0, −f]`` and ``−s_i d ω²`` of rotor ``i``."""
    u = w * w
    f = c[L.C_B] * c[L.C_THRUST_SCALE + i] * u
    return f, -c[L.C_RY + i] * f, c[L.C_RX + i] * f, -c[L.C_SPIN + i] * c[L.C_D] * u


@kernel
def rotor_wrench(c, w):
    """Total thrust (N, up) and body moments (N·m) of rotor speeds ``w`` (4, rad/s).

    Returns ``(T, tx, ty, tz)``: the allocation ``A·ω²`` of docs/algorithms.md.  (The four
    rotors are written out rather than looped over: ``w`` may be a tuple, and constant
    indices keep a loop over vehicles free of branches.)
    """
    f0, x0, y0, z0 = _rotor(c, 0, w[0])
    f1, x1, y1, z1 = _rotor(c, 1, w[1])
    f2, x2, y2, z2 = _rotor(c, 2, w[2])
    f3, x3, y3, z3 = _rotor(c, 3, w[3])
    return f0 + f1 + f2 + f3, x0 + x1 + x2 + x3, y0 + y1 + y2 + y3, z0 + z1 + z2 + z3


@kernel(inline=True)
def body_rates(c, s, w, wd, fe, me, lean=False):
    """``ṡ`` of the 13 rigid-body states: a pure function of values, no memory written.

    Parameters
    ----------
    c : ndarray (NC,)
        Coefficients.
    s : tuple of 13 floats
        Position, velocity (NED), ``q_nb`` [w, x, y, z], body rates (layout 0:13).
    w, wd : tuple (or array) of 4 floats
        Rotor speeds (rad/s) and accelerations (rad/s²) at this instant.
    fe, me : tuple (or array) of 3 floats
        External force in NED (N) and moment in FRD (N·m).
    lean : bool
        The caller guarantees free flight (no bench): the bench code is left out.

    Returns
    -------
    tuple of 13 floats
        ``ṡ``.  Written with values only (no arrays) so that a loop over vehicles calling
        it compiles to SIMD code (:mod:`quadlab.sim.kernel`'s batch).
    """
    qw, qx, qy, qz = s[6], s[7], s[8], s[9]
    p, q, r = s[10], s[11], s[12]
    thrust, tx, ty, tz = rotor_wrench(c, w)

    # Translational: thrust along -z_b rotated to NED is -T times R's third column.
    r02 = 2.0 * (qx * qz + qw * qy)
    r12 = 2.0 * (qy * qz - qw * qx)
    r22 = 1.0 - 2.0 * (qx * qx + qy * qy)
    inv_m = c[L.C_INV_MASS]
    an = (-thrust * r02 - c[L.C_KFT] * s[3] + fe[0]) * inv_m
    ae = (-thrust * r12 - c[L.C_KFT + 1] * s[4] + fe[1]) * inv_m
    ad = (-thrust * r22 - c[L.C_KFT + 2] * s[5] + fe[2]) * inv_m + c[L.C_G]

    # Attitude kinematics: q' = 1/2 q (x) [0, omega].
    dqw = 0.5 * (-qx * p - qy * q - qz * r)
    dqx = 0.5 * (qw * p + qy * r - qz * q)
    dqy = 0.5 * (qw * q - qx * r + qz * p)
    dqz = 0.5 * (qw * r + qx * q - qy * p)

    # Rotational: rotor momentum h_r = J_r sum(s_i w_i) e_z and its rate.
    jr = c[L.C_JR]
    sp = L.C_SPIN
    h = jr * (c[sp] * w[0] + c[sp + 1] * w[1] + c[sp + 2] * w[2] + c[sp + 3] * w[3])
    hd = jr * (c[sp] * wd[0] + c[sp + 1] * wd[1] + c[sp + 2] * wd[2] + c[sp + 3] * wd[3])
    j = L.C_J  # (indexing c directly: a slice would cost a view per call)
    jw0 = c[j] * p + c[j + 1] * q + c[j + 2] * r
    jw1 = c[j + 3] * p + c[j + 4] * q + c[j + 5] * r
    jw2 = c[j + 6] * p + c[j + 7] * q + c[j + 8] * r + h  # total angular momentum, body frame
    mx = tx - (q * jw2 - r * jw1) - c[L.C_KFA] * p * abs(p) + me[0]
    my = ty - (r * jw0 - p * jw2) - c[L.C_KFA + 1] * q * abs(q) + me[1]
    mz = tz - (p * jw1 - q * jw0) - hd - c[L.C_KFA + 2] * r * abs(r) + me[2]
    mode = 0.0 if lean else c[L.C_BENCH_MODE]
    if mode != 0.0:  # on a bench: its friction, and the bifilar cords' twist-back
        mx -= c[L.C_BENCH_FRIC] * p
        my -= c[L.C_BENCH_FRIC + 1] * q
        mz -= c[L.C_BENCH_FRIC + 2] * r
        if mode == 3.0:  # k sin(yaw), with sin(atan2(y, x)) = y / |(x, y)| (no trig call)
            ys = 2.0 * (qw * qz + qx * qy)
            xs = 1.0 - 2.0 * (qy * qy + qz * qz)
            hyp = sqrt(xs * xs + ys * ys)
            mz -= c[L.C_BIFILAR_K] * (ys / hyp if hyp > 0.0 else 0.0)
    ji = L.C_JINV
    dp = c[ji] * mx + c[ji + 1] * my + c[ji + 2] * mz
    dq = c[ji + 3] * mx + c[ji + 4] * my + c[ji + 5] * mz
    dr = c[ji + 6] * mx + c[ji + 7] * my + c[ji + 8] * mz
    vn, ve, vd = s[3], s[4], s[5]
    if mode != 0.0:  # every bench holds the centre of mass still
        vn = ve = vd = an = ae = ad = 0.0
        if mode == 1.0:  # single-axis hinge: the bearing takes every other moment
            if c[L.C_BENCH_AXIS] == 0.0:
                dq = 0.0
                dr = 0.0
            else:
                dp = 0.0
                dr = 0.0
    return (vn, ve, vd, an, ae, ad, dqw, dqx, dqy, dqz, dp, dq, dr)


@kernel
def body_state(x):
    """The 13 rigid-body states of state array ``x`` as a tuple (see :func:`body_rates`)."""
    return (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11], x[12])


@kernel
def store_body(x, s):
    """Write the 13-tuple ``s`` into ``x[0:13]``."""
    x[0], x[1], x[2], x[3], x[4], x[5], x[6] = s[0], s[1], s[2], s[3], s[4], s[5], s[6]
    x[7], x[8], x[9], x[10], x[11], x[12] = s[7], s[8], s[9], s[10], s[11], s[12]


@kernel
def rk4_combine(s, h6, k1, k2, k3, k4):
    """The RK4 update ``s + h/6·(k1 + 2 k2 + 2 k3 + k4)`` for 13-tuples (``h6 = h/6``)."""
    return (s[0] + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            s[1] + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            s[2] + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
            s[3] + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
            s[4] + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]),
            s[5] + h6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]),
            s[6] + h6 * (k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6]),
            s[7] + h6 * (k1[7] + 2.0 * k2[7] + 2.0 * k3[7] + k4[7]),
            s[8] + h6 * (k1[8] + 2.0 * k2[8] + 2.0 * k3[8] + k4[8]),
            s[9] + h6 * (k1[9] + 2.0 * k2[9] + 2.0 * k3[9] + k4[9]),
            s[10] + h6 * (k1[10] + 2.0 * k2[10] + 2.0 * k3[10] + k4[10]),
            s[11] + h6 * (k1[11] + 2.0 * k2[11] + 2.0 * k3[11] + k4[11]),
            s[12] + h6 * (k1[12] + 2.0 * k2[12] + 2.0 * k3[12] + k4[12]))


@kernel
def rk4_stage(s, h, k):
    """``s + h·k`` for 13-tuples: the argument of an RK4 stage."""
    return (s[0] + h * k[0], s[1] + h * k[1], s[2] + h * k[2], s[3] + h * k[3], s[4] + h * k[4],
            s[5] + h * k[5], s[6] + h * k[6], s[7] + h * k[7], s[8] + h * k[8], s[9] + h * k[9],
            s[10] + h * k[10], s[11] + h * k[11], s[12] + h * k[12])


@kernel(inline=True)
def rigid_body_derivative(x, w, wd, c, f_ext, m_ext, xd):
    """Write ``ẋ`` of the 13 rigid-body states into ``xd[0:13]`` (array form of :func:`body_rates`).

    Parameters
    ----------
    x : ndarray (≥13,)
        State (layout in :mod:`quadlab.dynamics.layout`); only 0:13 are read.
    w, wd : ndarray (4,)
        Rotor speeds (rad/s) and accelerations (rad/s²) at this instant.
    c : ndarray (NC,)
        Coefficients.
    f_ext : ndarray (3,)
        External force in NED, N.
    m_ext : ndarray (3,)
        External moment in FRD, N·m.
    xd : ndarray (≥13,)
        Output.
    """
    store_body(xd, body_rates(c, body_state(x), w, wd, f_ext, m_ext))


@kernel
def _derivative_call(x, w, wd, c, f_ext, m_ext, out):
    # not inlined into the prange loop below (numba's parfor analysis rejects the tuples)
    rigid_body_derivative(x, w, wd, c, f_ext, m_ext, out)


@parallel_kernel
def _batch_derivative(x, w, wd, c, f_ext, m_ext, out):
    for k in prange(x.shape[0]):
        _derivative_call(x[k], w[k], wd[k], c[k], f_ext[k], m_ext[k], out[k])


def state_derivative(t, x, u, params, f_ext=None, m_ext=None):
    """Rigid-body ``ẋ`` for one vehicle or a batch: ``f(t, x, u, params)``.

    Parameters
    ----------
    t : float
        Time, s (the model is time-invariant; kept for the contract).
    x : array_like, shape (13,) or (N, 13) or (…, NX)
        State(s); only the first 13 entries are used.
    u : array_like, shape (4,) or (N, 4) or (N, 8)
        Rotor speeds (rad/s), optionally followed by rotor accelerations (rad/s²).
    params : array_like, shape (NC,) or (N, NC)
        Coefficients from :func:`quadlab.dynamics.coefficients.derive`.
    f_ext, m_ext : array_like, shape (3,) or (N, 3), optional
        External force (NED, N) and moment (FRD, N·m).

    Returns
    -------
    numpy.ndarray, shape (13,) or (N, 13)
    """
    x = np.asarray(x, dtype=float)
    single = x.ndim == 1
    xb = np.atleast_2d(x)
    n = xb.shape[0]
    ub = np.broadcast_to(np.atleast_2d(np.asarray(u, dtype=float)), (n, np.shape(u)[-1]))
    w = np.ascontiguousarray(ub[:, :4])
    wd = np.ascontiguousarray(ub[:, 4:8]) if ub.shape[1] >= 8 else np.zeros((n, 4))
    cb = np.ascontiguousarray(np.broadcast_to(np.atleast_2d(params), (n, L.NC)))
    fe = np.ascontiguousarray(np.broadcast_to(np.zeros(3) if f_ext is None else f_ext, (n, 3)), dtype=float)
    me = np.ascontiguousarray(np.broadcast_to(np.zeros(3) if m_ext is None else m_ext, (n, 3)), dtype=float)
    xb = np.ascontiguousarray(xb)
    out = np.zeros((n, 13))
    if n < 256:  # a thread-pool launch costs more than a few derivatives
        for k in range(n):
            _derivative_call(xb[k], w[k], wd[k], cb[k], fe[k], me[k], out[k])
    else:
        _batch_derivative(np.ascontiguousarray(xb), w, wd, cb, fe, me, out)
    return out[0] if single else out
