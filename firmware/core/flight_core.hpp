// One control-loop iteration, the whole signal chain of the flight controller:
//   IMU sample -> calibration offsets -> Madgwick -> safety state machine -> setpoint
//   -> attitude controller -> collective thrust -> mixer -> ESC map -> ESC-cal override
//   -> kill (applied last) -> four pulse widths.
// The Due sketch, the SITL runner and the QEMU benchmark all call FlightCore::step; it
// does no I/O (the HAL reads sensors and writes the pulses).
#pragma once

#include "attitude_control.hpp"
#include "esc.hpp"
#include "madgwick.hpp"
#include "mixer.hpp"
#include "params.hpp"
#include "safety.hpp"

namespace quadlab {

struct ImuSample {
    Vec3 gyro = {0.0f, 0.0f, 0.0f};   ///< omega_b, rad/s, FRD
    Vec3 accel = {0.0f, 0.0f, 0.0f};  ///< f_b, m/s^2, FRD (level at rest: [0,0,-g])
    Vec3 mag = {0.0f, 0.0f, 0.0f};    ///< m_b, any unit, FRD; zero = no magnetometer
    bool magFresh = false;            ///< mag is a new sample (AK8963: 100 Hz) -> MARG step
    bool valid = false;               ///< the read succeeded (no I2C timeout, finite)
};

struct PilotCommand {
    Real throttle = 0.0f;                  ///< 0..1 of full collective (4 b omega_max^2)
    Vec3 euler = {0.0f, 0.0f, 0.0f};       ///< roll, pitch, yaw setpoint, rad
    bool armRequest = false;
    bool disarmRequest = false;
    bool kill = false;
    bool escCalRequest = false;
    bool imuCalRequest = false;
};

struct FlightInputs {
    uint32_t nowUs = 0;
    Real dt = 0.002f;          ///< measured loop period, s
    ImuSample imu;
    PilotCommand pilot;
    uint32_t lastLinkUs = 0;
    bool everLink = false;
    Real batteryV = 0.0f;      ///< pack volts; <= 0 when not measured
    Real groundRange = -1.0f;  ///< m, sonar pointing down; < 0 when no echo
};

struct FlightOutputs {
    uint16_t pwmUs[kMotors] = {1000, 1000, 1000, 1000};
    Real omegaCmd[kMotors] = {0.0f, 0.0f, 0.0f, 0.0f};
    Vec3 torque = {0.0f, 0.0f, 0.0f};
    Real thrust = 0.0f;
    Vec3 euler = {0.0f, 0.0f, 0.0f};
    Vec3 eulerSetpoint = {0.0f, 0.0f, 0.0f};
    MixerSaturation sat;
    SafetyOutputs safety;
};

struct FlightCoreSettings {
    MadgwickSettings madgwick;
    ThesisAngleSettings thesis;
    CascadedSettings cascaded;
    bool useCascaded = false;
    MixerSettings mixer;
    EscSettings esc;
    SafetySettings safety;
    Real massKg = 1.2f;
    bool tiltCompensation = true;
    Real iResetThrust = 0.2f;   ///< x hover: integrators held at zero below this thrust
    Real maxTilt = 0.35f;       ///< rad, bound on the pilot's roll/pitch setpoint
    Real nominalVoltage = 14.8f;///< used when the battery is not measured
    uint32_t imuCalSamples = 500;
    Real descentRate = 0.7f;    ///< m/s, commanded vertical speed in failsafe / landing
    Real descentGain = 1.0f;    ///< 1/s, vertical-speed error -> acceleration
};

/// Build every block's settings from the parameter table (units converted here).
FlightCoreSettings flightSettingsFromParams(const ParamTable& p);

class FlightCore {
public:
    bool init(const FlightCoreSettings& settings);
    /// Retune without resetting filter or integrator state (gains from the radio pots);
    /// false (and nothing changed but the gains) if the new geometry is singular.
    bool applySettings(const FlightCoreSettings& settings);
    const FlightOutputs& step(const FlightInputs& in);

    const Madgwick& estimator() const { return _ahrs; }
    const FlightOutputs& outputs() const { return _out; }
    const ImuCalibrationResult& imuCalibration() const { return _imuCal; }
    void setImuCalibration(const ImuCalibrationResult& c) { _imuCal = c; }
    const SafetyMachine& safety() const { return _safety; }
    /// Software-in-the-loop comparison hook: use this attitude instead of the estimate
    /// (nullptr: back to Madgwick).  Never set on the board.
    void setAttitudeOverride(const Quat* q) {
        _override = q != nullptr;
        if (q != nullptr) _overrideQ = quatNormalize(*q);
    }
    const Mixer& mixer() const { return _mixer; }
    Real verticalSpeedEstimate() const { return _vzEst; }

private:
    bool applyDerived(const FlightCoreSettings& settings);
    void updateVerticalSpeed(const DcmRow3& row, const ImuSample& imu, const FlightInputs& in, Real dt);

    FlightCoreSettings _settings{};
    Real _hover = 0.0f;       ///< m g, N
    Real _thrustCap = 0.0f;   ///< 2 m g, N: the tilt-compensated thrust's bound
    Real _iResetN = 0.0f;     ///< I_RESET_THR m g, N: integrators held below this thrust
    Real _fullThrust = 0.0f;  ///< thrust at throttle 1 and nominal voltage, N
    Real _cachedV = -1.0f;    ///< battery voltage the omega_max cache is for
    Real _cachedUMax = 0.0f;  ///< omega_max^2 at _cachedV
    Madgwick _ahrs;
    ThesisAngleController _thesis;
    CascadedController _cascaded;
    Mixer _mixer;
    EscMap _esc;
    SafetyMachine _safety;
    ImuCalibrator _calibrator;
    ImuCalibrationResult _imuCal{};
    FlightOutputs _out{};
    uint32_t _lastImuUs = 0;
    Vec3 _lastGyro = {0.0f, 0.0f, 0.0f};
    bool _override = false;
    Real _vzEst = 0.0f;        ///< vertical speed estimate, m/s, NED (down +)
    Real _lastSonar = -1.0f;
    uint32_t _lastSonarUs = 0;
    Quat _overrideQ = kQuatIdentity;
    FlightMode _prevMode = FlightMode::Disarmed;
};

}  // namespace quadlab
