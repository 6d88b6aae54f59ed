// Profiling driver for tools/m3_profile.py: the benchmark's armed FlightCore::step passes,
// each bracketed by profileMark(k) so that a QEMU execution trace (-singlestep -d exec)
// can be cut into passes and attributed to functions.  Not a benchmark itself (the trace
// is slow): a few iterations per pass are enough, every iteration does the same work.
#include "../../core/flight_core.hpp"
#include "armed_core.hpp"
#include "pack_reading.hpp"

using namespace quadlab;

extern "C" __attribute__((noinline, used)) void profileMark(int k) { __asm__ volatile("" : : "r"(k) : "memory"); }

int main() {
    constexpr int kN = 20;
    static Vec3 gyro[kN], accel[kN], mag[kN];
    for (int i = 0; i < kN; ++i) {
        const Real a = 0.1f * static_cast<Real>(i);
        const Quat q = quatFromEuler(0.2f * sinf(a), 0.15f * cosf(a), a);
        gyro[i] = {0.3f * cosf(a), -0.2f * sinf(a), 0.1f};
        accel[i] = quatRotateInv(q, {0.1f, -0.05f, -kG0});
        mag[i] = quatRotateInv(q, {0.22f, 0.01f, 0.42f});
    }
    ParamTable params;
    params.init();
    FlightCoreSettings fs = flightSettingsFromParams(params);
    FlightCore core;
    FlightInputs in;
    uint32_t tUs = armForBenchmark(core, fs, in);  // the benchmark's armed core
    // pass 1: thesis, MARG every tick; 2: thesis, IMU only; 3: cascaded, MARG
    const bool cascaded[3] = {false, false, true};
    const bool marg[3] = {true, false, true};
    uint32_t acc = 0;
    for (int p = 0; p < 3; ++p) {
        fs.useCascaded = cascaded[p];
        core.applySettings(fs);
        profileMark(p + 1);
        for (int i = 0; i < kN; ++i) {
            tUs += 2000;
            in.nowUs = tUs;
            in.lastLinkUs = tUs;
            in.imu.gyro = gyro[i];
            in.imu.accel = accel[i];
            in.imu.mag = mag[i];
            in.imu.magFresh = marg[p];
            in.batteryV = ditheredPackVolts(static_cast<uint32_t>(i));  // as the benchmark
            acc += core.step(in).pwmUs[0];
        }
        profileMark(-(p + 1));
    }
    return core.outputs().safety.mode == FlightMode::Armed ? static_cast<int>(acc & 0u) : 2;
}
