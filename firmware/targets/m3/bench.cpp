// Instruction-count benchmark of one control-loop iteration on the Cortex-M3 (QEMU
// mps2-an385, run with -icount shift=0 so that virtual time advances exactly 1 ns per
// executed instruction).  QEMU does not model the DWT cycle counter; SysTick runs off
// QEMU's virtual clock, so SysTick ticks are proportional to executed instructions.
// The ratio is calibrated at run time against a loop of known instruction count, then
// every block is timed over many iterations.  Output lines: "BENCH <name> <insns/iter>".
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "../../core/flight_core.hpp"
#include "armed_core.hpp"
#include "pack_reading.hpp"

using namespace quadlab;

namespace {

volatile uint32_t& reg(uint32_t a) { return *reinterpret_cast<volatile uint32_t*>(a); }
constexpr uint32_t kSysTickCsr = 0xE000E010, kSysTickRvr = 0xE000E014, kSysTickCvr = 0xE000E018;

void sysTickStart() {
    reg(kSysTickCsr) = 0;
    reg(kSysTickRvr) = 0x00FFFFFF;
    reg(kSysTickCvr) = 0;
    reg(kSysTickCsr) = (1u << 2) | 1u;  // processor clock, enabled, no interrupt
}
inline uint32_t now() { return reg(kSysTickCvr); }
inline uint32_t elapsed(uint32_t start, uint32_t end) { return (start - end) & 0x00FFFFFFu; }  // counts down

// 2 instructions per pass (subs + bne): exactly 2 n + a few.
__attribute__((noinline)) void knownLoop(uint32_t n) {
    __asm__ volatile("1: subs %0, %0, #1\n bne 1b\n" : "+r"(n) : : "cc");
}

// Instructions per SysTick tick, from the known loop (two lengths, so fixed overheads cancel).
double calibrate() {
    const uint32_t n1 = 100000, n2 = 1100000;
    uint32_t t0 = now();
    knownLoop(n1);
    uint32_t t1 = now();
    knownLoop(n2);
    uint32_t t2 = now();
    const double d = static_cast<double>(elapsed(t1, t2)) - static_cast<double>(elapsed(t0, t1));
    return 2.0 * static_cast<double>(n2 - n1) / d;
}

struct Samples {
    Vec3 gyro[64];
    Vec3 accel[64];
    Vec3 mag[64];
};

}  // namespace

