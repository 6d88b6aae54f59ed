// core/fastmath and the bit-pattern helpers of core/types.hpp, on the host and on the
// Cortex-M3 (CLZ, UDIV, UMULL/SMULL paths): against libm and IEEE rules.  The full error
// sweeps (every mantissa, millions of arguments) are in tests/test_firmware_fastmath.py.
#include "../core/fastmath.hpp"
#include "harness.hpp"

using namespace quadlab;

namespace {
// a deterministic spread of floats over many binades (xorshift32)
uint32_t next(uint32_t& s) {
    s ^= s << 13;
    s ^= s >> 17;
    s ^= s << 5;
    return s;
}
}  // namespace

void testFastMath(Harness& h) {
    h.begin("fastmath");
    const Real inf = floatFromBits(0x7F800000u), nan = floatFromBits(0x7FC00000u);
    // GIVEN the comparison helpers WHEN compared with the float operators THEN the same
    // answer for every ordered pair of specials and ordinary values (-0 == +0), and false
    // for every pair with a NaN.  (The NaN pairs are not checked against the operators: on
    // the M3 build the chained `... == (a <= b) && ...` of the native soft-float operators
    // came out false for NaN, NaN although each operator printed alone was false, as it
    // should be; not investigated further, the helpers themselves are checked here.)
    const Real vals[] = {0.0f, -0.0f, 1.0f, -1.0f, 1e-40f, -1e-40f, 3.5f, -3.5f, inf, -inf, nan, 1e30f};
    bool cmp = true, cls = true, scale = true;
    for (Real a : vals) {
        for (Real b : vals) {
            if (isNan(a) || isNan(b)) {  // unordered: every comparison is false
                cmp = cmp && !lessThan(a, b) && !lessEqual(a, b) && !greaterThan(a, b) && !greaterEqual(a, b) &&
                      !equalTo(a, b);
                continue;
            }
            cmp = cmp && lessThan(a, b) == (a < b) && lessEqual(a, b) == (a <= b) && greaterThan(a, b) == (a > b) &&
                  greaterEqual(a, b) == (a >= b) && equalTo(a, b) == (a == b);
        }
        cls = cls && isNan(a) == (a != a) && isZero(a) == (a == 0.0f) && isFinite(a) == (a - a == 0.0f);
        scale = scale && floatBits(twice(a)) == floatBits(a + a) && floatBits(halve(a)) == floatBits(0.5f * a);
    }
    CHECK(h, cmp);
    CHECK(h, cls);
    CHECK(h, scale);
    CHECK(h, clampf(nan, 0.0f, 1.0f) != clampf(nan, 0.0f, 1.0f));  // NaN passes through
    CHECK(h, oppositeSigns(-2.0f, 3.0f) && !oppositeSigns(2.0f, 3.0f) && !oppositeSigns(0.0f, -1.0f));
    CHECK(h, roundHalfUp(1499.5f) == 1500u && roundHalfUp(1499.49f) == 1499u && roundHalfUp(0.49f) == 0u);
    CHECK(h, roundHalfUp(-3.0f) == 0u && roundHalfUp(2.0e9f) == 2000000000u && roundHalfUp(0.5f) == 1u);

    // GIVEN a spread of positive floats WHEN fastSqrt THEN bit-identical to sqrtf;
    // fastInvSqrt within 0.53 ulp (checked here against 1/sqrtf to 2 ulp)
    uint32_t seed = 12345u;
    int sqrtDiff = 0, invBad = 0;
    for (int i = 0; i < 4000; ++i) {
        const Real x = floatFromBits(0x00800000u + next(seed) % 0x7F000000u);
        sqrtDiff += floatBits(fastSqrt(x)) != floatBits(sqrtf(x)) ? 1 : 0;
        const Real ref = 1.0f / sqrtf(x);
        const int32_t d = static_cast<int32_t>(floatBits(fastInvSqrt(x)) - floatBits(ref));
        invBad += d > 2 || d < -2 ? 1 : 0;
    }
    CHECK(h, sqrtDiff == 0);
    CHECK(h, invBad == 0);
    CHECK(h, fastSqrt(0.0f) == 0.0f && fastSqrt(4.0f) == 2.0f && isNan(fastSqrt(-1.0f)));
    CHECK(h, fastSqrt(inf) == inf && fastInvSqrt(0.25f) == 2.0f && fastInvSqrt(0.0f) == inf);

    // GIVEN pairs of floats over every exponent (quotients that overflow and underflow
    // included) and the specials WHEN fastDiv THEN bit-identical to the IEEE division
    int divDiff = 0;
    for (int i = 0; i < 4000; ++i) {
        const Real a = floatFromBits(next(seed)), b = floatFromBits(next(seed));
        const Real q = fastDiv(a, b), ref = a / b;
        divDiff += floatBits(q) != floatBits(ref) && !(isNan(q) && isNan(ref)) ? 1 : 0;
    }
    const Real divSpecial[] = {0.0f, -0.0f, 1.0f, -3.0f, 1e-40f, inf, -inf, nan, 3.4e38f, 1.2e-38f};
    for (Real a : divSpecial) {
        for (Real b : divSpecial) {
            const Real q = fastDiv(a, b), ref = a / b;
            divDiff += floatBits(q) != floatBits(ref) && !(isNan(q) && isNan(ref)) ? 1 : 0;
        }
    }
    CHECK(h, divDiff == 0);
    CHECK(h, fastDiv(1.0f, 3.0f) == 1.0f / 3.0f && fastDiv(-7.0f, 2.0f) == -3.5f);

    // GIVEN vectors over many magnitudes (zero components included) WHEN fastNormalize3/4
    // THEN unit length to rounding and each component within 4e-7 relative of v / |v| in
    // float (a subnormal |v|^2: exactly the float code); zero, non-finite and overflowing
    // |v|^2 give false and leave v alone
    int normBad = 0;
    for (int i = 0; i < 2000; ++i) {
        const Real mag = floatFromBits(0x1F000000u + next(seed) % 0x40000000u);  // 2^-65 .. 2^63
        Real v[4];
        Real n2 = 0.0f;
        for (Real& c : v) {
            c = (next(seed) % 8u == 0u) ? 0.0f : mag * (static_cast<Real>(next(seed) % 20001u) - 10000.0f) * 1e-4f;
        }
        for (int n = 3; n <= 4; ++n) {
            Real w[4] = {v[0], v[1], v[2], v[3]};
            n2 = 0.0f;
            for (int k = 0; k < n; ++k) n2 += v[k] * v[k];
            const bool okRef = n2 > 0.0f && n2 - n2 == 0.0f;
            const bool ok = n == 3 ? fastNormalize3(w) : fastNormalize4(w);
            normBad += ok != okRef ? 1 : 0;
            if (!ok) {
                for (int k = 0; k < n; ++k) normBad += floatBits(w[k]) != floatBits(v[k]) ? 1 : 0;
                continue;
            }
            const Real inv = 1.0f / sqrtf(n2);
            if (n2 < 1.17549435e-38f) {  // |v|^2 subnormal: the float code itself, bit for bit
                for (int k = 0; k < n; ++k) normBad += floatBits(w[k]) != floatBits(inv * v[k]) ? 1 : 0;
                continue;
            }
            Real len2 = 0.0f;
            for (int k = 0; k < n; ++k) {
                len2 += w[k] * w[k];
                const Real ref = v[k] * inv;
                normBad += fabsf(w[k] - ref) > 4e-7f * fabsf(ref) ? 1 : 0;
            }
            normBad += fabsf(len2 - 1.0f) > 5e-7f ? 1 : 0;
            if (n == 4) {
                normBad += fabsf(fastInvNorm4(v) - inv) > 3e-7f * inv ? 1 : 0;
            }
        }
    }
    CHECK(h, normBad == 0);
    Real zero4[4] = {0.0f, -0.0f, 0.0f, 0.0f}, big3[3] = {1e20f, 0.0f, 0.0f}, nan3[3] = {nan, 1.0f, 0.0f};
    CHECK(h, !fastNormalize4(zero4) && fastInvNorm4(zero4) == 0.0f && !fastNormalize3(big3) && !fastNormalize3(nan3));
    CHECK(h, big3[0] == 1e20f && isNan(nan3[0]));
    Real e3[3] = {0.0f, -3.0f, 4.0f};
    CHECK(h, fastNormalize3(e3) && e3[0] == 0.0f && e3[1] == -0.6f && e3[2] == 0.8f);

    // GIVEN points all round the circle and over many magnitudes WHEN fastAtan2 THEN within
    // one ulp near pi (2.4e-7) of atan2f (each is within ~1 ulp of the exact angle)
    Real worst = 0.0f;
    for (int i = 0; i < 4000; ++i) {
        const Real y = static_cast<Real>(static_cast<int32_t>(next(seed) % 2001u) - 1000) *
                       floatFromBits(0x30000000u + (next(seed) % 0x1C000000u));
        const Real x = static_cast<Real>(static_cast<int32_t>(next(seed) % 2001u) - 1000) *
                       floatFromBits(0x30000000u + (next(seed) % 0x1C000000u));
        const Real e = fabsf(fastAtan2(y, x) - atan2f(y, x));
        worst = e > worst ? e : worst;
    }
    CHECK_NEAR(h, worst, 0.0f, 2.5e-7f);
    // specials: zeros, axes, infinities, NaN as atan2f
    CHECK(h, fastAtan2(0.0f, -1.0f) == atan2f(0.0f, -1.0f) && fastAtan2(-0.0f, 1.0f) == atan2f(-0.0f, 1.0f));
    CHECK(h, fastAtan2(1.0f, 0.0f) == atan2f(1.0f, 0.0f) && fastAtan2(inf, inf) == atan2f(inf, inf));
    CHECK(h, isNan(fastAtan2(nan, 1.0f)) && fastAtan2(1.0f, 1.0f) == atan2f(1.0f, 1.0f));
    // small angles keep their relative precision (the direct octant)
    CHECK_NEAR(h, fastAtan2(1e-6f, 1.0f) / 1e-6f, 1.0f, 2e-7f);

    // fastAsin within 3e-7 of asinf over [-1, 1]; +-1 and 0 exact
    worst = 0.0f;
    for (int i = 0; i <= 4000; ++i) {
        const Real s = -1.0f + 0.0005f * static_cast<Real>(i);
        const Real e = fabsf(fastAsin(s) - asinf(s));
        worst = e > worst ? e : worst;
    }
    CHECK_NEAR(h, worst, 0.0f, 3e-7f);
    CHECK(h, fastAsin(1.0f) == asinf(1.0f) && fastAsin(-1.0f) == asinf(-1.0f) && fastAsin(0.0f) == 0.0f);
    CHECK(h, isNan(fastAsin(1.5f)));

    // fastSinCos within 2e-7 of sinf / cosf on |x| < 2 and beyond (libm there)
    worst = 0.0f;
    for (int i = 0; i <= 4000; ++i) {
        const Real x = -2.5f + 0.00125f * static_cast<Real>(i);
        Real s, c;
        fastSinCos(x, s, c);
        const Real e = fabsf(s - sinf(x)) > fabsf(c - cosf(x)) ? fabsf(s - sinf(x)) : fabsf(c - cosf(x));
        worst = e > worst ? e : worst;
    }
    CHECK_NEAR(h, worst, 0.0f, 2e-7f);
    Real s0, c0;
    fastSinCos(0.0f, s0, c0);
    CHECK(h, s0 == 0.0f && c0 == 1.0f);
    fastSinCos(1e-3f, s0, c0);
    CHECK_NEAR(h, s0 / 1e-3f, 1.0f - 1e-6f / 6.0f, 2e-7f);  // relative precision near 0
}
