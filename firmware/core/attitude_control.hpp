// Two attitude controller structures:
//  * ThesisAngleController - docs/algorithms.md "Thesis angle controller (angle_pid)":
//    ZYX Euler angles from q, Euler rates from body rates by thesis 2.6, three PIDs with
//    the Rate derivative source (no kick), output torque in N m.
//  * CascadedController - angle loop (P on the quaternion attitude error, PX4
//    AttitudeControl style) -> body-rate setpoint (clamped) -> rate loop (three PIDs,
//    derivative of the measured rate) -> torque in N m.
#pragma once

#include "mixer.hpp"
#include "pid.hpp"
#include "quat.hpp"

namespace quadlab {

/// Euler-angle rates (rad/s) from body rates omega_b (rad/s), thesis 2.6 (ZYX).
/// Near pitch +-90 deg cos(theta) is bounded away from zero (|cos| >= 1e-6).
Vec3 eulerRates(Vec3 euler, Vec3 omega_b);

/// The same from the attitude quaternion without trigonometry (one sqrt, divisions):
/// with R = R_nb(q), sin(phi)cos(theta) = R21, cos(phi)cos(theta) = R22,
/// sin(theta) = -R20, cos(theta) = sqrt(R21^2 + R22^2) >= 0 (ZYX, pitch in [-pi/2, pi/2]).
Vec3 eulerRatesFromQuat(const Quat& q, Vec3 omega_b);
/// The same from the third row of R_nb(q) (quatDcmRow3), which the flight loop has anyway.
Vec3 eulerRatesFromRow(const DcmRow3& row, Vec3 omega_b);

/// Collective thrust (N): base T, or T / max(cos(roll) cos(pitch), 0.5) with tilt
/// compensation; never above cap (2 m g).
Real tiltCompensatedThrust(Real base, Real cosTilt, bool tiltCompensation, Real cap);

/// cos(roll) cos(pitch) = R_nb[2][2] = 1 - 2 (x^2 + y^2): the cosine of the tilt.
inline Real cosTilt(const Quat& q) { return 1.0f - twice(q.x * q.x + q.y * q.y); }

struct ThesisAngleSettings {
    PidSettings axis[3];  ///< roll, pitch, yaw (yaw: wrap = true)
};

struct ControlOutput {
    Vec3 torque;     ///< N m, FRD
    Vec3 euler;      ///< the attitude used, rad (roll, pitch, yaw)
    Vec3 rateSetpoint;  ///< rad/s (cascaded only; zero for the thesis controller)
};

class ThesisAngleController {
public:
    void init(const ThesisAngleSettings& settings);
    /// New gains and limits without resetting integrators or filters.
    void retune(const ThesisAngleSettings& settings);
    void reset();
    void resetIntegrals() {
        for (Pid& p : _pid) p.resetIntegral();
    }
    /// eulerSp (rad) setpoints; q attitude; omega_b body rates (rad/s); dt (s);
    /// sat: the mixer's last saturation flags (anti-windup).
    ControlOutput update(Vec3 eulerSp, const Quat& q, Vec3 omega_b, Real dt, const MixerSaturation& sat);
    /// Same with the Euler angles of q already computed (the flight loop needs them anyway).
    ControlOutput update(Vec3 eulerSp, const Quat& q, Vec3 euler, Vec3 omega_b, Real dt, const MixerSaturation& sat);
    /// Same with the third row of R_nb(q) as well (quatDcmRow3(q); bit-identical results).
    ControlOutput update(Vec3 eulerSp, const DcmRow3& row, Vec3 euler, Vec3 omega_b, Real dt,
                         const MixerSaturation& sat);
    Pid& pid(int axis) { return _pid[axis]; }
    const Pid& pid(int axis) const { return _pid[axis]; }

private:
    Pid _pid[3];
};

struct CascadedSettings {
    Vec3 angleP = {6.0f, 6.0f, 3.0f};   ///< attitude-error gain, 1/s
    Vec3 rateMax = {3.5f, 3.5f, 2.0f};  ///< rate setpoint bound, rad/s
    PidSettings rate[3];                ///< body-rate PIDs (Measurement source)
};

class CascadedController {
public:
    void init(const CascadedSettings& settings);
    void retune(const CascadedSettings& settings);
    void reset();
    void resetIntegrals() {
        for (Pid& p : _rate) p.resetIntegral();
    }
    ControlOutput update(const Quat& qSp, const Quat& q, Vec3 omega_b, Real dt, const MixerSaturation& sat);
    /// Same with the Euler angles of q already computed (reported in ControlOutput::euler).
    ControlOutput update(const Quat& qSp, const Quat& q, Vec3 euler, Vec3 omega_b, Real dt,
                         const MixerSaturation& sat);
    /// Same with the setpoint as ZYX Euler angles (rad), what the flight loop has: the error
    /// q* (x) q_sp is formed without q_sp (quatConjMulEuler; equal up to float rounding).
    ControlOutput updateEuler(Vec3 eulerSp, const Quat& q, Vec3 euler, Vec3 omega_b, Real dt,
                              const MixerSaturation& sat);
    Pid& pid(int axis) { return _rate[axis]; }

private:
    /// The angle and rate loops from the attitude error q_e = q* (x) q_sp.
    ControlOutput fromError(Quat qe, Vec3 euler, Vec3 omega_b, Real dt, const MixerSaturation& sat);

    CascadedSettings _settings{};
    Pid _rate[3];
};

}  // namespace quadlab
