// Quaternion math, scalar-first Hamilton [w,x,y,z], q_nb rotating body -> NED:
// v_n = q (x) [0, v_b] (x) q*.  Mirrors src/quadlab/rotations.py one for one
// (quat_mul, quat_conj, quat_normalize, quat_rotate, quat_rotate_inv, quat_to_dcm,
// quat_from_axis_angle, quat_from_euler, quat_to_euler, quat_canonical,
// quat_angle_between).
#pragma once

#include "types.hpp"

namespace quadlab {

struct Quat {
    Real w;
    Real x;
    Real y;
    Real z;
};

constexpr Quat kQuatIdentity{1.0f, 0.0f, 0.0f, 0.0f};

/// Hamilton product a (x) b.
inline Quat quatMul(const Quat& a, const Quat& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

inline Quat quatConj(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }

/// q / |q|; a zero or non-finite quaternion becomes the identity (never NaN),
/// like rotations.quat_normalize_k.
Quat quatNormalize(const Quat& q);

/// R_nb(q) as a row-major 3x3 (body -> NED).
void quatToDcm(const Quat& q, Real r[9]);

/// v_n = R(q) v_b.
Vec3 quatRotate(const Quat& q, Vec3 v_b);

/// v_b = R(q)^T v_n.
Vec3 quatRotateInv(const Quat& q, Vec3 v_n);

/// Rotation by angle (rad) about axis (need not be unit; zero axis -> identity).
Quat quatFromAxisAngle(Vec3 axis, Real angle);

/// ZYX Euler (rad): q = qz(yaw) (x) qy(pitch) (x) qx(roll)  (thesis 2.1 as printed).
Quat quatFromEuler(Real roll, Real pitch, Real yaw);

/// q* (x) quatFromEuler(roll, pitch, yaw): the attitude error of an Euler setpoint (the
/// cascade's), without forming the setpoint quaternion.
Quat quatConjMulEuler(const Quat& q, Real roll, Real pitch, Real yaw);

/// The third row of R_nb(q), the NED z components of the body axes: for a unit q (ZYX)
/// r20 = -sin(pitch), r21 = sin(roll) cos(pitch), r22 = cos(roll) cos(pitch).  The Euler
/// conversion, the tilt cosine, the trig-free Euler rates and the vertical-speed estimate
/// all start from it, so the flight loop forms it once per tick (7 float operations).
struct DcmRow3 {
    Real r20;
    Real r21;
    Real r22;
};
inline DcmRow3 quatDcmRow3(const Quat& q) {
    // r20 as the negated pitch sine of quatToEuler, so that the two agree bit for bit
    // (fl(a - b) = -fl(b - a) in round-to-nearest; only a zero's sign can differ from
    // twice(x z - w y), which no consumer can tell apart in a sum)
    return {-twice(q.w * q.y - q.x * q.z), twice(q.w * q.x + q.y * q.z), 1.0f - twice(q.x * q.x + q.y * q.y)};
}

/// (roll, pitch, yaw) ZYX, rad; roll/yaw in (-pi, pi], pitch in [-pi/2, pi/2].
Vec3 quatToEuler(const Quat& q);
/// The same with the third row of R_nb(q) already formed (quatDcmRow3(q)): bit-identical.
Vec3 quatToEuler(const Quat& q, const DcmRow3& row);

/// The representative of +-q with w >= 0.
inline Quat quatCanonical(const Quat& q) { return q.w < 0.0f ? Quat{-q.w, -q.x, -q.y, -q.z} : q; }

/// Rotation angle (rad, [0, pi]) between two attitudes, sign-blind.
Real quatAngleBetween(const Quat& a, const Quat& b);

}  // namespace quadlab
