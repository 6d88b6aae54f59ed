// The battery voltage the M3 benchmark, the profiling driver and the QEMU flight demo feed
// the loop: a 4S pack at 15.6 V read the way DueHal::batteryVolts reads it (12-bit ADC on
// A0 at 3.3 V full scale, behind the 47k/10k divider, BAT_DIV = 5.7), the code dithering
// by +-1 LSB from one tick to the next as a real pack reading does (ADC noise, ripple of
// the motor current).  Consecutive readings always differ, so every tick pays for the
// steady-speed recomputation that a changed voltage causes (FlightCore::step, step 7) -
// the worst case, and nearly every tick on the board.  A constant voltage would hide it.
#pragma once

#include <cstdint>

namespace quadlab {

inline float ditheredPackVolts(uint32_t k) {
    constexpr int32_t kCode = 3396;  // 15.6 V / 5.7 at 3.3 V / 4095 per LSB
    constexpr int32_t kDither[4] = {0, 1, 0, -1};
    const int32_t code = kCode + kDither[k & 3u];
    return static_cast<float>(code) * (3.3f / 4095.0f) * 5.7f;  // DueHal::batteryVolts
}

}  // namespace quadlab
