"""Euler-Poinsot motion (rigidspin.analytic.torque_free) held to integration of the full equations.

References: a Taylor-series integrator of Euler's equations and ``dR/dt = R [w]x``
in long double (64-bit mantissa, order 28, about 1e-16 rad over 100 revolutions;
written here, independent of the code under test) where DOP853 at rtol 1e-13
(``numerical.propagate``) is itself the limit (~1e-12 rad over 100 revolutions);
DOP853 as a second reference at its own accuracy; mpmath (40 digits) for the
special functions, the parameter mc and the omega of near-separatrix cases over
many periods; the flow property, invariants and the ODE residual (finite
differences) out to t = 1e8 s. Attitude errors are rotation angles in rad.
"""

from __future__ import annotations

import itertools
import math

import mpmath as mp
import numpy as np
import pytest

import rigidspin
from rigidspin.analytic import torque_free as tf
from rigidspin.analytic.axisymmetric import theorem5
from rigidspin.analytic.spherical import sphere
from rigidspin.numerical import propagate
from rigidspin.rotations import dcm_from_quaternion, orthonormality_error, rotation_angle_between, skew

RAD = 1.0
EPS = np.finfo(float).eps
ATT_TOL = 1e-12 * RAD  # attitude vs the long-double reference over 100 revolutions
OMEGA_TOL = 1e-13  # relative to max |omega|
# vs DOP853 rtol 1e-13 over 100 revolutions: DOP853 itself errs by 1e-12..1.2e-10 rad on these
# cases (the long-double reference agrees with the closed form to < 1e-12 on the same ones)
DOP_ATT_TOL = 5e-10 * RAD
DOP_OMEGA_TOL = 1e-10
N_REV = 100
PERMS = list(itertools.permutations(range(3)))


# ---------------------------------------------------------------------------
# the independent reference: Taylor series in long double
# ---------------------------------------------------------------------------


def taylor_reference(t, inertia, omega0, R0=None, *, order=28, hfac=0.5):
    """Integrate Euler's equations and dR/dt = R [w]x by Taylor series in long double.

    The Taylor coefficients follow from the quadratic right-hand sides by Cauchy
    products (w_{n+1} = k (w_j * w_k)_n / (n+1), R_{n+1} = (R * [w]x)_n / (n+1));
    steps of at most ``hfac / |omega0|`` land exactly on the output times.
    """
    ld = np.longdouble
    I1, I2, I3 = (ld(float(v)) for v in inertia)
    k = np.array([(I2 - I3) / I1, (I3 - I1) / I2, (I1 - I2) / I3], dtype=ld)
    w = np.asarray(omega0, dtype=float).astype(ld)
    R = (np.eye(3) if R0 is None else np.asarray(R0, dtype=float)).astype(ld)
    hmax = hfac / float(np.linalg.norm(omega0))
    W = np.zeros((order + 1, 3), dtype=ld)
    Rc = np.zeros((order + 1, 3, 3), dtype=ld)
    S = np.zeros((order + 1, 3, 3), dtype=ld)
    inv = np.array([ld(1) / ld(n + 1) for n in range(order)], dtype=ld)
    out_w, out_R = [], []
    tcur = ld(0)
    for tn in np.asarray(t, dtype=float):
        span = ld(tn) - tcur
        ns = int(np.ceil(float(span) / hmax)) if span > 0 else 0
        h = span / ld(max(ns, 1))
        for _ in range(ns):
            W[0] = w
            Rc[0] = R
            for n in range(order):
                x = W[n::-1] if n else W[:1]
                y = W[: n + 1]
                a, b, c = y[:, 1] @ x[:, 2], y[:, 2] @ x[:, 0], y[:, 0] @ x[:, 1]
                S[n, 0, 1], S[n, 0, 2], S[n, 1, 0] = -W[n, 2], W[n, 1], W[n, 2]
                S[n, 1, 2], S[n, 2, 0], S[n, 2, 1] = -W[n, 0], -W[n, 1], W[n, 0]
                W[n + 1] = k * np.array([a, b, c], dtype=ld) * inv[n]
                Rc[n + 1] = np.matmul(Rc[: n + 1], S[n::-1] if n else S[:1]).sum(axis=0) * inv[n]
            w = W[order].copy()
            Rn = Rc[order].copy()
            for n in range(order - 1, -1, -1):
                w = W[n] + h * w
                Rn = Rc[n] + h * Rn
            R = Rn
        tcur = ld(tn)
        out_w.append(w.copy())
        out_R.append(R.copy())
    return np.array(out_w).astype(float), np.array(out_R).astype(float)


# ---------------------------------------------------------------------------
# seeded random bodies and states
# ---------------------------------------------------------------------------


def random_rotation(rng):
    return dcm_from_quaternion(rng.normal(size=4))


def random_sorted_body(rng):
    """I_lo < I_mid < I_hi, kg m^2, with the triangle inequality."""
    lo = rng.uniform(1.0, 10.0)
    mid = lo * rng.uniform(1.1, 2.0)
    hi = min(mid * rng.uniform(1.1, 2.0), 0.98 * (lo + mid))
    return np.array([lo, mid, hi])


def near_axis_omega(rng, axis, spread=0.35):
    """Rate of order 1 rad/s mostly about sorted axis 0 (minor), 1 (intermediate) or 2 (major)."""
    w = rng.normal(size=3) * spread
    w[axis] = rng.choice([-1.0, 1.0]) * rng.uniform(0.8, 1.5)
    return w