int main() {
    sysTickStart();
    const double ipt = calibrate();
    std::printf("BENCH calibration_insns_per_tick %.4f\n", ipt);

    // synthetic moving-vehicle samples, precomputed so generation is not timed
    static Samples s;
    for (int i = 0; i < 64; ++i) {
        const Real a = 0.1f * static_cast<Real>(i);
        const Quat q = quatFromEuler(0.2f * sinf(a), 0.15f * cosf(a), a);
        s.gyro[i] = {0.3f * cosf(a), -0.2f * sinf(a), 0.1f};
        s.accel[i] = quatRotateInv(q, {0.1f, -0.05f, -kG0});
        s.mag[i] = quatRotateInv(q, {0.22f, 0.01f, 0.42f});
    }
    ParamTable params;
    params.init();
    FlightCoreSettings fs = flightSettingsFromParams(params);
    const int n = 500;
    volatile float sink = 0.0f;

    // --- Madgwick MARG
    Madgwick f;
    f.init(fs.madgwick);
    uint32_t t0 = now();
    for (int i = 0; i < n; ++i) f.updateMarg(s.gyro[i & 63], s.accel[i & 63], s.mag[i & 63], 0.002f);
    uint32_t t1 = now();
    sink = sink + f.quaternion().w;
    std::printf("BENCH madgwick_marg %.1f\n", ipt * elapsed(t0, t1) / n);

    // --- Madgwick IMU
    f.init(fs.madgwick);
    t0 = now();
    for (int i = 0; i < n; ++i) f.updateImu(s.gyro[i & 63], s.accel[i & 63], 0.002f);
    t1 = now();
    sink = sink + f.quaternion().w;
    std::printf("BENCH madgwick_imu %.1f\n", ipt * elapsed(t0, t1) / n);

    // --- thesis angle controller (Euler angles, 2.6 rates, three PIDs)
    ThesisAngleController tc;
    tc.init(fs.thesis);
    MixerSaturation none;
    const Quat qa = quatFromEuler(0.1f, -0.05f, 0.3f);
    t0 = now();
    for (int i = 0; i < n; ++i) sink = sink + tc.update({0.0f, 0.0f, 0.0f}, qa, s.gyro[i & 63], 0.002f, none).torque.x;
    t1 = now();
    std::printf("BENCH thesis_controller %.1f\n", ipt * elapsed(t0, t1) / n);

    // --- cascaded controller: updateEuler, the entry point FlightCore::step calls (Euler
    //     setpoint, error q* (x) q_sp without forming q_sp), with the Euler angles of q
    //     computed in the loop like the thesis row's; a non-zero setpoint (libm's sin/cos
    //     take a shortcut at 0) away from qa
    CascadedController cc;
    cc.init(fs.cascaded);
    const Vec3 spc = {0.2f, 0.05f, 0.1f};
    t0 = now();
    for (int i = 0; i < n; ++i) sink = sink + cc.updateEuler(spc, qa, quatToEuler(qa), s.gyro[i & 63], 0.002f, none).torque.x;
    t1 = now();
    std::printf("BENCH cascaded_controller %.1f\n", ipt * elapsed(t0, t1) / n);

    // --- mixer + ESC map (4 motors)
    Mixer mx;
    mx.init(fs.mixer);
    EscMap esc;
    esc.init(fs.esc);
    t0 = now();
    for (int i = 0; i < n; ++i) {
        const MixerOutput mo = mx.mix(9.0f + 0.001f * static_cast<Real>(i & 63), {0.02f, -0.01f, 0.003f}, 1.0e6f);
        Real pwm[kMotors];
        esc.pulsesUs(mo.omega, 15.5f, true, pwm);
        sink = sink + pwm[0];
    }
    t1 = now();
    std::printf("BENCH mixer_and_esc %.1f\n", ipt * elapsed(t0, t1) / n);

    // --- omega_max at the measured battery voltage (EscMap::steadySpeed): FlightCore::step
    //     recomputes it whenever the reading changes, i.e. nearly every tick on the board
    static Real packV[64];
    for (int i = 0; i < 64; ++i) packV[i] = ditheredPackVolts(static_cast<uint32_t>(i));
    t0 = now();
    for (int i = 0; i < n; ++i) sink = sink + esc.steadySpeed(packV[i & 63]);
    t1 = now();
    std::printf("BENCH esc_steady_speed %.1f\n", ipt * elapsed(t0, t1) / n);

    // --- the whole loop iteration: FlightCore::step, armed and flying (MARG + safety +
    //     thesis controller + thrust + mixer + ESC map + kill)
    FlightCore core;
    FlightInputs in;
    uint32_t tUs = armForBenchmark(core, fs, in);
    int armedOk = core.outputs().safety.mode == FlightMode::Armed ? 1 : 0;
    struct Pass {
        const char* name;
        bool cascaded;
        int magEvery;  // a fresh magnetometer sample every k iterations (0 = never)
    };
    const Pass passes[] = {
        {"flight_core_step_thesis", false, 1},        // worst case: MARG on every iteration
        {"flight_core_step_thesis_mag100hz", false, 5},  // AK8963 at 100 Hz, loop at 500 Hz
        {"flight_core_step_thesis_imu", false, 0},
        {"flight_core_step_cascaded", true, 1},
    };
    for (const Pass& pass : passes) {
        fs.useCascaded = pass.cascaded;
        core.applySettings(fs);
        t0 = now();
        for (int i = 0; i < n; ++i) {
            tUs += 2000;
            in.nowUs = tUs;
            in.lastLinkUs = tUs;
            in.imu.gyro = s.gyro[i & 63];
            in.imu.accel = s.accel[i & 63];
            in.imu.mag = s.mag[i & 63];
            in.imu.magFresh = pass.magEvery > 0 && (i % pass.magEvery) == 0;
            in.batteryV = ditheredPackVolts(static_cast<uint32_t>(i));  // changes every tick
            sink = sink + static_cast<float>(core.step(in).pwmUs[0]);
        }
        t1 = now();
        armedOk &= core.outputs().safety.mode == FlightMode::Armed ? 1 : 0;
        std::printf("BENCH %s %.1f\n", pass.name, ipt * elapsed(t0, t1) / n);
    }
    std::printf("BENCH armed_during_benchmark %d\n", armedOk);
    std::printf("BENCH sizeof_flight_core %u\n", static_cast<unsigned>(sizeof(FlightCore)));
    std::printf("BENCH sizeof_param_table %u\n", static_cast<unsigned>(sizeof(ParamTable)));
    std::printf("BENCH pwm0_last %u\n", static_cast<unsigned>(core.outputs().pwmUs[0]));
    (void)sink;
    return armedOk ? 0 : 2;
}
