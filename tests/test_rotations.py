"""Rotation conversions: round trips (hypothesis), conventions, error angle."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from rigidspin import rotations as rot

TIGHT = 1e-13  # rad or dimensionless, round-trip tolerance

angles = st.floats(-np.pi, np.pi, allow_nan=False)
unit = st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1
)


@given(unit)
@settings(max_examples=200, deadline=None)
def test_quaternion_round_trip(q):
    q = np.asarray(q) / np.linalg.norm(q)
    R = rot.dcm_from_quaternion(q)
    assert np.max(np.abs(R.T @ R - np.eye(3))) < 1e-14
    q2 = rot.quaternion_from_dcm(R)
    assert min(np.max(np.abs(q2 - q)), np.max(np.abs(q2 + q))) < 1e-14
    # same rotation as scipy (scalar-last), and the scalar_first keyword
    assert np.allclose(R, Rotation.from_quat(q).as_matrix(), atol=1e-14)
    qf = rot.quaternion_from_dcm(R, scalar_first=True)
    assert np.allclose(rot.dcm_from_quaternion(qf, scalar_first=True), R, atol=1e-14)


@given(angles, st.floats(-1.5, 1.5), angles)
@settings(max_examples=200, deadline=None)
def test_euler312_round_trip(phx, phy, phz):
    e = np.array([phx, phy, phz])
    R = rot.dcm_from_euler312(e)
    # Beck & Longuski Eq. 47: R_NB = Rz(phi_z) Rx(phi_x) Ry(phi_y)
    assert np.allclose(R, rot.rot_z(phz) @ rot.rot_x(phx) @ rot.rot_y(phy), atol=1e-15)
    assert np.allclose(rot.dcm_from_euler312(rot.euler312_from_dcm(R)), R, atol=1e-13)


def test_elementary_rotations_map_body_to_inertial():
    # rot_z(pi/2) maps the body x axis onto the inertial y axis
    assert np.allclose(rot.rot_z(np.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-16)
    assert np.allclose(rot.rot_x(np.pi / 2) @ [0, 1, 0], [0, 0, 1], atol=1e-16)
    assert np.allclose(rot.rot_y(np.pi / 2) @ [0, 0, 1], [1, 0, 0], atol=1e-16)


def test_skew_is_cross_product():
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(2, 3))
    assert np.allclose(rot.skew(a) @ b, np.cross(a, b), atol=1e-15)
    assert np.allclose(rot.unskew(rot.skew(a)), a, atol=0)


def test_stereographic_round_trip_and_pole():
    rng = np.random.default_rng(2)
    R = Rotation.random(500, random_state=3).as_matrix()
    w = rot.stereographic_from_dcm(R)
    assert np.max(rot.rotation_angle_between(rot.dcm_from_stereographic(w), R)) < 1e-11
    # an inertial axis along -sigma_3 (Romano erratum 3): w_3 is infinite and
    # maps back to the exact rotation
    Rp = rot.rot_x(np.pi)
    wp = rot.stereographic_from_dcm(Rp)
    assert np.isinf(wp[2].real)
    assert rot.rotation_angle_between(rot.dcm_from_stereographic(wp), Rp) < 1e-15
    del rng


def test_rotation_angle_between_matches_scipy_magnitude():
    rng = np.random.default_rng(4)
    R1 = Rotation.random(200, random_state=5)
    small = Rotation.from_rotvec(rng.normal(size=(200, 3)) * 10.0 ** rng.uniform(-12, 0, size=(200, 1)))
    R2 = R1 * small
    ang = rot.rotation_angle_between(R1.as_matrix(), R2.as_matrix())
    ref = small.magnitude()
    # relative accuracy even for tiny angles (atan2 form, no arccos cancellation)
    assert np.all(np.abs(ang - ref) <= 1e-15 + 1e-9 * ref)


def test_axis_angle_and_scipy_bridge():
    R = rot.axis_angle_dcm([0, 0, 1], 0.3)
    assert np.allclose(R, rot.rot_z(0.3), atol=1e-16)
    assert np.allclose(rot.from_rotation(rot.to_rotation(R)), R, atol=1e-15)


def test_vectorised_leading_axes():
    q = Rotation.random(12, random_state=6).as_quat().reshape(3, 4, 4)
    R = rot.dcm_from_quaternion(q)
    assert R.shape == (3, 4, 3, 3)
    assert rot.orthonormality_error(R).shape == (3, 4)


def test_unwrap_time_is_numpys_unwrap_bit_for_bit():
    """rotations.unwrap_time (the solutions' 3-1-2 angles in time) equals np.unwrap(axis=0) bit for bit: random
    walks of every step size (none, some and most steps wrapped), steps of exactly +-pi, NaN, infinities and
    signed zeros."""
    rng = np.random.default_rng(11)
    for trial in range(300):
        n = int(rng.integers(2, 1500))
        p = np.cumsum(rng.normal(size=(n, 3)) * 10.0 ** rng.uniform(-3, 1.5), axis=0)
        p = np.mod(p + np.pi, 2 * np.pi) - np.pi
        if trial % 5 == 0:
            p[rng.integers(0, n, 5), rng.integers(0, 3)] = rng.choice([np.pi, -np.pi, np.nan, np.inf, -0.0])
        if trial % 7 == 0:
            p[1:, 0] = p[:-1, 0] + np.pi * rng.choice([-1.0, 1.0])
        with np.errstate(invalid="ignore"):
            assert rot.unwrap_time(p).tobytes() == np.unwrap(p, axis=0).tobytes(), trial