def near_separatrix_omega(rng, Is, mc_target, side):
    """A state with H^2 - 2 T I_mid = side * (small), giving mc ~ mc_target (sorted axes)."""
    A, B, C = Is
    wb = rng.choice([-1.0, 1.0]) * rng.uniform(0.8, 1.2)
    wa = rng.choice([-1.0, 1.0]) * rng.uniform(0.2, 0.6)
    P = B * (B - A) * wb**2 + C * (C - A) * wa**2 * A * (B - A) / (C * (C - B))
    S = side * mc_target * (C - B) * P / (C - A)
    wc2 = (A * (B - A) * wa**2 + S) / (C * (C - B))
    return np.array([wa, wb, rng.choice([-1.0, 1.0]) * np.sqrt(wc2)])


def permuted(Is, w, perm):
    """The same physical body with its axes listed in the order ``perm``."""
    p = np.asarray(perm)
    return Is[p], w[p]


def span(w0, n_rev=N_REV):
    return n_rev * 2.0 * np.pi / np.linalg.norm(w0)


def errors(omega, R, ref_w, ref_R):
    att = float(rotation_angle_between(R, ref_R).max())
    om = float(np.abs(omega - ref_w).max() / np.abs(ref_w).max())
    return att, om


def check_taylor(I, w0, R0, T, n=9, omega_tol=OMEGA_TOL):
    t = np.linspace(0.0, T, n)
    omega, R = tf.euler_poinsot(t, I, w0, R0)
    rw, rR = taylor_reference(t, I, w0, R0)
    att, om = errors(omega, R, rw, rR)
    assert att <= ATT_TOL, f"attitude error {att:.3g} rad"
    assert om <= omega_tol, f"relative omega error {om:.3g}"
    assert orthonormality_error(R).max() <= 1e-14
    return att, om


# ---------------------------------------------------------------------------
# private special functions against mpmath
# ---------------------------------------------------------------------------


def mp_closed_form(Is, w, t, *, attitude=False):
    """omega (L&L Eq. 37.10) and, optionally, R_NB (R0 = identity) of the closed form in mpmath (40 digits).

    Sorted axes ``Is`` (A < B < C); either side of the separatrix (``S < 0``: the
    roles of A and C exchanged in the right-handed frame (e_hi, e_mid, -e_lo)). The
    attitude evaluates the module's derived phi(t) (module docstring) in mpmath: it
    checks the double-precision arithmetic (reduction modulo 2K, Pi(n | m), R_J);
    the formula itself is held to the Taylor integrator in the tests below.
    """
    mp.mp.dps = 40
    A, B, C = (mp.mpf(float(v)) for v in Is)
    wa, wb, wc = (mp.mpf(float(v)) for v in w)
    minor = C * (C - B) * wc**2 - A * (B - A) * wa**2 < 0
    if minor:
        A, C, wa, wc = C, A, wc, -wa
    Q = A * (C - A) * wa**2 + B * (C - B) * wb**2
    P = B * (B - A) * wb**2 + C * (C - A) * wc**2
    m = (B - A) * Q / ((C - B) * P)
    lam = mp.sqrt((C - B) * P / (A * B * C)) * mp.sign(wc) * mp.sign(C - B)
    al = [mp.sqrt(Q / (A * (C - A))), mp.sqrt(Q / (B * (C - B))), mp.sqrt(P / (C * (C - A)))]
    u0 = mp.ellipf(mp.atan2(wb / al[1], wa / al[0]), m)
    H = mp.sqrt((A * wa) ** 2 + (B * wb) ** 2 + (C * wc) ** 2)
    n = -C * (B - A) / (A * (C - B))
    K, Pc = mp.ellipk(m), mp.ellippi(n, m)

    def w_of(u):
        return [al[0] * mp.ellipfun("cn", u, m=m), al[1] * mp.ellipfun("sn", u, m=m),
                mp.sign(wc) * al[2] * mp.ellipfun("dn", u, m=m)]

    def pi_am(u):  # Pi(n; am u | m) by quasi-periodicity
        j = mp.nint(u / (2 * K))
        r = u - 2 * K * j
        return 2 * j * Pc + mp.ellippi(n, mp.atan2(mp.ellipfun("sn", r, m=m), mp.ellipfun("cn", r, m=m)), m)

    def m313(u, ph):  # R_IB' = Rz(phi) Rx(theta) Rz(psi), L&L 37.12-37.13
        x, y, z = (I_ * v for I_, v in zip((A, B, C), w_of(u)))
        ht = mp.sqrt(x * x + y * y)
        rz = mp.matrix([[mp.cos(ph), -mp.sin(ph), 0], [mp.sin(ph), mp.cos(ph), 0], [0, 0, 1]])
        rx = mp.matrix([[1, 0, 0], [0, z / H, -ht / H], [0, ht / H, z / H]])
        return rz * rx * mp.matrix([[y / ht, -x / ht, 0], [x / ht, y / ht, 0], [0, 0, 1]])

    Qp = mp.matrix([[0, 0, 1], [0, 1, 0], [-1, 0, 0]]) if minor else mp.eye(3)  # w_B' = Qp w_B
    M0, P0 = m313(u0, 0), pi_am(u0)
    om, R = [], []
    for ti in t:
        u = u0 + lam * mp.mpf(float(ti))
        om.append([float(v) for v in (Qp.T * mp.matrix(w_of(u)))])
        if attitude:
            ph = H * mp.mpf(float(ti)) / C + H * (C - A) / (A * C * lam) * (pi_am(u) - P0)
            R.append(np.array((Qp.T * M0.T * m313(u, ph) * Qp).tolist(), dtype=float))
    return np.array(om), (np.array(R) if attitude else None)


