#include "attitude_control.hpp"

#include "fastmath.hpp"

namespace quadlab {

Vec3 eulerRates(Vec3 euler, Vec3 w) {
    const Real sphi = sinf(euler.x), cphi = cosf(euler.x);
    Real cth = cosf(euler.y);
    const Real sth = sinf(euler.y);
    if (fabsf(cth) < 1e-6f) {
        cth = cth < 0.0f ? -1e-6f : 1e-6f;
    }
    const Real tth = sth / cth;
    return {w.x + sphi * tth * w.y + cphi * tth * w.z,
            cphi * w.y - sphi * w.z,
            (sphi * w.y + cphi * w.z) / cth};
}

Vec3 eulerRatesFromQuat(const Quat& q, Vec3 w) { return eulerRatesFromRow(quatDcmRow3(q), w); }

Vec3 eulerRatesFromRow(const DcmRow3& row, Vec3 w) {
    const Real r21 = row.r21, r22 = row.r22;
    Real c2 = r21 * r21 + r22 * r22;  // cos^2(theta)
    if (lessThan(c2, 1e-12f)) {
        c2 = 1e-12f;  // |cos(theta)| >= 1e-6, as eulerRates
    }
    const Real ic = fastInvSqrt(c2);  // 1 / cos(theta), within 0.53 ulp (core/fastmath.hpp)
    const Real sth = -row.r20;
    const Real a = (r21 * w.y + r22 * w.z) * (ic * ic);  // (sin(phi) q + cos(phi) r) / cos(theta)
    return {w.x + sth * a, (r22 * w.y - r21 * w.z) * ic, a};
}

Real tiltCompensatedThrust(Real base, Real c, bool tiltCompensation, Real cap) {
    Real t = base;
    if (tiltCompensation) {
        t = greaterThan(c, 0.5f) ? fastDiv(base, c) : twice(base);  // at most x2 beyond 60 deg of tilt
    }
    return lessThan(t, cap) ? t : cap;
}

void ThesisAngleController::init(const ThesisAngleSettings& settings) {
    for (int i = 0; i < 3; ++i) {
        _pid[i].init(settings.axis[i]);
    }
}

void ThesisAngleController::retune(const ThesisAngleSettings& settings) {
    for (int i = 0; i < 3; ++i) {
        _pid[i].setSettings(settings.axis[i]);
    }
}

void CascadedController::retune(const CascadedSettings& settings) {
    _settings = settings;
    for (int i = 0; i < 3; ++i) {
        _rate[i].setSettings(settings.rate[i]);
    }
}

void ThesisAngleController::reset() {
    for (Pid& p : _pid) {
        p.reset();
    }
}

ControlOutput ThesisAngleController::update(Vec3 eulerSp, const Quat& q, Vec3 omega_b, Real dt,
                                            const MixerSaturation& sat) {
    const DcmRow3 row = quatDcmRow3(q);
    return update(eulerSp, row, quatToEuler(q, row), omega_b, dt, sat);
}

ControlOutput ThesisAngleController::update(Vec3 eulerSp, const Quat& q, Vec3 e, Vec3 omega_b, Real dt,
                                            const MixerSaturation& sat) {
    return update(eulerSp, quatDcmRow3(q), e, omega_b, dt, sat);
}

ControlOutput ThesisAngleController::update(Vec3 eulerSp, const DcmRow3& row, Vec3 e, Vec3 omega_b, Real dt,
                                            const MixerSaturation& sat) {
    const Vec3 ed = eulerRatesFromRow(row, omega_b);
    ControlOutput o{};
    o.euler = e;
    o.torque.x = _pid[0].update(eulerSp.x, e.x, ed.x, dt, sat.rollPitch).u;
    o.torque.y = _pid[1].update(eulerSp.y, e.y, ed.y, dt, sat.rollPitch).u;
    o.torque.z = _pid[2].update(eulerSp.z, e.z, ed.z, dt, sat.yaw).u;
    return o;
}

void CascadedController::init(const CascadedSettings& settings) {
    _settings = settings;
    for (int i = 0; i < 3; ++i) {
        _rate[i].init(settings.rate[i]);
    }
}

void CascadedController::reset() {
    for (Pid& p : _rate) {
        p.reset();
    }
}

ControlOutput CascadedController::update(const Quat& qSp, const Quat& q, Vec3 omega_b, Real dt,
                                         const MixerSaturation& sat) {
    return update(qSp, q, quatToEuler(q), omega_b, dt, sat);
}

ControlOutput CascadedController::update(const Quat& qSp, const Quat& q, Vec3 euler, Vec3 omega_b, Real dt,
                                         const MixerSaturation& sat) {
    // attitude error in the body frame, q_e = q* (x) q_sp
    return fromError(quatMul(quatConj(q), qSp), euler, omega_b, dt, sat);
}

ControlOutput CascadedController::updateEuler(Vec3 eulerSp, const Quat& q, Vec3 euler, Vec3 omega_b, Real dt,
                                              const MixerSaturation& sat) {
    return fromError(quatConjMulEuler(q, eulerSp.x, eulerSp.y, eulerSp.z), euler, omega_b, dt, sat);
}

ControlOutput CascadedController::fromError(Quat qe, Vec3 euler, Vec3 omega_b, Real dt, const MixerSaturation& sat) {
    // the shortest way round (q and -q are one attitude: the antipodal case gives the same
    // command)
    if (lessThan(qe.w, 0.0f)) {
        qe = {-qe.w, -qe.x, -qe.y, -qe.z};
    }
    const Vec3 k = _settings.angleP;
    const Vec3 rMax = _settings.rateMax;
    ControlOutput o{};
    o.euler = euler;
    // rotation vector of q_e (rad, body axes): 2 atan2(|v|, w) v/|v|
    const Real n2 = qe.x * qe.x + qe.y * qe.y + qe.z * qe.z;
    Real s = 2.0f;  // the limit of 2 atan2(n, w) / n for n -> 0 (w -> 1)
    if (greaterThan(n2, 1e-24f)) {
        const Real invN = fastInvSqrt(n2);
        s = twice(fastAtan2(n2 * invN, qe.w)) * invN;  // |v| = n2 / |v|, no sqrt or divide
    }
    o.rateSetpoint = {clampf(k.x * s * qe.x, -rMax.x, rMax.x),
                      clampf(k.y * s * qe.y, -rMax.y, rMax.y),
                      clampf(k.z * s * qe.z, -rMax.z, rMax.z)};
    const Real invDt = fastDiv(1.0f, dt);  // one division for the three D terms
    o.torque.x = _rate[0].update(o.rateSetpoint.x, omega_b.x, 0.0f, dt, invDt, sat.rollPitch).u;
    o.torque.y = _rate[1].update(o.rateSetpoint.y, omega_b.y, 0.0f, dt, invDt, sat.rollPitch).u;
    o.torque.z = _rate[2].update(o.rateSetpoint.z, omega_b.z, 0.0f, dt, invDt, sat.yaw).u;
    return o;
}

}  // namespace quadlab
