"""Romano (2008) Theorems 2-5 (rigidspin.analytic.axisymmetric) held to integration.

References: ``numerical.propagate`` (DOP853, full Euler equations + quaternion
kinematics, rtol 1e-13) for >= 100 revolutions; mpmath (40 digits) for the
phase at huge times; the flow property and the ODE residual (central finite
differences) at large t. Attitude errors are rotation angles in rad.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest

from rigidspin.analytic import axisymmetric as ax
from rigidspin.numerical import propagate
from rigidspin.rotations import (
    axis_angle_dcm,
    dcm_from_quaternion,
    orthonormality_error,
    rotation_angle_between,
    skew,
)

RAD = 1.0
EPS = np.finfo(float).eps
ATT_TOL = 1e-10 * RAD  # attitude vs DOP853 rtol 1e-13 over >= 100 revolutions
OMEGA_TOL = 1e-12  # relative to max |omega| over the run
N_REV = 100

T_BIG = 1.0e6  # s, horizon of the flow and residual checks (theorem 5, slow spin-ups)
T_MID = 1.0e4  # s, the same for a second set of slow spin-ups
T_LOWK = 1.0e4  # s, the same for the small-k cases (their rates grow as U t)


def random_rotation(rng):
    return dcm_from_quaternion(rng.normal(size=4))


def random_body(rng, shape):
    I = rng.uniform(5.0, 50.0)
    ratio = rng.uniform(1.1, 1.9) if shape == "oblate" else rng.uniform(0.2, 0.9)
    return I, ratio * I


def random_omega(rng, r0=None):
    w = rng.normal(size=3) * np.array([0.4, 0.4, 1.0])
    if r0 is not None:
        w[2] = r0
    return w


def span(omega0):
    """Time for N_REV revolutions at the initial rate, s."""
    return N_REV * 2.0 * np.pi / np.linalg.norm(omega0)


def check_against(t, omega, R, ref):
    att = rotation_angle_between(R, ref.R_NB).max()
    scale = np.linalg.norm(ref.omega, axis=1).max()
    om = np.abs(omega - ref.omega).max() / scale
    assert att <= ATT_TOL, f"attitude error {att:.3g} rad"
    assert om <= OMEGA_TOL, f"relative omega error {om:.3g}"
    assert orthonormality_error(R).max() <= 1e-14
    return att, om


# ---------------------------------------------------------------------------
# against tight integration of the full equations, >= 100 revolutions
# ---------------------------------------------------------------------------


def run_theorem5(seed, shape):
    rng = np.random.default_rng(seed)
    I, I3 = random_body(rng, shape)
    w0 = random_omega(rng)
    R0 = random_rotation(rng)
    t = np.linspace(0.0, span(w0), 37)
    omega, R = ax.theorem5(t, I, I3, w0, R0)
    ref = propagate(t, (I, I, I3), w0, R0=R0, rtol=1e-13)
    return check_against(t, omega, R, ref)


def sphere_k(wbar0, u):
    """|wbar0 x u|: Romano's transverse rate |p0 - i q0| in the torque frame K (Eq. 19)."""
    return float(np.linalg.norm(np.cross(wbar0, u / np.linalg.norm(u))))


def horizon(w0, U):
    """>= 100 revolutions: N_REV at the initial rate, or less once U t^2 / 2 >= N_REV 2 pi."""
    T = span(w0)
    return T if U == 0.0 else min(T, np.sqrt(2.0 * N_REV * 2.0 * np.pi / U))


# k = |gamma| / sqrt(U) (|gamma| = the sphere's rate across the torque, U = |torque| / I)
# is the one parameter of the virtual-sphere problem (spherical.py). k=None: a slow
# spin-up whose torque changes the rates by O(1) over 100 revolutions (large k,
# typically 10..100); a number: the torque is set to give that k.


