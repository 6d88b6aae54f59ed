"""Control allocation from geometry, and the mixer with desaturation.

The allocation (effectiveness) matrix ``A`` maps squared rotor speeds to total thrust and
body moments, built from rotor positions, spin directions, b and d (PX4's
``computeEffectivenessMatrix`` idea; thesis 2.37 is its thesis-frame special case).  The
mixer inverts it and, when a motor would saturate, keeps roll/pitch authority first, then
thrust, then yaw (docs/algorithms.md, "Mixer with desaturation"), reporting which axes
it had to give up so the PID integrators stop winding up.
"""

from __future__ import annotations

import numpy as np

from quadlab._jit import kernel, sqrt
from quadlab.params.types import RotorParams

__all__ = ["allocation_matrix", "mix_values", "mix_k", "mix", "SAT_RP", "SAT_THRUST", "SAT_YAW"]

SAT_RP = 0
SAT_THRUST = 1
SAT_YAW = 2


def allocation_matrix(rotors: RotorParams) -> np.ndarray:
    """``A`` (4×4): ``[T, τx, τy, τz] = A·ω²`` in FRD, T positive up (N, N·m).

    Column i: ``[b, −y_i·b, x_i·b, −s_i·d]``.

    Examples
    --------
    >>> from quadlab.params import load_airframe
    >>> a = allocation_matrix(load_airframe("thesis").rotors)
    >>> np.sign(a[1:]).astype(int).tolist()  # roll, pitch, yaw signs of M1..M4
    [[1, -1, -1, 1], [1, 1, -1, -1], [1, -1, 1, -1]]
    """
    pos = rotors.positions_m
    b, d = rotors.thrust_coeff_N_s2, rotors.torque_coeff_Nm_s2
    s = rotors.spin_sign
    return np.array([np.full(4, b), -pos[:, 1] * b, pos[:, 0] * b, -s * d])


@kernel
def _fits(u, u_max):
    return not (u < 0.0 or u > u_max)  # (a NaN command "fits": it stays visible as NaN)


@kernel
def _yaw_room(base, uy, u_max):
    """The largest share k ≤ 1 of the yaw command ``uy`` that keeps one motor (at ``base``
    without yaw) inside [0, u_max]; 1 when the full share fits."""
    up = uy > 0.0 and base + uy > u_max
    down = uy < 0.0 and base + uy < 0.0
    room = (u_max - base if up else -base) / uy  # one division (the batch computes every lane)
    return max(0.0, room) if (up or down) else 1.0


@kernel(inline=True)
def mix_values(a, o, thrust, tx, ty, tz, u_max):
    """Mixer with desaturation for one vehicle (docs/algorithms.md), as values.

    Parameters
    ----------
    a : ndarray
        ``A⁻¹`` row-major in ``a[o:o + 16]`` (an offset, not a slice: the batch passes
        a strided column of its block array, see :func:`quadlab._jit.column`).
    o : int
    thrust, tx, ty, tz : float
        Demanded total thrust (N) and body moments (N·m).
    u_max : float
        ``ω_max²`` (rad²/s²).

    Returns
    -------
    tuple
        The four commanded rotor speeds (rad/s), then 1.0/0.0 flags: roll/pitch, thrust,
        yaw had to be reduced.  Branch-free apart from selects, so the batch's loop over
        vehicles compiles it to SIMD code; :func:`mix_k` stores the same into arrays.
    """
    # the squared-speed shares of thrust, roll/pitch and yaw, per motor
    ut0, ut1, ut2, ut3 = a[o] * thrust, a[o + 4] * thrust, a[o + 8] * thrust, a[o + 12] * thrust
    rp0, rp1 = a[o + 1] * tx + a[o + 2] * ty, a[o + 5] * tx + a[o + 6] * ty
    rp2, rp3 = a[o + 9] * tx + a[o + 10] * ty, a[o + 13] * tx + a[o + 14] * ty
    uy0, uy1, uy2, uy3 = a[o + 3] * tz, a[o + 7] * tz, a[o + 11] * tz, a[o + 15] * tz
    # 0. Nothing to do when the full command fits.
    f0, f1, f2, f3 = ut0 + rp0 + uy0, ut1 + rp1 + uy1, ut2 + rp2 + uy2, ut3 + rp3 + uy3
    fits = _fits(f0, u_max) and _fits(f1, u_max) and _fits(f2, u_max) and _fits(f3, u_max)
    # 1. Roll/pitch first: scale them down if their spread alone exceeds the range.
    span = max(rp0, rp1, rp2, rp3) - min(rp0, rp1, rp2, rp3)
    s_rp = span > u_max
    g = u_max / span if s_rp else 1.0
    rp0, rp1, rp2, rp3 = rp0 * g, rp1 * g, rp2 * g, rp3 * g
    # 2. Thrust: shift all motors equally so ut + urp fits in [0, u_max].
    b0, b1, b2, b3 = ut0 + rp0, ut1 + rp1, ut2 + rp2, ut3 + rp3
    top = max(b0, b1, b2, b3)
    bot = min(b0, b1, b2, b3)
    shift = -bot if bot < 0.0 else (u_max - top if top > u_max else 0.0)
    b0, b1, b2, b3 = b0 + shift, b1 + shift, b2 + shift, b3 + shift
    # 3. Yaw last: the largest k in [0, 1] keeping every motor inside.
    k = min(_yaw_room(b0, uy0, u_max), _yaw_room(b1, uy1, u_max), _yaw_room(b2, uy2, u_max),
            _yaw_room(b3, uy3, u_max))
    # Squared speeds to speeds: the full command where it fits, else the desaturated one.
    u0 = f0 if fits else min(u_max, max(0.0, b0 + k * uy0))
    u1 = f1 if fits else min(u_max, max(0.0, b1 + k * uy1))
    u2 = f2 if fits else min(u_max, max(0.0, b2 + k * uy2))
    u3 = f3 if fits else min(u_max, max(0.0, b3 + k * uy3))
    cut_rp = 1.0 if s_rp and not fits else 0.0
    cut_t = 1.0 if shift != 0.0 and not fits else 0.0
    cut_y = 1.0 if k < 1.0 and not fits else 0.0
    return sqrt(u0), sqrt(u1), sqrt(u2), sqrt(u3), cut_rp, cut_t, cut_y


@kernel
def mix_k(ainv, thrust, tx, ty, tz, u_max, w_out, sat_out):
    """:func:`mix_values` into arrays: rotor speeds ``w_out`` (4, rad/s) and the
    saturation flags ``sat_out`` (3: roll/pitch, thrust, yaw; 1.0 where reduced)."""
    w_out[0], w_out[1], w_out[2], w_out[3], sat_out[0], sat_out[1], sat_out[2] = mix_values(
        ainv, 0, thrust, tx, ty, tz, u_max)


def mix(ainv, thrust, torque, u_max):
    """NumPy form of :func:`mix_k`: returns ``(omega_cmd (4,), saturation flags (3,) bool)``.

    Parameters
    ----------
    ainv : array_like (4, 4)
        Inverse allocation matrix.
    thrust : float
        N.
    torque : array_like (3,)
        N·m, FRD.
    u_max : float
        ω_max², rad²/s².
    """
    w = np.empty(4)
    s = np.empty(3)
    mix_k(np.ascontiguousarray(np.asarray(ainv, float).ravel()), float(thrust), float(torque[0]),
          float(torque[1]), float(torque[2]), float(u_max), w, s)
    return w, s.astype(bool)
