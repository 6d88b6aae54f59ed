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
}

void Pid::reset() { _state = PidState{}; }

PidOutput Pid::update(Real r, Real y, Real ydot, Real dt, bool saturated) {
    const PidSettings& s = _settings;
    dt = clampf(dt, _dtMin, _dtMax);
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
                d = -dy / dt;
            }
            break;
        case DerivativeSource::Error:
            if (_state.primed) {
                Real de = e - _state.prevError;
                if (s.wrap) {
                    de = wrapPi(de);
                }
                d = de / dt;
            }
            break;
    }
    if (_state.primed && greaterThan(s.cutoffHz, 0.0f)) {
        const Real alpha = dt / (dt + 1.0f / (kTwoPi * s.cutoffHz));
        _state.dFilt += alpha * (d - _state.dFilt);
    } else {  // no filter (alpha = 1), or
        _state.dFilt = d;  // the first step: the filter starts at the first sample
    }
    const Real dTerm = s.kd * _state.dFilt;

    if (!saturated || e * _state.integral < 0.0f) {  // saturated: may only unwind
        _state.integral += s.ki * e * dt;
    }
    _state.integral = clampf(_state.integral, -s.iLimit, s.iLimit);
    const Real u = clampf(p + _state.integral + dTerm, -s.outLimit, s.outLimit);

    _state.prevMeas = y;
    _state.prevError = e;
    _state.primed = true;
    return {u, p, _state.integral, dTerm};
}

}  // namespace quadlab
