// quadlab firmware core: basic types.  Portable C++17, float32 only (the Due's
// Cortex-M3 has no FPU: every double is a slow soft-float call), no heap, no globals.
// Frames: NED world, FRD body; quaternions [w,x,y,z] Hamilton, body -> NED; SI units.
#pragma once

#if __cplusplus < 201703L
#error "quadlab's firmware needs C++17. The Arduino SAM core bundles gcc 4.8.3 (-std=gnu++11): build with a newer arm-none-eabi-gcc, see docs/firmware.md 'Building and flashing'."
#endif

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace quadlab {

/// The one precision typedef of the core (VQF style).  Must stay float on the M3.
using Real = float;

constexpr Real kPi = 3.14159265358979f;
constexpr Real kTwoPi = 6.28318530717959f;
constexpr Real kG0 = 9.80665f;  ///< standard gravity, m/s^2

/// A 3-vector (body or world, see the variable's name).
struct Vec3 {
    Real x;
    Real y;
    Real z;
};

inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
inline Vec3 operator*(Real s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline Real dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline Real norm(Vec3 a) { return sqrtf(dot(a, a)); }

/// The IEEE-754 binary32 bit pattern of v, and back.  (__builtin_memcpy, which GCC and
/// Clang fold into a register move, keeps <cstring> out of the core.)
inline uint32_t floatBits(Real v) {
    static_assert(sizeof(Real) == sizeof(uint32_t), "float32");
    uint32_t u;
    __builtin_memcpy(&u, &v, sizeof u);
    return u;
}
inline Real floatFromBits(uint32_t u) {
    Real v;
    __builtin_memcpy(&v, &u, sizeof v);
    return v;
}

/// False for NaN and +-inf: the exponent bits, ~3 instructions instead of a soft-float
/// subtract and compare (~100 on the M3).
inline bool isFinite(Real v) { return (floatBits(v) & 0x7F800000u) != 0x7F800000u; }
inline bool isFinite(Vec3 v) { return isFinite(v.x) && isFinite(v.y) && isFinite(v.z); }
inline bool isNan(Real v) { return (floatBits(v) & 0x7FFFFFFFu) > 0x7F800000u; }
/// v == 0.0f (either sign), on the bits.
inline bool isZero(Real v) { return (floatBits(v) << 1) == 0u; }

/// Float comparisons done on the bit patterns, with exactly IEEE-754's results (anything
/// compared with NaN is false, -0 == +0).  On the soft-float M3 a `<` between floats is a
/// call into libgcc's __aeabi_fcmp* chain (~60 instructions); these are ~10 inline.
/// orderKey maps every non-NaN float to an int32 ordered the same way (sign-magnitude to
/// two's complement; +0 and -0 both map to 0).
inline int32_t orderKey(Real v) {
    const int32_t i = static_cast<int32_t>(floatBits(v));
    return i >= 0 ? i : INT32_MIN - i;
}
inline bool lessThan(Real a, Real b) { return !isNan(a) && !isNan(b) && orderKey(a) < orderKey(b); }
inline bool lessEqual(Real a, Real b) { return !isNan(a) && !isNan(b) && orderKey(a) <= orderKey(b); }
inline bool greaterThan(Real a, Real b) { return lessThan(b, a); }
inline bool equalTo(Real a, Real b) { return !isNan(a) && !isNan(b) && orderKey(a) == orderKey(b); }
inline bool greaterEqual(Real a, Real b) { return lessEqual(b, a); }

/// 2 v and v / 2, bit-identical to v + v and 0.5f * v: for a normal v whose result stays
/// normal the exponent field moves by one (an integer add), otherwise the float operation.
inline Real twice(Real v) {
    const uint32_t u = floatBits(v);
    return ((u >> 23) & 0xFFu) - 1u < 253u ? floatFromBits(u + (1u << 23)) : v + v;
}
inline Real halve(Real v) {
    const uint32_t u = floatBits(v);
    return ((u >> 23) & 0xFFu) - 2u < 253u ? floatFromBits(u - (1u << 23)) : 0.5f * v;
}

/// a b < 0 on the sign bits: both non-zero, neither NaN, signs differ (the float product
/// would say the same except when it underflows to -0, below 1e-45).
inline bool oppositeSigns(Real a, Real b) {
    return !isNan(a) && !isNan(b) && !isZero(a) && !isZero(b) && ((floatBits(a) ^ floatBits(b)) >> 31) != 0u;
}

/// v < lo ? lo : (v > hi ? hi : v), NaN passed through, as the float expression would.
inline Real clampf(Real v, Real lo, Real hi) { return lessThan(v, lo) ? lo : (greaterThan(v, hi) ? hi : v); }
inline Real signf(Real v) { return greaterThan(v, 0.0f) ? 1.0f : (lessThan(v, 0.0f) ? -1.0f : 0.0f); }

/// Wrap an angle (rad) into (-pi, pi] (docs/algorithms.md, PID yaw error).
/// The common case (|a| <= 3 pi, one turn off) costs two compares and at most one
/// subtraction, the same arithmetic as the general formula there.
inline Real wrapPi(Real a) {
    if (lessEqual(a, kPi) && greaterThan(a, -kPi)) return a;
    if (greaterThan(a, kPi) && lessEqual(a, 3.0f * kPi)) return a - kTwoPi;
    if (lessEqual(a, -kPi) && greaterThan(a, -3.0f * kPi)) return a + kTwoPi;
    return a - kTwoPi * ceilf((a - kPi) / kTwoPi);
}

}  // namespace quadlab
