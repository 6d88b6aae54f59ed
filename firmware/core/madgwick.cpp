#include "madgwick.hpp"

#include "fastmath.hpp"

namespace quadlab {

void Madgwick::init(const MadgwickSettings& settings, const Quat& q0) {
    _settings = settings;
    _state.q = quatNormalize(q0);
    _state.gyroBias = {0.0f, 0.0f, 0.0f};
}

void Madgwick::updateImu(Vec3 gyro, Vec3 accel, Real dt) { update(gyro, accel, {0.0f, 0.0f, 0.0f}, false, dt); }

void Madgwick::updateMarg(Vec3 gyro, Vec3 accel, Vec3 mag, Real dt) { update(gyro, accel, mag, true, dt); }

void Madgwick::update(Vec3 gyro, Vec3 accel, Vec3 mag, bool useMag, Real dt) {
    if (!greaterThan(dt, 0.0f) || !isFinite(dt)) {
        return;
    }
    if (!isFinite(gyro)) {
        gyro = {0.0f, 0.0f, 0.0f};
    }
    // body->NED to the report's body->NWU frame: q_wb = [x, -w, z, -y]
    const Quat& qn = _state.q;
    const Real q1 = qn.x, q2 = -qn.w, q3 = qn.z, q4 = -qn.y;  // report's SEq_1..SEq_4
    // Arithmetic is arranged for the M3's soft float (a float add costs ~1.3 multiplies):
    // shared products are formed once, doublings move the exponent (twice(), exact), the
    // gradient is computed as grad/2 -- a power-of-two scale is exact in floating point
    // and vanishes in the normalisation -- and 1/|grad| is folded into the step gains.
    Quat g{0.0f, 0.0f, 0.0f, 0.0f};  // grad / 2
    Real gInv = 0.0f;                // 1 / |grad / 2|: qdot_eps = gInv g; 0 = no step
    Vec3 a = accel;
    if (fastNormalize(a)) {  // a / |a|; false for a zero or non-finite |a|^2
        const Real q1q3 = q1 * q3, q2q4 = q2 * q4, q1q2 = q1 * q2, q3q4 = q3 * q4;
        const Real q2q2 = q2 * q2, q3q3 = q3 * q3;
        const Real t1 = q2q4 - q1q3;          // (R^T e_z)_x / 2
        const Real t2 = q1q2 + q3q4;          // (R^T e_z)_y / 2
        const Real t3 = 0.5f - q2q2 - q3q3;   // (R^T e_z)_z / 2
        // eq. 25 (d = [0,0,1]): f_g = 2 c3 - a, c3 = (t1, t2, t3)
        Vec3 fg = {twice(t1) - a.x, twice(t2) - a.y, twice(t3) - a.z};
        // eq. 26 as grad/2 = J_g^T f_g / 2 = A(f_g), with the linear map
        //   A(v) = (d(2 c3)/dq)^T v / 2 = [q2 v2 - q3 v1, q4 v1 + q1 v2 - 2 q2 v3,
        //                                  q4 v2 - q1 v1 - 2 q3 v3, q2 v1 + q3 v2]
        Vec3 fbx{0.0f, 0.0f, 0.0f};  // b_x f_b (MARG)
        bool field = false;
        Vec3 m = mag;
        if (useMag && fastNormalize(m)) {
            const Real q1q4 = q1 * q4, q2q3 = q2 * q3, q4q4 = q4 * q4;
            const Real u1 = 0.5f - q3q3 - q4q4;  // c1 = (u1, u2, u3) = R^T e_x / 2
            const Real u2 = q2q3 - q1q4;
            const Real u3 = q1q3 + q2q4;
            // eq. 45: h = q (x) m (x) q* = 2 H; eq. 46: b = [|h_xy|, 0, h_z] = 2 [Bx, 0, Bz]
            const Real hx = m.x * u1 + m.y * u2 + m.z * u3;
            const Real hy = m.x * (q2q3 + q1q4) + m.y * (0.5f - q2q2 - q4q4) + m.z * (q3q4 - q1q2);
            const Real hz = m.x * t1 + m.y * t2 + m.z * t3;
            const Real bX = fastSqrt(hx * hx + hy * hy);  // bx / 2
            const Real bx = twice(bX), bz = twice(hz);    // the report's b_x, b_z
            const Real bx2 = twice(bx), bz2 = twice(bz);  // 2 b_x, 2 b_z
            // eq. 29 (d = [bx,0,bz]): f_b = 2 b_x c1 + 2 b_z c3 - m
            const Vec3 fb = {bx2 * u1 + bz2 * t1 - m.x, bx2 * u2 + bz2 * t2 - m.y, bx2 * u3 + bz2 * t3 - m.z};
            // eq. 30: J_b = b_x d(2 c1)/dq + b_z d(2 c3)/dq (b held constant), so
            //   J_b^T f_b / 2 = b_z A(f_b) + B(b_x f_b),
            //   B(v) = (d(2 c1)/dq)^T v / 2 = [q3 v3 - q4 v2, q3 v2 + q4 v3,
            //                                  q2 v2 + q1 v3 - 2 q3 v1, q2 v3 - q1 v2 - 2 q4 v1];
            // A is linear: A(f_g) + b_z A(f_b) = A(f_g + b_z f_b), one A for both sensors
            // (the same sum as eqs. 31-34, in 26 multiplies and 19 adds instead of 30 and 26)
            fg = fg + bz * fb;
            fbx = bx * fb;
            field = true;
        }
        const Real v3x2 = twice(fg.z);
        g = {q2 * fg.y - q3 * fg.x,
             q4 * fg.x + q1 * fg.y - q2 * v3x2,
             q4 * fg.y - q1 * fg.x - q3 * v3x2,
             q2 * fg.x + q3 * fg.y};
        if (field) {
            const Real w1x2 = twice(fbx.x);
            g.w += q3 * fbx.z - q4 * fbx.y;
            g.x += q3 * fbx.y + q4 * fbx.z;
            g.y += q2 * fbx.y + q1 * fbx.z - q3 * w1x2;
            g.z += q2 * fbx.z - q1 * fbx.y - q4 * w1x2;
        }
        const Real gv[4] = {g.w, g.x, g.y, g.z};
        gInv = fastInvNorm4(gv);  // eq. 43: qdot_eps = grad / |grad|; 0: zero or not finite
        if (isZero(gInv)) {
            g = {0.0f, 0.0f, 0.0f, 0.0f};
        }
    }
    if (!isZero(gInv) && greaterThan(_settings.zeta, 0.0f)) {
        // eq. 47: omega_eps = 2 q* (x) qdot_eps (vector part); eq. 48: b += zeta omega_eps dt
        const Real ex = q1 * g.x - q2 * g.w - q3 * g.z + q4 * g.y;
        const Real ey = q1 * g.y + q2 * g.z - q3 * g.w - q4 * g.x;
        const Real ez = q1 * g.z - q2 * g.y + q3 * g.x - q4 * g.w;
        const Real k = twice(_settings.zeta * dt) * gInv;
        _state.gyroBias = _state.gyroBias + Vec3{k * ex, k * ey, k * ez};
    }
    // eq. 49: omega_c = omega - b_w (skipped while b_w = 0: x - 0 = x exactly), pre-scaled
    // by dt/2 for eq. 11
    const Vec3 b = _state.gyroBias;
    const Vec3 wc = isZero(b.x) && isZero(b.y) && isZero(b.z) ? gyro : gyro - b;
    const Real hdt = halve(dt);
    const Real wx = wc.x * hdt;
    const Real wy = wc.y * hdt;
    const Real wz = wc.z * hdt;
    const Real bdt = _settings.beta * dt * gInv;
    // eqs. 11, 42, 44: q + (0.5 q (x) [0, w] - beta qdot_eps) dt
    const Real p1 = q1 - (q2 * wx + q3 * wy + q4 * wz) - bdt * g.w;
    const Real p2 = q2 + (q1 * wx + q3 * wz - q4 * wy) - bdt * g.x;
    const Real p3 = q3 + (q1 * wy - q2 * wz + q4 * wx) - bdt * g.y;
    const Real p4 = q4 + (q1 * wz + q2 * wy - q3 * wx) - bdt * g.z;
    Real p[4] = {p1, p2, p3, p4};
    if (fastNormalize4(p)) {  // renormalise (ERRATA 3.24); false: a zero or non-finite |p|^2
        // back to body -> NED: q_nb = [-x, w, -z, y] of q_wb
        _state.q = {-p[1], p[0], -p[3], p[2]};
    }
}

}  // namespace quadlab
