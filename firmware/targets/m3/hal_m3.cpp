#include "hal_m3.hpp"

#include "../../core/radio_packet.hpp"
#include "pack_reading.hpp"

namespace quadlab {

namespace {
volatile uint32_t& reg(uint32_t a) { return *reinterpret_cast<volatile uint32_t*>(a); }
constexpr uint32_t kCsr = 0xE000E010, kRvr = 0xE000E014, kCvr = 0xE000E018;
constexpr uint32_t kTicksPerUs = 25;  // mps2-an385 SysTick: 25 MHz processor clock
}  // namespace

void M3Hal::begin() {
    reg(kCsr) = 0;
    reg(kRvr) = 0x00FFFFFF;
    reg(kCvr) = 0;
    reg(kCsr) = (1u << 2) | 1u;
    _lastTick = reg(kCvr);
}

uint32_t M3Hal::micros() {
    const uint32_t now = reg(kCvr);
    _ticks += (_lastTick - now) & 0x00FFFFFFu;  // counts down; called far more often than it wraps
    _lastTick = now;
    return static_cast<uint32_t>(_ticks / kTicksPerUs);
}

ImuSample M3Hal::readImu() {
    auto noise = [this]() {
        _rng = _rng * 1664525u + 1013904223u;
        return static_cast<Real>(static_cast<int32_t>(_rng >> 8) - (1 << 23)) * (1.0f / 8388608.0f);
    };
    ImuSample s;
    s.gyro = {0.01f * noise(), 0.01f * noise(), 0.01f * noise()};
    s.accel = {0.05f * noise(), 0.05f * noise(), -kG0 + 0.05f * noise()};
    s.mag = {22.0f, 0.5f, 42.0f};
    s.magFresh = (_rng & 7u) < 2u;  // ~ every 4th to 5th sample, like a 100 Hz AK8963
    s.valid = true;
    return s;
}

float M3Hal::batteryVolts() { return ditheredPackVolts(_batteryReads++); }

void M3Hal::writeMotors(const uint16_t pwmUs[kMotors]) {
    for (int i = 0; i < kMotors; ++i) motors[i] = pwmUs[i];
    ++motorWrites;
}

// Scripted transmitter at 50 Hz: IMU calibration at 0.1 s, arm at 1.5 s, 45 % throttle.
size_t M3Hal::radioRead(uint8_t* buf, size_t cap) {
    const uint32_t now = micros();
    if (cap < kRadioPayload || now - _lastRadioUs < 20000u) return 0;
    _lastRadioUs = now;
    RadioCommand c;
    c.seq = ++_seq;
    c.throttlePermille = now > 1600000u ? 450 : 0;
    c.flags = (now > 100000u && now < 200000u) ? kFlagImuCal : ((now > 1500000u && now < 1600000u) ? kFlagArm : 0);
    radioEncode(c, buf);
    return kRadioPayload;
}

}  // namespace quadlab
