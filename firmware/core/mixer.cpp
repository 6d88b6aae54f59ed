#include "mixer.hpp"

#include "fastmath.hpp"

namespace quadlab {

MixerSettings mixerSettingsX(Real armLength, Real thrustCoeff, Real torqueCoeff, Real omegaMax) {
    MixerSettings s;
    const Real a = armLength * 0.70710678f;
    const Real xs[kMotors] = {a, a, -a, -a};
    const Real ys[kMotors] = {-a, a, a, -a};
    for (int i = 0; i < kMotors; ++i) {
        s.x[i] = xs[i];
        s.y[i] = ys[i];
    }
    s.thrustCoeff = thrustCoeff;
    s.torqueCoeff = torqueCoeff;
    s.omegaMax = omegaMax;
    return s;
}

bool invert4(const Real a[16], Real out[16]) {
    Real m[4][8];
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            m[r][c] = a[4 * r + c];
            m[r][c + 4] = (r == c) ? 1.0f : 0.0f;
        }
    }
    for (int c = 0; c < 4; ++c) {
        int piv = c;
        for (int r = c + 1; r < 4; ++r) {
            if (fabsf(m[r][c]) > fabsf(m[piv][c])) {
                piv = r;
            }
        }
        if (!(fabsf(m[piv][c]) > 0.0f)) {
            return false;
        }
        if (piv != c) {
            for (int k = 0; k < 8; ++k) {
                const Real t = m[c][k];
                m[c][k] = m[piv][k];
                m[piv][k] = t;
            }
        }
        const Real inv = 1.0f / m[c][c];
        for (int k = 0; k < 8; ++k) {
            m[c][k] *= inv;
        }
        for (int r = 0; r < 4; ++r) {
            if (r != c) {
                const Real f = m[r][c];
                for (int k = 0; k < 8; ++k) {
                    m[r][k] -= f * m[c][k];
                }
            }
        }
    }
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            out[4 * r + c] = m[r][c + 4];
        }
    }
    return true;
}

bool Mixer::init(const MixerSettings& settings) {
    _settings = settings;
    const Real b = settings.thrustCoeff, d = settings.torqueCoeff;
    for (int i = 0; i < kMotors; ++i) {
        _a[0 * 4 + i] = b;                          // T
        _a[1 * 4 + i] = -settings.y[i] * b;         // tau_x
        _a[2 * 4 + i] = settings.x[i] * b;          // tau_y
        _a[3 * 4 + i] = -settings.spin[i] * d;      // tau_z
    }
    _uMax = settings.omegaMax * settings.omegaMax;
    return invert4(_a, _ainv);
}

void Mixer::allocate(const Real omega[kMotors], Real& thrust, Vec3& torque) const {
    Real out[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (int r = 0; r < 4; ++r) {
        for (int i = 0; i < kMotors; ++i) {
            out[r] += _a[4 * r + i] * omega[i] * omega[i];
        }
    }
    thrust = out[0];
    torque = {out[1], out[2], out[3]};
}

MixerOutput Mixer::mix(Real thrust, Vec3 torque) const { return mix(thrust, torque, _uMax); }

MixerOutput Mixer::mix(Real thrust, Vec3 torque, Real uMax) const {
    MixerOutput o{};
    Real uT[kMotors], uRp[kMotors], uY[kMotors];
    // step 1: the three parts through A^-1
    for (int i = 0; i < kMotors; ++i) {
        const Real* row = &_ainv[4 * i];
        uT[i] = row[0] * thrust;
        uRp[i] = row[1] * torque.x + row[2] * torque.y;
        uY[i] = row[3] * torque.z;
    }
    // step 1b: nothing to do when the full command fits (no flags)
    bool fits = true;
    Real uSum[kMotors];
    for (int i = 0; i < kMotors; ++i) {
        uSum[i] = uT[i] + uRp[i] + uY[i];
        fits = fits && greaterEqual(uSum[i], 0.0f) && lessEqual(uSum[i], uMax);
    }
    if (fits) {
        for (int i = 0; i < kMotors; ++i) {
            o.omega[i] = fastSqrt(uSum[i]);  // correctly rounded, as sqrtf
        }
        return o;
    }
    // step 2: roll/pitch first
    Real lo = uRp[0], hi = uRp[0];
    for (int i = 1; i < kMotors; ++i) {
        lo = lessThan(uRp[i], lo) ? uRp[i] : lo;
        hi = greaterThan(uRp[i], hi) ? uRp[i] : hi;
    }
    const Real span = hi - lo;
    if (greaterThan(span, uMax)) {
        const Real k = fastDiv(uMax, span);
        for (int i = 0; i < kMotors; ++i) {
            uRp[i] *= k;
        }
        o.sat.rollPitch = true;
    }
    // step 3: shift the thrust by the least amount bringing u_T + u_rp into [0, u_max]
    Real base[kMotors];
    lo = uT[0] + uRp[0];
    hi = lo;
    for (int i = 0; i < kMotors; ++i) {
        base[i] = uT[i] + uRp[i];
        lo = lessThan(base[i], lo) ? base[i] : lo;
        hi = greaterThan(base[i], hi) ? base[i] : hi;
    }
    Real shift = 0.0f;
    if (lessThan(lo, 0.0f)) {
        shift = -lo;
    } else if (greaterThan(hi, uMax)) {
        shift = uMax - hi;
    }
    if (!isZero(shift)) {
        o.sat.thrust = true;
        for (int i = 0; i < kMotors; ++i) {
            base[i] += shift;
        }
    }
    // step 4: yaw last, largest k in [0, 1] keeping every motor in [0, u_max]
    //   k_i = room_i / |u_y,i| (room: u_max - base above, base below); the smallest ratio is
    //   found by cross-multiplying (the denominators are > 0), so one division, not four
    Real kNum = 1.0f, kDen = 1.0f;  // k = kNum / kDen, starting at 1
    for (int i = 0; i < kMotors; ++i) {
        Real num, den;
        if (greaterThan(uY[i], 0.0f)) {
            num = uMax - base[i];
            den = uY[i];
        } else if (lessThan(uY[i], 0.0f)) {
            num = base[i];
            den = -uY[i];
        } else {
            continue;
        }
        if (lessThan(num * kDen, kNum * den)) {
            kNum = num;
            kDen = den;
        }
    }
    Real k = 1.0f;
    if (!equalTo(kNum, kDen)) {
        k = clampf(fastDiv(kNum, kDen), 0.0f, 1.0f);
    }
    o.sat.yaw = lessThan(k, 1.0f);
    // step 5
    for (int i = 0; i < kMotors; ++i) {
        o.omega[i] = fastSqrt(clampf(base[i] + k * uY[i], 0.0f, uMax));
    }
    return o;
}

}  // namespace quadlab
