// C-ABI shim over the portable core for pytest (ctypes): one opaque handle per block,
// plain float arrays in and out.  Host target only; no Arduino, no I/O.
#include "../../core/attitude_control.hpp"
#include "../../core/esc.hpp"
#include "../../core/fastmath.hpp"
#include "../../core/flight_core.hpp"
#include "../../core/madgwick.hpp"
#include "../../core/mixer.hpp"
#include "../../core/params.hpp"
#include "../../core/pid.hpp"
#include "../../core/quat.hpp"
#include "../../core/radio_packet.hpp"

#include <new>

using namespace quadlab;

namespace {
Quat toQuat(const float* q) { return {q[0], q[1], q[2], q[3]}; }
void fromQuat(const Quat& q, float* out) {
    out[0] = q.w;
    out[1] = q.x;
    out[2] = q.y;
    out[3] = q.z;
}
Vec3 toVec(const float* v) { return {v[0], v[1], v[2]}; }
}  // namespace

extern "C" {

int ql_abi_version() { return 1; }

// ---------------------------------------------------------------- quaternions
void ql_quat_mul(const float* a, const float* b, float* out) { fromQuat(quatMul(toQuat(a), toQuat(b)), out); }
void ql_quat_normalize(const float* q, float* out) { fromQuat(quatNormalize(toQuat(q)), out); }
void ql_quat_rotate(const float* q, const float* v, float* out) {
    const Vec3 r = quatRotate(toQuat(q), toVec(v));
    out[0] = r.x; out[1] = r.y; out[2] = r.z;
}
void ql_quat_rotate_inv(const float* q, const float* v, float* out) {
    const Vec3 r = quatRotateInv(toQuat(q), toVec(v));
    out[0] = r.x; out[1] = r.y; out[2] = r.z;
}
void ql_quat_to_euler(const float* q, float* out) {
    const Vec3 e = quatToEuler(toQuat(q));
    out[0] = e.x; out[1] = e.y; out[2] = e.z;
}
void ql_quat_from_euler(float roll, float pitch, float yaw, float* out) {
    fromQuat(quatFromEuler(roll, pitch, yaw), out);
}
void ql_quat_to_dcm(const float* q, float* out9) { quatToDcm(toQuat(q), out9); }

// ---------------------------------------------------------------- Madgwick
// Runs a whole sequence: n samples of gyro[3], accel[3], mag[3] (mag all zero -> IMU),
// dt[n]; writes q[4] and bias[3] after every step.
void ql_madgwick_run(float beta, float zeta, const float* q0, int n, const float* gyro, const float* accel,
                     const float* mag, const float* dt, int marg, float* qOut, float* biasOut) {
    Madgwick f;
    MadgwickSettings s;
    s.beta = beta;
    s.zeta = zeta;
    f.init(s, toQuat(q0));
    for (int i = 0; i < n; ++i) {
        if (marg) {
            f.updateMarg(toVec(gyro + 3 * i), toVec(accel + 3 * i), toVec(mag + 3 * i), dt[i]);
        } else {
            f.updateImu(toVec(gyro + 3 * i), toVec(accel + 3 * i), dt[i]);
        }
        fromQuat(f.quaternion(), qOut + 4 * i);
        biasOut[3 * i + 0] = f.state().gyroBias.x;
        biasOut[3 * i + 1] = f.state().gyroBias.y;
        biasOut[3 * i + 2] = f.state().gyroBias.z;
    }
}

// ---------------------------------------------------------------- PID
// settings: kp, ki, kd, iLimit, outLimit, cutoffHz, nominalDt; source 0 rate,
// 1 measurement, 2 error.  Per step inputs r, y, ydot, dt, saturated; outputs u, p, i, d.
void ql_pid_run(const float* settings, int source, int wrap, int n, const float* r, const float* y,
                const float* ydot, const float* dt, const unsigned char* sat, float* out4) {
    PidSettings s;
    s.kp = settings[0];
    s.ki = settings[1];
    s.kd = settings[2];
    s.iLimit = settings[3];
    s.outLimit = settings[4];
    s.cutoffHz = settings[5];
    s.nominalDt = settings[6];
    s.source = static_cast<DerivativeSource>(source);
    s.wrap = wrap != 0;
    Pid p;
    p.init(s);
    for (int i = 0; i < n; ++i) {
        const PidOutput o = p.update(r[i], y[i], ydot[i], dt[i], sat[i] != 0);
        out4[4 * i + 0] = o.u;
        out4[4 * i + 1] = o.p;
        out4[4 * i + 2] = o.i;
        out4[4 * i + 3] = o.d;
    }
}

// ---------------------------------------------------------------- mixer
// geometry: x[4], y[4], spin[4], b, d, omegaMax.  Per case: T, tau[3] -> omega[4], flags[3].
int ql_mixer_run(const float* geom, int n, const float* wrench, float* omega, unsigned char* flags) {
    MixerSettings s;
    for (int i = 0; i < 4; ++i) {
        s.x[i] = geom[i];
        s.y[i] = geom[4 + i];
        s.spin[i] = geom[8 + i];
    }
    s.thrustCoeff = geom[12];
    s.torqueCoeff = geom[13];
    s.omegaMax = geom[14];
    Mixer m;
    if (!m.init(s)) {
        return 0;
    }
    for (int k = 0; k < n; ++k) {
        const float* w = wrench + 4 * k;
        const MixerOutput o = m.mix(w[0], {w[1], w[2], w[3]});
        for (int i = 0; i < 4; ++i) omega[4 * k + i] = o.omega[i];
        flags[3 * k + 0] = o.sat.rollPitch;
        flags[3 * k + 1] = o.sat.thrust;
        flags[3 * k + 2] = o.sat.yaw;
    }
    return 1;
}

void ql_mixer_allocation_inverse(const float* geom, float* out16) {
    MixerSettings s;
    for (int i = 0; i < 4; ++i) {
        s.x[i] = geom[i];
        s.y[i] = geom[4 + i];
        s.spin[i] = geom[8 + i];
    }
    s.thrustCoeff = geom[12];
    s.torqueCoeff = geom[13];
    s.omegaMax = geom[14];
    Mixer m;
    m.init(s);
    for (int i = 0; i < 16; ++i) out16[i] = m.allocationInverse()[i];
}

// ---------------------------------------------------------------- ESC map
// settings: model (0 bldc, 1 tf2), ke, R, i0, d, K, pwmMin, pwmMax, pwmIdle
void ql_esc_run(const float* st, int n, const float* omega, const float* vbatt, const unsigned char* armed,
                float* pwm) {
    EscSettings s;
    s.model = st[0] > 0.5f ? MotorModel::Tf2 : MotorModel::Bldc;
    s.ke = st[1];
    s.resistance = st[2];
    s.noLoadCurrent = st[3];
    s.torqueCoeff = st[4];
    s.gain = st[5];
    s.pwmMinUs = st[6];
    s.pwmMaxUs = st[7];
    s.pwmIdleUs = st[8];
    EscMap e;
    e.init(s);
    for (int i = 0; i < n; ++i) pwm[i] = e.pulseUs(omega[i], vbatt[i], armed[i] != 0);
}

// ---------------------------------------------------------------- thesis angle controller
// pid settings as ql_pid_run, 7 floats per axis (roll, pitch, yaw); per step: euler sp[3],
// q[4], omega[3], dt, sat flags[3] -> torque[3]
void ql_angle_run(const float* settings21, int n, const float* sp, const float* q, const float* omega,
                  const float* dt, const unsigned char* sat, float* torque) {
    ThesisAngleSettings s;
    for (int a = 0; a < 3; ++a) {
        const float* g = settings21 + 7 * a;
        s.axis[a].kp = g[0];
        s.axis[a].ki = g[1];
        s.axis[a].kd = g[2];
        s.axis[a].iLimit = g[3];
        s.axis[a].outLimit = g[4];
        s.axis[a].cutoffHz = g[5];
        s.axis[a].nominalDt = g[6];
        s.axis[a].source = DerivativeSource::Rate;
        s.axis[a].wrap = a == 2;
    }
    ThesisAngleController c;
    c.init(s);
    for (int i = 0; i < n; ++i) {
        MixerSaturation ms;
        ms.rollPitch = sat[3 * i] != 0;
        ms.thrust = sat[3 * i + 1] != 0;
        ms.yaw = sat[3 * i + 2] != 0;
        const ControlOutput o = c.update(toVec(sp + 3 * i), toQuat(q + 4 * i), toVec(omega + 3 * i), dt[i], ms);
        torque[3 * i + 0] = o.torque.x;
        torque[3 * i + 1] = o.torque.y;
        torque[3 * i + 2] = o.torque.z;
    }
}

void ql_euler_rates(const float* euler, const float* omega, float* out) {
    const Vec3 r = eulerRates(toVec(euler), toVec(omega));
    out[0] = r.x; out[1] = r.y; out[2] = r.z;
}

// ---------------------------------------------------------------- params / radio
int ql_param_count() { return static_cast<int>(kParamCount); }
const char* ql_param_name(int i) { return paramDef(static_cast<size_t>(i)).name; }
const char* ql_param_unit(int i) { return paramDef(static_cast<size_t>(i)).unit; }
void ql_param_def(int i, float* out3) {
    const ParamDef& d = paramDef(static_cast<size_t>(i));
    out3[0] = d.defaultValue;
    out3[1] = d.minValue;
    out3[2] = d.maxValue;
}
unsigned ql_crc16(const unsigned char* d, int n) { return crc16(d, static_cast<size_t>(n)); }
void ql_radio_encode(int seq, int throttle, const int* gains3, const int* sp3, int flags, int source,
                     unsigned char* out32) {
    RadioCommand c;
    c.seq = static_cast<uint16_t>(seq);
    c.throttlePermille = static_cast<uint16_t>(throttle);
    for (int i = 0; i < 3; ++i) {
        c.gain[i] = static_cast<uint16_t>(gains3[i]);
        c.setpoint[i] = static_cast<int16_t>(sp3[i]);
    }
    c.flags = static_cast<uint8_t>(flags);
    c.source = static_cast<uint8_t>(source);
    radioEncode(c, out32);
}

}  // extern "C"

