#include <cstdio>

#include "harness.hpp"

void testQuat(Harness& h);
void testMadgwick(Harness& h);
void testPid(Harness& h);
void testMixer(Harness& h);
void testEsc(Harness& h);
void testControl(Harness& h);
void testSafety(Harness& h);
void testParams(Harness& h);
void testRadio(Harness& h);
void testScheduler(Harness& h);
void testFlightCore(Harness& h);
void testNmeaRemapPilot(Harness& h);
void testFastMath(Harness& h);

int main() {
    Harness h;
    testQuat(h);
    testMadgwick(h);
    testPid(h);
    testMixer(h);
    testEsc(h);
    testControl(h);
    testSafety(h);
    testParams(h);
    testRadio(h);
    testScheduler(h);
    testFlightCore(h);
    testNmeaRemapPilot(h);
    testFastMath(h);
#ifdef QUADLAB_FORCE_FAILURE
    h.begin("forced");
    CHECK(h, 1 + 1 == 3);  // this build must exit non-zero (tests the exit-status path)
#endif
    std::printf("core tests: %d checks, %d failures\n", h.checks, h.failures);
    return h.failures == 0 ? 0 : 1;
}
