#include "quat.hpp"

#include "fastmath.hpp"

namespace quadlab {

Quat quatNormalize(const Quat& q) {
    const Real n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
    if (!greaterThan(n2, 0.0f) || !isFinite(n2)) {
        return kQuatIdentity;
    }
    const Real inv = fastInvSqrt(n2);
    return {q.w * inv, q.x * inv, q.y * inv, q.z * inv};
}

void quatToDcm(const Quat& q, Real r[9]) {
    const Real w = q.w, x = q.x, y = q.y, z = q.z;
    r[0] = 1.0f - 2.0f * (y * y + z * z);
    r[1] = 2.0f * (x * y - w * z);
    r[2] = 2.0f * (x * z + w * y);
    r[3] = 2.0f * (x * y + w * z);
    r[4] = 1.0f - 2.0f * (x * x + z * z);
    r[5] = 2.0f * (y * z - w * x);
    r[6] = 2.0f * (x * z - w * y);
    r[7] = 2.0f * (y * z + w * x);
    r[8] = 1.0f - 2.0f * (x * x + y * y);
}

Vec3 quatRotate(const Quat& q, Vec3 v) {
    Real r[9];
    quatToDcm(q, r);
    return {r[0] * v.x + r[1] * v.y + r[2] * v.z,
            r[3] * v.x + r[4] * v.y + r[5] * v.z,
            r[6] * v.x + r[7] * v.y + r[8] * v.z};
}

Vec3 quatRotateInv(const Quat& q, Vec3 v) {
    Real r[9];
    quatToDcm(q, r);
    return {r[0] * v.x + r[3] * v.y + r[6] * v.z,
            r[1] * v.x + r[4] * v.y + r[7] * v.z,
            r[2] * v.x + r[5] * v.y + r[8] * v.z};
}

Quat quatFromAxisAngle(Vec3 axis, Real angle) {
    const Real n = norm(axis);
    if (!(n > 0.0f)) {
        return kQuatIdentity;
    }
    const Real s = sinf(0.5f * angle) / n;
    return {cosf(0.5f * angle), s * axis.x, s * axis.y, s * axis.z};
}

Quat quatFromEuler(Real roll, Real pitch, Real yaw) {
    Real cr, sr, cp, sp, cy, sy;  // fixed-point sin/cos (core/fastmath.hpp): ~2e-9
    fastSinCos(halve(roll), sr, cr);
    fastSinCos(halve(pitch), sp, cp);
    fastSinCos(halve(yaw), sy, cy);
    return {cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy};
}

Quat quatConjMulEuler(const Quat& q, Real roll, Real pitch, Real yaw) {
    // q* (x) (qz (x) qy (x) qx) = ((q* (x) qz) (x) qy) (x) qx by associativity.  A product
    // with a rotation about one axis, [c, s e_k], has four non-zero terms per component
    // pair: 8 multiplies and 4 adds, so the three cost 24 and 12 (quatFromEuler then
    // quatMul: 28 and 16).
    Real cr, sr, cp, sp, cy, sy;  // fixed-point sin/cos (core/fastmath.hpp), as quatFromEuler
    fastSinCos(halve(roll), sr, cr);
    fastSinCos(halve(pitch), sp, cp);
    fastSinCos(halve(yaw), sy, cy);
    const Real w = q.w, x = -q.x, y = -q.y, z = -q.z;  // q*
    // (x) [cy, 0, 0, sy]
    const Quat a{w * cy - z * sy, x * cy + y * sy, y * cy - x * sy, w * sy + z * cy};
    // (x) [cp, 0, sp, 0]
    const Quat b{a.w * cp - a.y * sp, a.x * cp - a.z * sp, a.w * sp + a.y * cp, a.x * sp + a.z * cp};
    // (x) [cr, sr, 0, 0]
    return {b.w * cr - b.x * sr, b.w * sr + b.x * cr, b.y * cr + b.z * sr, b.z * cr - b.y * sr};
}

Vec3 quatToEuler(const Quat& q) { return quatToEuler(q, quatDcmRow3(q)); }

Vec3 quatToEuler(const Quat& q, const DcmRow3& row) {
    const Real w = q.w, x = q.x, y = q.y, z = q.z;
    // fixed-point atan2 / asin (core/fastmath.hpp): within 1.5 ulp of the exact angles;
    // roll = atan2(2 (w x + y z), 1 - 2 (x^2 + y^2)), pitch = asin(2 (w y - x z))
    const Real roll = fastAtan2(row.r21, row.r22);
    const Real pitch = fastAsin(clampf(-row.r20, -1.0f, 1.0f));
    const Real yaw = fastAtan2(twice(w * z + x * y), 1.0f - twice(y * y + z * z));
    return {roll, pitch, yaw};
}

Real quatAngleBetween(const Quat& a, const Quat& b) {
    const Real d = fabsf(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
    return 2.0f * acosf(clampf(d, 0.0f, 1.0f));
}

}  // namespace quadlab
