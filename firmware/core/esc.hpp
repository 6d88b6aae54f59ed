// ESC output mapping, docs/algorithms.md "ESC output mapping": invert the steady-state
// motor model at the battery voltage, then duty -> pulse width.
#pragma once

#include "types.hpp"

namespace quadlab {

enum class MotorModel : uint8_t { Bldc = 0, Tf2 = 1 };

struct EscSettings {
    MotorModel model = MotorModel::Bldc;
    Real ke = 0.0f;           ///< K_e = K_t, V s/rad (bldc)
    Real resistance = 0.0f;   ///< R, ohm (bldc)
    Real noLoadCurrent = 0.0f;///< i0, A (bldc)
    Real torqueCoeff = 0.0f;  ///< d, N m s^2 (bldc load d*omega^2)
    Real gain = 1.0f;         ///< K, rad/s per V (tf2)
    Real pwmMinUs = 1000.0f;
    Real pwmMaxUs = 2000.0f;
    Real pwmIdleUs = 1000.0f;
};

class EscMap {
public:
    void init(const EscSettings& settings);
    /// Motor voltage needed for a steady omega (rad/s); 0 for omega <= 0.
    Real motorVoltage(Real omega) const;
    /// Steady rotor speed (rad/s) at a constant motor voltage v: the mixer's omega_max at
    /// the battery voltage (inverse of motorVoltage).  Per-tick cost: constants from
    /// init(), fastSqrt and fastDiv, no libm call and no soft-float division.
    Real steadySpeed(Real v) const;
    /// Pulse width (us) for omega at battery voltage vBatt; pwmMin when disarmed.
    Real pulseUs(Real omega, Real vBatt, bool armed) const;
    /// All four motors at once (one division for 1/vBatt).
    void pulsesUs(const Real omega[4], Real vBatt, bool armed, Real out[4]) const;
    const EscSettings& settings() const { return _settings; }

private:
    Real dutySpan(Real omega, Real spanInvV, Real span) const;
    EscSettings _settings{};
    Real _c1 = 0.0f;  ///< R d / K_e (bldc): V = omega (K_e + c1 omega) + c0
    Real _c0 = 0.0f;  ///< R i0
    Real _invGain = 1.0f;
    Real _ssB = 0.0f;   ///< K_e^2 / R (steadySpeed)
    Real _ssB2 = 0.0f;  ///< (K_e^2 / R)^2
    Real _ss2D = 0.0f;  ///< 2 d
    Real _ssP1 = 0.0f;  ///< 2 K_e / R
    Real _ssP0 = 0.0f;  ///< 2 K_e i0
};

}  // namespace quadlab
