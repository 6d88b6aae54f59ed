// Bare-metal Cortex-M3 HAL for QEMU's mps2-an385: the real SysTick as the microsecond
// clock (so the loop's timing runs on QEMU's instruction-driven virtual clock), a
// synthetic IMU (a level vehicle at rest with deterministic noise), a dithered battery reading, motor pulses kept in
// memory, a scripted radio.  It exists to run the *whole* FlightLoop on the M3 under
// emulation and count overruns at an emulated Due speed (benchmarks/firmware.py).
#pragma once

#include "../../hal/hal.hpp"

namespace quadlab {

class M3Hal : public Hal {
public:
    void begin();
    uint32_t micros() override;
    ImuSample readImu() override;
    void writeMotors(const uint16_t pwmUs[kMotors]) override;
    size_t linkRead(uint8_t*, size_t) override { return 0; }
    size_t linkWrite(const uint8_t*, size_t n) override { return n; }
    size_t radioRead(uint8_t* buf, size_t cap) override;
    bool radioWrite(const uint8_t*, size_t) override { return false; }
    float sonarRangeM() override { return 0.5f; }
    bool irObstacle() override { return false; }
    size_t gpsRead(uint8_t*, size_t) override { return 0; }
    /// a 15.6 V pack through the Due's ADC, +-1 LSB from tick to tick (pack_reading.hpp)
    float batteryVolts() override;
    void setLed(bool) override {}
    size_t loadParams(uint8_t*, size_t) override { return 0; }
    bool saveParams(const uint8_t*, size_t) override { return true; }

    uint16_t motors[kMotors] = {0, 0, 0, 0};
    uint32_t motorWrites = 0;

private:
    uint32_t _lastTick = 0;
    uint64_t _ticks = 0;
    uint32_t _rng = 12345;
    uint32_t _lastRadioUs = 0;
    uint16_t _seq = 0;
    uint32_t _batteryReads = 0;
};

}  // namespace quadlab
