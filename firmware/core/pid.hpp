// One-axis discrete PID, exactly docs/algorithms.md "PID (one axis, discrete, pid_step)".
#pragma once

#include "types.hpp"
#include "fastmath.hpp"

namespace quadlab {

/// Where the derivative term comes from (docs/algorithms.md).
enum class DerivativeSource : uint8_t {
    Rate = 0,         ///< d = -ydot, ydot supplied (gyro / Euler rate): no kick
    Measurement = 1,  ///< d = -(y - prev_meas)/dt (wrapped for an angle axis)
    Error = 2,        ///< d = (e - prev_e)/dt: the thesis's form, kicks on steps
};

struct PidSettings {
    Real kp = 0.0f;
    Real ki = 0.0f;
    Real kd = 0.0f;
    Real iLimit = 0.0f;      ///< |integral| bound, output units
    Real outLimit = 0.0f;    ///< |u| bound, output units
    Real cutoffHz = 0.0f;    ///< derivative low-pass cut-off fc, Hz (0 = none)
    Real nominalDt = 0.002f; ///< nominal period, s; dt is bounded to [0.2, 5] x this
    DerivativeSource source = DerivativeSource::Rate;
    bool wrap = false;       ///< angle axis (yaw): errors wrapped into (-pi, pi]
};

struct PidState {
    Real integral = 0.0f;
    Real prevMeas = 0.0f;
    Real prevError = 0.0f;
    Real dFilt = 0.0f;
    bool primed = false;  ///< false until the first step: finite differences start at 0 and
                          ///< the low-pass starts at the first sample (no lag, no kick)
};

struct PidOutput {
    Real u;  ///< clamped command
    Real p;
    Real i;
    Real d;
};

class Pid {
public:
    void init(const PidSettings& settings);
    void reset();
    /// Hold the integral at zero (on the ground / low throttle), keeping D history.
    void resetIntegral() { _state.integral = 0.0f; }

    /// One step.  r setpoint, y measurement, ydot measured rate (Rate source only),
    /// dt measured period (s), saturated: the mixer saturated this axis (anti-windup).
    PidOutput update(Real r, Real y, Real ydot, Real dt, bool saturated) {
        const bool needInv = _settings.source != DerivativeSource::Rate && _state.primed;
        return update(r, y, ydot, dt, needInv ? fastDiv(1.0f, dt) : 0.0f, saturated);
    }
    /// Same with invDt = 1 / dt given (several PIDs on one period share one division: a
    /// finite-difference derivative multiplies by it instead of dividing by dt).
    PidOutput update(Real r, Real y, Real ydot, Real dt, Real invDt, bool saturated);

    const PidState& state() const { return _state; }
    /// New gains and limits, state kept (live retuning).
    void setSettings(const PidSettings& settings);
    const PidSettings& settings() const { return _settings; }

private:
    PidSettings _settings{};
    Real _dtMin = 0.0004f;  ///< 0.2 x nominal period (derived once, not per step)
    Real _dtMax = 0.01f;    ///< 5 x nominal period
    Real _invDtMin = 2500.0f;  ///< 1 / _dtMin
    Real _invDtMax = 100.0f;   ///< 1 / _dtMax
    PidState _state{};
};

}  // namespace quadlab
