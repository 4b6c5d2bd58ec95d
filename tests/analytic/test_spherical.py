"""Romano (2008) Sec. 3, the sphere under constant torque, against DOP853.

Attitude errors are rotation angles (rad) from ``rotation_angle_between``.
The reference is ``numerical.propagate`` (DOP853, rtol 1e-13, "full" model:
for I1 = I2 = I3 it is exactly the sphere's equations).
"""

from __future__ import annotations

import mpmath as mp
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


@pytest.fixture(autouse=True, params=["auto", pytest.param("numpy", marks=pytest.mark.slow)])
def engine(request, monkeypatch):
    """Every check on both engines: "auto" (the compiled route of _spherical_nb where numba imports and it
    covers the case, as solve uses it) and the numpy path, the tested reference of that kernel (make sweep; make
    test compares the two engines directly, tests/analytic/test_spherical_nb.py)."""
    if request.param == "numpy":
        from rigidspin.analytic import spherical

        monkeypatch.setattr(spherical, "_engine", lambda engine, *args: "numpy")
    return request.param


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


def test_no_stepping_far_beyond_the_middle_region():
    """Far beyond the middle region the fundamental matrix is the asymptotic closed form at every point: no
    Taylor-stepped nodes (whose number would grow with t), whatever t (a structural check, not a timing)."""
    from rigidspin.analytic.spherical import _Chi

    k, U = 1.3, 0.01
    for T in [1e2, 1e4, 1e6]:
        s = 0.3 + U * (T + np.arange(200.0))  # s = r0 + U t, all past X sqrt(U)
        chi = _Chi(k, U, s, np.zeros_like(s))
        assert chi._nodes is None and np.all(s / np.sqrt(U) >= chi.X)
        F = chi.F_at(s, np.zeros_like(s))
        assert np.all(np.isfinite(F)) and np.abs(np.abs(np.linalg.det(F)) - 1.0).max() <= 1e-12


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


# --------------------------------------------------------------------------
# long horizons against the solution of the same double inputs at 50 digits
# (mpmath), issue "every unbounded angle in double-double"
# --------------------------------------------------------------------------
#: attitude error (rad) the double-double phases reach at any t (Theorem 5's
#: level, 5e-16 at 1e8 s): a few units of 1e-16, the rounding of the output
DD_LEVEL = 2e-15 * rad
#: the 1F1 / Taylor route whose x-range crosses the stepped middle |x| < X(k):
#: a bounded error of the stepping (40 random cases: <= 3.1e-14, median 3.8e-15,
#: the same at t = 1e2 s and 1e8 s; mostly k's rounding), not growing with t
MIDDLE_LEVEL = 4e-14 * rad
LONG = np.array([1e6, 1e8])


def _mp_v(a):
    return [mp.mpf(float(x)) for x in np.asarray(a, float).reshape(3)]


def _mp_dot(a, b):
    return mp.fsum(x * y for x, y in zip(a, b))


def _mp_norm(a):
    return mp.sqrt(_mp_dot(a, a))


def _mp_cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _mp_rodrigues(axis, angle):
    """mp 3x3 of the active rotation by angle about unit axis (lists of mpf)."""
    x, y, z = axis
    K = mp.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return mp.eye(3) + mp.sin(angle) * K + (1 - mp.cos(angle)) * (K * K)


def _mp_np(M):
    return np.array([[float(M[i, j]) for j in range(3)] for i in range(3)])


def _mp_apply_R0(R0, E):
    return E if R0 is None else mp.matrix(np.asarray(R0, float).tolist()) * E


def _mp_fixed_axis(t, w0, m, I=1.0, R0=None):
    """Rate omega0 parallel to omega_dot = m / I (or zero): rotation about u by r0 t + U t^2 / 2."""
    with mp.workdps(50):
        w, mm = _mp_v(w0), _mp_v(m)
        n = _mp_norm(mm)
        u = [c / n for c in mm]
        U = n / mp.mpf(float(I))
        r0 = _mp_dot(w, u)
        out = []
        for tt in np.atleast_1d(t):
            tt = mp.mpf(float(tt))
            out.append(_mp_np(_mp_apply_R0(R0, _mp_rodrigues(u, r0 * tt + U * tt * tt / 2))))
        return np.array(out)


