#include "flight_core.hpp"

#include "fastmath.hpp"

namespace quadlab {

FlightCoreSettings flightSettingsFromParams(const ParamTable& p) {
    FlightCoreSettings s;
    using P = ParamId;
    const Real dt = 1.0f / p.get(P::LoopHz);
    s.madgwick.beta = p.get(P::MadgBeta);
    s.madgwick.zeta = p.get(P::MadgZeta);
    const P gains[3][3] = {{P::AttRollKp, P::AttRollKi, P::AttRollKd},
                           {P::AttPitchKp, P::AttPitchKi, P::AttPitchKd},
                           {P::AttYawKp, P::AttYawKi, P::AttYawKd}};
    for (int i = 0; i < 3; ++i) {
        PidSettings& a = s.thesis.axis[i];
        a.kp = p.get(gains[i][0]);
        a.ki = p.get(gains[i][1]);
        a.kd = p.get(gains[i][2]);
        a.iLimit = p.get(P::AttILimit);
        a.outLimit = p.get(i < 2 ? P::AttOutLimRp : P::AttOutLimYaw);
        a.cutoffHz = p.get(P::AttDCutoff);
        a.nominalDt = dt;
        a.source = static_cast<DerivativeSource>(static_cast<int>(p.get(P::AttDSource) + 0.5f));
        a.wrap = i == 2;
        PidSettings& r = s.cascaded.rate[i];
        r.kp = p.get(i < 2 ? P::RateRpKp : P::RateYawKp);
        r.ki = p.get(i < 2 ? P::RateRpKi : P::RateYawKi);
        r.kd = i < 2 ? p.get(P::RateRpKd) : 0.0f;
        r.iLimit = p.get(P::AttILimit);
        r.outLimit = p.get(i < 2 ? P::AttOutLimRp : P::AttOutLimYaw);
        r.cutoffHz = p.get(P::RateDCutoff);
        r.nominalDt = dt;
        r.source = DerivativeSource::Measurement;
        r.wrap = false;
    }
    s.cascaded.angleP = {p.get(P::AngRpP), p.get(P::AngRpP), p.get(P::AngYawP)};
    s.cascaded.rateMax = {p.get(P::RateMaxRp), p.get(P::RateMaxRp), p.get(P::RateMaxYaw)};
    s.useCascaded = p.get(P::CtrlMode) > 0.5f;
    s.mixer = mixerSettingsX(p.get(P::ArmLen), p.get(P::RotorB), p.get(P::RotorD), p.get(P::OmegaMax));
    s.esc.model = p.get(P::MotModel) > 0.5f ? MotorModel::Tf2 : MotorModel::Bldc;
    s.esc.gain = p.get(P::MotTf2K);
    s.esc.ke = 60.0f / (kTwoPi * p.get(P::MotKv));
    s.esc.resistance = p.get(P::MotR);
    s.esc.noLoadCurrent = p.get(P::MotI0);
    s.esc.torqueCoeff = p.get(P::RotorD);
    s.esc.pwmMinUs = p.get(P::PwmMin);
    s.esc.pwmMaxUs = p.get(P::PwmMax);
    s.esc.pwmIdleUs = p.get(P::PwmIdle);
    s.safety.armThrottleMax = p.get(P::ArmThrMax);
    s.safety.armTiltMax = p.get(P::ArmTiltMax);
    s.safety.linkTimeoutUs = static_cast<uint32_t>(p.get(P::LinkTimeout) * 1000.0f);
    s.safety.imuTimeoutUs = static_cast<uint32_t>(p.get(P::ImuTimeoutMs) * 1000.0f);
    s.safety.descentUs = static_cast<uint32_t>(p.get(P::FsDescentMs) * 1000.0f);
    s.safety.descentThrust = p.get(P::FsDescentThr);
    s.safety.landedRange = p.get(P::LandRange);
    s.descentRate = p.get(P::DescRate);
    s.safety.cellWarnV = p.get(P::BatWarnV);
    s.safety.cellLandV = p.get(P::BatLandV);
    s.safety.cells = p.get(P::BatCells);
    s.massKg = p.get(P::MassKg);
    s.tiltCompensation = p.get(P::TiltComp) > 0.5f;
    s.iResetThrust = p.get(P::IResetThr);
    s.maxTilt = p.get(P::MaxTilt);
    s.nominalVoltage = 3.7f * p.get(P::BatCells);
    s.imuCalSamples = static_cast<uint32_t>(p.get(P::LoopHz));  // one second of samples
    return s;
}

bool FlightCore::init(const FlightCoreSettings& settings) {
    _ahrs.init(settings.madgwick);
    _thesis.init(settings.thesis);
    _cascaded.init(settings.cascaded);
    _safety.init(settings.safety);
    _out = FlightOutputs{};
    _lastImuUs = 0;
    _lastGyro = {0.0f, 0.0f, 0.0f};
    _prevMode = FlightMode::Disarmed;
    return applyDerived(settings);
}

bool FlightCore::applyDerived(const FlightCoreSettings& s) {
    Mixer m;
    if (!m.init(s.mixer)) {
        return false;  // singular geometry: keep the previous mixer
    }
    _mixer = m;
    _settings = s;
    _esc.init(s.esc);
    _hover = s.massKg * kG0;
    _thrustCap = 2.0f * _hover;
    _iResetN = s.iResetThrust * _hover;
    const Real wFull = _esc.steadySpeed(s.nominalVoltage);
    _fullThrust = 4.0f * s.mixer.thrustCoeff * wFull * wFull;  // throttle 1 at nominal V
    _cachedV = -1.0f;  // force the omega_max cache to refresh
    return true;
}

bool FlightCore::applySettings(const FlightCoreSettings& s) {
    _thesis.retune(s.thesis);
    _cascaded.retune(s.cascaded);
    _safety.setSettings(s.safety);
    MadgwickState st = _ahrs.state();
    _ahrs.init(s.madgwick);
    _ahrs.setState(st);
    return applyDerived(s);
}

void FlightCore::updateVerticalSpeed(const DcmRow3& row, const ImuSample& imu, const FlightInputs& in, Real dt) {
    // Vertical speed (NED, down +): the accelerometer's specific force rotated to NED plus
    // gravity, integrated; pulled towards the sonar's rate of change (height = -z) when
    // the sonar gives a new reading; zero while disarmed (on the ground).
    if (!_safety.outputs().motorsArmed) {
        _vzEst = 0.0f;
        _lastSonar = -1.0f;
        return;
    }
    if (imu.valid) {
        // only the third row of R_nb is needed (the NED z of the body axes), formed once per tick
        const Real azN = row.r20 * imu.accel.x + row.r21 * imu.accel.y + row.r22 * imu.accel.z + kG0;
        _vzEst += azN * dt;
    }
    const Real sonar = in.groundRange;
    if (greaterEqual(sonar, 0.0f) && !equalTo(sonar, _lastSonar)) {
        if (greaterEqual(_lastSonar, 0.0f) && in.nowUs != _lastSonarUs) {
            const Real rate = -fastDiv(sonar - _lastSonar, static_cast<Real>(in.nowUs - _lastSonarUs) * 1e-6f);
            _vzEst += 0.3f * (rate - _vzEst);  // complementary blend, once per sonar sample
        }
        _lastSonar = sonar;
        _lastSonarUs = in.nowUs;
    }
    _vzEst = clampf(_vzEst, -20.0f, 20.0f);
}

const FlightOutputs& FlightCore::step(const FlightInputs& in) {
    const FlightCoreSettings& s = _settings;
    const Real dt = in.dt;

    // 1. IMU: a failed or non-finite read is not a sample (the safety machine times it out)
    ImuSample imu = in.imu;
    imu.valid = imu.valid && isFinite(imu.gyro) && isFinite(imu.accel);
    if (imu.valid) {
        _lastImuUs = in.nowUs;
        imu.gyro = imu.gyro - _imuCal.gyroOffset;
        imu.accel = imu.accel - _imuCal.accelOffset;
        _lastGyro = imu.gyro;
        // 2. attitude estimate: MARG when a fresh magnetometer sample came with this one
        //    (the AK8963 runs at 100 Hz, the loop at 500 Hz), IMU otherwise
        if (imu.magFresh && isFinite(imu.mag)) {
            _ahrs.updateMarg(imu.gyro, imu.accel, imu.mag, dt);
        } else {
            _ahrs.updateImu(imu.gyro, imu.accel, dt);
        }
    }
    imu.gyro = _lastGyro;  // a failed read holds the last good rate (and times out)
    const Quat q = _override ? _overrideQ : _ahrs.quaternion();
    const DcmRow3 row = quatDcmRow3(q);  // shared by the Euler angles, tilt, rates, vertical speed
    const Vec3 euler = quatToEuler(q, row);
    const Real cTilt = row.r22;          // cosTilt(q), the same expression
    updateVerticalSpeed(row, imu, in, dt);

    // 3. safety state machine
    SafetyInputs si;
    si.nowUs = in.nowUs;
    si.throttle = clampf(in.pilot.throttle, 0.0f, 1.0f);
    si.armRequest = in.pilot.armRequest;
    si.disarmRequest = in.pilot.disarmRequest;
    si.kill = in.pilot.kill;
    si.escCalRequest = in.pilot.escCalRequest;
    si.imuCalRequest = in.pilot.imuCalRequest;
    si.imuCalDone = _calibrator.done();
    si.lastImuUs = _lastImuUs;
    si.imuCalibrated = _imuCal.valid;
    si.lastLinkUs = in.lastLinkUs;
    si.everLink = in.everLink;
    si.cosTilt = cTilt;
    si.batteryV = in.batteryV;
    si.groundRange = in.groundRange;
    const SafetyOutputs& so = _safety.update(si);
    if (so.mode == FlightMode::ImuCalibration && _prevMode != FlightMode::ImuCalibration) {
        _calibrator.init(s.imuCalSamples);
    }
    if (so.mode == FlightMode::ImuCalibration && in.imu.valid && !_calibrator.done()) {
        if (_calibrator.add(in.imu.gyro, in.imu.accel) && _calibrator.result().valid) {
            _imuCal = _calibrator.result();
        }
    }
    const bool armedNow = so.motorsArmed;
    if (armedNow && _prevMode == FlightMode::Disarmed) {
        _thesis.reset();  // fresh integrators at every arming
        _cascaded.reset();
    }
    _prevMode = so.mode;

    // 4. setpoint: the pilot's, or level (heading held) in failsafe / landing
    Vec3 sp{clampf(in.pilot.euler.x, -s.maxTilt, s.maxTilt), clampf(in.pilot.euler.y, -s.maxTilt, s.maxTilt),
            in.pilot.euler.z};
    Real thrustBase = si.throttle * _fullThrust;
    if (so.forceLevel) {
        sp = {0.0f, 0.0f, euler.z};
    }
    if (so.overrideThrust) {
        // failsafe / landing descent: hold DESC_RATE down with a vertical-speed loop,
        // T = m (g - a_des), a_des = k (v_des - v_z); bounded to [FS_DESC_THR, 1.3] x hover
        const Real aDes = s.descentGain * (s.descentRate - _vzEst);
        thrustBase = clampf(1.0f - fastDiv(aDes, kG0), s.safety.descentThrust, 1.3f) * _hover;
    }

    Real thrust = 0.0f;
    ControlOutput c{};
    if (armedNow) {
        // 5. attitude controller -> torque (N m); the yaw PID wraps its error itself
        if (s.useCascaded) {
            c = _cascaded.updateEuler(sp, q, euler, imu.gyro, dt, _out.sat);
        } else {
            c = _thesis.update(sp, row, euler, imu.gyro, dt, _out.sat);
        }
        // 6. collective thrust; on the ground / at low throttle no integrator build-up
        thrust = tiltCompensatedThrust(thrustBase, cTilt, s.tiltCompensation, _thrustCap);
        if (lessThan(thrust, _iResetN)) {
            _thesis.resetIntegrals();
            _cascaded.resetIntegrals();
        }
    } else {
        _thesis.reset();
        _cascaded.reset();
    }
    // 7. mixer with desaturation; omega_max is the steady speed at the battery voltage
    //    (what the motors can reach now), never above OMEGA_MAX; recomputed only when
    //    the measured voltage changes - on the board nearly every tick (the ADC reading
    //    moves by an LSB or more), so steadySpeed is on the per-tick path (~380
    //    instructions on the M3: fastSqrt + fastDiv, no libm)
    const Real v = greaterThan(in.batteryV, 0.0f) ? in.batteryV : s.nominalVoltage;
    if (!equalTo(v, _cachedV)) {
        _cachedV = v;
        const Real w = _esc.steadySpeed(v);
        const Real wMax = lessThan(w, s.mixer.omegaMax) ? w : s.mixer.omegaMax;
        _cachedUMax = wMax * wMax;
    }
    MixerOutput mo{};
    if (armedNow) {
        mo = _mixer.mix(thrust, c.torque, _cachedUMax);
    }
    // 8. ESC map
    Real pwm[kMotors];
    _esc.pulsesUs(mo.omega, v, armedNow, pwm);
    for (int i = 0; i < kMotors; ++i) {
        _out.omegaCmd[i] = mo.omega[i];
        // 9. ESC calibration (thesis IV.4): raw max then min pulse
        if (so.escCalOutput) {
            pwm[i] = so.escCalHigh ? s.esc.pwmMaxUs : s.esc.pwmMinUs;
        }
        _out.pwmUs[i] = static_cast<uint16_t>(roundHalfUp(pwm[i]));  // within [PWM_MIN, PWM_MAX] by construction
    }
    // 10. kill: applied last, after everything else
    if (in.pilot.kill) {
        for (int i = 0; i < kMotors; ++i) {
            _out.pwmUs[i] = static_cast<uint16_t>(roundHalfUp(s.esc.pwmMinUs));
            _out.omegaCmd[i] = 0.0f;
        }
    }
    _out.torque = c.torque;
    _out.thrust = thrust;
    _out.euler = euler;
    _out.eulerSetpoint = sp;
    _out.sat = mo.sat;
    _out.safety = so;
    return _out;
}

}  // namespace quadlab
