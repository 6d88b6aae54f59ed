"""The compiled-kernel conventions (quadlab._jit): no refcounting runtime in kernels,
and an on-disk cache keyed to the source tree."""

import math

import numba
import numpy as np
import pytest

from quadlab import _jit
from quadlab.sim import kernel as K


def test_hot_kernels_run_without_the_refcount_runtime():
    # _nrt=False is a private numba option: pin it, since losing it costs 2.5x speed
    from quadlab.control.attitude import controller_tick
    from quadlab.dynamics.motor import motor_advance
    from quadlab.dynamics.rigid_body import rigid_body_derivative

    for fn in (K.physics_step, rigid_body_derivative, motor_advance, controller_tick, K.control_tick,
               K.run_vehicle):
        assert fn.targetoptions.get("_nrt") is False, fn
    assert K._run_block.targetoptions.get("_nrt", True) is not False  # it allocates the block's arrays


def test_a_kernel_that_allocates_fails_loudly():
    @_jit.kernel
    def bad(n):
        return np.zeros(n)

    with pytest.raises(numba.core.errors.TypingError):
        bad(3)


def test_cache_folder_is_keyed_to_the_sources():
    folder = numba.config.CACHE_DIR
    assert folder and len(folder.rstrip("/").split("/")[-1]) == 16


def test_own_exp_atan2_asin_agree_with_the_c_library():
    # quadlab._jit's plain-arithmetic math (so that SIMD loops can use it) against libm.
    from numba import njit

    from quadlab._jit import asin, atan2, exp, sqrt

    @njit
    def run(y, x, e, a, s, r):
        for i in range(x.size):
            e[i] = exp(x[i] * 50.0)
            a[i] = atan2(y[i], x[i])
            s[i] = asin(max(-1.0, min(1.0, y[i] / 3.0)))
            r[i] = sqrt(abs(x[i]))

    rng = np.random.default_rng(7)
    y, x = rng.normal(size=(2, 200_000))
    e, a, s, r = (np.empty_like(x) for _ in range(4))
    run(y, x, e, a, s, r)

    def ulp(got, ref):
        return np.max(np.abs(got - ref) / np.spacing(np.abs(ref)))

    assert ulp(e, np.exp(x * 50.0)) <= 1.0
    assert ulp(a, np.arctan2(y, x)) <= 2.0
    assert ulp(s, np.arcsin(np.clip(y / 3.0, -1, 1))) <= 2.0
    np.testing.assert_array_equal(r, np.sqrt(np.abs(x)))  # the intrinsic is IEEE sqrt
    edges = [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, -1.0),
             (-0.0, -1.0), (1.0, -1.0), (-2.0, -2.0)]
    yy = np.array([p[0] for p in edges])
    xx = np.array([p[1] for p in edges])
    aa = np.empty_like(xx)
    run(yy, xx, np.empty_like(xx), aa, np.empty_like(xx), np.empty_like(xx))
    for got, (p, q) in zip(aa, edges, strict=True):
        ref = math.atan2(p, q)
        assert got == pytest.approx(ref, abs=1e-15) and math.copysign(1, got) == math.copysign(1, ref), (p, q)
    nan_in = np.array([math.nan, 1.0])
    out = np.empty(2)
    run(nan_in, nan_in[::-1].copy(), np.empty(2), out, np.empty(2), np.empty(2))
    assert np.isnan(out).all()  # atan2(nan, 1) and atan2(1, nan)


def test_column_view_reads_and_writes_the_column():
    from numba import njit

    from quadlab._jit import column

    @njit
    def bump(a, v):
        col = column(a, v, 1, 2, 4)  # a[1:3, v]; 4 = a.shape[1]
        col[0] += 100.0
        return col.shape[0], col[1]

    a = np.arange(12.0).reshape(3, 4)
    assert bump(a, 2) == (2, 10.0)
    assert a[1, 2] == 106.0 and a[0, 2] == 2.0 and a[1, 1] == 5.0