@pytest.mark.parametrize("mc_target", [1e-3, 1e-6, 1e-9])
@pytest.mark.parametrize("side", [-1, 1])
def test_near_separatrix_100_revolutions_against_mpmath(mc_target, side):
    # K and the reduction modulo 2K in double-double (special.elliptic): measured 1.7e-15..3.4e-15
    # (omega, relative) and 1.7e-13..2.5e-13 rad (attitude, eps times the phase) here; with the
    # former private helpers (K in double) omega was 2.3e-14..5.1e-14
    rng = np.random.default_rng(1300 + 10 * side + int(-np.log10(mc_target)))
    Is = random_sorted_body(rng)
    w = near_separatrix_omega(rng, Is, mc_target, side)
    t = np.concatenate([np.linspace(0.0, span(w), 30), span(w) * rng.uniform(0.9, 1.0, 30)])
    ref_w, ref_R = mp_closed_form(Is, w, t, attitude=mc_target == 1e-6)
    omega, R = tf.euler_poinsot(t, Is, w)
    err = np.abs(omega - ref_w).max() / np.abs(ref_w).max()
    assert err <= 1e-14, err
    if ref_R is not None:
        assert rotation_angle_between(R, ref_R).max() <= 1e-12 * RAD


@pytest.mark.parametrize("seed", range(4))
def test_parameter_mc_is_exact(seed):
    # mc = 1 - m from the inertia and initial rate without cancellation: against 50 digits
    mp.mp.dps = 50
    rng = np.random.default_rng(seed)
    Is = random_sorted_body(rng)
    for mc_target in (1e-3, 1e-8, 1e-12):
        for side in (-1, 1):
            w = near_separatrix_omega(rng, Is, mc_target, side)
            A, B, C = (mp.mpf(float(v)) for v in Is)
            wa, wb, wc = (mp.mpf(float(v)) for v in w)
            S = C * (C - B) * wc**2 - A * (B - A) * wa**2
            P = B * (B - A) * wb**2 + C * (C - A) * wc**2
            Q = A * (C - A) * wa**2 + B * (C - B) * wb**2
            if S > 0:
                mc_ref = (C - A) * S / ((C - B) * P)
            else:  # circulation about the minor axis: the roles of A and C exchanged
                mc_ref = (C - A) * (-S) / ((B - A) * Q)
            got = tf.invariants(Is, w)
            assert got["regime"] == ("major" if S > 0 else "minor")
            assert abs(got["mc"] - mc_ref) <= 8 * EPS * mc_ref
            assert 0.2 * mc_target < got["mc"] < 5 * mc_target


# ---------------------------------------------------------------------------
# against the long-double reference, >= 100 revolutions, every inertia order
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("perm", [q if i in (0, 3) else pytest.param(q, marks=pytest.mark.slow)
                                  for i, q in enumerate(PERMS)])  # two orders in make test, all six in make sweep
@pytest.mark.parametrize("axis", [0, 2])
def test_near_minor_and_major_axis(perm, axis):
    rng = np.random.default_rng(100 + 10 * axis + PERMS.index(perm))
    Is = random_sorted_body(rng)
    w = near_axis_omega(rng, axis)
    I, w0 = permuted(Is, w, perm)
    assert tf.invariants(I, w0)["regime"] == ("minor" if axis == 0 else "major")
    check_taylor(I, w0, random_rotation(rng), span(w0))


@pytest.mark.parametrize("side", [-1, 1])
@pytest.mark.parametrize("perm", [PERMS[0], PERMS[5]])
def test_near_intermediate_axis(side, perm):
    rng = np.random.default_rng(200 + side + PERMS.index(perm))
    Is = random_sorted_body(rng)
    w = near_separatrix_omega(rng, Is, 1e-3, side)
    I, w0 = permuted(Is, w, perm)
    check_taylor(I, w0, random_rotation(rng), span(w0))


@pytest.mark.parametrize("mc_target", [1e-6, 1e-9, 1e-12])
def test_close_to_separatrix_one_flip(mc_target):
    # The flip time depends on mc like K ~ ln(4/sqrt(mc)): an integration error
    # delta in the invariants moves it by ~delta/mc. Long double (1e-19) still
    # resolves one omega period at mc = 1e-12 to the tolerances below.
    rng = np.random.default_rng(300 + int(-np.log10(mc_target)))
    Is = random_sorted_body(rng)
    w = near_separatrix_omega(rng, Is, mc_target, rng.choice([-1, 1]))
    perm = PERMS[rng.integers(6)]
    I, w0 = permuted(Is, w, perm)
    inv = tf.invariants(I, w0)
    t = np.linspace(0.0, 1.05 * inv["period"], 9)
    omega, R = tf.euler_poinsot(t, I, w0, random_rotation(rng))
    rw, rR = taylor_reference(t, I, w0, R[0])
    att, om = errors(omega, R, rw, rR)
    tol = 1e-13 + 1e-19 / mc_target * 10  # the reference's own error, ~ its invariants' error / mc
    assert om <= tol and att <= tol, (om, att)


