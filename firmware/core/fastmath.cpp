#include "fastmath.hpp"

namespace quadlab {

namespace {

constexpr uint32_t kMantMask = 0x007FFFFFu;
constexpr uint32_t kImplicit = 0x00800000u;

// True unless u is the bit pattern of a positive normal float (zero, subnormal, negative,
// inf and NaN all wrap to >= 0x7F000000 under the unsigned subtraction).
inline bool notPositiveNormal(uint32_t u) { return u - 0x00800000u >= 0x7F000000u; }

// Seeds for 1/sqrt(v), v in [i/4, (i+1)/4), i = 4..15, Q31: the constant
// 2 / (sqrt(i/4) + sqrt((i+1)/4)), which minimises the worst relative error on its
// interval (5.6 % on [1, 1.25), less above), rounded down.
constexpr uint32_t kRsqrtSeed[12] = {2027808485u, 1833279004u, 1685874034u, 1569173291u,
                                     1473799776u, 1393954486u, 1325831752u, 1266816278u,
                                     1215043330u, 1169142593u, 1128081401u, 1091064748u};

struct RsqrtParts {
    uint32_t a;  ///< mantissa v = a / 2^30 in [1, 4)
    uint32_t r;  ///< 2^31 / sqrt(v), from below
    int32_t h;   ///< x = v 4^h
};

// 2^31 / sqrt(v) for v = a / 2^30 in [1, 4) (a in [2^30, 2^32)), by three Newton steps
// r <- r (3 - v r^2) / 2 from the seed: relative error 5.6 % -> 4.7e-3 -> 3.3e-5 -> 1.6e-9,
// plus ~2e-9 of fixed-point truncation (every step truncates, so r stays below
// 1/sqrt(v) <= 1 and 2^31 r fits 32 bits).
inline uint32_t rsqrtQ31(uint32_t a) {
    uint32_t r = kRsqrtSeed[(a >> 28) - 4u];
    for (int k = 0; k < 3; ++k) {
        const uint32_t r2 = static_cast<uint32_t>((static_cast<uint64_t>(r) * r) >> 31);    // r^2, Q31
        const uint32_t vr2 = static_cast<uint32_t>((static_cast<uint64_t>(a) * r2) >> 31);  // v r^2, Q30
        r = static_cast<uint32_t>((static_cast<uint64_t>(r) * (0xC0000000u - vr2)) >> 31);  // (3 - v r^2) r / 2
    }
    return r;
}

// A positive normal x (bit pattern u) as v 4^h, and 1/sqrt(v) (rsqrtQ31).
inline RsqrtParts rsqrtParts(uint32_t u) {
    const int32_t e = static_cast<int32_t>(u >> 23) - 127;
    const uint32_t odd = static_cast<uint32_t>(e) & 1u;
    RsqrtParts o;
    o.h = (e - static_cast<int32_t>(odd)) / 2;
    o.a = ((u & kMantMask) | kImplicit) << (7u + odd);
    o.r = rsqrtQ31(o.a);
    return o;
}

// atan(t) ~ t P(t^2) on [0, 1], P's coefficients in Q30 (t, t^3, ..., t^19).  Fitted for
// this file by iteratively reweighted least squares towards the minimax polynomial of the
// absolute error: 9e-10 rad with exact arithmetic, 5e-9 rad with the Q30 evaluation below.
constexpr int32_t kAtanPoly[10] = {1073741803, -357912299, 214710105, -152978387, 116801732,
                                   -88194567,  59085928,   -30591693, 10272829,   -1620597};
constexpr uint32_t kPiQ29 = 1686629713u;     // pi 2^29, rounded
constexpr uint32_t kHalfPiQ29 = 843314857u;  // pi/2 2^29, rounded

// sin(r) ~ r S(r^2), cos(r) ~ C(r^2) on |r| <= pi/4, Q30, fitted like kAtanPoly: 1.2e-9 and
// 5e-11 with exact arithmetic, ~2e-9 with the Q30 evaluation.
constexpr int32_t kSinPoly[4] = {1073741809, -178956649, 8945971, -208973};
constexpr int32_t kCosPoly[5] = {1073741824, -536870908, 44739189, -1491064, 26178};
constexpr int32_t kHalfPiQ30 = 1686629713;  // pi/2 2^30, rounded

// a b / 2^30 rounded (Q30 product); one SMULL and three instructions on the M3
inline int32_t mulQ30(int32_t a, int32_t b) {
    return static_cast<int32_t>((static_cast<int64_t>(a) * b + (int64_t{1} << 29)) >> 30);
}

// v 2^-k as a float, rounded to nearest (ties up), v > 0; the result must be normal.
inline Real floatFromFixed(uint32_t v, int32_t k) {
    const int32_t lz = __builtin_clz(v);
    const uint32_t n = v << lz;  // leading one at bit 31
    const uint32_t mant = (n >> 8) + ((n >> 7) & 1u);  // 24 significant bits, [2^23, 2^24]
    // value (n / 2^31) 2^(31 - k - lz): biased exponent 158 - k - lz; adding mant (with its
    // leading one, or a rounding carry to 2^24) to (exponent - 1) << 23 assembles the float
    return floatFromBits((static_cast<uint32_t>(157 - k - lz) << 23) + mant);
}

// v 2^-30 as a float, v a signed Q30 value (0 gives +0)
inline Real floatFromQ30(int32_t v) {
    if (v == 0) {
        return 0.0f;
    }
    const Real m = floatFromFixed(static_cast<uint32_t>(v < 0 ? -v : v), 30);
    return v < 0 ? -m : m;
}

}  // namespace

Real fastDiv(Real a, Real b) {
    const uint32_t ua = floatBits(a), ub = floatBits(b);
    const uint32_t ea = (ua >> 23) & 0xFFu, eb = (ub >> 23) & 0xFFu;
    if (ea - 1u >= 254u || eb - 1u >= 254u) {
        return a / b;  // a zero, subnormal, infinite or NaN operand
    }
    // a / b = (ma / mb) 2^(ea - eb), mantissas with the implicit one in [2^23, 2^24);
    // scaled so that the ratio is in [1, 2): biased exponent e of the quotient
    uint32_t ma = (ua & kMantMask) | kImplicit;
    const uint32_t mb = (ub & kMantMask) | kImplicit;
    int32_t e = static_cast<int32_t>(ea) - static_cast<int32_t>(eb) + 127;
    if (ma < mb) {
        ma <<= 1;  // < 2^25
        --e;
    }
    if (e < 1 || e > 253) {
        return a / b;  // the quotient underflows or (after rounding, perhaps) overflows
    }
    // q = floor(ma / mb 2^24), the 1 before the point and 24 bits after it, by long
    // division on the hardware divider, 8 bits at a time: the remainder stays below
    // mb < 2^24, so rem << 8 fits 32 bits
    uint32_t q = 1u;
    uint32_t rem = ma - mb;
    for (int k = 0; k < 3; ++k) {
        rem <<= 8;
        const uint32_t d = rem / mb;
        rem -= d * mb;
        q = (q << 8) | d;
    }
    // q in [2^24, 2^25): 24 significant bits and the rounding bit.  Round half up is round
    // to nearest here: a quotient of two 24-bit mantissas is never exactly half-way between
    // two floats (ma 2^k = (odd 25-bit) mb would make mb's odd part divide ma's, and the
    // quotient fit 24 bits), so the bits below never matter for the direction.
    const uint32_t mant = (q + 1u) >> 1;  // [2^23, 2^24]; 2^24 carries into the exponent
    const uint32_t sign = (ua ^ ub) & 0x80000000u;
    return floatFromBits(sign | ((static_cast<uint32_t>(e - 1) << 23) + mant));
}

Real fastSqrt(Real x) {
    const uint32_t u = floatBits(x);
    if ((u << 1) == 0u) {
        return x;  // +-0
    }
    if (notPositiveNormal(u)) {
        return sqrtf(x);
    }
    const RsqrtParts p = rsqrtParts(u);
    // sqrt(v) 2^23 = v (1/sqrt v) 2^23, then made exact: s = floor(sqrt(n)) for n = v 2^46
    // (an integer), rounded up when n - s^2 > s (n >= (s + 1/2)^2; a tie cannot happen)
    uint32_t s = static_cast<uint32_t>((static_cast<uint64_t>(p.a) * p.r) >> 38);
    const int64_t n = static_cast<int64_t>(static_cast<uint64_t>(p.a) << 16);
    int64_t rem = n - static_cast<int64_t>(static_cast<uint64_t>(s) * s);
    while (rem < 0) {
        --s;
        rem += 2 * static_cast<int64_t>(s) + 1;
    }
    while (rem > 2 * static_cast<int64_t>(s)) {
        rem -= 2 * static_cast<int64_t>(s) + 1;
        ++s;
    }
    if (rem > static_cast<int64_t>(s)) {
        ++s;
    }
    // sqrt(x) = (s / 2^23) 2^h, s in [2^23, 2^24] (2^24: the carry bumps the exponent)
    return floatFromBits((static_cast<uint32_t>(p.h + 126) << 23) + s);
}

Real fastInvSqrt(Real x) {
    const uint32_t u = floatBits(x);
    if (notPositiveNormal(u)) {
        return 1.0f / sqrtf(x);
    }
    const RsqrtParts p = rsqrtParts(u);
    // 1/sqrt(x) = (r / 2^31) 2^-h with r / 2^31 in (1/2, 1): round r to 24 bits
    const uint32_t mant = (p.r + 64u) >> 7;  // [2^23, 2^24]
    return floatFromBits((static_cast<uint32_t>(125 - p.h) << 23) + mant);
}

namespace {

// The float32 code the fixed-point normalisation stands for, used where it does not apply:
// n2 = v0^2 + v1^2 + ... (left to right), false unless 0 < n2 < inf, then v_i = inv v_i.
__attribute__((noinline)) bool normalizeFloat(Real* v, int n, Real* invNorm) {  // the cold path
    Real n2 = v[0] * v[0];
    for (int i = 1; i < n; ++i) {
        n2 += v[i] * v[i];
    }
    if (floatBits(n2) - 1u >= 0x7F7FFFFFu) {  // not 0 < n2 < inf: +0, inf or NaN
        return false;
    }
    const Real inv = fastInvSqrt(n2);
    for (int i = 0; i < n; ++i) {
        v[i] = inv * v[i];
    }
    if (invNorm != nullptr) {
        *invNorm = inv;
    }
    return true;
}

// v / |v| (scale = true) and/or 1/|v| (invNorm != nullptr), n = 3 or 4, on the integer
// mantissas.  With biased exponents e_i and mantissas m_i (implicit one, [2^23, 2^24)),
// emax the largest exponent and d_i = emax - e_i:
//   |v|^2 = 2^(2 (emax - 150) - 14) S,  S = sum (m_i 2^7 >> d_i)^2  in [2^60, 2^64)
// (each term below 2^62; the shift truncates only terms 2^-32 of the largest or smaller:
// S is exact to 2^-36).  S 4^k with k = [S < 2^62] puts the top 32 bits a in [2^30, 2^32),
// i.e. v = a / 2^30 in [1, 4) and |v| = sqrt(v) 2^(emax - 126 - k); with r = 2^31 / sqrt(v)
// (rsqrtQ31), 1/|v| = (r / 2^31) 2^-(emax - 126 - k) and
//   v_i / |v| = m_i r 2^(e_i - emax + k - 55),
// a 24 x 32-bit product rounded once to 24 bits.
// The fast path needs every component normal or zero, one non-zero, |v_i| < 2^62 and
// >= 2^-60 for the largest (so the float32 n2 would be normal and finite: the same answer
// as normalizeFloat's test), and the smallest non-zero within 2^-60 of the largest (its
// quotient stays a normal float); anything else takes normalizeFloat.
// n is a template parameter so that GCC unrolls the three loops (~40 instructions a call
// less than loops over a run-time n); one body per n (noinline), the float code out of line.
template <int n>
__attribute__((noinline)) bool normalizeFixed(Real* v, bool scale, Real* invNorm) {
    uint32_t u[n];
    uint32_t emax = 0u;
    bool special = false;
#pragma GCC unroll 4
    for (int i = 0; i < n; ++i) {
        u[i] = floatBits(v[i]) & 0x7FFFFFFFu;
        special = special || (u[i] - 1u < kMantMask) || u[i] >= 0x7F800000u;  // subnormal, inf, NaN
        const uint32_t e = u[i] >> 23;
        emax = e > emax ? e : emax;
    }
    if (special || emax - 67u > 188u - 67u) {
        return normalizeFloat(v, n, invNorm);  // |v|'s largest component outside [2^-60, 2^62)
    }
    uint64_t sum = 0u;
#pragma GCC unroll 4
    for (int i = 0; i < n; ++i) {
        const uint32_t e = u[i] >> 23;
        if (e == 0u) {
            continue;  // a zero
        }
        const uint32_t d = emax - e;
        if (d > 60u) {
            return normalizeFloat(v, n, invNorm);
        }
        const uint32_t m = ((u[i] & kMantMask) | kImplicit) << 7;  // [2^30, 2^31)
        const uint32_t ms = d < 32u ? m >> d : 0u;
        sum += static_cast<uint64_t>(ms) * ms;
    }
    const uint32_t k = sum < (uint64_t{1} << 62) ? 1u : 0u;
    const uint32_t a = static_cast<uint32_t>((sum << (2u * k)) >> 32);
    const uint32_t r = rsqrtQ31(a);
    const int32_t h = static_cast<int32_t>(emax) - 126 - static_cast<int32_t>(k);  // |v| = sqrt(v) 2^h
    if (invNorm != nullptr) {
        // (r / 2^31) 2^-h with r / 2^31 in (1/2, 1]: r rounded to 24 bits, as fastInvSqrt
        *invNorm = floatFromBits((static_cast<uint32_t>(125 - h) << 23) + ((r + 64u) >> 7));
    }
    if (scale) {
#pragma GCC unroll 4
        for (int i = 0; i < n; ++i) {
            const uint32_t e = u[i] >> 23;
            if (e == 0u) {
                continue;  // +-0 / |v| = +-0
            }
            const uint64_t p = static_cast<uint64_t>((u[i] & kMantMask) | kImplicit) * r;  // [2^53, 2^55)
            // (p / 2^24) 2^-(31 + emax - e - k): floatFromFixed rounds the 30-31 bits to 24
            const Real q = floatFromFixed(static_cast<uint32_t>(p >> 24),
                                          31 + static_cast<int32_t>(emax - e) - static_cast<int32_t>(k));
            v[i] = (floatBits(v[i]) >> 31) != 0u ? -q : q;
        }
    }
    return true;
}

}  // namespace

bool fastNormalize3(Real v[3]) { return normalizeFixed<3>(v, true, nullptr); }

bool fastNormalize4(Real v[4]) { return normalizeFixed<4>(v, true, nullptr); }

Real fastInvNorm4(const Real v[4]) {
    Real w[4] = {v[0], v[1], v[2], v[3]};
    Real inv = 0.0f;
    return normalizeFixed<4>(w, false, &inv) ? inv : 0.0f;
}

Real fastAtan2(Real y, Real x) {
    const uint32_t uy = floatBits(y), ux = floatBits(x);
    const uint32_t ay = uy & 0x7FFFFFFFu, ax = ux & 0x7FFFFFFFu;
    if ((ay >> 23) - 1u >= 254u || (ax >> 23) - 1u >= 254u) {
        return atan2f(y, x);  // a zero, subnormal, infinite or NaN argument
    }
    // the octant: t = min / max of |y|, |x| in (0, 1]
    const bool swap = ay > ax;  // |y| > |x|: atan2 = pi/2 - atan(|x| / |y|)
    const uint32_t num = swap ? ax : ay, den = swap ? ay : ax;
    const uint32_t mNum = (num & kMantMask) | kImplicit, mDen = (den & kMantMask) | kImplicit;
    const uint32_t sh = (den >> 23) - (num >> 23);  // t = (mNum / mDen) 2^-sh
    if (sh > 60u) {
        return atan2f(y, x);  // t < 2^-60: leave the tiny angles to libm
    }
    // q = floor(mNum / mDen 2^30), Q30 in (2^29, 2^31): long division on the hardware
    // divider, 8 bits at a time (the remainder stays below mDen < 2^24, so rem << 8 fits)
    uint32_t q = mNum / mDen;  // 0 or 1
    uint32_t rem = mNum - q * mDen;
    for (int k = 0; k < 3; ++k) {
        rem <<= 8;
        const uint32_t d = rem / mDen;
        rem -= d * mDen;
        q = (q << 8) | d;
    }
    q = (q << 6) | ((rem << 6) / mDen);
    // atan(t) = t P(t^2), Horner in Q30 with rounding
    const uint32_t t = sh < 31u ? q >> sh : 0u;  // Q30, <= 2^30
    const int32_t z = mulQ30(static_cast<int32_t>(t), static_cast<int32_t>(t));  // t^2
    int32_t p = kAtanPoly[9];
    // unrolled: as a loop GCC hoists z's sign extension and loses the SMULL (~2x slower)
#pragma GCC unroll 9
    for (int k = 8; k >= 0; --k) {
        p = kAtanPoly[k] + mulQ30(p, z);
    }
    // atan(t) 2^(30 + sh) = q P: kept with its own exponent, so that a small angle keeps its
    // relative precision (P is in [pi/4, 1], positive)
    const uint32_t a = static_cast<uint32_t>((static_cast<uint64_t>(q) * static_cast<uint32_t>(p) + (1u << 29)) >> 30);
    const bool xNeg = (ux >> 31) != 0u;
    Real r;
    if (!swap && !xNeg) {
        r = floatFromFixed(a, 30 + static_cast<int32_t>(sh));
    } else {
        uint32_t ang = sh < 31u ? ((a >> sh) + 1u) >> 1 : 0u;  // atan(t), Q29
        if (swap) {
            ang = kHalfPiQ29 - ang;  // >= pi/4
        }
        if (xNeg) {
            ang = kPiQ29 - ang;  // >= pi/2
        }
        r = floatFromFixed(ang, 29);
    }
    return (uy >> 31) != 0u ? -r : r;
}

void fastSinCos(Real x, Real& s, Real& c) {
    const uint32_t u = floatBits(x);
    const uint32_t ax = u & 0x7FFFFFFFu;
    const uint32_t e = ax >> 23;
    if (e < 107u || e > 127u) {  // |x| < 2^-20 or |x| >= 2 (or not finite): libm
        s = sinf(x);
        c = cosf(x);
        return;
    }
    // |x| 2^30 (< 2^31), and one quadrant step: |x| = k pi/2 + r, k in {0, 1}, |r| <= pi/4
    const uint32_t m = (ax & kMantMask) | kImplicit;
    const int32_t xq = static_cast<int32_t>(e >= 120u ? m << (e - 120u) : (m + (1u << (119u - e))) >> (120u - e));
    const bool k1 = xq > kHalfPiQ30 / 2;
    const int32_t r = k1 ? xq - kHalfPiQ30 : xq;
    const int32_t z = mulQ30(r, r);
    int32_t sp = kSinPoly[3];
#pragma GCC unroll 3
    for (int i = 2; i >= 0; --i) {
        sp = kSinPoly[i] + mulQ30(sp, z);
    }
    int32_t cp = kCosPoly[4];
#pragma GCC unroll 4
    for (int i = 3; i >= 0; --i) {
        cp = kCosPoly[i] + mulQ30(cp, z);
    }
    Real sinAbs, cosAbs;  // of |x|
    if (k1) {
        sinAbs = floatFromQ30(cp);                   // sin(pi/2 + r) = cos r
        cosAbs = -floatFromQ30(mulQ30(r, sp));      // cos(pi/2 + r) = -sin r
    } else {
        // sin |x| = |x| S: the float's own mantissa times S keeps the relative precision
        const uint32_t prod = static_cast<uint32_t>((static_cast<uint64_t>(m) * static_cast<uint32_t>(sp)) >> 24);
        sinAbs = floatFromFixed(prod, 156 - static_cast<int32_t>(e));
        cosAbs = floatFromQ30(cp);
    }
    s = (u >> 31) != 0u ? -sinAbs : sinAbs;
    c = cosAbs;
}

Real fastAsin(Real s) {
    if ((floatBits(s) & 0x7FFFFFFFu) > 0x3F800000u) {
        return asinf(s);  // |s| > 1 or NaN: libm's NaN
    }
    // asin s = atan2(s, c), c = sqrt(1 - s^2): for |s| < 1/2 as 1 - s s (two roundings),
    // above as (1 - s)(1 + s), where 1 - s is exact and 1 - s^2 would cancel
    const Real c2 = lessThan(fabsf(s), 0.5f) ? 1.0f - s * s : (1.0f - s) * (1.0f + s);
    return fastAtan2(s, fastSqrt(c2));
}

}  // namespace quadlab