extern "C" {

// The thesis controller chain exactly as quadlab.control.attitude.controller_tick runs it:
// angle PIDs (sat flags from the previous tick) -> thrust (hover or sp[3], tilt
// compensation, cap) -> mixer with omega_max = steady speed at v_batt -> ESC pulses.
// ctl: gains[9] (kp,ki,kd per roll,pitch,yaw), iLimit, tLimit[3], tilt, derivMode,
//      hover, thrustCap, alpha (unused: fc 0), nominalDt, iResetThrust  (20 floats)
// geom: as ql_mixer_run (15); esc: as ql_esc_run (9)
// per step: q[4], omega[3], sp[4] (thrust NaN = hover), vBatt, dt
// out per step: pwm[4], cmd[11] = thrust, torque[3], omega[4], sat[3]
int ql_thesis_chain_run(const float* ctl, const float* geom, const float* escSt, int n, const float* q,
                        const float* omega, const float* sp, const float* vbatt, const float* dt, float* pwm,
                        float* cmd) {
    ThesisAngleSettings ts;
    for (int a = 0; a < 3; ++a) {
        PidSettings& p = ts.axis[a];
        p.kp = ctl[3 * a];
        p.ki = ctl[3 * a + 1];
        p.kd = ctl[3 * a + 2];
        p.iLimit = ctl[9];
        p.outLimit = ctl[10 + a];
        p.cutoffHz = 0.0f;
        p.nominalDt = ctl[18];
        p.source = static_cast<DerivativeSource>(static_cast<int>(ctl[14]));
        p.wrap = a == 2;
    }
    const bool tilt = ctl[13] != 0.0f;
    const float hover = ctl[15], cap = ctl[16];
    MixerSettings ms;
    for (int i = 0; i < 4; ++i) {
        ms.x[i] = geom[i];
        ms.y[i] = geom[4 + i];
        ms.spin[i] = geom[8 + i];
    }
    ms.thrustCoeff = geom[12];
    ms.torqueCoeff = geom[13];
    ms.omegaMax = geom[14];
    Mixer mixer;
    if (!mixer.init(ms)) return 0;
    EscSettings es;
    es.model = escSt[0] > 0.5f ? MotorModel::Tf2 : MotorModel::Bldc;
    es.ke = escSt[1];
    es.resistance = escSt[2];
    es.noLoadCurrent = escSt[3];
    es.torqueCoeff = escSt[4];
    es.gain = escSt[5];
    es.pwmMinUs = escSt[6];
    es.pwmMaxUs = escSt[7];
    es.pwmIdleUs = escSt[8];
    EscMap esc;
    esc.init(es);
    ThesisAngleController c;
    c.init(ts);
    // ctl[20] = 1: the cascade (quaternion error), ctl[21..23] angle P, ctl[24..32] rate
    // PID gains (kp, ki, kd per axis), ctl[33..35] rate limits (rad/s)
    const bool cascade = ctl[20] > 0.5f;
    CascadedSettings csx;
    csx.angleP = {ctl[21], ctl[22], ctl[23]};
    csx.rateMax = {ctl[33], ctl[34], ctl[35]};
    for (int a = 0; a < 3; ++a) {
        PidSettings& p = csx.rate[a];
        p = ts.axis[a];
        p.kp = ctl[24 + 3 * a];
        p.ki = ctl[25 + 3 * a];
        p.kd = ctl[26 + 3 * a];
        p.source = DerivativeSource::Measurement;
        p.wrap = false;
    }
    CascadedController cc;
    cc.init(csx);
    MixerSaturation sat;
    for (int k = 0; k < n; ++k) {
        const Vec3 e = toVec(sp + 4 * k);
        ControlOutput o = cascade ? cc.updateEuler(e, toQuat(q + 4 * k), quatToEuler(toQuat(q + 4 * k)), toVec(omega + 3 * k), dt[k], sat)
                                  : c.update(e, toQuat(q + 4 * k), toVec(omega + 3 * k), dt[k], sat);
        const float spT = sp[4 * k + 3];
        const float base = (spT - spT == 0.0f) ? spT : hover;  // NaN -> hover
        const float thrust = tiltCompensatedThrust(base, cosTilt(toQuat(q + 4 * k)), tilt, cap);
        if (thrust < ctl[19]) {
            c.resetIntegrals();  // integrators held at zero below the reset thrust
            cc.resetIntegrals();
        }
        const float wMax = esc.steadySpeed(vbatt[k]);
        const MixerOutput mo = mixer.mix(thrust, o.torque, wMax * wMax);
        sat = mo.sat;
        float* c11 = cmd + 11 * k;
        c11[0] = thrust;
        c11[1] = o.torque.x;
        c11[2] = o.torque.y;
        c11[3] = o.torque.z;
        for (int i = 0; i < 4; ++i) {
            c11[4 + i] = mo.omega[i];
            pwm[4 * k + i] = esc.pulseUs(mo.omega[i], vbatt[k], true);
        }
        c11[8] = mo.sat.rollPitch;
        c11[9] = mo.sat.thrust;
        c11[10] = mo.sat.yaw;
    }
    return 1;
}

float ql_esc_steady_speed(const float* st, float v) {
    EscSettings s;
    s.model = st[0] > 0.5f ? MotorModel::Tf2 : MotorModel::Bldc;
    s.ke = st[1];
    s.resistance = st[2];
    s.noLoadCurrent = st[3];
    s.torqueCoeff = st[4];
    s.gain = st[5];
    EscMap e;
    e.init(s);
    return e.steadySpeed(v);
}

}  // extern "C"

