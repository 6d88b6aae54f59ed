"""Quaternion module against SciPy's Rotation (scalar_first=True) as an independent oracle."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from quadlab import rotations as R

unit = st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4).filter(
    lambda v: np.linalg.norm(v) > 0.1
)


@given(unit, unit)
@settings(max_examples=60, deadline=None)
def test_quat_mul_matches_scipy_composition(a, b):
    # GIVEN two unit quaternions; THEN a⊗b is SciPy's composition A*B
    a = np.array(a) / np.linalg.norm(a)
    b = np.array(b) / np.linalg.norm(b)
    ours = R.quat_canonical(R.quat_mul(a, b))
    ref = (Rotation.from_quat(a, scalar_first=True) * Rotation.from_quat(b, scalar_first=True)).as_quat(
        scalar_first=True, canonical=True
    )
    np.testing.assert_allclose(ours, ref, atol=1e-12)


def test_canonical_half_turns_pick_the_first_nonzero_component_positive():
    # w = 0 (a half-turn): q and -q both have w >= 0; SciPy's canonical form (the reference)
    # takes the first non-zero of x, y, z positive.  k ⊗ j = -i is the case hypothesis found.
    np.testing.assert_array_equal(R.quat_canonical(R.quat_mul([0, 0, 0, 1.0], [0, 0, 1.0, 0])), [0, 1, 0, 0])
    for q in ([0.0, 0.0, -0.6, 0.8], [-0.0, -1.0, 0.0, 0.0], [-0.5, 0.5, 0.5, 0.5]):
        ref = Rotation.from_quat(q, scalar_first=True).as_quat(scalar_first=True, canonical=True)
        np.testing.assert_allclose(R.quat_canonical(q), ref, atol=0)
    np.testing.assert_array_equal(R.quat_canonical([[0.0, 0, -1, 0], [0.5, -0.5, 0.5, 0.5]]),
                                  [[0, 0, 1, 0], [0.5, -0.5, 0.5, 0.5]])


@given(unit)
@settings(max_examples=60, deadline=None)
def test_dcm_and_euler_match_scipy(q):
    q = np.array(q) / np.linalg.norm(q)
    rot = Rotation.from_quat(q, scalar_first=True)
    np.testing.assert_allclose(R.quat_to_dcm(q), rot.as_matrix(), atol=1e-12)
    # ZYX intrinsic yaw-pitch-roll = SciPy "ZYX" (upper case: intrinsic); angles compared
    # modulo 2*pi, and only away from gimbal lock where the split is not unique.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # SciPy's own gimbal-lock notice
        yaw, pitch, roll = rot.as_euler("ZYX")
    ours = R.quat_to_euler(q)
    if abs(pitch) < np.radians(89):
        d = np.angle(np.exp(1j * (ours - [roll, pitch, yaw])))
        np.testing.assert_allclose(d, 0.0, atol=1e-9)
    # the round trip holds everywhere
    # (compared as attitudes: q and -q are the same; near gimbal lock asin loses half the digits)
    assert R.quat_angle_between(R.quat_from_euler(*ours), q) < 1e-6
    assert R.quat_angle_between(R.dcm_to_quat(rot.as_matrix()), q) < 1e-7


def test_rotate_body_to_ned_convention():
    # A 90° yaw (nose to East): body x maps to NED y (East).
    q = R.quat_from_axis_angle([0, 0, 1], np.pi / 2)
    np.testing.assert_allclose(R.quat_rotate(q, [1, 0, 0]), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(R.quat_rotate_inv(q, [0, 1, 0]), [1, 0, 0], atol=1e-15)
    # thesis 2.1 printed matrix is Rz(psi) Ry(theta) Rx(phi), body -> earth
    ph, th, ps = 0.3, -0.2, 1.1
    c, s = np.cos, np.sin
    r21 = np.array([
        [c(ps) * c(th), c(ps) * s(th) * s(ph) - s(ps) * c(ph), c(ps) * s(th) * c(ph) + s(ps) * s(ph)],
        [s(ps) * c(th), s(ps) * s(th) * s(ph) + c(ps) * c(ph), s(ps) * s(th) * c(ph) - s(ph) * c(ps)],
        [-s(th), c(th) * s(ph), c(th) * c(ph)],
    ])
    np.testing.assert_allclose(R.quat_to_dcm(R.quat_from_euler(ph, th, ps)), r21, atol=1e-15)


def test_level_attitude_reads_zero_roll_not_pi():
    # ERRATA 3.16: the thesis's formula reads +-180 deg roll for a level IMU.
    np.testing.assert_allclose(R.quat_to_euler([1, 0, 0, 0]), [0, 0, 0])


def test_q_and_minus_q_are_one_attitude():
    q = R.quat_normalize([0.3, -0.5, 0.2, 0.7])
    assert R.quat_angle_between(q, -q) == pytest.approx(0.0, abs=1e-7)
    np.testing.assert_allclose(R.quat_to_dcm(q), R.quat_to_dcm(-q))


def test_kernels_match_numpy_versions():
    q = R.quat_normalize([0.9, 0.1, -0.3, 0.2])
    b = R.quat_normalize([0.2, 0.4, 0.1, -0.8])
    out = np.empty(4)
    R.quat_mul_k(q, b, out)
    np.testing.assert_allclose(out, R.quat_mul(q, b), atol=1e-15)
    m = np.empty((3, 3))
    R.quat_to_dcm_k(q, m)
    np.testing.assert_allclose(m, R.quat_to_dcm(q), atol=1e-15)
    e = np.empty(3)
    R.quat_to_euler_k(q, e)
    np.testing.assert_allclose(e, R.quat_to_euler(q), atol=1e-15)
    z = np.zeros(4)
    R.quat_normalize_k(z)
    np.testing.assert_array_equal(z, [1, 0, 0, 0])  # never NaN


def test_zero_quaternion_and_axis_rejected():
    with pytest.raises(ValueError, match="zero"):
        R.quat_normalize([0, 0, 0, 0])
    with pytest.raises(ValueError, match="zero"):
        R.quat_from_axis_angle([0, 0, 0], 1.0)
