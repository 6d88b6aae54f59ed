"""The compiled-kernel conventions (quadlab._jit): no refcounting runtime in kernels,
and an on-disk cache keyed to the source tree."""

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