@pytest.mark.parametrize("mc_target", [1e-6, 1e-12])
def test_near_separatrix_omega_many_periods_against_mpmath(mc_target):
    # omega of L&L Eq. 37.10 evaluated in mpmath (40 digits, m from the exact
    # inputs) 30 periods out: checks the phase, period and parameter in double.
    mp.mp.dps = 40
    rng = np.random.default_rng(400)
    Is = random_sorted_body(rng)
    w = near_separatrix_omega(rng, Is, mc_target, 1)  # circulation about the major axis
    A, B, C = (mp.mpf(float(v)) for v in Is)
    wa, wb, wc = (mp.mpf(float(v)) for v in w)
    Q = A * (C - A) * wa**2 + B * (C - B) * wb**2
    P = B * (B - A) * wb**2 + C * (C - A) * wc**2
    m = (B - A) * Q / ((C - B) * P)
    lam = mp.sqrt((C - B) * P / (A * B * C)) * mp.sign(wc) * mp.sign(C - B)
    al = [mp.sqrt(Q / (A * (C - A))), mp.sqrt(Q / (B * (C - B))), mp.sqrt(P / (C * (C - A)))]
    phi0 = mp.atan2(wb / al[1], wa / al[0])
    u0 = mp.ellipf(phi0, m)
    period = float(4 * mp.ellipk(m) / abs(lam))
    t = np.array([0.37, 10.3, 29.7]) * period
    omega, _ = tf.euler_poinsot(t, Is, w)
    for i, ti in enumerate(t):
        u = u0 + lam * mp.mpf(float(ti))
        ref = [al[0] * mp.ellipfun("cn", u, m=m), al[1] * mp.ellipfun("sn", u, m=m),
               mp.sign(wc) * al[2] * mp.ellipfun("dn", u, m=m)]
        err = max(abs(omega[i, k] - ref[k]) for k in range(3)) / max(abs(x) for x in ref)
        # the phase error ~ eps * lambda t, amplified in omega by |d omega/du| / |omega| <~ 1
        assert err <= 4e-15 * (1 + float(abs(lam)) * ti), (i, float(err))


# ---------------------------------------------------------------------------
# on the separatrix, pure spins, DOP853, outside test problems
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("perm", PERMS)
def test_exactly_on_the_separatrix(perm):
    # I = (3, 4, 6): C (C - B) = 12 = 4 A (B - A), so w_lo = 2 w_hi gives H^2 = 2 T I_mid exactly
    Is = np.array([3.0, 4.0, 6.0])
    rng = np.random.default_rng(500 + PERMS.index(perm))
    for _ in range(2):
        s = rng.choice([-1.0, 1.0], size=3)
        w = np.array([2.0 * s[0] * 0.25, s[1] * rng.uniform(0.2, 1.0), s[2] * 0.25])
        I, w0 = permuted(Is, w, perm)
        assert tf.invariants(I, w0)["regime"] == "separatrix"
        # asymptotic approach to the intermediate axis: integration amplifies its
        # own errors by exp(lambda t); lambda t <= 8 keeps the reference good
        lam = abs(tf.invariants(I, w0)["lambda"])
        t = np.linspace(-8.0 / lam, 8.0 / lam, 7)
        omega, R = tf.euler_poinsot(t, I, w0, random_rotation(rng))
        rw, rR = taylor_reference(t[3:], I, w0, R[3])
        att, om = errors(omega[3:], R[3:], rw, rR)
        assert att <= 1e-13 and om <= 1e-14, (att, om)
        # and backwards in time: the reversed motion from the same state
        rw, rR = taylor_reference(-t[3::-1], I, -w0, R[3])
        att, om = errors(-omega[3::-1], R[3::-1], rw, rR)
        assert att <= 1e-13 and om <= 1e-14, (att, om)


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("perm", [PERMS[0], PERMS[3]])
def test_pure_spin_about_any_principal_axis(axis, perm):
    rng = np.random.default_rng(600 + axis)
    Is = random_sorted_body(rng)
    w = np.zeros(3)
    w[axis] = rng.uniform(0.5, 2.0) * rng.choice([-1.0, 1.0])
    I, w0 = permuted(Is, w, perm)
    R0 = random_rotation(rng)
    t = np.array([0.0, 1.0, 1e3, 1e6])
    omega, R = tf.euler_poinsot(t, I, w0, R0)
    assert np.array_equal(omega, np.broadcast_to(w0, omega.shape))  # constant, even about the unstable axis
    # R = R0 rot(axis, |w| t): compare with the rotation angle formed in mpmath
    mp.mp.dps = 30
    k = int(np.flatnonzero(w0)[0])
    for i, ti in enumerate(t):
        ang = float(mp.fmod(mp.mpf(float(w0[k])) * mp.mpf(float(ti)), 2 * mp.pi))
        e = np.zeros(3)
        e[k] = 1.0
        ref = R0 @ (np.eye(3) + np.sin(ang) * skew(e) + (1 - np.cos(ang)) * skew(e) @ skew(e))
        assert rotation_angle_between(R[i], ref) <= 4e-16 * (1 + abs(ang))


@pytest.mark.parametrize("seed", range(3))
def test_against_dop853(seed):
    rng = np.random.default_rng(700 + seed)
    Is = random_sorted_body(rng)
    w = near_axis_omega(rng, [0, 2, 1][seed], spread=0.5)
    I, w0 = permuted(Is, w, PERMS[rng.integers(6)])
    R0 = random_rotation(rng)
    t = np.linspace(0.0, span(w0), 41)
    omega, R = tf.euler_poinsot(t, I, w0, R0)
    ref = propagate(t, I, w0, R0=R0, rtol=1e-13)
    att, om = errors(omega, R, ref.omega, ref.R_NB)
    assert att <= DOP_ATT_TOL and om <= DOP_OMEGA_TOL, (att, om)


