"""Error bounds of the firmware's fixed-point math (``firmware/core/fastmath``), measured
here and stated in ``docs/firmware.md`` ("Cortex-M3 numbers").

The division is compared bit for bit with NumPy's (IEEE) float32 division over every
exponent pair.  The square roots are swept over every float32 mantissa at an even and an odd exponent (all
that the algorithm sees: the exponent only shifts the result); atan2, asin and sin/cos over
millions of seeded arguments against NumPy's float64 functions.  An ulp is that of the
float32 result.
"""

from __future__ import annotations

import fwbuild as fw  # firmware/tools, on sys.path from conftest.py
import numpy as np
import pytest

pytestmark = [
    pytest.mark.firmware,
    pytest.mark.skipif(bool(fw.have("g++", "make")), reason="needs g++ and make"),
]

SQRT, INV_SQRT, ATAN2, ASIN, SIN, COS, DIV = range(7)


@pytest.fixture(scope="module")
def lib():
    return fw.load_shim()


def _run(lib, fn, a, b=None):
    a = fw.f32(a)
    b = a if b is None else fw.f32(b)
    out = np.zeros_like(a)
    lib.ql_fastmath_run(fn, a.size, fw.ptr(a), fw.ptr(b), fw.ptr(out))
    return out


def _ulp(ref):
    v = np.abs(np.asarray(ref, dtype=np.float32))
    return (np.nextafter(v, np.float32(np.inf)) - v).astype(np.float64)


@pytest.mark.parametrize("biased_exponent", [127, 128])
def test_sqrt_is_correctly_rounded_and_inv_sqrt_within_053_ulp(lib, biased_exponent):
    x = ((np.uint32(biased_exponent) << 23) | np.arange(2**23, dtype=np.uint32)).view(np.float32)
    s = _run(lib, SQRT, x)
    # IEEE sqrt is correctly rounded; so is NumPy's float32 sqrt: bit for bit
    assert np.array_equal(s.view(np.uint32), np.sqrt(x).view(np.uint32))
    ref = 1.0 / np.sqrt(x.astype(np.float64))
    err = np.abs(_run(lib, INV_SQRT, x) - ref) / _ulp(ref)
    assert err.max() < 0.53, err.max()  # measured 0.511 / 0.523 (1/sqrtf: up to 1.5 ulp)


def test_sqrt_specials(lib):
    x = np.float32([0.0, -0.0, np.inf, -1.0, np.nan, 1e-40, 4.0])
    s = _run(lib, SQRT, x)
    with np.errstate(invalid="ignore"):
        ref = np.sqrt(x)
    np.testing.assert_array_equal(s[:3], ref[:3])
    assert np.isnan(s[3]) and np.isnan(s[4])  # libm's NaN (its payload may differ)
    np.testing.assert_array_equal(s[5:], ref[5:])


def test_atan2_within_085_ulp(lib):
    rng = np.random.default_rng(0)
    n = 2_000_000
    y = np.r_[rng.uniform(-1, 1, n), rng.normal(size=n) * 10.0 ** rng.uniform(-8, 8, n)]
    x = np.r_[rng.uniform(-1, 1, n), rng.normal(size=n) * 10.0 ** rng.uniform(-8, 8, n)]
    y, x = y.astype(np.float32), x.astype(np.float32)
    r = _run(lib, ATAN2, y, x).astype(np.float64)
    ref = np.arctan2(y.astype(np.float64), x.astype(np.float64))
    d = np.abs(r - ref)
    assert (d / _ulp(ref)).max() < 0.85  # measured 0.84
    assert (d - 0.5 * _ulp(ref)).max() < 2e-8  # rounding + 1.6e-8 rad (Q29 and pi/2 rounding)


def test_atan2_specials_are_libm(lib):
    y = np.float32([0.0, -0.0, 0.0, -0.0, 1.0, -1.0, np.inf, np.nan, 1.0])
    x = np.float32([1.0, 1.0, -1.0, -1.0, 0.0, 0.0, np.inf, 1.0, np.nan])
    r = _run(lib, ATAN2, y, x)
    np.testing.assert_array_equal(r, np.arctan2(y, x))


def test_asin_within_15_ulp(lib):
    rng = np.random.default_rng(1)
    s = np.r_[
        rng.uniform(-1, 1, 2_000_000), 1 - rng.uniform(0, 1e-3, 500_000), [1.0, -1.0, 0.0, 0.5]
    ].astype(np.float32)
    r = _run(lib, ASIN, s).astype(np.float64)
    ref = np.arcsin(s.astype(np.float64))
    assert (np.abs(r - ref) / _ulp(ref)).max() < 1.5  # measured 1.45
    assert np.isnan(_run(lib, ASIN, [1.5])[0])


@pytest.mark.parametrize("fn,f", [(SIN, np.sin), (COS, np.cos)])
def test_sincos_within_half_ulp_plus_25e9(lib, fn, f):
    rng = np.random.default_rng(2)
    x = np.r_[rng.uniform(-2.2, 2.2, 2_000_000), 10.0 ** rng.uniform(-8, 0, 200_000)]
    x = x.astype(np.float32)
    r = _run(lib, fn, x).astype(np.float64)
    ref = f(x.astype(np.float64))
    d = np.abs(r - ref) - 0.5 * _ulp(ref)
    assert d.max() < 2.5e-9  # measured 1.8e-9 (sin), 2.1e-9 (cos)


