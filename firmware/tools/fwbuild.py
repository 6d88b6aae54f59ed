"""Build helpers shared by tests/test_firmware_*.py and benchmarks/firmware.py.

The firmware is built with its own Makefile into ``firmware/build/`` (git-ignored); this
module only drives ``make`` and loads the host C-ABI shim with ctypes.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from pathlib import Path

import numpy as np

FIRMWARE = Path(__file__).resolve().parents[1]
BUILD = FIRMWARE / "build"

__all__ = ["FIRMWARE", "BUILD", "QEMU_M3", "make", "have", "load_shim", "f32", "u8"]

#: qemu-system-arm on the mps2-an385 (Cortex-M3) board with semihosting: the ELF's exit
#: status is QEMU's; append ``-kernel ELF`` (and e.g. ``-icount shift=0``).
QEMU_M3 = [
    "qemu-system-arm", "-M", "mps2-an385", "-nographic", "-monitor", "none", "-serial", "none",
    "-semihosting-config", "enable=on,target=native",
]


def have(*tools: str) -> list[str]:
    """The tools in ``tools`` that are missing from PATH."""
    return [t for t in tools if shutil.which(t) is None]


def make(*targets: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """``make -C firmware <targets>``; raises with make's output on failure."""
    jobs = ["-j2"]
    p = subprocess.run(
        ["make", "-C", str(FIRMWARE), *jobs, *targets],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    if p.returncode != 0:
        raise RuntimeError(
            f"make {' '.join(targets)} failed ({p.returncode}):\n"
            f"{p.stdout[-4000:]}\n{p.stderr[-4000:]}"
        )
    return p


_F = ctypes.POINTER(ctypes.c_float)
_U8 = ctypes.POINTER(ctypes.c_ubyte)
_I = ctypes.POINTER(ctypes.c_int)


def f32(a) -> np.ndarray:
    """A C-contiguous float32 copy of ``a``."""
    return np.ascontiguousarray(a, dtype=np.float32)


def u8(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.uint8)


def ptr(a: np.ndarray):
    """ctypes pointer to a numpy array's data (float32, uint8 or int32)."""
    if a.dtype == np.float32:
        return a.ctypes.data_as(_F)
    if a.dtype == np.uint8:
        return a.ctypes.data_as(_U8)
    if a.dtype == np.int32:
        return a.ctypes.data_as(_I)
    raise TypeError(a.dtype)


def load_shim() -> ctypes.CDLL:
    """Build (if needed) and load ``build/host/libquadlab_shim.so``."""
    make("shim")
    lib = ctypes.CDLL(str(BUILD / "host" / "libquadlab_shim.so"))
    c_int, c_float = ctypes.c_int, ctypes.c_float
    sig = {
        "ql_abi_version": ([], c_int),
        "ql_quat_mul": ([_F, _F, _F], None),
        "ql_quat_normalize": ([_F, _F], None),
        "ql_quat_rotate": ([_F, _F, _F], None),
        "ql_quat_rotate_inv": ([_F, _F, _F], None),
        "ql_quat_to_euler": ([_F, _F], None),
        "ql_quat_from_euler": ([c_float, c_float, c_float, _F], None),
        "ql_quat_to_dcm": ([_F, _F], None),
        "ql_madgwick_run": ([c_float, c_float, _F, c_int, _F, _F, _F, _F, c_int, _F, _F], None),
        "ql_madgwick_step": ([_F, _F, c_int, c_float, c_float, c_float, _F], None),
        "ql_pid_run": ([_F, c_int, c_int, c_int, _F, _F, _F, _F, _U8, _F], None),
        "ql_mixer_run": ([_F, c_int, _F, _F, _U8], c_int),
        "ql_mixer_allocation_inverse": ([_F, _F], None),
        "ql_esc_run": ([_F, c_int, _F, _F, _U8, _F], None),
        "ql_esc_steady_speed": ([_F, c_float], c_float),
        "ql_angle_run": ([_F, c_int, _F, _F, _F, _F, _U8, _F], None),
        "ql_euler_rates": ([_F, _F, _F], None),
        "ql_fastmath_run": ([c_int, c_int, _F, _F, _F], None),
        "ql_fastnorm_run": ([c_int, c_int, _F, _F, _F, _U8], None),
        "ql_thesis_chain_run": ([_F, _F, _F, c_int, _F, _F, _F, _F, _F, _F, _F], c_int),
        "ql_param_count": ([], c_int),
        "ql_param_name": ([c_int], ctypes.c_char_p),
        "ql_param_unit": ([c_int], ctypes.c_char_p),
        "ql_param_def": ([c_int, _F], None),
        "ql_crc16": ([_U8, c_int], ctypes.c_uint),
        "ql_radio_encode": ([c_int, c_int, _I, _I, c_int, c_int, _U8], None),
        "ql_sitl_new": ([ctypes.c_uint], ctypes.c_void_p),
        "ql_sitl_free": ([ctypes.c_void_p], None),
        "ql_sitl_set_param": ([ctypes.c_void_p, ctypes.c_char_p, c_float], c_int),
        "ql_sitl_step": (
            [ctypes.c_void_p, ctypes.c_uint, _F, c_int, c_float, c_float, _U8, _F, _F],
            c_int,
        ),
        "ql_sitl_throttle_for_thrust": ([ctypes.c_void_p, c_float], c_float),
        "ql_sitl_enable_mavlink": ([ctypes.c_void_p, c_int, c_int], c_int),
        "ql_sitl_get_param": ([ctypes.c_void_p, ctypes.c_char_p], c_float),
        "ql_sitl_preflight": ([ctypes.c_void_p], None),
    }
    for name, (args, res) in sig.items():
        fn = getattr(lib, name)
        fn.argtypes = args
        fn.restype = res
    return lib