def test_hipparchus_test_problem_7():
    # Hipparchus' TestProblem7 (free rigid body): I = (3/8, 1/2, 5/8), omega0 = (5, 0, 4)
    I = np.array([0.375, 0.5, 0.625])
    w0 = np.array([5.0, 0.0, 4.0])
    assert tf.invariants(I, w0)["regime"] == "major"
    check_taylor(I, w0, None, span(w0), n=11)
    t = np.linspace(0.0, 20.0, 201)
    omega, R = tf.euler_poinsot(t, I, w0)
    ref = propagate(t, I, w0, rtol=1e-13)
    att, om = errors(omega, R, ref.omega, ref.R_NB)
    assert att <= DOP_ATT_TOL and om <= DOP_OMEGA_TOL


# ---------------------------------------------------------------------------
# continuity with the axisymmetric and spherical solutions
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("delta", [0.0, 1e-15, 1e-12, 1e-9, 1e-6])
def test_continuous_with_theorem5_as_I1_tends_to_I2(delta):
    rng = np.random.default_rng(800)
    Ia, I3 = 4.0, 6.5
    for _ in range(3):
        w0 = rng.normal(size=3)
        R0 = random_rotation(rng)
        t = np.linspace(0.0, span(w0, 20), 9)
        omega, R = tf.euler_poinsot(t, [Ia, Ia * (1 + delta), I3], w0, R0)
        wr, Rr = theorem5(t, Ia, I3, w0, R0)
        turned = np.linalg.norm(w0) * t[-1]
        tol = 1e-13 * (1 + turned) + 10 * delta * turned
        assert rotation_angle_between(R, Rr).max() <= tol
        assert np.abs(omega - wr).max() <= tol * np.linalg.norm(w0)


@pytest.mark.parametrize("delta", [0.0, 1e-15, 1e-12, 1e-9, 1e-6])
def test_continuous_with_theorem5_as_I2_tends_to_I3(delta):
    # symmetric about user axis 1: theorem5 in the cyclically relabelled frame (2, 3, 1)
    rng = np.random.default_rng(900)
    Ia, I1 = 4.0, 7.5
    P = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])  # w' = P w, proper
    for _ in range(3):
        w0 = rng.normal(size=3)
        R0 = random_rotation(rng)
        t = np.linspace(0.0, span(w0, 20), 9)
        omega, R = tf.euler_poinsot(t, [I1, Ia, Ia * (1 + delta)], w0, R0)
        wr, Rr = theorem5(t, Ia, I1, P @ w0, R0 @ P.T)
        turned = np.linalg.norm(w0) * t[-1]
        tol = 1e-13 * (1 + turned) + 10 * delta * turned
        assert rotation_angle_between(R, Rr @ P).max() <= tol
        assert np.abs(omega - wr @ P).max() <= tol * np.linalg.norm(w0)


@pytest.mark.parametrize("delta", [0.0, 1e-15, 1e-12, 1e-9])
def test_continuous_with_the_sphere(delta):
    rng = np.random.default_rng(1000)
    I0 = 3.0
    for _ in range(3):
        d = rng.uniform(-1.0, 1.0, 3) * delta
        w0 = rng.normal(size=3)
        R0 = random_rotation(rng)
        t = np.linspace(0.0, span(w0, 20), 9)
        omega, R = tf.euler_poinsot(t, I0 * (1 + d), w0, R0)
        wr, Rr = sphere(t, I0, np.zeros(3), w0, R0)
        turned = np.linalg.norm(w0) * t[-1]
        tol = 1e-13 * (1 + turned) + 10 * delta * turned
        assert rotation_angle_between(R, Rr).max() <= tol
        assert np.abs(omega - wr).max() <= tol * np.linalg.norm(w0)


# ---------------------------------------------------------------------------
# long horizons: kinematics residual, invariants, flow property
# ---------------------------------------------------------------------------


def body_cases():
    rng = np.random.default_rng(1100)
    out = []
    for axis, mc in ((0, None), (2, None), (1, 1e-9)):
        Is = random_sorted_body(rng)
        w = near_axis_omega(rng, axis) if mc is None else near_separatrix_omega(rng, Is, mc, 1)
        I, w0 = permuted(Is, w, PERMS[rng.integers(6)])
        out.append((I, w0, random_rotation(rng)))
    return out


@pytest.mark.parametrize("k", range(3))
def test_kinematics_residual_and_invariants_to_1e8(k):
    I, w0, R0 = body_cases()[k]
    h = 2.0**-9  # s; t +- h, t +- 2h exact doubles at every t below
    for tc in (1e2, 1e5, 1e8):
        t = tc + np.array([-2 * h, -h, 0.0, h, 2 * h])
        omega, R = tf.euler_poinsot(t, I, w0, R0)
        dR = (R[0] - 8 * R[1] + 8 * R[3] - R[4]) / (12 * h)  # 4th-order central difference
        res = np.abs(R[2].T @ dR - skew(omega[2])).max()
        wn = np.linalg.norm(w0) * max(I) / min(I)
        assert res <= 1e-10 * wn, (tc, res)
        dw = (omega[0] - 8 * omega[1] + 8 * omega[3] - omega[4]) / (12 * h)
        euler = (np.roll(I, -1) - np.roll(I, -2)) * np.roll(omega[2], -1) * np.roll(omega[2], -2) / I
        assert np.abs(dw - euler).max() <= 1e-10 * wn**2
        # inertial angular momentum and kinetic energy: constant to round-off
        hN0 = R0 @ (I * w0)
        hN = np.einsum("nij,nj->ni", R, I * omega)
        assert np.abs(hN - hN0).max() <= 1e-14 * np.linalg.norm(hN0)
        T0 = w0 @ (I * w0)
        assert np.abs(np.einsum("ni,ni->n", omega, I * omega) - T0).max() <= 1e-14 * T0


