#include "esc.hpp"

#include "fastmath.hpp"

namespace quadlab {

void EscMap::init(const EscSettings& settings) {
    _settings = settings;
    _c1 = settings.ke > 0.0f ? settings.resistance * settings.torqueCoeff / settings.ke : 0.0f;
    _c0 = settings.resistance * settings.noLoadCurrent;
    _invGain = settings.gain > 0.0f ? 1.0f / settings.gain : 0.0f;
    // steadySpeed's constants (bldc): b = K_e^2/R, b^2, 2 d, p = 2 K_e (v/R - i0) = p1 v - p0
    const Real invR = settings.resistance > 0.0f ? 1.0f / settings.resistance : 0.0f;
    _ssB = settings.ke * settings.ke * invR;
    _ssB2 = _ssB * _ssB;
    _ss2D = 2.0f * settings.torqueCoeff;
    _ssP1 = 2.0f * settings.ke * invR;
    _ssP0 = 2.0f * settings.ke * settings.noLoadCurrent;
}

Real EscMap::motorVoltage(Real omega) const {
    if (!greaterThan(omega, 0.0f)) {
        return 0.0f;
    }
    if (_settings.model == MotorModel::Tf2) {
        return omega * _invGain;
    }
    // K_e w + R (d w^2 / K_t + i0), K_t = K_e, regrouped with precomputed constants
    return omega * (_settings.ke + _c1 * omega) + _c0;
}

// duty * span, as clamp(V_m (span / V), 0, span): the span folded into 1/V once per call
inline Real EscMap::dutySpan(Real omega, Real spanInvV, Real span) const {
    const Real d = motorVoltage(omega) * spanInvV;
    return isFinite(d) ? clampf(d, 0.0f, span) : 0.0f;
}

void EscMap::pulsesUs(const Real omega[4], Real vBatt, bool armed, Real out[4]) const {
    const EscSettings& s = _settings;
    // no usable voltage estimate: duty 0 (idle), never blind full throttle
    const Real invV = greaterThan(vBatt, 0.0f) ? fastDiv(1.0f, vBatt) : 0.0f;
    const Real span = s.pwmMaxUs - s.pwmMinUs;
    const Real spanInvV = invV * span;
    for (int i = 0; i < 4; ++i) {
        if (!armed) {
            out[i] = s.pwmMinUs;
            continue;
        }
        const Real pwm = s.pwmMinUs + dutySpan(omega[i], spanInvV, span);
        out[i] = greaterThan(pwm, s.pwmIdleUs) ? pwm : s.pwmIdleUs;
    }
}

Real EscMap::steadySpeed(Real v) const {
    if (!greaterThan(v, 0.0f)) {
        return 0.0f;
    }
    if (_settings.model == MotorModel::Tf2) {
        return _settings.gain * v;
    }
    // K_e (v - K_e w)/R = d w^2 + K_e i0  ->  d w^2 + b w + c = 0 with b = K_e^2/R,
    // c = K_e (i0 - v/R) = -p/2.  The positive root in the form without cancellation,
    // w = p / (b + sqrt(b^2 + 2 d p)), every constant from init(): per call 2 multiplies,
    // 3 adds, one fastSqrt and one fastDiv (the loop calls it whenever the measured
    // battery voltage changes, i.e. nearly every tick on the board)
    const Real p = _ssP1 * v - _ssP0;
    if (!greaterThan(p, 0.0f)) {
        return 0.0f;  // c >= 0: the voltage does not overcome the no-load current
    }
    return fastDiv(p, _ssB + fastSqrt(_ssB2 + _ss2D * p));
}

Real EscMap::pulseUs(Real omega, Real vBatt, bool armed) const {
    const Real w[4] = {omega, 0.0f, 0.0f, 0.0f};
    Real out[4];
    pulsesUs(w, vBatt, armed, out);
    return out[0];
}

}  // namespace quadlab
