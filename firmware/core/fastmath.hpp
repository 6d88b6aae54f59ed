// Division, square root, inverse square root, atan2, asin, sin/cos and rounding for a core
// without an FPU.
//
// On the Due's Cortex-M3 every float operation is a soft-float library call (an add ~40
// instructions, a multiply ~30, a divide ~150), and newlib's sqrtf (bit by bit, ~310
// instructions), atan2f (~980) and asinf (~1 090) are built from dozens of them.  The M3
// does have a single-cycle 32x32 -> 64-bit integer multiply, a hardware divide and CLZ, so
// these functions take the float apart, do the arithmetic on the integer mantissa in fixed
// point, and assemble a float again.  Inputs and outputs stay float32; the algorithms that
// call them are unchanged.  Derivations and measured errors: docs/firmware.md "Cortex-M3
// numbers"; the bounds are checked by tests/test_firmware_fastmath.py (through the shim's
// ql_fastmath_run: every float32 mantissa at both exponent parities for the square roots,
// millions of arguments for the others, against float64).
//
//   fastDiv(a, b)    correctly rounded: bit-identical to the IEEE division a / b
//   fastSqrt(x)      correctly rounded: bit-identical to IEEE sqrtf for every x
//   fastInvSqrt(x)   1/sqrt(x) within 0.53 ulp (1.0f / sqrtf(x): up to 1.5 ulp)
//   fastNormalize3/4(v)  v / |v| in place, each component within 0.6 ulp; false (v kept)
//                    exactly when the float32 sum of squares is zero or not finite
//   fastInvNorm4(v)  1 / |v| within 0.55 ulp, 0 where fastNormalize4 would say false
//                    (both bounds on the fixed-point path only: a subnormal component,
//                    the largest |v_i| >= 2^62 or < 2^-60, or components more than 60
//                    binades apart take the float code, fastInvSqrt(n2) v_i, whose error
//                    is the float code's: measured 2.4 ulp per component and 1.8 ulp for
//                    1/|v| while n2 is normal, far more once n2 is subnormal, |v| < 2^-63)
//   fastAtan2(y, x)  within 0.84 ulp, and 0.5 ulp + 1.6e-8 rad, of the exact atan2; the
//                    direct octant (|y| <= |x|, x > 0) keeps a small angle's relative precision
//   fastAsin(s)      atan2(s, sqrt(1 - s^2)): within 1.5 ulp of asin(s)
//   fastSinCos(x)    both within 0.5 ulp + 2.1e-9 for |x| < 2
//   roundHalfUp(v)   floor(v + 1/2), exact
//
// Zeros, subnormals, infinities and NaN take the libm function (or the float division),
// or give the same result it does, so the special-value behaviour is exactly libm's.
#pragma once

#include "types.hpp"

namespace quadlab {

/// a / b; a result that would leave the normal range (and every zero, subnormal, infinite
/// or NaN operand) takes the soft-float division itself.
Real fastDiv(Real a, Real b);
Real fastSqrt(Real x);
Real fastInvSqrt(Real x);
/// v / |v| in place for a 3- or 4-vector, from the integer mantissas (the sum of squares
/// without rounding, 1/sqrt in fixed point, one rounding per component).  False, v left
/// alone, exactly when the float32 v0^2 + v1^2 + ... would be zero or not finite (what
/// the float code `n2 > 0 && isFinite(n2)` tests); subnormal, infinite or NaN components
/// and extreme ranges take that float code (fastInvSqrt(n2) times each component).
bool fastNormalize3(Real v[3]);
bool fastNormalize4(Real v[4]);
inline bool fastNormalize(Vec3& v) {
    Real t[3] = {v.x, v.y, v.z};
    if (!fastNormalize3(t)) {
        return false;
    }
    v = {t[0], t[1], t[2]};
    return true;
}
/// 1 / |v| of a 4-vector the same way; 0 where fastNormalize4 would return false.
Real fastInvNorm4(const Real v[4]);
Real fastAtan2(Real y, Real x);
Real fastAsin(Real s);
/// sin and cos of x at once; |x| < 2 (half-angles of attitudes) in fixed point, within
/// 0.5 ulp + 2.1e-9 (sin keeps its relative precision near 0); libm beyond.
void fastSinCos(Real x, Real& s, Real& c);

/// floor(v + 1/2) for 0 <= v < 2^32, computed exactly on the bits (0 for v < 1/2,
/// negative or NaN; 2^32 - 1 above the range): what static_cast<uint32_t>(v + 0.5f)
/// gives wherever v + 0.5f is exact (e.g. every pulse width in us), without the soft-float
/// add and conversion.
inline uint32_t roundHalfUp(Real v) {
    const uint32_t u = floatBits(v);
    if (u < 0x3F000000u) {
        return 0u;  // +0 <= v < 1/2
    }
    if (u >= 0x4F800000u) {
        return u <= 0x7F800000u ? 0xFFFFFFFFu : 0u;  // v >= 2^32 (+inf included); NaN or negative
    }
    const uint32_t e = u >> 23;  // 126 .. 158
    const uint32_t m = (u & 0x007FFFFFu) | 0x00800000u;
    if (e >= 150u) {
        return m << (e - 150u);  // an integer already
    }
    const uint32_t sh = 150u - e;  // fraction bits, 1 .. 24
    return (m + (1u << (sh - 1u))) >> sh;
}

}  // namespace quadlab