@pytest.mark.parametrize("k", range(3))
def test_flow_property_to_1e8(k):
    I, w0, R0 = body_cases()[k]
    wn = np.linalg.norm(w0)
    mc = tf.invariants(I, w0)["mc"]
    for t1, t2 in ((37.0, 91.0), (3.3e4, 7.7e5), (4.1e7, 5.9e7)):
        w1, R1 = tf.euler_poinsot(t1, I, w0, R0)
        w2, R2 = tf.euler_poinsot(t2, I, w1, R1)
        wd, Rd = tf.euler_poinsot(t1 + t2, I, w0, R0)
        turned = wn * (t1 + t2)
        # restarting from the rounded state changes the rates by ~eps: phase error ~ eps * angle;
        # near the separatrix the rounding of the state moves mc by ~eps relative to mc (the
        # problem's own conditioning, eps/mc), and with it the period
        tol = 1e-14 + 20 * EPS * turned * (1.0 + 1e-3 / mc)
        assert rotation_angle_between(R2, Rd) <= tol, (t1, t2, rotation_angle_between(R2, Rd) / turned)
        assert np.abs(w2 - wd).max() <= tol * wn


def test_phase_refusal():
    with pytest.raises(ValueError, match="2\\*\\*52"):
        tf.euler_poinsot(1e17, [1.0, 2.0, 2.5], [0.3, 0.2, 1.0])
    out = tf.final_state_batch(np.array([1.0, 1e17]), [1.0, 2.0, 2.5], [0.3, 0.2, 1.0])
    assert list(out["errors"]) == [1] and "2**52" in out["errors"][1]
    assert np.all(np.isfinite(out["omega"][0])) and np.all(np.isnan(out["R_NB"][1]))


def test_scalar_and_shapes_and_R0_exact():
    I, w0, R0 = body_cases()[0]
    w, R = tf.euler_poinsot(0.0, I, w0, R0)
    assert w.shape == (3,) and R.shape == (3, 3)
    assert np.abs(w - w0).max() <= 4 * EPS * np.abs(w0).max()
    assert rotation_angle_between(R, R0) <= 4 * EPS
    w, R = tf.euler_poinsot([0.0, 1.0], I, w0, R0)
    assert w.shape == (2, 3) and R.shape == (2, 3, 3)
    with pytest.raises(ValueError, match="inertia"):
        tf.euler_poinsot(1.0, [1.0, -2.0, 2.5], w0)
    assert tf.applies(I, w0) is None
    assert "torque" in tf.applies(I, w0, torque=[0.0, 0.0, 1.0])


# ---------------------------------------------------------------------------
# batch kernel
# ---------------------------------------------------------------------------


def test_batch_equals_single_solves():
    rng = np.random.default_rng(1200)
    K = 60
    I = np.empty((K, 3))
    W = np.empty((K, 3))
    for k in range(K):
        Is = random_sorted_body(rng)
        kind = k % 6
        if kind < 3:
            w = near_axis_omega(rng, kind)
        elif kind == 3:
            w = near_separatrix_omega(rng, Is, 1e-10, rng.choice([-1, 1]))
        elif kind == 4:
            w = np.array([0.5, 0.7, 0.25])  # with Is (3, 4, 6): exactly on the separatrix
            Is = np.array([3.0, 4.0, 6.0])
        else:
            w = np.zeros(3)
            w[rng.integers(3)] = 1.3  # pure spin
        I[k], W[k] = permuted(Is, w, PERMS[rng.integers(6)])
    R0 = np.array([random_rotation(rng) for _ in range(K)])
    t = rng.uniform(0.0, 1e4, K)
    I[7] = [1.0, -1.0, 1.0]  # refused per sample
    out = tf.final_state_batch(t, I, W, R0)
    assert list(out["errors"]) == [7] and "inertia" in out["errors"][7]
    for k in range(K):
        if k == 7:
            continue
        w1, R1 = tf.euler_poinsot(t[k], I[k], W[k], R0[k])
        assert np.abs(out["omega"][k] - w1).max() <= 4 * EPS * np.abs(w1).max()
        # Carlson's R_J (special.elliptic) iterates until every element of the call has converged:
        # Pi(n | m) may differ by an ulp between a batch and a single solve, and the rotation about
        # the momentum by an ulp of its secular part, ~ eps * |omega| t (t <= 1e4 s here)
        att = rotation_angle_between(out["R_NB"][k], R1)
        assert att <= 1e-15 + 2 * EPS * np.linalg.norm(W[k]) * max(I[k]) / min(I[k]) * t[k], (k, att)
    # a shared R0 (3, 3) and a scalar time broadcast
    out2 = tf.final_state_batch(5.0, I[:3], W[:3], R0[0])
    w1, R1 = tf.euler_poinsot(5.0, I[1], W[1], R0[0])
    assert rotation_angle_between(out2["R_NB"][1], R1) <= 1e-15