def _mp_torque_free(t, w0, R0=None):
    with mp.workdps(50):
        w = _mp_v(w0)
        n = _mp_norm(w)
        a = [c / n for c in w]
        return np.array([_mp_np(_mp_apply_R0(R0, _mp_rodrigues(a, n * mp.mpf(float(tt))))) for tt in np.atleast_1d(t)])


def _mp_frame(u):
    """Rows e1, e2, u of an orthonormal frame (mp) with third axis u."""
    a = [mp.mpf(1), mp.mpf(0), mp.mpf(0)] if abs(u[0]) < 0.6 else [mp.mpf(0), mp.mpf(1), mp.mpf(0)]
    au = _mp_dot(a, u)
    e1 = [x - au * y for x, y in zip(a, u)]
    n1 = _mp_norm(e1)
    e1 = [x / n1 for x in e1]
    e2 = _mp_cross(u, e1)
    return e1, e2


def _mp_su2_to_dcm(Q):
    """DCM of Q = w I - i (x sx + y sy + z sz) (mp 2x2)."""
    w = mp.re(Q[0, 0])
    z = -mp.im(Q[0, 0])
    y = -mp.re(Q[0, 1])
    x = -mp.im(Q[0, 1])
    return mp.matrix([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def _mp_oblique(t, w0, m, I=1.0, R0=None, dps=50, method="pcfd"):
    """omega = omega0 + (m / I) t, any directions: the SU(2) propagator of
    W' = (i/2) (omega_K . sigma) W in a frame K with e3 = u, from parabolic
    cylinder functions (x = s / sqrt(U), s = r0 + U t; psi1 solves Weber's
    equation psi1'' + (x^2/4 + k^2/4 - i/2) psi1 = 0: D_nu(e^{i pi/4} x),
    nu = -1 - i k^2/4, and D_{-nu-1}(e^{-i pi/4} x)), or for k >> 1 from the
    leading adiabatic solution (error ~ 1/k^2)."""
    with mp.workdps(dps):
        w, mm = _mp_v(w0), _mp_v(m)
        n = _mp_norm(mm)
        u = [c / n for c in mm]
        U = n / mp.mpf(float(I))
        e1, e2 = _mp_frame(u)
        p0, q0, r0 = _mp_dot(e1, w), _mp_dot(e2, w), _mp_dot(u, w)
        gam = mp.mpc(p0, q0)
        RKB = mp.matrix([e1, e2, u])
        sq = mp.sqrt(U)
        kap = gam / sq
        k2 = abs(kap) ** 2
        g = abs(gam)
        c = mp.expjpi(mp.mpf(1) / 4)
        cb = mp.conj(c)
        nu = -1 - 1j * k2 / 4
        mo = -nu - 1

        def Phi(x):
            a1 = mp.pcfd(nu, c * x)
            a1p = c * (c * x / 2 * a1 - mp.pcfd(nu + 1, c * x))
            b1 = mp.pcfd(mo, cb * x)
            b1p = cb * (cb * x / 2 * b1 - mp.pcfd(mo + 1, cb * x))
            a2 = (-2j * a1p - x * a1) / mp.conj(kap)
            b2 = (-2j * b1p - x * b1) / mp.conj(kap)
            return mp.matrix([[a1, b1], [a2, b2]])

        def vecs(s):
            th = mp.atan2(g, s)
            ph = mp.arg(gam)
            cp, sp = mp.cos(th / 2), mp.sin(th / 2)
            vp = mp.matrix([cp, mp.expj(ph) * sp])
            vm = mp.matrix([-mp.expj(-ph) * sp, cp])
            return vp, vm

        def F(s):
            return (s * mp.sqrt(s * s + g * g) + g * g * mp.asinh(s / g)) / 2

        out = []
        if method == "pcfd":
            P0inv = Phi(r0 / sq) ** -1
        else:
            vp0, vm0 = vecs(r0)
        for tt in np.atleast_1d(t):
            s1 = r0 + U * mp.mpf(float(tt))
            if method == "pcfd":
                W = Phi(s1 / sq) * P0inv
            else:
                J = (F(s1) - F(r0)) / (2 * U)
                vp1, vm1 = vecs(s1)
                W = mp.expj(J) * vp1 * vp0.H + mp.expj(-J) * vm1 * vm0.H
            E = _mp_su2_to_dcm(W.H)
            out.append(_mp_np(_mp_apply_R0(R0, RKB.T * E * RKB)))
        return np.array(out)


def _case_kx(k, x0, U=1e-3):
    """omega0 with k = |omega0 x u| / sqrt(U) and x0 = r0 / sqrt(U), omega_dot = U u (oblique u)."""
    wd = U * np.array([0.3, 0.5, -0.8]) / np.linalg.norm([0.3, 0.5, -0.8])
    u = wd / np.linalg.norm(wd)
    perp = np.cross(u, [1.0, 0.0, 0.0])
    perp /= np.linalg.norm(perp)
    return (x0 * u + k * perp) * np.sqrt(U), wd


@pytest.mark.slow  # a check of the test references themselves (each is used against the closed forms in make test)
def test_mp_references_against_integration():
    """The 50-digit references below agree with DOP853 (rtol 1e-13) at short horizons."""
    R0 = Rotation.from_rotvec([0.4, -0.2, 0.9]).as_matrix()
    t = np.linspace(0.0, 150.0, 7)
    cases = [
        (_mp_fixed_axis, np.array([0.0, 0.0, 0.0]), np.array([0.001, 0.002, -0.0007]), 3.0),
        (_mp_fixed_axis, -0.35 * np.array([1.0, 2.0, -2.0]), 0.0004 * np.array([1.0, 2.0, -2.0]), 1.0),
        (_mp_oblique, *_case_kx(0.744, 7.54), 1.0),  # 1F1 route, crossing the middle
        (_mp_oblique, *_case_kx(0.744, -7.54), 2.5),
        (_mp_oblique, np.array([0.3, -0.7, 1.1]), np.array([0.0007, 0.0003, -0.0004]), 1.0),  # k = 42
    ]
    for ref, w0, m, I in cases:
        ext = {"dps": 50 + int(0.2 * _k(w0, m / I) ** 2)} if ref is _mp_oblique else {}
        Rr = ref(t, w0, m, I, R0=R0, **ext)
        num = _ref(t, I, m, w0, R0)
        assert rotation_angle_between(Rr, num.R_NB).max() <= 1e-10, ref.__name__
    w0 = np.array([0.3, -0.7, 1.1])
    assert rotation_angle_between(_mp_torque_free(t, w0, R0), _ref(t, 1.0, np.zeros(3), w0, R0).R_NB).max() <= 1e-10
    # the leading adiabatic form (its error ~ 1/k^2 = 6e-12 here) against integration,
    # over a horizon where the torque adds U t^2 / 2 = 4.8e-5 rad
    wd = np.array([3e-12, 5e-12, -8e-12])
    t = np.linspace(0.0, 3e3, 3)
    Rr = _mp_oblique(t, w0, wd, method="adiabatic", R0=R0)
    assert rotation_angle_between(Rr, _ref(t, 1.0, wd, w0, R0).R_NB).max() <= 2e-9


@pytest.mark.parametrize("T", [1e6, 3e6, 1e8])
def test_issue_sphere_omega0_zero(T):
    """Issue case: I = 3, torque [0.001, 0.002, -0.0007], omega0 = 0 (was 1.55e-8 rad at 1e6 s)."""
    M = np.array([0.001, 0.002, -0.0007])
    _, R = sphere(np.array([T]), 3.0, M, np.zeros(3))
    assert rotation_angle_between(R, _mp_fixed_axis([T], np.zeros(3), M, 3.0)).max() <= DD_LEVEL


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_parallel_rate_long_horizon(sign):
    """omega0 exactly parallel to the torque (Theorems 2 and 4 reduce to it): U t^2/2 + r0 t in dd."""
    u = np.array([1.0, 2.0, -2.0])
    w0, m = sign * 0.35 * u, 0.0012 * u
    R0 = Rotation.from_rotvec([0.1, 0.2, -0.3]).as_matrix()
    _, R2 = sphere(LONG, 3.0, m, w0, R0)
    assert rotation_angle_between(R2, _mp_fixed_axis(LONG, w0, m, 3.0, R0)).max() <= DD_LEVEL
    wd = 0.0004 * u  # = m / 3 up to rounding; exactly parallel to u as doubles
    R = sphere_attitude(LONG, w0, wd, R0)
    assert rotation_angle_between(R, _mp_fixed_axis(LONG, w0, wd, 1.0, R0)).max() <= DD_LEVEL


@pytest.mark.parametrize("wd", [np.zeros(3), np.array([1e-33, 0.0, 2e-33])])
def test_torque_free_long_horizon(wd):
    """Torque-free sphere (and below TORQUE_FREE_THRESHOLD): |omega0| t in dd (was 9.3e-9 rad at 1e8 s)."""
    w0 = np.array([0.3, -0.7, 1.1])
    R = sphere_attitude(LONG, w0, wd)
    # the neglected torque below the threshold turns by <= U t^2 / 2 <= 2**-54 rad
    assert rotation_angle_between(R, _mp_torque_free(LONG, w0)).max() <= DD_LEVEL


@pytest.mark.parametrize(
    "k, x0, I, level",
    [
        (0.744, 20.0, 1.0, DD_LEVEL),  # asymptotic (1/x) expansion only, x >= X
        (9.5, 20.0, 2.0, DD_LEVEL),
        (0.744, 7.54, 1.0, MIDDLE_LEVEL),  # starts in the Taylor-stepped middle
        (5.0, -30.0, 3.0, MIDDLE_LEVEL),  # crosses the whole middle
    ],
)
def test_oblique_1f1_route_long_horizon(k, x0, I, level):
    """k < 10: Theta = s^2/(4U) + mu ln|x| in dd (was 1e-8 rad at 1e6 s, 1e-4 rad at 1e8 s)."""
    w0, wd = _case_kx(k, x0)
    t = np.concatenate([[1e2], LONG])
    _, R = sphere(t, I, wd * I, w0)
    Rr = _mp_oblique(t, w0, wd * I, I, dps=50 + int(0.2 * k * k))
    assert rotation_angle_between(R, Rr).max() <= level


def test_oblique_adiabatic_route_long_horizon():
    """k = 42 (superadiabatic route, dd half-angle J; was 2.6e-8 rad at 1e6 s) against the Weber functions."""
    w0 = np.array([0.3, -0.7, 1.1])
    wd = np.array([0.0007, 0.0003, -0.0004])
    Rr = _mp_oblique(LONG, w0, wd, dps=50 + int(0.2 * _k(w0, wd) ** 2))
    assert rotation_angle_between(sphere_attitude(LONG, w0, wd), Rr).max() <= DD_LEVEL


@pytest.mark.parametrize("U", [1e-16, 1e-21])
def test_weak_torque_adiabatic_long_horizon(U):
    """k = 1e8, 4e10: the cancellation-free J in dd (U = 1e-21 was 3e-8 rad at 1e8 s).

    Reference: the leading adiabatic solution at 50 digits, whose neglected terms
    are ~1/k^2 <= 1e-16.
    """
    w0 = np.array([0.3, -0.7, 1.1])
    wd = U * np.array([0.3, 0.5, -0.8])
    Rr = _mp_oblique(LONG, w0, wd, method="adiabatic", dps=60)
    assert rotation_angle_between(sphere_attitude(LONG, w0, wd), Rr).max() <= DD_LEVEL


# --------------------------------------------------------------------------
# the middle stepped from x = 0: Phi_+(0) and the connection N in closed form
# --------------------------------------------------------------------------
def test_arg_gamma_against_mpmath():
    """Im ln Gamma(x0 + i y), x0 = 1/2, 1, y in [0, 12.5] (mu = 2y < 25 for k < 10), and beyond:
    within 2e-15 absolute of 40-digit mpmath (seen 9.4e-16; the values reach ~20, 80 at y = 40)."""
    from rigidspin.analytic.spherical import _arg_gamma

    rng = np.random.default_rng(41)
    y = np.concatenate([[0.0, 1e-300, 12.5], np.geomspace(1e-12, 12.5, 40), rng.uniform(0.0, 12.5, 160)])
    big = rng.uniform(12.5, 40.0, 20)
    with mp.workdps(40):
        for x0 in (0.5, 1.0):
            for ys, tol in ((y, 2e-15), (big, 4e-15)):
                hi, lo = _arg_gamma(x0, (ys, np.zeros_like(ys)))
                ref = [mp.im(mp.loggamma(mp.mpf(x0) + 1j * mp.mpf(float(v)))) for v in ys]
                err = max(abs(float(mp.mpf(float(h)) + mp.mpf(float(q)) - r)) for h, q, r in zip(hi, lo, ref))
                assert err <= tol, (x0, err)


def _mp_phi_plus(k, x):
    """First column of Phi_+ at x (40 digits): exp(-pi mu/4) D_{i mu}(e^{-i pi/4} x) and
    (2 / (i k)) times its derivative minus x / k times it (from (*))."""
    with mp.workdps(40):
        m, kk, xx = mp.mpf(float(k)) ** 2 / 4, mp.mpf(float(k)), mp.mpf(float(x))
        c, z = mp.exp(-mp.pi * m / 4), mp.exp(-1j * mp.pi / 4)
        chi1 = c * mp.pcfd(1j * m, z * xx)
        d = c * mp.diff(lambda v: mp.pcfd(1j * m, z * v), xx)
        return complex(chi1), complex(2 / (1j * kk) * d - xx * chi1 / kk)


def test_origin_column_and_connection_against_weber_functions():
    """Phi_+(0) (closed form) against mpmath's D_nu within 2e-15 (seen 1.1e-15); the connection
    N: Phi_-(x) N (the 1/x expansion at x <= -X times N) equals Phi_+ continued there (mpmath)
    within 2e-15 (seen 7.8e-16), and |N_11| is the Landau-Zener amplitude e^{-pi k^2/4}."""
    from rigidspin.analytic import spherical as sp
    from rigidspin.special.eft import dd_add, dd_mul, reduce_2pi
    from rigidspin.special.eft import two_prod as _two_prod

    rng = np.random.default_rng(42)
    for k in np.concatenate([[1e-4, 0.05, 9.99], rng.uniform(0.1, 9.9, 9)]):
        mu = np.array([0.25 * k * k])
        a, b, na, nb = sp._origin_column((mu, np.zeros(1)))
        ra, rb = _mp_phi_plus(k, 0.0)
        assert abs(a[0] - ra) <= 2e-15 and abs(b[0] - rb) <= 2e-15, k
        assert na[0] == pytest.approx(np.exp(-np.pi * mu[0]), rel=1e-15, abs=0)
        assert abs(abs(na[0]) ** 2 + abs(nb[0]) ** 2 - 1.0) <= 1e-15
        X, nt = sp._asym_plan(float(k))
        x = -1.3 * X
        # Theta(x) = x^2/4 + mu ln|x| in double-double (a double sum of ~140 rad is off by 1e-14)
        q = dd_mul(_two_prod(np.array([x]), np.array([x])), (0.25, 0.0))
        th = reduce_2pi(*dd_add(q, dd_mul((mu, np.zeros(1)), sp._dd_log((np.array([-x]), np.zeros(1))))))
        F = sp._asym_fund(np.array([x]), float(k), nt, th)[0] @ sp._su2(na, nb)[0]
        ra, rb = _mp_phi_plus(k, x)
        assert abs(F[0, 0] - ra) <= 2e-15 and abs(F[1, 0] - rb) <= 2e-15, k


@pytest.mark.parametrize("k", [3.3, 8.7])
@pytest.mark.parametrize(
    "layout",
    [
        (0.9, [2.0]),  # positive side walked down from X
        (0.2, [1.5, 0.6]),  # positive side walked up from x = 0
        (-0.9, [1.2, -0.5]),  # negative side walked up from -X (F(-X) = Phi_-(-X) N)
        (-0.2, [1.4, -0.8]),  # negative side walked down from x = 0
        (0.3, [-1.5, -0.7, 0.7, 1.5]),  # points past -X (N) and in the middle on both sides
    ],
)
def test_full_middle_layouts_against_weber_functions(k, layout):
    """x-ranges reaching past X with points in the middle: the scalar path (middle stepped from
    x = 0) and the numpy batch path (each side walked from 0 or from +-X, whichever is shorter;
    the layouts above take each of the four starts) against the 50-digit Weber functions."""
    from rigidspin.analytic import spherical as sp

    X, _ = sp._asym_plan(k)
    x0, xs = layout
    U = 1e-3
    w0, wd = _case_kx(k, x0 * X, U)
    t = (np.array(xs) * X - x0 * X) / np.sqrt(U)
    Rr = _mp_oblique(t, w0, wd, dps=50 + int(0.2 * k * k))
    _, Rs = sphere(t, 1.0, wd, w0)
    _, Rb, bad = sp.sphere_batch(t, np.array([1.0]), wd[None], w0[None], engine="numpy")
    assert not bad.any()
    assert rotation_angle_between(Rs, Rr).max() <= MIDDLE_LEVEL
    assert rotation_angle_between(Rb[0], Rr).max() <= MIDDLE_LEVEL
