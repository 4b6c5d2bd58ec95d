"""Romano (2008) Sec. 3, the sphere under constant torque, against DOP853.

Attitude errors are rotation angles (rad) from ``rotation_angle_between``.
The reference is ``numerical.propagate`` (DOP853, rtol 1e-13, "full" model:
for I1 = I2 = I3 it is exactly the sphere's equations).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rigidspin.analytic.spherical import (
    TORQUE_FREE_THRESHOLD,
    frame_K,
    sphere,
    sphere_attitude,
)
from rigidspin.numerical import propagate
from rigidspin.rotations import orthonormality_error, rot_x, rotation_angle_between, skew

rad = 1.0
RTOL_REF = 1e-13


def _ref(t, I, torque, w0, R0=None):
    return propagate(t, [I, I, I], w0, torque=torque, R0=R0, rtol=RTOL_REF)


def _k(w0, wd):
    U = np.linalg.norm(wd)
    u = wd / U
    return np.linalg.norm(np.cross(w0, u)) / np.sqrt(U)


def _random_case(rng):
    I = 10 ** rng.uniform(0, 3)
    w0 = rng.normal(size=3) * 10 ** rng.uniform(-1.5, -0.3)
    M = rng.normal(size=3) * I * 10 ** rng.uniform(-3.5, -1.5)
    R0 = Rotation.random(random_state=rng.integers(1 << 31)).as_matrix()
    return I, M, w0, R0


@pytest.mark.parametrize("seed", range(4))
def test_random_cases_against_integration(seed):
    """>= 100 revolutions: attitude <= 1e-10 rad, omega <= 1e-12 relative."""
    rng = np.random.default_rng(seed)
    I, M, w0, R0 = _random_case(rng)
    wd = M / I
    # horizon: 100 revolutions of the final rate, at most 2000 s
    W = lambda T: np.linalg.norm(w0) * T + 0.5 * np.linalg.norm(wd) * T * T  # noqa: E731
    T = 50.0
    while W(T) < 2 * np.pi * 100 and T < 2000:
        T *= 1.3
    t = np.linspace(0, T, 257)
    omega, R = sphere(t, I, M, w0, R0)
    ref = _ref(t, I, M, w0, R0)
    scale = np.linalg.norm(ref.omega, axis=1).max()
    assert np.abs(omega - ref.omega).max() <= 1e-12 * scale
    err = rotation_angle_between(R, ref.R_NB).max()
    assert err <= 1e-10 * rad, (err, _k(w0, wd))
    assert orthonormality_error(R).max() < 1e-14


@pytest.mark.parametrize("k", [0.05, 1.0, 3.0, 8.0, 20.0, 60.0, 400.0])
def test_parameter_k_range(k):
    """Across k = |omega_perp| / sqrt(U) (Romano's |nu + 1| = k^2 / 4) incl. beta* = 50."""
    U = 0.02
    wperp = k * np.sqrt(U)
    w0 = np.array([wperp * 0.6, -wperp * 0.8, -0.5 * np.sqrt(U) * 3.0])
    wd = np.array([0.0, 0.0, U])
    # rotate the whole problem so the torque is not along e3
    Q = Rotation.from_rotvec([0.3, -1.1, 0.4]).as_matrix()
    w0, wd = Q @ w0, Q @ wd
    T = min(250.0, 2 * np.pi * 30 / max(np.linalg.norm(w0), 1e-3))
    t = np.linspace(0, T, 101)
    R = sphere_attitude(t, w0, wd)
    ref = _ref(t, 1.0, wd, w0)
    assert rotation_angle_between(R, ref.R_NB).max() <= 1e-10


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_torque_along_and_against_spin(sign):
    """p0 = q0 = 0 (Theorem 1 excludes it): rotation about u by r0 t + U t^2/2."""
    u = np.array([1.0, 2.0, -2.0]) / 3.0
    w0 = 0.7 * u
    wd = sign * 0.003 * u
    t = np.linspace(0, 300, 61)
    R = sphere_attitude(t, w0, wd)
    ref = _ref(t, 1.0, wd, w0)
    assert rotation_angle_between(R, ref.R_NB).max() <= 1e-10
    # independent elementary form: Rodrigues about u
    ang = 0.7 * t + 0.5 * sign * 0.003 * t**2
    K = skew(u)
    Rr = np.eye(3) + np.sin(ang)[:, None, None] * K + (1 - np.cos(ang))[:, None, None] * (K @ K)
    assert rotation_angle_between(R, Rr).max() <= 1e-13 * (1 + ang.max())


def test_nearly_aligned_is_continuous():
    """|omega_perp| -> 0: the general route tends to the aligned closed form."""
    u = np.array([0.0, 0.6, 0.8])
    t = np.linspace(0, 150, 31)
    wd = 0.01 * u
    R_al = sphere_attitude(t, 0.5 * u, wd)
    for eps in [1e-6, 1e-12]:
        w0 = 0.5 * u + eps * np.array([1.0, 0.0, 0.0])
        R = sphere_attitude(t, w0, wd)
        ref = _ref(t, 1.0, wd, w0)
        assert rotation_angle_between(R, ref.R_NB).max() <= 1e-10
        # perturbation bound: the attitude changes by O(eps * t)
        assert rotation_angle_between(R, R_al).max() <= 4 * eps * t.max() + 1e-12


def test_torque_free_and_switch():
    """U = 0 exact; just below / above the switch both agree with integration."""
    w0 = np.array([0.2, -0.1, 0.4])
    t = np.linspace(0, 200, 51)
    R = sphere_attitude(t, w0, np.zeros(3))
    ref = _ref(t, 1.0, np.zeros(3), w0)
    assert rotation_angle_between(R, ref.R_NB).max() <= 1e-10
    wn = np.linalg.norm(w0)
    K = skew(w0 / wn)
    a = wn * t
    Rr = np.eye(3) + np.sin(a)[:, None, None] * K + (1 - np.cos(a))[:, None, None] * (K @ K)
    assert rotation_angle_between(R, Rr).max() <= 1e-13 * (1 + a.max())
    # U at the switch (U t^2 / 2 = threshold) and 4x above: general route
    d = np.array([0.3, 0.5, -0.8]) / np.linalg.norm([0.3, 0.5, -0.8])
    U_sw = 2 * TORQUE_FREE_THRESHOLD / t.max() ** 2
    for U in [0.5 * U_sw, 4 * U_sw, 1e12 * U_sw]:
        Rs = sphere_attitude(t, w0, U * d)
        refs = _ref(t, 1.0, U * d, w0)
        assert rotation_angle_between(Rs, refs.R_NB).max() <= 1e-10
        # distance from torque-free bounded by the torque's added rotation
        assert rotation_angle_between(Rs, Rr).max() <= 0.5 * U * t.max() ** 2 + 1e-12


def test_r0_zero_and_stereographic_pole():
    """r0 = 0 (Romano's c_3 has 1/r0) and an initial attitude at the pole of w_k."""
    wd = np.array([0.0, 0.0, 0.004])
    w0 = np.array([0.3, 0.2, 0.0])  # r0 = 0
    t = np.linspace(0, 200, 41)
    for R0 in [np.eye(3), rot_x(np.pi), rot_x(np.pi) @ rot_x(1e-9)]:
        R = sphere_attitude(t, w0, wd, R0)
        assert np.all(np.isfinite(R))
        ref = _ref(t, 1.0, wd, w0, R0)
        assert rotation_angle_between(R, ref.R_NB).max() <= 1e-10
    # rates that pass through the pole of the body-frame w_3 during the motion
    R = sphere_attitude(t, np.array([0.0, 0.5, 0.0]), wd)
    ref = _ref(t, 1.0, wd, [0.0, 0.5, 0.0])
    assert rotation_angle_between(R, ref.R_NB).max() <= 1e-10


@pytest.mark.parametrize("seed", [11, 12])
def test_flow_property_long_horizon(seed):
    """state(t1) -> t2 equals the direct solution at t2, for t up to 1e6 s.

    Tolerance 1e-13 (1 + angle turned): the times themselves carry a relative
    rounding of 1e-16, i.e. ~1e-16 of the angle.
    """
    rng = np.random.default_rng(seed)
    w0 = rng.normal(size=3) * 0.3
    wd = rng.normal(size=3) * 0.01
    for T in [1e2, 1e4, 1e6]:
        t1, t2 = 0.37 * T, T
        Ra, Rb = sphere_attitude(np.array([t1, t2]), w0, wd)
        Rc = sphere_attitude(t2 - t1, w0 + wd * t1, wd, Ra)
        angle = np.linalg.norm(w0) * T + 0.5 * np.linalg.norm(wd) * T * T
        assert rotation_angle_between(Rb, Rc) <= 1e-13 * (1 + angle)


@pytest.mark.parametrize("T", [1e2, 1e4, 1e6])
def test_ode_residual_large_t(T):
    """Central differences of R_NB against R_NB skew(omega) at large t (Romano Eq. 4)."""
    w0 = np.array([0.1, -0.25, 0.05])
    wd = np.array([0.002, 0.001, -0.003])
    wT = w0 + wd * T
    h = 2.0 ** np.floor(np.log2(1e-3 / np.linalg.norm(wT)))  # exact t +- h
    R = sphere_attitude(T + h * np.array([-2.0, -1.0, 0.0, 1.0, 2.0]), w0, wd)
    dR = (-R[4] + 8 * R[3] - 8 * R[1] + R[0]) / (12 * h)
    res = np.abs(dR - R[2] @ skew(wT)).max() / np.linalg.norm(wT)
    assert res <= 1e-11  # 4th-order FD truncation ~ (|w| h)^4 / 30 = 3e-14


def test_cost_flat_in_time():
    """Far beyond the middle region the cost does not grow with t (no stepping)."""
    import time

    w0 = np.array([0.05, 0.02, 0.3])
    wd = np.array([0.0, 0.0, 0.01])
    sphere_attitude(np.array([1e2]), w0, wd)
    times = []
    for T in [1e2, 1e4, 1e6]:
        t = T + np.arange(200.0)
        t0 = time.perf_counter()
        for _ in range(3):
            sphere_attitude(t, w0, wd)
        times.append(time.perf_counter() - t0)
    assert max(times) <= 5 * min(times)


def test_shapes_scalar_and_negative_time():
    w0 = np.array([0.1, 0.2, 0.3])
    wd = np.array([0.01, 0.0, 0.0])
    R = sphere_attitude(5.0, w0, wd)
    assert R.shape == (3, 3)
    om, R2 = sphere(np.array([0.0, 5.0]), 2.0, 2 * wd, w0)
    assert om.shape == (2, 3) and R2.shape == (2, 3, 3)
    assert rotation_angle_between(R2[0], np.eye(3)) <= 1e-15
    assert rotation_angle_between(R2[1], R) <= 1e-14
    # running backwards from state(5) returns to identity
    Rb = sphere_attitude(-5.0, w0 + 5 * wd, wd, R)
    assert rotation_angle_between(Rb, np.eye(3)) <= 1e-14
    with pytest.raises(ValueError):
        sphere(1.0, 0.0, wd, w0)
    with pytest.raises(ValueError):
        sphere_attitude(np.ones((2, 2)), w0, wd)


@pytest.mark.parametrize(
    "u", [[0, 0, 1], [0, 0, -1], [1, 0, 0], [0, 1, 0], [0.3, 0, -0.7], [1, 2, 3]]
)
def test_frame_K(u):
    """Romano Eq. 17 (R_KB u = e3) with erratum 2 (u2 = 0 allowed)."""
    u = np.asarray(u, float) / np.linalg.norm(u)
    RKB = frame_K(u)
    assert np.abs(RKB @ u - [0, 0, 1]).max() <= 1e-15
    assert orthonormality_error(RKB) <= 1e-15


def _romano_w(t, p0, q0, r0, U, wk0):
    """Romano Theorem 1, Eqs. 8-10, with c from w_k(0) by Moebius inversion (erratum 1)."""
    from rigidspin.special.hyp1f1 import hyp1f1 as M

    nu = -1 - 1j * (p0**2 + q0**2) / (4 * U)  # Eq. 10
    pre = (1 + 1j) * np.sqrt(U) / (3 * (p0 - 1j * q0))  # Eq. 8

    def parts(z):
        # G(z, c) = (A + B c) / (D c + E), Eq. 9
        z2 = z * z
        A = 2 * M((3 - nu) / 2, 2.5, z2) * (nu - 1) * z2 - 3 * M((1 - nu) / 2, 1.5, z2)
        B = 6 * M(1 - nu / 2, 1.5, z2) * nu * z
        D = M(-nu / 2, 0.5, z2)
        E = M((1 - nu) / 2, 1.5, z2) * z
        return A, B, D, E

    z0 = (1 + 1j) * r0 / (2 * np.sqrt(U))  # Eq. 10 at t = 0
    A, B, D, E = parts(np.array(z0))
    T = wk0 / pre - 6 * z0
    # inverse of the Moebius map c -> w(0, c), in projective form c = cn / cd
    # (c = infinity is needed for w_3(0) = 0 when r0 = 0)
    cn, cd = A - T * E, T * D - B
    z = (1 + 1j) * (r0 + U * t) / (2 * np.sqrt(U))
    A, B, D, E = parts(z)
    return pre * (6 * z + (A * cd + B * cn) / (D * cn + E * cd))


@pytest.mark.parametrize("r0", [0.15, -0.3, 0.0])
def test_romano_eq8_stereographic_variables(r0):
    """Romano Eqs. 8-12 (via our hyp1f1) reproduce w_k(t) of sphere_attitude.

    Identity initial attitude: w_1(0) = -i, w_2(0) = 1, w_3(0) = 0 (Eq. 12
    inverted); the printed c_2, c_3 of Eq. 13 are replaced by the Moebius
    inversion (papers' erratum 1), which also covers r0 = 0.
    """
    from rigidspin.rotations import stereographic_from_dcm

    p0, q0, U = 0.3, -0.2, 0.02
    t = np.linspace(0, 60, 13)
    ws = stereographic_from_dcm(sphere_attitude(t, [p0, q0, r0], [0, 0, U]))
    for kk, w0k in enumerate([-1j, 1.0, 0.0]):
        w = _romano_w(t, p0, q0, r0, U, w0k)
        # compare the points on the sphere (chordal distance), finite at any w
        d = np.abs(w - ws[:, kk]) / np.sqrt((1 + np.abs(w) ** 2) * (1 + np.abs(ws[:, kk]) ** 2))
        assert d.max() <= 1e-12, (kk, d.max())


@pytest.mark.parametrize("k", [9.0, 12.0, 30.0])
def test_routes_agree_at_the_switch(k, monkeypatch):
    """Taylor/1-over-x route and the superadiabatic route, both forced, agree."""
    import rigidspin.analytic.spherical as sp

    U = 0.01
    w0 = np.array([0.0, k * np.sqrt(U), -1.5])  # r0 < 0: crosses the middle
    wd = np.array([0.0, 0.0, U])
    t = np.linspace(0, 400, 41)
    monkeypatch.setattr(sp, "_K_ADIABATIC", 1e9)
    R_taylor = sp.sphere_attitude(t, w0, wd)
    monkeypatch.setattr(sp, "_K_ADIABATIC", 0.0)
    R_adi = sp.sphere_attitude(t, w0, wd)
    angle = 0.5 * (np.linalg.norm(w0) + np.linalg.norm(w0 + wd * t[-1])) * t[-1]
    assert rotation_angle_between(R_taylor, R_adi).max() <= 1e-13 * (1 + angle)


@pytest.mark.parametrize("U", [1e-4, 1e-8])
def test_weak_torque_long_horizon(U):
    """Large k (weak torque): flow property and ODE residual up to t = 1e6 s."""
    w0 = np.array([0.3, 0.1, -0.2])
    wd = U * np.array([0.0, 0.6, 0.8])
    for T in [1e4, 1e6]:
        t1 = 0.37 * T
        Ra, Rb = sphere_attitude(np.array([t1, T]), w0, wd)
        Rc = sphere_attitude(T - t1, w0 + wd * t1, wd, Ra)
        angle = np.linalg.norm(w0) * T + 0.5 * U * T * T
        assert rotation_angle_between(Rb, Rc) <= 1e-13 * (1 + angle)
        wT = w0 + wd * T
        h = 2.0 ** np.floor(np.log2(1e-3 / np.linalg.norm(wT)))
        R = sphere_attitude(T + h * np.array([-2.0, -1.0, 0.0, 1.0, 2.0]), w0, wd)
        dR = (-R[4] + 8 * R[3] - 8 * R[1] + R[0]) / (12 * h)
        assert np.abs(dR - R[2] @ skew(wT)).max() / np.linalg.norm(wT) <= 1e-11


@pytest.mark.slow
def test_sweep_random_cases():
    """Exhaustive: 40 random spheres (k from 1e-2 to 1e3) over >= 100 revolutions."""
    rng = np.random.default_rng(2024)
    worst = 0.0
    for _ in range(40):
        w0 = rng.normal(size=3) * 10 ** rng.uniform(-1.5, 0)
        wd = rng.normal(size=3) * 10 ** rng.uniform(-6, -1)
        R0 = Rotation.random(random_state=rng.integers(1 << 31)).as_matrix()
        T = 2 * np.pi * 100 / np.linalg.norm(w0)
        T = min(T, np.sqrt(2 * 2 * np.pi * 100 / np.linalg.norm(wd)))
        t = np.linspace(0, T, 101)
        R = sphere_attitude(t, w0, wd, R0)
        ref = _ref(t, 1.0, wd, w0, R0)
        worst = max(worst, rotation_angle_between(R, ref.R_NB).max())
    assert worst <= 1e-10


@pytest.mark.parametrize(
    "omega0, omega_dot",
    [
        ([0.3, 0.1, 0.5], [0.05, 0.0, 0.1]),  # general: Landau-Zener / adiabatic phases
        ([0.0, 0.0, 0.5], [0.0, 0.0, 0.1]),  # rate along the torque: r0 t + U t^2 / 2
        ([0.3, 0.1, 0.5], [0.0, 0.0, 0.0]),  # torque-free: |omega0| t
    ],
)
def test_unresolvable_phase_is_refused(omega0, omega_dot):
    """Past 2**52 rad of phase one ulp of t turns the body by ~1 rad: a ValueError, not a number."""
    U = np.linalg.norm(omega_dot)
    w = np.linalg.norm(omega0)
    # a t whose phase (|omega0| t + U t^2 / 2) is ~1e17 rad, and one at ~1e14 rad that still works
    big = 1e17 / w if U == 0 else np.sqrt(2e17 / U)
    ok = 1e14 / w if U == 0 else np.sqrt(2e14 / U)
    with pytest.raises(ValueError, match="too large for the attitude"):
        sphere_attitude([0.0, big], omega0, omega_dot)
    R = sphere_attitude([0.0, ok], omega0, omega_dot)
    assert orthonormality_error(R[-1]) <= 1e-14