# ---------------------------------------------------------------------------
# the shipped example cases
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["dzhanibekov-flip", "tumbling-asteroid"])
def test_examples_against_dop853(name):
    case = rigidspin.example(name)
    assert case.description and case.torque_body is None and case.torque_rotating is None
    omega, R = tf.euler_poinsot(case.t, case.inertia, case.omega0, case.R0)
    ref = propagate(case.t, case.inertia, case.omega0, R0=case.R0, rtol=1e-13)
    att, om = errors(omega, R, ref.omega, ref.R_NB)
    # the flips (mc ~ 5e-8) amplify DOP853's own error in the invariants by ~1/mc
    dop_tol = 1e-6 if name == "dzhanibekov-flip" else 1e-10
    assert att <= dop_tol and om <= dop_tol, (att, om)
    sub = slice(0, None, 100)
    rw, rR = taylor_reference(case.t[sub], case.inertia, case.omega0, case.R0)
    att, om = errors(omega[sub], R[sub], rw, rR)
    assert att <= 1e-11 and om <= 1e-11, (att, om)
    if name == "dzhanibekov-flip":
        # several flips: the intermediate-axis component changes sign repeatedly
        b = omega[:, 1]
        assert np.count_nonzero(np.diff(np.sign(b)) != 0) >= 6
    else:
        assert tf.invariants(case.inertia, case.omega0)["regime"] == "minor"  # long-axis mode


# ---------------------------------------------------------------------------
# exhaustive sweeps (slow)
# ---------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(8))
def test_sweep_all_regimes_all_orders(seed):
    rng = np.random.default_rng(5000 + seed)
    for perm in PERMS:
        Is = random_sorted_body(rng)
        for axis in (0, 2):
            I, w0 = permuted(Is, near_axis_omega(rng, axis, spread=rng.uniform(0.05, 1.0)), perm)
            check_taylor(I, w0, random_rotation(rng), span(w0), n=5)
        for mc in (1e-2, 1e-4):
            I, w0 = permuted(Is, near_separatrix_omega(rng, Is, mc, rng.choice([-1, 1])), perm)
            # near the separatrix omega's phase error (~eps lambda t) is amplified by |d omega/du|
            # during the flips: up to ~1.5e-13 relative over 100 revolutions at mc = 1e-4
            check_taylor(I, w0, random_rotation(rng), span(w0), n=5, omega_tol=3e-13)


@pytest.mark.parametrize("k", [2, 4, 6, 8])
@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_rod_like_bodies_against_mpmath(k, engine):
    # A << B <= C <= A + B (the triangle inequality makes a rod's two large moments nearly equal), spin
    # near the major axis: the characteristic n = -C (B - A) / (A (C - B)) is below -1e4 .. -1e16. Before
    # phi took its major-regime form H t / C + coef Pi (module docstring, "two forms of phi"), its
    # H t / A + coef J cancelled to C / A of its terms and the attitude was 1e-2 rad off at 2.5e5 s
    # (A / B = 2e-9); measured now: <= 3e-14 rad over 100 revolutions
    if engine == "numba":
        pytest.importorskip("numba")
    rng = np.random.default_rng(7100 + k)
    for _ in range(3):
        A = 10.0 ** (-k) * rng.uniform(0.5, 2.0)
        B = rng.uniform(1.0, 3.0)
        Is = np.array([A, B, B + A * rng.uniform(0.05, 0.95)])
        wc = rng.uniform(0.2, 2.0) * rng.choice([-1.0, 1.0])
        # S = C (C - B) w_c^2 - A (B - A) w_a^2 > 0 (the momentum circulates around the major axis C)
        wa = 0.9 * np.sqrt(Is[2] * (Is[2] - B) / (A * (B - A))) * wc * rng.uniform(-1.0, 1.0)
        w = np.array([wa, wc * rng.uniform(-2.0, 2.0), wc])
        inv = tf.invariants(Is, w)
        assert inv["regime"] == "major" and inv["n"] < -1e3
        t = np.sort(span(w) * rng.uniform(0.0, 1.0, 12))
        ref_w, ref_R = mp_closed_form(Is, w, t, attitude=True)
        omega, R = tf.euler_poinsot(t, Is, w, engine=engine)
        assert np.abs(omega - ref_w).max() <= 1e-14 * np.abs(ref_w).max()
        assert rotation_angle_between(R, ref_R).max() <= 1e-12 * RAD


@pytest.mark.parametrize("d", [1e-15, 1e-13, 1e-11, 1e-9])
def test_nearly_symmetric_bodies_in_fast_transverse_spin_have_no_roundoff_floor(d):
    # two moments equal to d (relative), a fast spin transverse to the near-symmetry axis: the elliptic
    # period is long beside the rotation; the plain difference Pi(n; am u) - Pi(n; am u0), times the large
    # coef, left up to 3e-11 rad at every time (torque_free's module docstring); by the addition theorem
    # the error is a few eps times the angle turned (measured <= 2.3e-14 rad at 100 s, 1150 rad turned)
    I = np.array([1.13600787, 1.0, 1.0 + d])
    w = np.array([3.74219567e-05, 1.11800860e01, -2.66834893e00])
    t = np.array([0.01, 1.0, 10.0, 100.0])
    o = np.argsort(I)
    _, ref_R = mp_closed_form(I[o], w[o], t, attitude=True)
    for engine in ("numpy", "auto"):
        _, R = tf.euler_poinsot(t, I[o], w[o], engine=engine)
        err = rotation_angle_between(R, ref_R)
        assert np.all(err <= 1e-14 * RAD + 4 * EPS * np.linalg.norm(w) * t), (engine, err)
    tr = rigidspin.solve(rigidspin.Case(inertia=I, omega0=w, t=t), "exact")
    assert not tr.warnings


