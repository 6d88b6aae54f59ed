"""The one place numba options are chosen for quadlab's compiled kernels.

``error_model="numpy"``: division by zero gives inf/nan instead of raising — the hot loop
then carries no per-division checks (kernels guard their own divisors).  ``cache=True``
keeps compiled code on disk so a user pays the JIT warm-up once.  No ``fastmath``:
results stay bit-reproducible and IEEE (NaN checks keep working).

numba's on-disk cache is keyed on each function's *own* source file only: a kernel that
calls or inlines kernels of other modules, or reads layout constants from them, would
silently reuse stale machine code after those change.  So the cache lives in a folder
named after a hash of every source file of the package (``~/.cache/quadlab/numba/<hash>``,
or ``$NUMBA_CACHE_DIR/<hash>`` if set): any change to quadlab compiles afresh, an unchanged
install loads in a second.

Beside the decorators, the few building blocks that let LLVM vectorise the batch's loop
over vehicles (``quadlab.sim.kernel``): ``sqrt`` (the ``llvm.sqrt`` intrinsic, where
``math.sqrt`` calls the C library), ``exp``, ``atan2`` and ``asin`` in plain arithmetic
(within 1–2 ulp of the C library), and ``column`` (a strided column view with a constant
row stride and no slice logic).
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

import numba
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic


def _configure_cache() -> None:
    pkg = Path(__file__).resolve().parent
    h = hashlib.sha1(numba.__version__.encode())
    for p in sorted(pkg.rglob("*.py")):
        try:
            h.update(p.relative_to(pkg).as_posix().encode())
            h.update(p.read_bytes())
        except OSError:
            return  # unreadable tree: keep numba's default
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "quadlab", "numba")
    folder = os.path.join(base, h.hexdigest()[:16])
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError:
        return  # read-only home: numba's default (or no cache) still works
    numba.config.CACHE_DIR = folder


_configure_cache()

__all__ = ["kernel", "parallel_kernel", "sqrt", "exp", "atan2", "asin", "column"]


def kernel(fn=None, *, inline: bool = False, allocates: bool = False):
    """``@kernel``: numba njit with quadlab's options (optionally ``inline="always"``).

    Kernels work on caller-owned arrays and allocate nothing, so by default they are
    compiled without numba's reference-counting runtime (``_nrt=False``): with it, every
    call of a function that has branches paid an atomic incref/decref per array argument
    — measured 50 ns for a 4-element loop that costs 2.4 ns without.  A kernel that does
    allocate (a workspace, a driver loop) says ``allocates=True``.
    """
    opts = {"cache": True, "error_model": "numpy"}
    if not allocates:
        opts["_nrt"] = False
    if inline:
        opts["inline"] = "always"
    if fn is None:
        return lambda f: njit(**opts)(f)
    return njit(**opts)(fn)


def parallel_kernel(fn):
    """``@parallel_kernel``: like :func:`kernel`, with ``prange`` parallel loops."""
    return njit(cache=True, error_model="numpy", parallel=True)(fn)


@intrinsic
def sqrt(typingctx, x):
    """IEEE square root of a float64 inside kernels, as the ``llvm.sqrt`` intrinsic.

    ``math.sqrt`` compiles to a call of the C library's ``sqrt`` (which may set
    ``errno`` for a negative argument), and a loop containing that call cannot be
    vectorised; the intrinsic gives the same correctly rounded result (NaN for x < 0)
    with no side effect, so the batch's loop over vehicles compiles to SIMD code.
    """
    if not isinstance(x, (types.Float, types.Integer)):
        return None
    sig = types.float64(x)

    def codegen(context, builder, signature, args):
        (v,) = args
        v = context.cast(builder, v, signature.args[0], types.float64)
        fn = builder.module.declare_intrinsic("llvm.sqrt", [ir.DoubleType()])
        return builder.call(fn, [v])

    return sig, codegen


@intrinsic
def column(typingctx, a, v, r0, n, width):
    """``a[r0:r0 + n, v]`` of a C-ordered ``(rows, width)`` array as a 1-D view, with no
    bounds or slice logic; ``width`` is a compile-time constant.

    This is what lets the batch's loop over the vehicles of a block compile to SIMD code.
    numba's own slicing normalises the slice and wraps negative indices with branches on
    the array's shape, and its strides are run-time values; with the row stride a
    constant (``width`` elements) every access is ``base + constant + 8·v``, so LLVM sees
    that different vehicles' columns never overlap and needs no run-time alias checks.
    The caller guarantees ``a.shape[1] == width``, ``0 <= v < width`` and
    ``r0 + n <= a.shape[0]``.
    """
    if not (isinstance(a, types.Array) and a.ndim == 2 and a.layout == "C"
            and all(isinstance(t, types.Integer) for t in (v, r0, n))
            and isinstance(width, types.IntegerLiteral)):
        return None
    out = types.Array(a.dtype, 1, "A", readonly=not a.mutable)
    sig = out(a, v, r0, n, width)
    w = int(width.literal_value)

    def codegen(context, builder, signature, args):
        from numba.core import cgutils
        from numba.core.imputils import impl_ret_borrowed
        from numba.np.arrayobj import make_array, populate_array

        arr = make_array(signature.args[0])(context, builder, args[0])
        iv, ir0, inn = (context.cast(builder, x, t, types.intp)
                         for x, t in zip(args[1:4], signature.args[1:4], strict=True))
        intp = context.get_value_type(types.intp)
        offset = builder.add(builder.mul(ir0, ir.Constant(intp, w)), iv)
        data = builder.gep(arr.data, [offset], inbounds=True)
        res = make_array(signature.return_type)(context, builder)
        row = ir.Constant(intp, w * context.get_abi_sizeof(context.get_data_type(a.dtype)))  # bytes
        populate_array(res, data=data, shape=cgutils.pack_array(builder, [inn]),
                       strides=cgutils.pack_array(builder, [row]),
                       itemsize=arr.itemsize, meminfo=arr.meminfo, parent=arr.parent)
        # a view borrows the array's memory: with the refcount runtime on, take a reference
        return impl_ret_borrowed(context, builder, signature.return_type, res._getvalue())

    return sig, codegen


@intrinsic
def _pow2(typingctx, n):
    """``2.0**n`` for an integer ``n`` in [-1022, 1023], built from the exponent bits."""
    if not isinstance(n, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        e = builder.add(context.cast(builder, args[0], signature.args[0], types.int64), ir.Constant(i64, 1023))
        return builder.bitcast(builder.shl(e, ir.Constant(i64, 52)), ir.DoubleType())

    return types.float64(n), codegen


_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01  # ln 2 split so that n·LN2_HI is exact (Cody–Waite)
_LN2_LO = 1.90821492927058770002e-10


@njit(cache=True, error_model="numpy", _nrt=False)
def exp(z):
    """``e**z`` (float64) in plain arithmetic, so that a loop calling it vectorises.

    ``math.exp`` is a call into the C library, which LLVM can only issue lane by lane;
    this is the textbook method instead: ``z = n·ln 2 + r`` with ``|r| ≤ ln 2 / 2``
    (Cody–Waite split of ln 2), ``e**r`` by its Taylor series to degree 13 (truncation
    below 5e-18 relative), times ``2**n`` from the exponent bits.  Within 2 ulp of
    ``math.exp`` (tests/test_jit.py); ``z`` is clamped to [−708, 709], so results never
    overflow and stay ≥ 3e−308 (no subnormals).  NaN stays NaN.
    """
    zc = min(709.0, max(-708.0, z))
    n = math.floor(zc * _LOG2E + 0.5)
    r = (zc - n * _LN2_HI) - n * _LN2_LO
    p = 1.0 / 6227020800.0  # 1/13!
    p = p * r + 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    p = p * r + 1.0
    p = p * r + 1.0
    return p * _pow2(n) if z == z else z


# atan(k/8), k = 0..8: the break points of atan2's argument reduction (read-only table)
_ATAN_EIGHTHS = np.array([math.atan(k / 8.0) for k in range(9)])
_ATAN_EIGHTHS.setflags(write=False)


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def atan2(y, x):
    """``atan2(y, x)`` (float64) in plain arithmetic: no library call, so it vectorises
    and inlines (the C library's costs ~13 ns a call here).

    Octant folding to ``t = min(|x|, |y|)/max(|x|, |y|) ∈ [0, 1]``, then
    ``atan t = atan(k/8) + atan u`` with ``k = round(8t)`` and
    ``u = (t − k/8)/(1 + t·k/8)``, ``|u| ≤ 1/16``, and ``atan u`` by its Taylor series
    to ``u¹⁵`` (truncation below 1e-18).  Within 2 ulp of ``math.atan2`` for finite
    arguments, signed zeros included (tests/test_jit.py); ±inf arguments are not handled.
    """
    ax = abs(x)
    ay = abs(y)
    num = min(ax, ay)
    den = max(max(ax, ay), 1e-300)  # both zero: num = 0 and every quotient is 0
    k = int(num / den * 8.0 + 0.5)
    ck = k * 0.125
    u = (num - ck * den) / (den + ck * num)
    s = u * u
    p = -1.0 / 15.0
    p = p * s + 1.0 / 13.0
    p = p * s - 1.0 / 11.0
    p = p * s + 1.0 / 9.0
    p = p * s - 1.0 / 7.0
    p = p * s + 1.0 / 5.0
    p = p * s - 1.0 / 3.0
    a = _ATAN_EIGHTHS[k] + (u + u * s * p)
    if ay > ax:
        a = 0.5 * math.pi - a
    if math.copysign(1.0, x) < 0.0:
        a = math.pi - a
    a = math.copysign(a, y)
    return a if (x == x and y == y) else x + y


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def asin(s):
    """``asin(s)`` for ``|s| ≤ 1`` as ``atan2(s, √((1 − s)(1 + s)))`` (no library call)."""
    return atan2(s, math.sqrt(max(0.0, (1.0 - s) * (1.0 + s))))
