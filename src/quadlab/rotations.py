"""Quaternions and rotations, scalar-first Hamilton, ``q = [w, x, y, z]``.

``q_nb`` rotates body vectors into NED: ``v_n = q ⊗ [0, v_b] ⊗ q*``.  Euler angles are
ZYX (yaw, pitch, roll), intrinsic, for display only.

Two flavours of every operation, kept side by side so they cannot drift apart:

* NumPy functions on arrays with any leading batch shape ``(..., 4)`` / ``(..., 3)`` —
  the public API;
* ``*_k`` kernels (numba ``njit``) on one vehicle, writing into caller-owned output
  arrays so the simulator's hot loop allocates nothing.  They mirror the firmware's
  ``quat.hpp`` one for one.

Tests check both flavours against each other and against SciPy's ``Rotation`` (with
``scalar_first=True``) as an independent oracle.
"""

from __future__ import annotations

import math

import numpy as np

from quadlab._jit import kernel, sqrt

__all__ = [
    "quat_mul",
    "quat_conj",
    "quat_normalize",
    "quat_rotate",
    "quat_rotate_inv",
    "quat_to_dcm",
    "dcm_to_quat",
    "quat_from_axis_angle",
    "quat_from_euler",
    "quat_to_euler",
    "quat_canonical",
    "quat_angle_between",
]


#: |sin(pitch)| above which ZYX Euler angles are treated as gimbal-locked.
_GIMBAL_EPS = 1e-12


