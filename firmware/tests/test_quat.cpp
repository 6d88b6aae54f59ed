#include "../core/quat.hpp"
#include "harness.hpp"

using namespace quadlab;

void testQuat(Harness& h) {
    h.begin("quat");
    // GIVEN 90 deg yaw about +z (NED down): body x (forward) -> NED east (+y)
    const Quat qz = quatFromAxisAngle({0.0f, 0.0f, 1.0f}, 0.5f * kPi);
    const Vec3 v = quatRotate(qz, {1.0f, 0.0f, 0.0f});
    CHECK_NEAR(h, v.x, 0.0f, 1e-6f);
    CHECK_NEAR(h, v.y, 1.0f, 1e-6f);
    CHECK_NEAR(h, v.z, 0.0f, 1e-6f);
    const Vec3 back = quatRotateInv(qz, v);
    CHECK_NEAR(h, back.x, 1.0f, 1e-6f);
    // Hamilton product: i*j = k
    const Quat k = quatMul({0, 1, 0, 0}, {0, 0, 1, 0});
    CHECK(h, k.w == 0.0f && k.x == 0.0f && k.y == 0.0f && k.z == 1.0f);
    // Euler round trip, ZYX
    const Quat q = quatFromEuler(0.3f, -0.2f, 2.5f);
    const Vec3 e = quatToEuler(q);
    CHECK_NEAR(h, e.x, 0.3f, 2e-6f);
    CHECK_NEAR(h, e.y, -0.2f, 2e-6f);
    CHECK_NEAR(h, e.z, 2.5f, 2e-6f);
    // the shared third row of R and the Euler angles from it: bit-identical to quatToEuler(q)
    const Quat qg = quatNormalize({0.6f, -0.3f, 0.5f, 0.2f});
    const DcmRow3 row = quatDcmRow3(qg);
    Real rg[9];
    quatToDcm(qg, rg);
    CHECK_NEAR(h, row.r20, rg[6], 2e-7f);
    CHECK_NEAR(h, row.r21, rg[7], 2e-7f);
    CHECK_NEAR(h, row.r22, rg[8], 2e-7f);
    const Vec3 ea = quatToEuler(qg), eb = quatToEuler(qg, row);
    CHECK(h, floatBits(ea.x) == floatBits(eb.x) && floatBits(ea.y) == floatBits(eb.y) &&
                 floatBits(ea.z) == floatBits(eb.z));
    // the attitude error of an Euler setpoint: q* (x) q_sp without q_sp, to rounding
    const Quat qe = quatConjMulEuler(qg, 0.3f, -0.2f, 2.5f);
    const Quat qr2 = quatMul(quatConj(qg), q);
    CHECK_NEAR(h, qe.w, qr2.w, 4e-7f);
    CHECK_NEAR(h, qe.x, qr2.x, 4e-7f);
    CHECK_NEAR(h, qe.y, qr2.y, 4e-7f);
    CHECK_NEAR(h, qe.z, qr2.z, 4e-7f);
    // level reads roll 0 (ERRATA 3.16)
    const Vec3 e0 = quatToEuler(kQuatIdentity);
    CHECK(h, e0.x == 0.0f && e0.y == 0.0f && e0.z == 0.0f);
    // q and -q are one attitude
    const Quat nq{-q.w, -q.x, -q.y, -q.z};
    CHECK_NEAR(h, quatAngleBetween(q, nq), 0.0f, 1e-3f);
    CHECK(h, quatCanonical(nq).w >= 0.0f);
    // zero guards: normalising a zero quaternion gives identity, never NaN
    const Quat z = quatNormalize({0, 0, 0, 0});
    CHECK(h, z.w == 1.0f && z.x == 0.0f);
    const Quat n = quatNormalize({2, 0, 0, 0});
    CHECK_NEAR(h, n.w, 1.0f, 0.0f);
    const Quat zeroAxis = quatFromAxisAngle({0, 0, 0}, 1.0f);
    CHECK(h, zeroAxis.w == 1.0f);
    // DCM agrees with rotate (row 2 of R for a 30 deg roll)
    Real r[9];
    const Quat qr = quatFromEuler(kPi / 6.0f, 0.0f, 0.0f);
    quatToDcm(qr, r);
    CHECK_NEAR(h, r[7], 0.5f, 1e-6f);   // R[2][1] = sin(roll)
    CHECK_NEAR(h, r[8], 0.8660254f, 1e-6f);
    // isFinite reads the exponent bits: NaN and +-inf are not finite, the rest are
    CHECK(h, !isFinite(std::nanf("")) && !isFinite(INFINITY) && !isFinite(-INFINITY));
    CHECK(h, isFinite(0.0f) && isFinite(-0.0f) && isFinite(3.4e38f) && isFinite(1e-45f) && isFinite(-2.5f));
    // wrapPi into (-pi, pi]
    CHECK_NEAR(h, wrapPi(kPi), kPi, 1e-6f);
    CHECK_NEAR(h, wrapPi(-kPi), kPi, 1e-6f);
    CHECK_NEAR(h, wrapPi(3.0f * kPi / 2.0f), -kPi / 2.0f, 1e-5f);
    CHECK_NEAR(h, wrapPi(0.1f), 0.1f, 1e-7f);
}
