#include "safety.hpp"

namespace quadlab {

const char* armRefusalText(ArmRefusal r) {
    switch (r) {
        case ArmRefusal::None: return "none";
        case ArmRefusal::ThrottleNotLow: return "throttle not low";
        case ArmRefusal::NotLevel: return "not level";
        case ArmRefusal::ImuNotCalibrated: return "IMU not calibrated";
        case ArmRefusal::ImuNotAnswering: return "IMU not answering";
        case ArmRefusal::NoLink: return "no link";
        case ArmRefusal::LinkNotRecovered: return "link lost earlier: need link and low throttle";
        case ArmRefusal::BatteryLow: return "battery low";
        case ArmRefusal::NotDisarmed: return "not disarmed";
        case ArmRefusal::ThrottleNotHigh: return "ESC calibration needs full throttle first";
        case ArmRefusal::Killed: return "kill asserted";
    }
    return "?";
}

const char* flightModeText(FlightMode m) {
    switch (m) {
        case FlightMode::Disarmed: return "disarmed";
        case FlightMode::Armed: return "armed";
        case FlightMode::Failsafe: return "failsafe (link lost)";
        case FlightMode::Landing: return "landing (battery)";
        case FlightMode::EscCalHigh: return "ESC calibration: max";
        case FlightMode::EscCalLow: return "ESC calibration: min";
        case FlightMode::ImuCalibration: return "IMU calibration";
    }
    return "?";
}

void SafetyMachine::init(const SafetySettings& settings) {
    _settings = settings;
    applyDerived();
    _out = SafetyOutputs{};
    _modeSinceUs = 0;
    _batteryLowTiming = false;
    _batteryWarnTiming = false;
    _needLinkAndLowThrottle = false;
    _refusals = 0;
}

void SafetyMachine::applyDerived() {
    _cosArmTiltMax = cosf(_settings.armTiltMax);
    _invCells = _settings.cells > 0.0f ? 1.0f / _settings.cells : 0.0f;
}

void SafetyMachine::setSettings(const SafetySettings& settings) {
    _settings = settings;
    applyDerived();
}

void SafetyMachine::enter(FlightMode m, uint32_t nowUs) {
    _out.mode = m;
    _modeSinceUs = nowUs;
}

void SafetyMachine::disarm(DisarmReason r) {
    _out.mode = FlightMode::Disarmed;
    _out.lastDisarm = r;
}

ArmRefusal SafetyMachine::armCheck(const SafetyInputs& in, bool linkOk, bool imuOk) const {
    if (in.kill) return ArmRefusal::Killed;
    if (!linkOk) return _needLinkAndLowThrottle ? ArmRefusal::LinkNotRecovered : ArmRefusal::NoLink;
    if (_needLinkAndLowThrottle) return ArmRefusal::LinkNotRecovered;
    if (!imuOk) return ArmRefusal::ImuNotAnswering;
    if (!in.imuCalibrated) return ArmRefusal::ImuNotCalibrated;
    if (!(in.throttle <= _settings.armThrottleMax)) return ArmRefusal::ThrottleNotLow;
    if (!(in.cosTilt >= _cosArmTiltMax)) return ArmRefusal::NotLevel;
    if (_out.batteryWarning) return ArmRefusal::BatteryLow;
    return ArmRefusal::None;
}

const SafetyOutputs& SafetyMachine::update(const SafetyInputs& in) {
    const SafetySettings& s = _settings;
    const uint32_t now = in.nowUs;
    const bool linkOk = in.everLink && (now - in.lastLinkUs) <= s.linkTimeoutUs;
    const bool imuOk = (now - in.lastImuUs) <= s.imuTimeoutUs;
    _out.linkLost = !linkOk;
    _out.killActive = in.kill;

    // Battery: warn, then land; each level must hold for batteryFilterUs (sag on punches).
    const bool measured = greaterThan(in.batteryV, 0.0f);
    const Real cellV = measured ? in.batteryV * _invCells : 0.0f;
    const bool warnNow = measured && lessThan(cellV, s.cellWarnV);
    const bool landNow = measured && lessThan(cellV, s.cellLandV);
    if (warnNow) {
        if (!_batteryWarnTiming) {
            _batteryWarnTiming = true;
            _batteryWarnSinceUs = now;
        }
    } else {
        _batteryWarnTiming = false;
    }
    if (landNow) {
        if (!_batteryLowTiming) {
            _batteryLowTiming = true;
            _batteryLowSinceUs = now;
        }
    } else {
        _batteryLowTiming = false;
    }
    if (_batteryWarnTiming && now - _batteryWarnSinceUs >= s.batteryFilterUs) {
        _out.batteryWarning = true;  // latched until reboot: a sagging pack recovers at rest
    }
    const bool batteryLand = _batteryLowTiming && now - _batteryLowSinceUs >= s.batteryFilterUs;

    // Re-arm guard after a link-loss disarm: needs the link back and throttle seen low.
    if (_needLinkAndLowThrottle && linkOk && in.throttle <= s.armThrottleMax) {
        _needLinkAndLowThrottle = false;
    }

    const bool flying = _out.mode == FlightMode::Armed || _out.mode == FlightMode::Failsafe ||
                        _out.mode == FlightMode::Landing;
    if (in.kill) {
        if (flying) {
            disarm(DisarmReason::Kill);
        } else if (_out.mode != FlightMode::Disarmed) {
            enter(FlightMode::Disarmed, now);
        }
        if (in.armRequest || in.escCalRequest || in.imuCalRequest) {
            _out.lastRefusal = ArmRefusal::Killed;
            ++_refusals;
        }
    } else if (flying && !imuOk) {
        disarm(DisarmReason::ImuFailure);
    } else if (flying && in.disarmRequest) {
        disarm(DisarmReason::Command);
    } else {
        switch (_out.mode) {
            case FlightMode::Disarmed:
                if (in.armRequest) {
                    const ArmRefusal r = armCheck(in, linkOk, imuOk);
                    _out.lastRefusal = r;
                    if (r == ArmRefusal::None) {
                        enter(FlightMode::Armed, now);
                        _out.lastDisarm = DisarmReason::None;
                    } else {
                        ++_refusals;
                    }
                } else if (in.escCalRequest) {
                    ArmRefusal r = ArmRefusal::None;
                    if (!linkOk) r = ArmRefusal::NoLink;
                    else if (!(in.throttle >= s.escCalHighThrottle)) r = ArmRefusal::ThrottleNotHigh;
                    _out.lastRefusal = r;
                    if (r == ArmRefusal::None) enter(FlightMode::EscCalHigh, now);
                    else ++_refusals;
                } else if (in.imuCalRequest) {
                    const ArmRefusal r = imuOk ? ArmRefusal::None : ArmRefusal::ImuNotAnswering;
                    _out.lastRefusal = r;
                    if (r == ArmRefusal::None) enter(FlightMode::ImuCalibration, now);
                    else ++_refusals;
                }
                break;
            case FlightMode::Armed:
                if (!linkOk) {
                    enter(FlightMode::Failsafe, now);
                } else if (batteryLand) {
                    enter(FlightMode::Landing, now);
                }
                break;
            case FlightMode::Failsafe:
            case FlightMode::Landing: {
                // touchdown (sonar close to the ground for landedHoldUs, once the descent
                // has run for a second) ends it early; otherwise the timeout does
                const bool low = greaterEqual(in.groundRange, 0.0f) && lessThan(in.groundRange, s.landedRange) &&
                                 now - _modeSinceUs >= 1000000u;
                if (!low) {
                    _landedTiming = false;
                } else if (!_landedTiming) {
                    _landedTiming = true;
                    _landedSinceUs = now;
                }
                const bool landed = _landedTiming && now - _landedSinceUs >= s.landedHoldUs;
                const bool timeout = now - _modeSinceUs >= s.descentUs;
                if (landed || timeout) {
                    const bool failsafe = _out.mode == FlightMode::Failsafe;
                    disarm(landed ? DisarmReason::Landed
                                  : (failsafe ? DisarmReason::LinkLossTimeout : DisarmReason::BatteryLanded));
                    if (failsafe) _needLinkAndLowThrottle = true;
                    _landedTiming = false;
                }
                break;
            }
            case FlightMode::EscCalHigh:
                if (!linkOk) {
                    enter(FlightMode::Disarmed, now);  // min pulse: the safe side
                } else if (in.throttle <= s.armThrottleMax) {
                    enter(FlightMode::EscCalLow, now);
                }
                break;
            case FlightMode::EscCalLow:
                if (now - _modeSinceUs >= s.escCalLowHoldUs) {
                    enter(FlightMode::Disarmed, now);
                }
                break;
            case FlightMode::ImuCalibration:
                if (in.imuCalDone || !imuOk) {
                    enter(FlightMode::Disarmed, now);
                }
                break;
        }
    }
    // (arm and calibration requests are ignored outside Disarmed: guarded modes)

    const FlightMode m = _out.mode;
    _out.motorsArmed = (m == FlightMode::Armed || m == FlightMode::Failsafe || m == FlightMode::Landing) && !in.kill;
    _out.forceLevel = m == FlightMode::Failsafe || m == FlightMode::Landing;
    _out.overrideThrust = _out.forceLevel;
    _out.thrustScale = 1.0f;
    if (_out.overrideThrust) {
        // ramp from hover to the descent thrust over the first second
        const Real t = static_cast<Real>(now - _modeSinceUs) * 1e-6f;
        const Real k = clampf(t, 0.0f, 1.0f);
        _out.thrustScale = 1.0f + k * (s.descentThrust - 1.0f);
    }
    _out.escCalOutput = (m == FlightMode::EscCalHigh || m == FlightMode::EscCalLow) && !in.kill;
    _out.escCalHigh = m == FlightMode::EscCalHigh;
    return _out;
}

void ImuCalibrator::init(uint32_t samples, Real motionGyro, Real motionAccel) {
    *this = ImuCalibrator{};
    _target = samples > 0 ? samples : 1;
    _motionGyro = motionGyro;
    _motionAccel = motionAccel;
}

bool ImuCalibrator::add(Vec3 gyro, Vec3 accel) {
    if (_done) {
        return true;
    }
    if (!isFinite(gyro) || !isFinite(accel) || norm(gyro) > _motionGyro ||
        fabsf(norm(accel) - kG0) > _motionAccel) {
        _done = true;
        _result.valid = false;
        return true;
    }
    _sumG = _sumG + gyro;
    _sumA = _sumA + accel;
    if (++_n >= _target) {
        const Real inv = 1.0f / static_cast<Real>(_n);
        _result.gyroOffset = inv * _sumG;
        _result.accelOffset = inv * _sumA - Vec3{0.0f, 0.0f, -kG0};
        _result.valid = true;
        _done = true;
    }
    return _done;
}

}  // namespace quadlab