def test_div_is_correctly_rounded(lib):
    """fastDiv is bit-identical to IEEE float32 division: every mantissa of the numerator
    against seeded denominators (each has 2^23 mantissas, the exponent only shifts the
    quotient), random bit patterns over every exponent (overflow and underflow take the
    float division), and the specials."""
    rng = np.random.default_rng(3)
    n = 2**23
    every = ((np.uint32(127) << 23) | np.arange(n, dtype=np.uint32)).view(np.float32)
    seeded = ((np.uint32(127) << 23) | rng.integers(0, 2**23, n, dtype=np.uint32)).view(np.float32)
    bits_a, bits_b = rng.integers(0, 2**32, (2, 4_000_000), dtype=np.uint64).astype(np.uint32)
    sp = np.float32([0.0, -0.0, 1.0, -3.0, 1e-40, np.inf, -np.inf, np.nan, 3.4e38, 1.2e-38, 2.0**-126])
    sa, sb = np.meshgrid(sp, sp)
    a = np.r_[every, seeded, bits_a.view(np.float32), sa.ravel()].astype(np.float32)
    b = np.r_[seeded, every, bits_b.view(np.float32), sb.ravel()].astype(np.float32)
    r = _run(lib, DIV, a, b)
    with np.errstate(all="ignore"):
        ref = a / b
    nan = np.isnan(ref)
    assert np.array_equal(np.isnan(r), nan)
    assert np.array_equal(r[~nan].view(np.uint32), ref[~nan].view(np.uint32))


def _norm_cases(rng, n):
    """Vectors for the normalisation: a common scale over 30 decades, components of
    independent scales (exponents up to ~50 bits apart, some exactly zero), and specials."""
    m = 1_000_000
    common = rng.normal(size=(m, n)) * 10.0 ** rng.uniform(-15, 15, (m, 1))
    spread = rng.normal(size=(m, n)) * 10.0 ** rng.uniform(-8, 8, (m, n))
    spread[rng.random((m, n)) < 0.1] = 0.0
    special = [
        [0.0] * n,
        [-0.0] + [0.0] * (n - 1),
        [1e-40] + [0.0] * (n - 1),  # subnormal
        [1e-40, 1.0] + [0.0] * (n - 2),
        [np.inf, 1.0] + [0.0] * (n - 2),
        [np.nan, 1.0] + [0.0] * (n - 2),
        [1e20, 1.0] + [0.0] * (n - 2),  # |v|^2 overflows float32: false
        [3e18, -2e18] + [1e18] * (n - 2),  # near the top of the fixed-point range
        [1e-25, 1e-26] + [0.0] * (n - 2),  # |v|^2 underflows to 0: false
        [1e-20, 0.0] + [0.0] * (n - 2),  # |v|^2 subnormal: the float code
        [1.0, 2.0**-70] + [0.0] * (n - 2),  # components 70 binades apart
        [-1.0, 0.0] + [0.0] * (n - 2),
    ]
    return np.r_[common, spread, special].astype(np.float32)


@pytest.mark.parametrize("n", [3, 4])
def test_normalize_within_06_ulp_and_ok_as_the_float_code(lib, n):
    """fastNormalize3/4 against float64: each component within 0.6 ulp where the
    fixed-point path applies, fastInvNorm4 within 0.55 ulp; elsewhere exactly the float
    code (fastInvSqrt of the float32 sum of squares, times each component); the return value
    is exactly the float code's `0 < n2 < inf`, and a false leaves v alone."""
    v = _norm_cases(np.random.default_rng(4 + n), n)
    count = v.shape[0]
    out = np.zeros_like(v)
    inv = np.zeros(count, np.float32)
    ok = np.zeros(count, np.uint8)
    lib.ql_fastnorm_run(n, count, fw.ptr(v), fw.ptr(out), fw.ptr(inv), fw.ptr(ok))
    with np.errstate(all="ignore"):
        n2 = v[:, 0] * v[:, 0]
        for k in range(1, n):
            n2 = n2 + v[:, k] * v[:, k]  # float32, left to right, as the float code
    ok_ref = (n2 > 0) & np.isfinite(n2)
    assert np.array_equal(ok.astype(bool), ok_ref)
    assert np.array_equal(out[~ok_ref].view(np.uint32), v[~ok_ref].view(np.uint32))
    a = np.abs(v.astype(np.float64))
    e = np.where(a > 0, np.floor(np.log2(np.where(a > 0, a, 1.0))), -np.inf)
    emax = e.max(axis=1)
    emin = np.where(a > 0, e, np.inf).min(axis=1)
    fast = (
        ok_ref
        & np.all((a == 0) | (a >= 2.0**-126), axis=1)
        & (emax >= -60)
        & (emax < 62)
        & (emax - emin <= 60)
    )
    assert fast.mean() > 0.99 and (~fast & ok_ref).any()
    vf = v[fast].astype(np.float64)
    norm = np.sqrt((vf * vf).sum(axis=1, keepdims=True))
    ref = vf / norm
    got = out[fast].astype(np.float64)
    zero = ref == 0
    assert np.array_equal(got[zero].view(np.uint64), vf[zero].view(np.uint64))  # +-0 kept
    err = np.abs(got[~zero] - ref[~zero]) / _ulp(ref[~zero])
    assert err.max() < 0.6, err.max()  # measured 0.524 (the float code: 2.4)
    if n == 4:
        ref_inv = 1.0 / norm[:, 0]
        err_inv = np.abs(inv[fast] - ref_inv) / _ulp(ref_inv)
        assert err_inv.max() < 0.55, err_inv.max()  # measured 0.520
        assert np.all(inv[~ok_ref] == 0.0)
    # the float code where the fixed-point path does not apply
    slow = ok_ref & ~fast
    inv_slow = _run(lib, INV_SQRT, n2[slow])
    with np.errstate(all="ignore"):
        exp = (inv_slow[:, None] * v[slow]).astype(np.float32)
    assert np.array_equal(out[slow].view(np.uint32), exp.view(np.uint32))
    if n == 4:
        assert np.array_equal(inv[slow], inv_slow)
