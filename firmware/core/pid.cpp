#include "pid.hpp"

namespace quadlab {

void Pid::init(const PidSettings& settings) {
    setSettings(settings);
    reset();
}

void Pid::setSettings(const PidSettings& settings) {
    _settings = settings;
    _dtMin = 0.2f * settings.nominalDt;
    _dtMax = 5.0f * settings.nominalDt;
    _invDtMin = 1.0f / _dtMin;
    _invDtMax = 1.0f / _dtMax;
}

void Pid::reset() { _state = PidState{}; }

PidOutput Pid::update(Real r, Real y, Real ydot, Real dt, Real invDt, bool saturated) {
    const PidSettings& s = _settings;
    // dt bounded to [0.2, 5] x nominal, and 1/dt with it
    if (lessThan(dt, _dtMin)) {
        dt = _dtMin;
        invDt = _invDtMin;
    } else if (greaterThan(dt, _dtMax)) {
        dt = _dtMax;
        invDt = _invDtMax;
    }
    Real e = r - y;
    if (s.wrap) {
        e = wrapPi(e);
    }
    const Real p = s.kp * e;

    Real d = 0.0f;
    switch (s.source) {
        case DerivativeSource::Rate:
            d = -ydot;
            break;
        case DerivativeSource::Measurement:
            if (_state.primed) {
                Real dy = y - _state.prevMeas;
                if (s.wrap) {
                    dy = wrapPi(dy);
                }
                d = -dy * invDt;
            }
            break;
        case DerivativeSource::Error:
            if (_state.primed) {
                Real de = e - _state.prevError;
                if (s.wrap) {
                    de = wrapPi(de);
                }
                d = de * invDt;
            }
            break;
    }
    if (_state.primed && greaterThan(s.cutoffHz, 0.0f)) {
        const Real alpha = fastDiv(dt, dt + fastDiv(1.0f, kTwoPi * s.cutoffHz));
        _state.dFilt += alpha * (d - _state.dFilt);
    } else {  // no filter (alpha = 1), or
        _state.dFilt = d;  // the first step: the filter starts at the first sample
    }
    // kd = 0 (e.g. the yaw rate loop): D is exactly 0 for a finite filter state, skipped
    const bool noD = isZero(s.kd) && isFinite(_state.dFilt);
    const Real dTerm = noD ? 0.0f : s.kd * _state.dFilt;

    if (!saturated || oppositeSigns(e, _state.integral)) {  // saturated: may only unwind
        _state.integral += s.ki * e * dt;
    }
    _state.integral = clampf(_state.integral, -s.iLimit, s.iLimit);
    const Real pi = p + _state.integral;
    const Real u = clampf(noD ? pi : pi + dTerm, -s.outLimit, s.outLimit);

    _state.prevMeas = y;
    _state.prevError = e;
    _state.primed = true;
    return {u, p, _state.integral, dTerm};
}

}  // namespace quadlab