# --------------------------------------------------------------------------- NumPy API
def quat_mul(a, b):
    """Hamilton product ``a ⊗ b``.

    Parameters
    ----------
    a, b : array_like, shape (..., 4)
        Quaternions ``[w, x, y, z]``; shapes broadcast.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_conj(q):
    """Conjugate ``[w, -x, -y, -z]`` (the inverse of a unit quaternion).

    Parameters
    ----------
    q : array_like, shape (..., 4)
    """
    q = np.array(q, dtype=float)
    q[..., 1:] *= -1.0
    return q


def quat_normalize(q):
    """Unit quaternion ``q / ‖q‖``; raises ``ValueError`` for a zero quaternion.

    Parameters
    ----------
    q : array_like, shape (..., 4)
    """
    q = np.asarray(q, dtype=float)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n == 0.0) or not np.all(np.isfinite(n)):
        raise ValueError("cannot normalise a zero or non-finite quaternion")
    return q / n


def quat_to_dcm(q):
    """Rotation matrix ``R_nb`` (body → NED) of a unit quaternion.

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
    """
    q = np.asarray(q, dtype=float)
    w, x, y, z = np.moveaxis(q, -1, 0)
    r = np.empty(q.shape[:-1] + (3, 3))
    r[..., 0, 0] = 1 - 2 * (y * y + z * z)
    r[..., 0, 1] = 2 * (x * y - w * z)
    r[..., 0, 2] = 2 * (x * z + w * y)
    r[..., 1, 0] = 2 * (x * y + w * z)
    r[..., 1, 1] = 1 - 2 * (x * x + z * z)
    r[..., 1, 2] = 2 * (y * z - w * x)
    r[..., 2, 0] = 2 * (x * z - w * y)
    r[..., 2, 1] = 2 * (y * z + w * x)
    r[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def dcm_to_quat(r):
    """Unit quaternion (``w ≥ 0``) of a rotation matrix ``R_nb`` (Shepperd's method).

    Parameters
    ----------
    r : array_like, shape (..., 3, 3)
    """
    r = np.asarray(r, dtype=float)
    shape = r.shape[:-2]
    rr = r.reshape(-1, 3, 3)
    out = np.empty((rr.shape[0], 4))
    for i, m in enumerate(rr):
        tr = m[0, 0] + m[1, 1] + m[2, 2]
        k = int(np.argmax([tr, m[0, 0], m[1, 1], m[2, 2]]))
        if k == 0:
            s = 2.0 * math.sqrt(1.0 + tr)
            q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
        elif k == 1:
            s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
            q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
        elif k == 2:
            s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
            q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
        else:
            s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
            q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
        out[i] = q
    return quat_canonical(quat_normalize(out)).reshape(shape + (4,))


def quat_rotate(q, v):
    """Rotate a body vector into NED: ``v_n = R(q) v_b``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
    v : array_like, shape (..., 3)
    """
    return np.einsum("...ij,...j->...i", quat_to_dcm(q), np.asarray(v, dtype=float))


def quat_rotate_inv(q, v):
    """Rotate an NED vector into the body frame: ``v_b = R(q)ᵀ v_n``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
    v : array_like, shape (..., 3)
    """
    return np.einsum("...ji,...j->...i", quat_to_dcm(q), np.asarray(v, dtype=float))


def quat_from_axis_angle(axis, angle):
    """Quaternion of a rotation by ``angle`` (rad) about the unit ``axis``.

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Need not be normalised; must not be zero.
    angle : array_like, shape (...)
        Radians, right-hand rule.
    """
    axis = np.asarray(axis, dtype=float)
    n = np.linalg.norm(axis, axis=-1, keepdims=True)
    if np.any(n == 0.0):
        raise ValueError("rotation axis must not be zero")
    half = 0.5 * np.asarray(angle, dtype=float)[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * axis / n], axis=-1)


def quat_from_euler(roll, pitch, yaw):
    """Quaternion from ZYX Euler angles (rad): ``q = q_z(yaw) ⊗ q_y(pitch) ⊗ q_x(roll)``.

    This is the matrix printed as thesis eq. 2.1, ``R = Rz(ψ) Ry(θ) Rx(φ)`` (the label
    ``Rotx(ψ)Roty(θ)Rotz(φ)`` there is wrong, ERRATA).

    Parameters
    ----------
    roll, pitch, yaw : array_like, shape (...)
        Radians.
    """
    roll, pitch, yaw = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (roll, pitch, yaw)))
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        axis=-1,
    )


def quat_to_euler(q):
    """ZYX Euler angles ``(roll, pitch, yaw)`` in rad of a unit quaternion.

    Roll and yaw in (−π, π], pitch in [−π/2, π/2].  A level attitude reads roll 0 (the
    thesis's eq. 3.16 reads ±π there, ERRATA).

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    numpy.ndarray, shape (..., 3)
    """
    q = np.asarray(q, dtype=float)
    w, x, y, z = np.moveaxis(q, -1, 0)
    s = np.clip(2 * (w * y - x * z), -1.0, 1.0)
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(s)
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    # Gimbal lock (pitch = ±90°): only yaw ∓ roll is defined; report roll 0 and the yaw
    # of q = q_z(ψ) ⊗ q_y(±π/2), i.e. ψ = 2·atan2(z, w).
    lock = np.abs(s) >= 1.0 - _GIMBAL_EPS
    if np.any(lock):
        roll = np.where(lock, 0.0, roll)
        ylock = np.angle(np.exp(2j * np.arctan2(z, w)))
        yaw = np.where(lock, ylock, yaw)
    return np.stack([roll, pitch, yaw], axis=-1)


def quat_canonical(q):
    """The one representative of ``±q`` (q and −q are one attitude) whose first non-zero
    component is positive: ``w > 0``, or for a half-turn (``w = 0``) the first non-zero of
    ``x, y, z`` — SciPy's ``as_quat(canonical=True)`` rule.

    Parameters
    ----------
    q : array_like, shape (..., 4)
    """
    q = np.asarray(q, dtype=float)
    first = np.argmax(q != 0.0, axis=-1)[..., None]  # index of the first non-zero component
    return np.where(np.take_along_axis(q, first, axis=-1) < 0.0, -q, q)


def quat_angle_between(a, b):
    """Rotation angle (rad, in [0, π]) of ``a ⊗ b*``: the attitude error, sign-blind.

    Parameters
    ----------
    a, b : array_like, shape (..., 4)
    """
    d = np.abs(np.sum(np.asarray(a, float) * np.asarray(b, float), axis=-1))
    return 2.0 * np.arccos(np.clip(d, 0.0, 1.0))


# ------------------------------------------------------------------ one-vehicle kernels
@kernel(inline=True)
def quat_mul_k(a, b, out):
    """``out = a ⊗ b`` for one quaternion each (``out`` may not alias ``a`` or ``b``)."""
    out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3]
    out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2]
    out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1]
    out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]


@kernel(inline=True)
def quat_normalize_k(q, k=0):
    """Normalise ``q[k:k+4]`` in place; a zero quaternion becomes identity (never NaN)."""
    n2 = q[k] * q[k] + q[k + 1] * q[k + 1] + q[k + 2] * q[k + 2] + q[k + 3] * q[k + 3]
    if n2 > 0.0:
        inv = 1.0 / sqrt(n2)
        q[k] *= inv
        q[k + 1] *= inv
        q[k + 2] *= inv
        q[k + 3] *= inv
    else:
        q[k] = 1.0
        q[k + 1] = 0.0
        q[k + 2] = 0.0
        q[k + 3] = 0.0


@kernel(inline=True)
def quat_to_dcm_k(q, r):
    """``r = R_nb(q)`` (3×3, body → NED) for one unit quaternion."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    r[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    r[0, 1] = 2.0 * (x * y - w * z)
    r[0, 2] = 2.0 * (x * z + w * y)
    r[1, 0] = 2.0 * (x * y + w * z)
    r[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    r[1, 2] = 2.0 * (y * z - w * x)
    r[2, 0] = 2.0 * (x * z - w * y)
    r[2, 1] = 2.0 * (y * z + w * x)
    r[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@kernel(inline=True)
def quat_to_euler_k(q, out):
    """``out = (roll, pitch, yaw)`` ZYX, rad, for one unit quaternion."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    s = 2.0 * (w * y - x * z)
    if s > 1.0:
        s = 1.0
    elif s < -1.0:
        s = -1.0
    out[1] = math.asin(s)
    if abs(s) >= 1.0 - _GIMBAL_EPS:  # gimbal lock: see quat_to_euler
        out[0] = 0.0
        a = 2.0 * math.atan2(z, w)
        out[2] = math.atan2(math.sin(a), math.cos(a))
    else:
        out[0] = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
        out[2] = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