def run_theorem2(seed, shape, sense, k=None):
    rng = np.random.default_rng(seed)
    I, I3 = random_body(rng, shape)
    w0 = random_omega(rng)
    R0 = random_rotation(rng)
    # axial torque aligned with (+1) or against (-1) the spin r0; against, it drives
    # r through zero and reverses the spin
    if k is None:
        T = span(w0)
        M3 = sense * np.sign(w0[2]) * rng.uniform(0.5, 2.0) * I3 * abs(w0[2]) / T
    else:
        U = (np.hypot(w0[0], w0[1]) / k) ** 2
        M3 = sense * np.sign(w0[2]) * I * U
        T = horizon(w0, U)
    t = np.linspace(0.0, T, 37)
    omega, R = ax.theorem2(t, I, I3, M3, w0, R0)
    ref = propagate(t, (I, I, I3), w0, torque=[0.0, 0.0, M3], R0=R0, rtol=1e-13)
    return check_against(t, omega, R, ref)


def run_theorem3(seed, shape, k=None):
    rng = np.random.default_rng(seed)
    I, I3 = random_body(rng, shape)
    w0 = random_omega(rng)
    R0 = random_rotation(rng)
    phase = rng.uniform(-np.pi, np.pi)
    if k is None:
        T = span(w0)
        m = rng.uniform(0.5, 2.0) * I * np.linalg.norm(w0) / T
    else:
        wbar0 = np.array([w0[0], w0[1], I3 / I * w0[2]])  # Romano Eq. 32
        U = (sphere_k(wbar0, np.array([np.cos(phase), np.sin(phase), 0.0])) / k) ** 2
        m = I * U
        T = horizon(w0, U)
    rate = ax.theorem3_rate(I, I3, w0[2])
    t = np.linspace(0.0, T, 37)
    omega, R = ax.theorem3(t, I, I3, m, phase, w0, R0)
    ref = propagate(t, (I, I, I3), w0, torque_rotating=(m, rate, phase), R0=R0, rtol=1e-13)
    return check_against(t, omega, R, ref)


def run_theorem4(seed, shape, k=None):
    rng = np.random.default_rng(seed)
    I, I3 = random_body(rng, shape)
    w0 = random_omega(rng, r0=0.0)
    R0 = random_rotation(rng)
    d = rng.normal(size=2)
    if k is None:
        T = span(w0)
        M1, M2 = d * I * np.linalg.norm(w0) / T
    else:
        U = (sphere_k(w0, np.array([d[0], d[1], 0.0])) / k) ** 2
        M1, M2 = d / np.hypot(*d) * I * U
        T = horizon(w0, U)
    t = np.linspace(0.0, T, 37)
    omega, R = ax.theorem4(t, I, I3, M1, M2, w0, R0)
    ref = propagate(t, (I, I, I3), w0, torque=[M1, M2, 0.0], R0=R0, rtol=1e-13)
    return check_against(t, omega, R, ref)


@pytest.mark.parametrize("seed,shape", [(11, "oblate"), (12, "prolate")])
def test_theorem5_matches_integration(seed, shape):
    run_theorem5(seed, shape)


@pytest.mark.parametrize(
    "seed,shape,sense,k",
    [(21, "oblate", +1, None), (22, "prolate", -1, None), (23, "prolate", +1, 2.5),
     (24, "oblate", -1, 1.5)],
)
def test_theorem2_matches_integration(seed, shape, sense, k):
    run_theorem2(seed, shape, sense, k)


@pytest.mark.parametrize("seed,shape,k", [(31, "prolate", None), (32, "oblate", 3.0)])
def test_theorem3_matches_integration(seed, shape, k):
    run_theorem3(seed, shape, k)


@pytest.mark.parametrize("seed,shape,k", [(41, "oblate", None), (42, "prolate", 2.0)])
def test_theorem4_matches_integration(seed, shape, k):
    run_theorem4(seed, shape, k)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(100, 106))
@pytest.mark.parametrize("shape", ["oblate", "prolate"])
@pytest.mark.parametrize("k", [None, 0.7, 4.0])
def test_sweep_matches_integration(seed, shape, k):
    run_theorem5(seed, shape)
    run_theorem2(seed, shape, +1, k)
    run_theorem2(seed + 1000, shape, -1, k)
    run_theorem3(seed, shape, k)
    run_theorem4(seed, shape, k)


