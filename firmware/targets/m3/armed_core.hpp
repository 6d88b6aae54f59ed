// The armed, flying FlightCore that the M3 benchmark (bench.cpp) and the profiling driver
// (profile.cpp) both measure: calibrated IMU, link up, armed at low throttle, then
// throttle 0.45 and a non-zero attitude setpoint (libm's sin/cos take a shortcut at 0).
#pragma once

#include <cstdint>

#include "../../core/flight_core.hpp"

namespace quadlab {

// Initialises `core` with `fs`, arms it, sets the pilot's flying command in `in`; returns
// the time stamp (µs) of the last step (the caller goes on in 2000 µs increments).
inline uint32_t armForBenchmark(FlightCore& core, const FlightCoreSettings& fs, FlightInputs& in) {
    core.init(fs);
    ImuCalibrationResult cal;
    cal.valid = true;
    core.setImuCalibration(cal);
    in.dt = 0.002f;
    in.everLink = true;
    in.batteryV = 15.6f;
    in.imu.valid = true;
    in.imu.accel = {0.0f, 0.0f, -kG0};
    uint32_t tUs = 1000;
    for (int i = 0; i < 5; ++i) {  // arm
        tUs += 2000;
        in.nowUs = tUs;
        in.lastLinkUs = tUs;
        in.pilot.armRequest = i == 2;
        core.step(in);
    }
    in.pilot.armRequest = false;
    in.pilot.throttle = 0.45f;
    in.pilot.euler = {0.1f, -0.05f, 0.3f};
    return tUs;
}

}  // namespace quadlab