extern "C" {

// One Madgwick step from an arbitrary state (quadlab.estimation.vectors rows):
// in7 = q[4], bias[3]; sample9 = gyro, accel, mag; out7 = q, bias after the step.
void ql_madgwick_step(const float* in7, const float* sample9, int useMag, float beta, float zeta, float dt,
                      float* out7) {
    Madgwick f;
    MadgwickSettings s;
    s.beta = beta;
    s.zeta = zeta;
    f.init(s);
    MadgwickState st;
    st.q = {in7[0], in7[1], in7[2], in7[3]};  // as given (not renormalised): the Python step
    st.gyroBias = {in7[4], in7[5], in7[6]};
    f.setState(st);
    if (useMag) {
        f.updateMarg(toVec(sample9), toVec(sample9 + 3), toVec(sample9 + 6), dt);
    } else {
        f.updateImu(toVec(sample9), toVec(sample9 + 3), dt);
    }
    fromQuat(f.quaternion(), out7);
    out7[4] = f.state().gyroBias.x;
    out7[5] = f.state().gyroBias.y;
    out7[6] = f.state().gyroBias.z;
}

}  // extern "C"

extern "C" {

// core/fastmath over arrays (tests/test_firmware_fastmath.py measures the errors):
// fn 0 fastSqrt(a), 1 fastInvSqrt(a), 2 fastAtan2(a, b), 3 fastAsin(a), 4 / 5 sin / cos of
// fastSinCos(a), 6 fastDiv(a, b).
void ql_fastmath_run(int fn, int n, const float* a, const float* b, float* out) {
    for (int i = 0; i < n; ++i) {
        switch (fn) {
            case 6: out[i] = fastDiv(a[i], b[i]); break;
            case 0: out[i] = fastSqrt(a[i]); break;
            case 1: out[i] = fastInvSqrt(a[i]); break;
            case 2: out[i] = fastAtan2(a[i], b[i]); break;
            case 3: out[i] = fastAsin(a[i]); break;
            case 4: { Real c; fastSinCos(a[i], out[i], c); break; }
            default: { Real s; fastSinCos(a[i], s, out[i]); break; }
        }
    }
}

// fastNormalize3 / fastNormalize4 (n = 3 / 4) over `count` vectors v (row-major): out the
// result (v itself where it returns false), ok its return value; inv fastInvNorm4 (n = 4).
void ql_fastnorm_run(int n, int count, const float* v, float* out, float* inv, unsigned char* ok) {
    for (int i = 0; i < count; ++i) {
        Real t[4] = {0.0f, 0.0f, 0.0f, 0.0f};
        for (int k = 0; k < n; ++k) t[k] = v[n * i + k];
        if (n == 4) {
            inv[i] = fastInvNorm4(t);
            ok[i] = fastNormalize4(t) ? 1 : 0;
        } else {
            ok[i] = fastNormalize3(t) ? 1 : 0;
        }
        for (int k = 0; k < n; ++k) out[n * i + k] = t[k];
    }
}

}  // extern "C"