def test_theorem3_phase_zero_is_romano_eq47():
    """Eq. 47 as printed (phase 0): omega = [(p0+Ut)c + q0 s, -(p0+Ut)s + q0 c, r0]."""
    I, I3 = 7.0, 11.0
    w0 = np.array([0.2, -0.5, 0.9])
    m = 0.3
    t = np.array([0.0, 1.3, 17.0, 90.0])
    omega, _ = ax.theorem3(t, I, I3, m, 0.0, w0)
    U = m / I
    f = (I - I3) / I * w0[2] * t  # Eq. 50
    p = w0[0] + U * t
    expected = np.stack(
        [p * np.cos(f) + w0[1] * np.sin(f), -p * np.sin(f) + w0[1] * np.cos(f), np.full(4, w0[2])],
        axis=1,
    )
    # the naive f above carries a rounding error ~ulp(|f|) = 1.4e-14 rad at |f| ~ 81 rad
    tol = 4 * EPS * np.abs(f).max() * np.abs(expected).max()
    np.testing.assert_allclose(omega, expected, rtol=0, atol=tol)


# ---------------------------------------------------------------------------
# any time horizon: mpmath phase, invariants, flow property, ODE residual
# ---------------------------------------------------------------------------


def _mp_theorem5(t, I, I3, w0, R0):
    """Romano Eqs. 58-64 at 40 digits from the double inputs (test reference)."""
    mp.mp.dps = 40
    I, I3, t = mp.mpf(I), mp.mpf(I3), mp.mpf(t)
    p0, q0, r0 = (mp.mpf(float(v)) for v in w0)
    f = (I - I3) / I * r0 * t  # Eq. 60
    wb = mp.matrix([p0, q0, I3 / I * r0])  # Eq. 32
    n = mp.sqrt(wb[0] ** 2 + wb[1] ** 2 + wb[2] ** 2)
    phi = n * t  # Eq. 63
    a = wb / n  # Eq. 64
    K = mp.matrix([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    Rphi = mp.eye(3) + mp.sin(phi) * K + (1 - mp.cos(phi)) * K * K
    Rz = mp.matrix([[mp.cos(f), -mp.sin(f), 0], [mp.sin(f), mp.cos(f), 0], [0, 0, 1]])
    R = mp.matrix(R0.tolist()) * Rphi * Rz
    omega = [p0 * mp.cos(f) + q0 * mp.sin(f), -p0 * mp.sin(f) + q0 * mp.cos(f), r0]
    return (np.array([float(v) for v in omega]),
            np.array([[float(R[i, j]) for j in range(3)] for i in range(3)]))


@pytest.mark.parametrize("t", [1.0e6, 3.7e9, 1.0e12])
def test_theorem5_huge_t_against_mpmath(t):
    """Phase kept to ~1e-16 rad absolute even where rate * t ~ 1e12 rad."""
    rng = np.random.default_rng(5)
    I, I3 = 13.0, 21.5
    w0 = random_omega(rng)
    R0 = random_rotation(rng)
    omega, R = ax.theorem5(t, I, I3, w0, R0)
    omega_ref, R_ref = _mp_theorem5(t, I, I3, w0, R0)
    assert np.abs(omega - omega_ref).max() <= 8 * EPS * np.linalg.norm(w0)
    assert rotation_angle_between(R, R_ref) <= 2e-15 * RAD


def test_theorem5_angular_momentum_conserved_at_large_t():
    """Inertial h = R_NB diag(I, I, I3) omega is constant (Romano Eq. 61)."""
    rng = np.random.default_rng(8)
    I, I3 = 4.0, 1.7
    w0 = random_omega(rng)
    R0 = random_rotation(rng)
    t = np.concatenate([[0.0], np.geomspace(1.0, 1e10, 40)])
    omega, R = ax.theorem5(t, I, I3, w0, R0)
    h = np.einsum("nij,nj->ni", R, omega * np.array([I, I, I3]))
    err = np.linalg.norm(h - h[0], axis=1).max() / np.linalg.norm(h[0])
    assert err <= 5e-15


def _theorem_cases(T_slow=T_MID):
    """(id, name, I, I3, omega0, R0, torque kwargs, horizon T) for the large-t checks.

    "slow": torques that change the rates by O(1) over T_slow (large k, up to ~1e3);
    "lowk": torques with k = |gamma|/sqrt(U) = 2.5 (see run_theorem2), over T_LOWK.
    Theorem 5 runs to T_BIG.
    """
    rng = np.random.default_rng(9)
    cases = []
    for shape in ("oblate", "prolate"):
        I, I3 = random_body(rng, shape)
        w0 = random_omega(rng)
        R0 = random_rotation(rng)
        w4 = w0.copy()
        w4[2] = 0.0
        cases.append((f"theorem5-{shape}", "theorem5", I, I3, w0, R0, dict(), T_BIG))
        # slow spin-up: rates stay O(1) rad/s up to T_slow
        T = T_slow
        cases.append((f"theorem2-{shape}-slow-{T:g}", "theorem2", I, I3, w0, R0,
                      dict(M3=-1.5 * I3 * w0[2] / T), T))
        cases.append((f"theorem3-{shape}-slow-{T:g}", "theorem3", I, I3, w0, R0,
                      dict(magnitude=0.7 * I / T, phase=rng.uniform(-3, 3)), T))
        cases.append((f"theorem4-{shape}-slow-{T:g}", "theorem4", I, I3, w4, R0,
                      dict(M1=0.4 * I / T, M2=-0.3 * I / T), T))
        # k = 2.5
        k = 2.5
        U = (np.hypot(w0[0], w0[1]) / k) ** 2
        cases.append((f"theorem2-{shape}-lowk", "theorem2", I, I3, w0, R0,
                      dict(M3=-np.sign(w0[2]) * I * U), T_LOWK))
        phase = rng.uniform(-3, 3)
        u = np.array([np.cos(phase), np.sin(phase), 0.0])
        U = (sphere_k(np.array([w0[0], w0[1], I3 / I * w0[2]]), u) / k) ** 2
        cases.append((f"theorem3-{shape}-lowk", "theorem3", I, I3, w0, R0,
                      dict(magnitude=I * U, phase=phase), T_LOWK))
        U = (sphere_k(w4, np.array([0.8, -0.6, 0.0])) / k) ** 2
        cases.append((f"theorem4-{shape}-lowk", "theorem4", I, I3, w4, R0,
                      dict(M1=0.8 * I * U, M2=-0.6 * I * U), T_LOWK))
    return cases


def _evaluate(name, t, I, I3, w0, R0, kw, t_origin=0.0):
    """Solution at t of the case restarted at t_origin (torque phase carried exactly)."""
    if name == "theorem5":
        return ax.theorem5(t, I, I3, w0, R0)
    if name == "theorem2":
        return ax.theorem2(t, I, I3, kw["M3"], w0, R0)
    if name == "theorem4":
        return ax.theorem4(t, I, I3, kw["M1"], kw["M2"], w0, R0)
    # theorem3: the torque angle at the new origin, rate t_origin + phase, at 40 digits.
    # The rate is the theorem's, exactly (I3 - I)/I r0 of the double inputs (theorem3
    # evaluates it in double-double): the double-rounded theorem3_rate would shift the
    # angle by ~1e-16 |rate| t_origin, and this motion amplifies a torque-angle error
    # ~5e4 times in the attitude over 4e5 s (measured), far above round-off.
    mp.mp.dps = 40
    rate = (mp.mpf(I3) - mp.mpf(I)) / mp.mpf(I) * mp.mpf(kw["r0_orig"])
    ph = float(mp.fmod(rate * mp.mpf(t_origin) + mp.mpf(kw["phase"]), 2 * mp.pi))
    return ax.theorem3(t, I, I3, kw["magnitude"], ph, w0, R0)


def _torque(name, t, I, I3, kw):
    if name == "theorem2":
        return np.array([0.0, 0.0, kw["M3"]])
    if name == "theorem4":
        return np.array([kw["M1"], kw["M2"], 0.0])
    if name == "theorem3":
        a = ax.theorem3_rate(I, I3, kw["r0_orig"]) * t + kw["phase"]
        return kw["magnitude"] * np.array([np.cos(a), np.sin(a), 0.0])
    return np.zeros(3)


SPINUP_T_BIG = [c for c in _theorem_cases(T_BIG) if "slow" in c[0]]
ALL_THEOREM_CASES = pytest.mark.parametrize("case", _theorem_cases() + SPINUP_T_BIG, ids=lambda c: c[0])


@ALL_THEOREM_CASES
def test_flow_property(case):
    """Restarting from the state at t1 reproduces the direct solution at t2."""
    _, name, I, I3, w0, R0, kw, T = case
    kw = dict(kw, r0_orig=w0[2])
    t1, t2 = 0.6 * T, T
    w1, R1 = _evaluate(name, t1, I, I3, w0, R0, kw)
    w2, R2 = _evaluate(name, t2, I, I3, w0, R0, kw)
    w2r, R2r = _evaluate(name, t2 - t1, I, I3, w1, R1, kw, t_origin=t1)
    # conditioning: the state at t1 is rounded (relative eps), and that error is
    # carried over t2 - t1 at the rates reached (|omega| (t2 - t1) eps), plus the
    # rounding of the torque angle and the rotating-frame phase at the new origin
    wmax = max(np.linalg.norm(w1), np.linalg.norm(w2))
    tol_att = 50 * EPS * (1.0 + wmax * (t2 - t1))
    assert rotation_angle_between(R2, R2r) <= tol_att
    assert np.abs(w2 - w2r).max() <= tol_att * wmax + 50 * EPS * wmax


@ALL_THEOREM_CASES
def test_ode_residual_at_large_t(case):
    """Euler's equations (Romano Eq. 3) and Eq. 4 by central differences at t = 0.9 T."""
    _, name, I, I3, w0, R0, kw, T = case
    kw = dict(kw, r0_orig=w0[2])
    tc = float(np.round(0.9 * T))  # integer < 2**20: tc +- h (a power of 2) are exact
    w = _evaluate(name, tc, I, I3, w0, R0, kw)[0]
    Iv = np.array([I, I, I3])
    M = _torque(name, tc, I, I3, kw)
    rhs = (M + np.cross(Iv * w, w)) / Iv  # Romano Eq. 3 with I1 = I2 = I
    W = np.linalg.norm(w) + np.sqrt(np.linalg.norm(rhs))  # rate scale, rad/s
    h = 2.0 ** np.round(np.log2(1e-3 / W))  # h W ~ 1e-3
    t = np.array([tc - h, tc, tc + h])
    omega, R = _evaluate(name, t, I, I3, w0, R0, kw)
    assert np.array_equal(omega[1], w)
    # central differences: truncation ~ (h W)^2 relative, round-off ~ eps / h
    fd = (omega[2] - omega[0]) / (2 * h)
    assert np.abs(fd - rhs).max() <= (h * W) ** 2 * W**2 + 10 * EPS * W / h
    # Romano Eq. 4: dR_NB/dt = R_NB Omega(omega)
    dR = (R[2] - R[0]) / (2 * h)
    assert np.abs(dR - R[1] @ skew(w)).max() <= (h * W) ** 2 * W + 10 * EPS / h


# ---------------------------------------------------------------------------
# shapes, special values, refusals
# ---------------------------------------------------------------------------


def test_initial_state_and_shapes():
    rng = np.random.default_rng(3)
    I, I3 = 9.0, 3.0
    w0 = random_omega(rng)
    R0 = random_rotation(rng)
    for fn, w in [
        (lambda t, w: ax.theorem5(t, I, I3, w, R0), w0),
        (lambda t, w: ax.theorem2(t, I, I3, 9.0, w, R0), w0),
        (lambda t, w: ax.theorem3(t, I, I3, 9.0, 0.3, w, R0), w0),
        (lambda t, w: ax.theorem4(t, I, I3, 9.0, -4.0, w, R0), w0 * [1, 1, 0]),
    ]:
        omega, R = fn(0.0, w)
        assert omega.shape == (3,) and R.shape == (3, 3)
        np.testing.assert_allclose(omega, w, rtol=0, atol=1e-15)
        assert rotation_angle_between(R, R0) <= 1e-15
        omega, R = fn(np.array([0.0, 0.5, 1.0]), w)
        assert omega.shape == (3, 3) and R.shape == (3, 3, 3)


def test_theorem5_zero_rate_and_pure_spin():
    I, I3 = 2.0, 3.0
    R0 = axis_angle_dcm(np.array([0.0, 0.6, 0.8]), 1.1)
    omega, R = ax.theorem5(np.array([0.0, 5.0]), I, I3, np.zeros(3), R0)
    assert np.all(omega == 0.0) and rotation_angle_between(R[1], R0) == 0.0
    # pure spin r0 about sigma_3: R_NB = R0 rot_z(r0 t)
    r0 = 0.7
    omega, R = ax.theorem5(np.array([10.0]), I, I3, [0.0, 0.0, r0], R0)
    expected = R0 @ axis_angle_dcm(np.array([0.0, 0.0, 1.0]), r0 * 10.0)
    assert rotation_angle_between(R[0], expected) <= 1e-14


def test_refusals():
    with pytest.raises(ValueError, match="r0 = 0"):
        ax.theorem4(1.0, 3.0, 2.0, 0.1, 0.0, [0.1, 0.2, 1e-9])
    with pytest.raises(ValueError, match="rotation matrix"):
        ax.theorem5(1.0, 3.0, 2.0, [0.1, 0.2, 0.3], R0=np.diag([1.0, 1.0, 2.0]))
    with pytest.raises(ValueError, match="inertia"):
        ax.theorem5(1.0, -3.0, 2.0, [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="omega0"):
        ax.theorem2(1.0, 3.0, 2.0, 0.1, [0.1, 0.2])
    with pytest.raises(ValueError, match="finite"):
        ax.theorem5([0.0, np.nan], 3.0, 2.0, [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="too large"):
        ax.theorem5([0.0, 1e17], 3.0, 2.0, [0.1, 0.2, 3.0])


def test_theorem3_rate():
    assert ax.theorem3_rate(10.0, 14.0, 0.5) == pytest.approx(0.2, rel=1e-15)
    assert ax.theorem3_rate(10.0, 4.0, -0.5) == pytest.approx(0.3, rel=1e-15)


# ---------------------------------------------------------------------------
# classify / why_not
# ---------------------------------------------------------------------------

W0 = np.array([0.1, -0.2, 0.5])


@pytest.mark.parametrize(
    "inertia,torque,rot,w0,expected,phrase",
    [
        ((3.0, 3.0, 5.0), None, None, W0, "theorem5", "Theorem 5"),
        ((3.0, 3.0, 1.0), [0.0, 0.0, 0.0], None, W0, "theorem5", "torque-free"),
        ((3.0, 3.0, 5.0), [0.0, 0.0, -2.0], None, W0, "theorem2", "Theorem 2"),
        ((3.0, 3.0, 1.0), [1e-14, 0.0, 2.0], None, W0, "theorem2", "symmetry axis"),
        ((3.0, 3.0, 5.0), [0.3, -0.2, 0.0], None, [0.1, 0.2, 0.0], "theorem4", "Theorem 4"),
        ((3.0, 3.0, 5.0), None, (0.4, 2.0 / 3.0 * 0.5, 1.0), W0, "theorem3", "Theorem 3"),
        ((3.0, 3.0, 1.0), None, (0.4, -2.0 / 3.0 * 0.5, 0.0), W0, "theorem3", "prolate"),
        ((3.0, 3.0 * (1 + 1e-14), 5.0), None, None, W0, "theorem5", "oblate"),
        ((4.0, 4.0, 4.0), [0.1, 0.2, 0.3], None, W0, "sphere", "spherical"),
        ((4.0, 4.0, 4.0), None, None, W0, "sphere", "spherical"),
        ((3.0, 3.0, 5.0), [0.3, -0.2, 0.0], None, W0, None, "r0 = 0.5"),
        ((3.0, 3.0, 5.0), [0.3, -0.2, 0.1], None, W0, None, "general body-fixed torque"),
        ((3.0, 3.0, 5.0), None, (0.4, 0.1, 0.0), W0, None, "Theorem 3 needs the rate"),
        ((3.0, 3.1, 5.0), None, None, W0, None, "I1 = I2"),
        ((5.0, 3.0, 3.0), None, None, W0, None, "symmetric about axis 1"),
        ((3.0, 5.0, 3.0), None, None, W0, None, "symmetric about axis 2"),
        ((4.0, 4.0, 4.0), None, (0.4, 0.1, 0.0), W0, None, "not linear in time"),
    ],
)
def test_classify(inertia, torque, rot, w0, expected, phrase):
    assert ax.classify(inertia, torque, rot, w0) == expected
    assert phrase in ax.why_not(inertia, torque, rot, w0)


def test_classify_rejects_bad_input():
    with pytest.raises(ValueError, match="not both"):
        ax.classify((1.0, 1.0, 2.0), [0, 0, 1.0], (1.0, 0.0, 0.0), W0)
    with pytest.raises(ValueError, match="inertia"):
        ax.classify((1.0, 1.0), None, None, W0)


def test_classified_theorem_matches_integration():
    """classify's answer, run through its theorem, is right (short horizon)."""
    I, I3 = 6.0, 9.0
    w0 = np.array([0.3, 0.1, 0.8])
    rate = ax.theorem3_rate(I, I3, w0[2])
    t = np.linspace(0.0, 20.0, 5)
    assert ax.classify((I, I, I3), None, (0.2, rate, 0.5), w0) == "theorem3"
    omega, R = ax.theorem3(t, I, I3, 0.2, 0.5, w0)
    ref = propagate(t, (I, I, I3), w0, torque_rotating=(0.2, rate, 0.5), rtol=1e-13)
    assert rotation_angle_between(R, ref.R_NB).max() <= 1e-11


def test_degenerate_torques_reduce_to_theorem5():
    """Theorem 2 with M3 = 0 and Theorem 3 with magnitude 0 are Theorem 5."""
    rng = np.random.default_rng(13)
    I, I3 = random_body(rng, "oblate")
    w0 = random_omega(rng)
    R0 = random_rotation(rng)
    t = np.array([0.0, 3.0, 77.0, 1234.5])
    w5, R5 = ax.theorem5(t, I, I3, w0, R0)
    for w, R in (ax.theorem2(t, I, I3, 0.0, w0, R0), ax.theorem3(t, I, I3, 0.0, 0.4, w0, R0)):
        assert np.abs(w - w5).max() <= 1e-15 * np.linalg.norm(w0)
        assert rotation_angle_between(R, R5).max() <= 1e-12


def test_theorem2_pure_spin_is_elementary():
    """omega0 along sigma_3 and M3: R_NB = R0 rot_z(r0 t + M3/(2 I3) t^2)."""
    I, I3 = 5.0, 8.0
    r0, M3 = 0.4, -0.03
    R0 = axis_angle_dcm(np.array([0.6, 0.0, 0.8]), 2.0)
    t = np.array([0.0, 10.0, 100.0, 1000.0])
    omega, R = ax.theorem2(t, I, I3, M3, [0.0, 0.0, r0], R0)
    ang = r0 * t + 0.5 * M3 / I3 * t**2
    expected = R0 @ axis_angle_dcm(np.array([0.0, 0.0, 1.0]), ang)
    # the reference's angle carries a rounding error ~ ulp(|ang|) ~ 2e-13 rad at 1000 s
    assert rotation_angle_between(R, expected).max() <= 1e-12
    np.testing.assert_allclose(omega[:, 2], r0 + M3 / I3 * t, rtol=1e-15)
    assert np.all(omega[:, :2] == 0.0)


def test_solve_axisymmetric_dispatch():
    I, I3 = 6.0, 9.0
    w0 = np.array([0.3, 0.1, 0.8])
    R0 = axis_angle_dcm(np.array([0.0, 1.0, 0.0]), 0.3)
    t = np.array([0.0, 2.0, 9.0])
    name, omega, R = ax.solve_axisymmetric(t, (I, I, I3), w0, torque=[0, 0, 0.5], R0=R0)
    w2, R2 = ax.theorem2(t, I, I3, 0.5, w0, R0)
    assert name == "theorem2" and np.array_equal(omega, w2) and np.array_equal(R, R2)
    name, omega, R = ax.solve_axisymmetric(t, (I, I, I3), w0, R0=R0)
    assert name == "theorem5"
    name, omega, R = ax.solve_axisymmetric(t, (I, I, I), w0, torque=[0.1, 0.2, 0.3])
    ref = propagate(t, (I, I, I), w0, torque=[0.1, 0.2, 0.3], rtol=1e-13)
    assert name == "sphere" and rotation_angle_between(R, ref.R_NB).max() <= 1e-11
    with pytest.raises(ValueError, match="matches none"):
        ax.solve_axisymmetric(t, (I, I, I3), w0, torque=[0.1, 0.0, 0.2])


def test_compiled_engine_equals_numpy_path():
    """engine="numba" (the compiled virtual sphere and body step, _spherical_nb.body_from_sphere) against the
    numpy reference over a seeded sweep of bodies, rates (1e-3..10 rad/s), torques (1e-4..10 N m) and horizons
    (1..1e5 s), every theorem: omega to 1e-15 of max |omega| (the phase is formed by the same double-double
    operations), attitude to 3e-14 rad + 1e-16 x the angle turned (cos, sin and the sphere kernel's rounding;
    measured at most 2.2e-14 rad); a phase past 2**52 rad gives the numpy path's message on both engines."""
    pytest.importorskip("numba")
    rng = np.random.default_rng(2026)
    for _ in range(40):
        I = 10.0 ** rng.uniform(-1, 3)
        I3 = I * 10.0 ** rng.uniform(-0.3, 0.3)
        w0 = rng.normal(size=3) * 10.0 ** rng.uniform(-3, 1)
        T = 10.0 ** rng.uniform(0, 5)
        t = np.linspace(0.0, T, 17)
        R0 = random_rotation(rng)
        M = 10.0 ** rng.uniform(-4, 1)
        for fn, args in ((ax.theorem2, (I, I3, M * rng.choice([-1.0, 1.0]), w0)),
                         (ax.theorem3, (I, I3, M, rng.uniform(-3, 3), w0)),
                         (ax.theorem4, (I, I3, M, -M / 2, np.r_[w0[:2], 0.0])),
                         (ax.theorem5, (I, I3, w0))):
            oa, Ra = fn(t, *args, R0=R0, engine="numba")
            ob, Rb = fn(t, *args, R0=R0, engine="numpy")
            scale = np.abs(ob).max()
            assert np.abs(oa - ob).max() <= 1e-15 * scale, fn.__name__
            turned = np.linalg.norm(ob, axis=1).max() * T
            assert rotation_angle_between(Ra, Rb).max() <= 3e-14 * RAD + 1e-16 * turned, fn.__name__
    for engine in ("numba", "numpy"):
        with pytest.raises(ValueError, match="exceeds 2\\*\\*52"):
            ax.theorem2([0.0, 1e9], 3.0, 2.0, 1.0, [0.1, 0.2, 3.0], engine=engine)
        with pytest.raises(ValueError, match="exceeds 2\\*\\*52"):
            ax.theorem5([0.0, 1e17], 3.0, 2.0, [0.1, 0.2, 3.0], engine=engine)


def test_orthonormality_error_of_one_matrix_is_the_numpy_one():
    """The R0 check's single-matrix path (Python floats) equals the stacked numpy path to rounding (1e-15),
    rotations and matrices 1e-12..1 off one alike, and refuses the same R0."""
    rng = np.random.default_rng(8)
    for _ in range(200):
        R = random_rotation(rng) + rng.normal(size=(3, 3)) * 10.0 ** rng.uniform(-12, 0)
        one, stacked = float(orthonormality_error(R)), float(orthonormality_error(R[None])[0])
        assert abs(one - stacked) <= 1e-15 * (1 + stacked)
    with pytest.raises(ValueError, match="not a proper rotation"):
        ax._rot0(np.diag([1.0, 1.0, -1.0]))