# one representative in make test (n = -1); the others in make sweep
@pytest.mark.parametrize("n", [pytest.param(-0.3, marks=pytest.mark.slow), -1.0,
                               pytest.param(-7.5, marks=pytest.mark.slow), pytest.param(-2e3, marks=pytest.mark.slow)])
def test_addition_term_against_quadrature(n):
    # T = Pi(n; am u) + Pi(n; am v) - Pi(n; am (u + v)) = -n S R_C(X, G) (torque_free._addition_term, derived
    # from DLMF 19.26.9) against the defining integral in 20-digit mpmath (a 1e-13 check), u and v anywhere in (-3K, 3K)
    rng = np.random.default_rng(int(-10 * n))
    for m in (0.0, 1e-6, 0.4, 0.93, 1.0 - 1e-9):
        K = float(mp.ellipk(m))
        for _ in range(2):
            u, v = rng.uniform(-3.0, 3.0, 2) * K
            sn = [float(mp.ellipfun("sn", x, m=m)) for x in (u, v, u + v)]
            cn3 = float(mp.ellipfun("cn", u + v, m=m))
            dn2 = float(mp.ellipfun("dn", v, m=m))
            got = tf._addition_term(sn[0], sn[1], dn2, sn[2], cn3, n, m)

            def Pi(x):
                # pieces between multiples of K: the integrand's peaks (sn = 0, width ~ |n|^-1/2) at their ends
                j = int(abs(x) // K)
                pts = [0.0] + [math.copysign(i * K, x) for i in range(1, j + 1)] + [x]
                return mp.quad(lambda s: 1 / (1 - n * mp.ellipfun("sn", s, m=m) ** 2), pts)

            with mp.workdps(20):
                pu = Pi(u)
                ref = float(pu + Pi(v) - Pi(u + v))
            assert got == pytest.approx(ref, rel=1e-13, abs=1e-15 * max(1.0, abs(float(pu)))), (m, u, v)


def _physical_body(rng):
    """Moments over nine decades, in any order, that satisfy the triangle inequality (a Case accepts them)."""
    while True:
        I = 10.0 ** rng.uniform(-3.0, 6.0) * 10.0 ** rng.uniform(-4.0, 0.0, 3)
        if rng.random() < 0.3:  # a rod: A << B <= C <= A + B
            B = I[0]
            A = B * 10.0 ** rng.uniform(-8.0, -2.0)
            I = rng.permutation([A, B, B + A * rng.uniform(0.0, 1.0)])
        elif rng.random() < 0.2:  # two nearly equal moments
            I[1] = I[0] * (1.0 + rng.choice([1e-12, 1e-9, 1e-6]) * rng.uniform(-1.0, 1.0))
        s = np.sort(I)
        if s[0] + s[1] >= s[2] * (1.0 + 1e-12):
            return I


def _fuzz(seed, n_bodies):
    """Seeded sweep over the whole range (moments over nine decades, rates over eight, any signs and
    order, times up to 10 revolutions): both engines against the closed form in 40-digit mpmath.
    Tolerances: omega 1e-13 |omega|; attitude 1e-12 rad + 4 eps x angle turned."""
    rng = np.random.default_rng(seed)
    for _ in range(n_bodies):
        I = _physical_body(rng)
        w = rng.choice([-1.0, 1.0], 3) * 10.0 ** rng.uniform(-6.0, 2.0) * 10.0 ** rng.uniform(-3.0, 0.0, 3)
        if tf.invariants(I, w)["regime"] in ("stationary", "separatrix"):
            continue
        o = np.argsort(I)
        Is, ws = I[o], w[o]
        wn = np.linalg.norm(w)
        t = np.sort(10 * 2 * np.pi / wn * rng.uniform(0.0, 1.0, 4))
        ref_w, ref_R = mp_closed_form(Is, ws, t, attitude=True)
        for engine in ("numpy", "auto"):
            omega, R = tf.euler_poinsot(t, Is, ws, engine=engine)
            assert np.abs(omega - ref_w).max() <= 1e-13 * wn, (I, w, engine)
            att = rotation_angle_between(R, ref_R)
            assert np.all(att <= 1e-12 * RAD + 4 * EPS * wn * t), (I, w, engine, att.max())


def test_fuzz_whole_range_against_mpmath():
    _fuzz(9100, 12)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_fuzz_whole_range_against_mpmath_slow(seed):
    _fuzz(9200 + seed, 60)


@pytest.mark.parametrize("engine", ["numpy", "auto"])
def test_long_horizon_near_the_separatrix_carries_mc_in_double_double(engine):
    # mc = 9.6e-7, a 0.0146 s period: at t = 100 s the reduction has counted 1.4e4 half periods; with K
    # formed from mc rounded to double (eps K per half period) omega was 2.5e-9 relative off there, with
    # the low part of mc in K (elliptic.ellipj_reduced's mc_lo) 1.8e-12 (numpy), 3.6e-12 (kernel)
    I = np.array([3.44969182e05, 2.20468704e-03, 2.12706648e05])
    w = np.array([2.26500470e-04, 1.00237864e-03, -3.74453494e-01])
    o = np.argsort(I)
    t = np.array([1.0, 10.0, 100.0])
    ref_w, _ = mp_closed_form(I[o], w[o], t)
    omega, _ = tf.euler_poinsot(t, I[o], w[o], engine=engine)
    err = np.abs(omega - ref_w).max(axis=1) / np.linalg.norm(w)
    assert np.all(err <= np.array([1e-13, 1e-12, 1e-11])), err
