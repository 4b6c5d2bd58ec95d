"""Tests of rigidspin.analytic.spinup (Tsiotras & Longuski 1996).

Every closed form is held to DOP853 integration (rigidspin.numerical.propagate):
of the spin-up model (the equations the zero order solves; it must agree to
round-off) and of the full Euler equations (measures the approximation).
Errors are Euclidean norms of the body-rate error vector, rad/s.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from scipy.integrate import quad, simpson, solve_ivp

from rigidspin.analytic import spinup as S
from rigidspin.analytic.spinup import (
    first_order,
    first_order_error_estimate,
    first_order_simplified,
    spinup_parameters,
    validity_warnings,
    zero_order,
    zero_order_error_bound,
)
from rigidspin.numerical import propagate

rad_s = 1.0  # rad/s

# T&L Sec. 5 example
I_TL = np.array([3500.0, 1000.0, 4200.0])
M_TL = np.array([-1.2, 1.5, 13.5])
W_TL = np.array([0.1, -0.2, 0.33])


def err(a, b):
    return np.linalg.norm(np.asarray(a) - np.asarray(b), axis=-1)


def random_case(rng, *, spin="up", sk=1, transverse=0.05):
    """A random body and torque; axis 3 largest (sk=1) or least (sk=-1) inertia."""
    if sk > 0:
        I12 = rng.uniform(800.0, 3000.0, 2)
        I3 = I12.max() * rng.uniform(1.05, 1.6)
    else:
        I12 = rng.uniform(800.0, 3000.0) * np.array([1.0, rng.uniform(0.8, 1.0)])
        I3 = I12.min() * rng.uniform(0.55, 0.95)  # >= 0.44 I1 >= |I1 - I2|
    I = np.array([*I12, I3])
    w3 = rng.choice([-1.0, 1.0]) * rng.uniform(0.2, 1.0)
    M3 = rng.uniform(2.0, 15.0) * (np.sign(w3) if spin == "up" else -np.sign(w3))
    M = np.array([*rng.normal(0.0, 0.1 * abs(M3), 2), M3])
    w0 = np.array([*rng.normal(0.0, transverse, 2), w3])
    return I, M, w0


# --------------------------------------------------------------------------
# zero order
# --------------------------------------------------------------------------


@pytest.mark.parametrize("spin", ["up", "down"])
@pytest.mark.parametrize("sk", [1, -1])
def test_zero_order_solves_spinup_model_to_roundoff(spin, sk):
    rng = np.random.default_rng(101 + 7 * (spin == "down") + 3 * sk)
    t = np.linspace(0.0, 150.0, 301)
    worst = 0.0
    for _ in range(4):
        I, M, w0 = random_case(rng, spin=spin, sk=sk)
        ref = propagate(t, I, w0, torque=M, model="spinup", rtol=1e-13).omega
        worst = max(worst, err(zero_order(t, I, M, w0), ref).max())
    assert worst <= 1e-11 * rad_s


def test_zero_order_through_omega3_zero():
    # spin-down through omega_3 = 0 (tau changes sign): Eq. 6 with signed E
    I, M, w0 = I_TL, np.array([0.3, -0.2, -13.5]), np.array([0.01, 0.02, 0.2])
    t = np.linspace(0.0, 150.0, 301)  # omega_3^0 = 0 at t = 62.2 s
    ref = propagate(t, I, w0, torque=M, model="spinup", rtol=1e-13).omega
    assert err(zero_order(t, I, M, w0), ref).max() <= 1e-11 * rad_s


def test_zero_order_M3_zero_limit():
    t = np.linspace(0.0, 200.0, 201)
    for w3 in (0.4, 0.0):
        w0 = np.array([0.05, -0.03, w3])
        M = np.array([0.7, -0.4, 0.0])
        ref = propagate(t, I_TL, w0, torque=M, model="spinup", rtol=1e-13).omega
        assert err(zero_order(t, I_TL, M, w0), ref).max() <= 1e-11 * rad_s


@pytest.mark.parametrize("M3", [1e-3, 1e-6, -1e-9])
def test_zero_order_small_M3(M3):
    # rho = k I3/M3 huge: E(x) - E(x0) with x ~ x0 ~ 1e5 must not cancel (A(x) form)
    t = np.linspace(0.0, 200.0, 201)
    M = np.array([-1.2, 1.5, M3])
    ref = propagate(t, I_TL, W_TL, torque=M, model="spinup", rtol=1e-13).omega
    assert err(zero_order(t, I_TL, M, W_TL), ref).max() <= 1e-11 * rad_s


def test_zero_order_exact_for_symmetric_body_full_equations():
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 200.0, 401)
    worst = 0.0
    for spin in ("up", "down", "up"):
        I, M, w0 = random_case(rng, spin=spin, transverse=0.2)
        I[1] = I[0]
        ref = propagate(t, I, w0, torque=M, model="full", rtol=1e-13).omega
        worst = max(worst, err(zero_order(t, I, M, w0), ref).max())
    assert worst <= 1e-11 * rad_s


def _eq6_mpmath(t, I, M, w0, dps=40):
    """T&L Eq. 6 (erratum 4) at 40 digits with mpmath Fresnel integrals."""
    with mpmath.workdps(dps):
        I1, I2, I3 = (mpmath.mpf(float(v)) for v in I)
        M1, M2, M3 = (mpmath.mpf(float(v)) for v in M)
        w1, w2, w3 = (mpmath.mpf(float(v)) for v in w0)
        k1, k2 = (I3 - I2) / I1, (I3 - I1) / I2
        rho = mpmath.sqrt(k1 * k2) * I3 / M3
        F = (M1 / I1) * (I3 / M3) * mpmath.sqrt(k2) + 1j * (M2 / I2) * (I3 / M3) * mpmath.sqrt(k1)
        Om0 = w1 * mpmath.sqrt(k2) + 1j * w2 * mpmath.sqrt(k1)
        out = []
        for tt in t:
            tau = w3 + M3 / I3 * mpmath.mpf(float(tt))
            q = mpmath.sqrt(rho / mpmath.pi)

            def E(x):
                return mpmath.fresnelc(x) - 1j * mpmath.fresnels(x)

            Om = mpmath.exp(0.5j * rho * tau**2) * (
                Om0 * mpmath.exp(-0.5j * rho * w3**2) + F / q * (E(tau * q) - E(w3 * q))
            )
            out.append([float(Om.real / mpmath.sqrt(k2)), float(Om.imag / mpmath.sqrt(k1)),
                        float(tau)])
        return np.array(out)


def test_zero_order_large_times_against_mpmath():
    # Phase rho tau^2/2 up to ~1.3e5 rad at t = 1e4 s; any float64 evaluation of that
    # phase errs by a few ulp, ~ rho tau^2 2^-52 ~ 6e-11 rad there (measured error at
    # 1e4 s: 1.3e-11 rad/s with |omega_12| ~ 0.3 rad/s).
    t = np.array([0.0, 1.0, 500.0, 3000.0, 10000.0])
    ref = _eq6_mpmath(t, I_TL, M_TL, W_TL)
    got = zero_order(t, I_TL, M_TL, W_TL)
    p = spinup_parameters(I_TL, M_TL, W_TL)
    tau = W_TL[2] + M_TL[2] / I_TL[2] * t
    tol = 1e-14 + 1.0 * np.abs(p.rho) * tau**2 * 2.0**-52  # rad/s
    assert np.all(err(got, ref) <= tol)


def test_zero_order_shapes_and_initial_value():
    w = zero_order(0.0, I_TL, M_TL, W_TL)
    assert w.shape == (3,)
    assert np.abs(w - W_TL).max() <= 1e-16
    assert zero_order(np.linspace(0, 1, 5), I_TL, M_TL, W_TL).shape == (5, 3)


def test_zero_order_errors():
    with pytest.raises(ValueError, match="intermediate|largest"):
        zero_order([0.0, 1.0], [1000.0, 3000.0, 2000.0], M_TL, W_TL)
    with pytest.raises(ValueError, match=">= 0"):
        zero_order([-1.0], I_TL, M_TL, W_TL)
    with pytest.raises(ValueError, match="3 components"):
        zero_order([0.0], I_TL[:2], M_TL, W_TL)


# --------------------------------------------------------------------------
# first order
# --------------------------------------------------------------------------


def test_first_order_better_than_zero_order_on_paper_example():
    t = np.linspace(0.0, 100.0, 1001)
    ref = propagate(t, I_TL, W_TL, torque=M_TL, model="full", rtol=1e-13).omega
    e0 = err(zero_order(t, I_TL, M_TL, W_TL), ref).max()
    e1 = err(first_order(t, I_TL, M_TL, W_TL), ref).max()
    es = err(first_order_simplified(t, I_TL, M_TL, W_TL), ref).max()
    # measured: e0 = 0.415, e1 = 0.0563 (ratio 0.14), es = 0.0894 rad/s
    assert 0.35 <= e0 <= 0.45
    assert e1 <= 0.07 * rad_s
    assert e1 / e0 <= 0.2
    assert es / e0 <= 0.25
    # omega_3 (Fig. 4): the first-order secular term removes the zero-order bias
    late = t >= 50.0
    bias0 = np.mean(zero_order(t, I_TL, M_TL, W_TL)[late, 2] - ref[late, 2])
    bias1 = np.mean(first_order(t, I_TL, M_TL, W_TL)[late, 2] - ref[late, 2])
    assert bias0 > 0.015 and abs(bias1) < 0.3 * bias0


def _random_asymmetric(rng, transverse):
    """Random asymmetric spin-up about the major axis: inertia, torque (small transverse part) and
    initial rate whose transverse part is ``transverse`` = (lo, hi) times w3 I3/I1 (drawn)."""
    I3 = rng.uniform(2000, 5000)
    I1 = I3 * rng.uniform(0.6, 0.9)
    I2 = max(I1 * rng.uniform(0.3, 0.7), I3 - I1 + 100.0)
    w3, M3 = rng.uniform(0.3, 1.0), rng.uniform(5, 20)
    M = np.array([*rng.normal(0, 0.05 * M3, 2), M3])
    ang, mag = rng.uniform(0, 2 * np.pi), rng.uniform(*transverse) * w3 * I3 / I1
    w0 = np.array([mag * np.cos(ang), 0.5 * mag * np.sin(ang) * I1 / I2, w3])
    return np.array([I1, I2, I3]), M, w0


def test_first_order_better_on_random_asymmetric_cases():
    rng = np.random.default_rng(12345)
    t = np.linspace(0.0, 100.0, 301)
    ratios = []
    for _ in range(6):
        I, M, w0 = _random_asymmetric(rng, (0.2, 0.5))
        ref = propagate(t, I, w0, torque=M, model="full", rtol=1e-12).omega
        e0 = err(zero_order(t, I, M, w0), ref).max()
        e1 = err(first_order(t, I, M, w0), ref).max()
        ratios.append(e1 / e0)
    # measured ratios 0.03-0.25 on the 12-case sweep, max of these 6: 0.245
    assert max(ratios) <= 0.3


def test_first_order_reduces_to_zero_order_when_symmetric():
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 100.0, 51)
    for _ in range(3):
        I, M, w0 = random_case(rng, transverse=0.2)
        I[1] = I[0]
        z = zero_order(t, I, M, w0)
        assert err(first_order(t, I, M, w0), z).max() <= 1e-13
        assert err(first_order_simplified(t, I, M, w0), z).max() <= 1e-13


def test_first_order_mirror_symmetry_negative_spin():
    # a half-turn of the body axes about axis 1 maps (w1, w2, w3) -> (w1, -w2, -w3)
    # and leaves Euler's equations unchanged: negative omega_3 must be the mirror image
    D = np.array([1.0, -1.0, -1.0])
    t = np.linspace(0.0, 100.0, 51)
    for f in (zero_order, first_order, first_order_simplified):
        a = f(t, I_TL, M_TL, W_TL)
        b = f(t, I_TL, M_TL * D, W_TL * D) * D
        assert np.abs(a - b).max() <= 1e-15


def test_first_order_spin_down():
    t = np.linspace(0.0, 150.0, 301)
    w0, M = np.array([0.01, -0.02, 0.9]), np.array([-0.5, 0.4, -13.5])
    ref = propagate(t, I_TL, w0, torque=M, model="full", rtol=1e-13).omega
    e0 = err(zero_order(t, I_TL, M, w0), ref).max()
    e1 = err(first_order(t, I_TL, M, w0), ref).max()
    # measured: e0 = 3.7e-4, e1 = 8.2e-5 rad/s
    assert e1 <= 1.2e-4 and e1 < 0.4 * e0


def test_first_order_least_inertia_axis():
    # k1, k2 < 0 (axis 3 of least inertia): sqrt|k|, rho = -k I3/M3 (derived here)
    I, M, w0 = np.array([3000.0, 2400.0, 1500.0]), np.array([0.2, -0.1, 8.0]), np.array([0.08, 0.1, 0.6])
    t = np.linspace(0.0, 150.0, 301)
    ref = propagate(t, I, w0, torque=M, model="full", rtol=1e-12).omega
    e0 = err(zero_order(t, I, M, w0), ref).max()
    e1 = err(first_order(t, I, M, w0), ref).max()
    # measured: e0 = 7.5e-3, e1 = 6.8e-4 rad/s
    assert e1 <= 1e-3 and e1 < 0.15 * e0


def test_first_order_omega_solves_its_shifted_equation():
    # Eq. 23 in Eq. 11: Omega' = F + i rho (tau + b1) Omega, from
    # Omega(tau0) e^{i rho (b3 + b1 tau0)}; integrate that linear ODE (DOP853).
    p = spinup_parameters(I_TL, M_TL, W_TL)
    t = np.linspace(0.0, 100.0, 11)
    c = S._canonical(t, p, "test")
    T = S._terms(c)

    def rhs(tau, y):
        Om = y[0] + 1j * y[1]
        d = c.F + 1j * c.rho * (tau + T.b1) * Om
        return [d.real, d.imag]

    Om_start = c.Om * np.exp(1j * c.rho * (T.b3 + T.b1 * c.tau0))
    sol = solve_ivp(rhs, (c.tau[0], c.tau[-1]), [Om_start.real, Om_start.imag],
                    t_eval=c.tau, method="DOP853", rtol=1e-13, atol=1e-15)
    Om_ref = sol.y[0] + 1j * sol.y[1]
    w = first_order(t, I_TL, M_TL, W_TL)
    Om_got = w[:, 0] * p.sqrt_k2 + 1j * w[:, 1] * p.sqrt_k1
    assert np.abs(Om_got - Om_ref).max() <= 1e-11


def test_first_order_omega3_is_eq10_quadrature():
    # Eq. 10 with the asymptotic [Omega^0]^2 = r0 e^{i rho u^2} + r1/u^2 + r2 e^{i rho u^2/2}/u:
    # the closed forms h0 (Fresnel), h1, h2 (Ei) against adaptive quadrature.
    p = spinup_parameters(I_TL, M_TL, W_TL)
    t = np.array([0.0, 5.0, 20.0, 60.0])
    c = S._canonical(t, p, "test")
    T = S._terms(c)

    def integrand(u):
        z = T.r0 * np.exp(1j * c.rho * u * u) + T.r1 / u**2 + T.r2 * np.exp(0.5j * c.rho * u * u) / u
        return z.imag

    w3 = first_order(t, I_TL, M_TL, W_TL)[:, 2]
    for tau, got in zip(c.tau, w3, strict=True):
        val, _ = quad(integrand, c.tau0, tau, limit=400, epsabs=1e-14, epsrel=1e-13)
        assert abs(got - (tau + c.eps * val)) <= 1e-11


def test_secular_coefficients_are_limits_of_eq10():
    # b_1 (Eq. 22) and alpha_0 (Sec. 3.4) are lim (omega_3 - tau); b_0, b_1, b_2 the
    # secular part of int (omega_3 - u) du (Eq. 22), here by Simpson on a fine grid.
    p = spinup_parameters(I_TL, M_TL, W_TL)
    t = np.array([0.0, 1e5])
    c = S._canonical(t, p, "test")
    T = S._terms(c)
    tau_end = c.tau[-1]
    assert abs(first_order(t, I_TL, M_TL, W_TL)[1, 2] - tau_end - T.b1) <= 5e-5
    assert abs(first_order_simplified(t, I_TL, M_TL, W_TL)[1, 2] - tau_end - T.alpha0) <= 5e-5
    tb = 2.0
    u = np.linspace(c.tau0, tb, 200001)
    val = simpson(S._first_order_omega3(c, T, u) - u, x=u)
    secular = T.b0 + T.b1 * tb + T.b2 * np.log(tb)
    # oscillating remainder ~ eps |r0| / (4 rho^2 tb^2) ~ 5e-6; b_3 instead of b_0 + b_2 ln
    # would be off by |b_2 ln(tb/tau0)| = 2.7e-4
    assert abs(val - secular) <= 3e-5
    assert abs(T.b3 - (T.b0 + T.b2 * np.log(c.tau0))) <= 1e-15


def test_h2_against_mpmath():
    p = spinup_parameters(I_TL, M_TL, W_TL)
    c = S._canonical(np.array([0.0, 100.0]), p, "test")
    for tau in (0.4, 0.7, 1.0):
        got = S._h2(c, np.array(tau))
        with mpmath.workdps(30):
            ref = mpmath.quad(lambda u: mpmath.exp(0.5j * c.rho * u * u) / u,
                              mpmath.linspace(c.tau0, tau, 40))
        assert abs(got - complex(ref)) <= 1e-13


def test_first_order_errors():
    t = np.linspace(0.0, 100.0, 11)
    with pytest.raises(ValueError, match="M3 = 0"):
        first_order(t, I_TL, [0.1, 0.1, 0.0], W_TL)
    with pytest.raises(ValueError, match="reaches 0"):
        first_order(t, I_TL, [0.1, 0.1, -13.5], [0.0, 0.0, 0.2])
    with pytest.raises(ValueError, match="tau0"):
        first_order_simplified(t, I_TL, M_TL, [0.1, 0.0, 0.0])


# --------------------------------------------------------------------------
# error bound and estimate
# --------------------------------------------------------------------------


def test_fresnel_sup_constant_against_mpmath():
    with mpmath.workdps(30):
        f = lambda x: -mpmath.sqrt(mpmath.fresnelc(x) ** 2 + mpmath.fresnels(x) ** 2)  # noqa: E731
        xm = mpmath.findroot(lambda x: mpmath.diff(f, x), 1.2)
        sup = -f(xm)
    assert abs(xm - 1.20938) < 1e-4
    assert 0.949 < sup < S.FRESNEL_E_MAX


def test_zero_order_error_bound_holds():
    rng = np.random.default_rng(2024)
    cases = [(I_TL, M_TL, W_TL)] + [random_case(rng, spin=s, transverse=0.1)
                                    for s in ("up", "down", "up", "up")]
    checked = 0
    for I, M, w0 in cases:
        b_end = zero_order_error_bound(np.array([0.0, 1e3]), I, M, w0)
        # horizon where the bound is still below 10 rad/s (it grows like e^{Lt})
        t = np.linspace(0.0, 60.0, 601)
        b = zero_order_error_bound(t, I, M, w0)
        ref = propagate(t, I, w0, torque=M, model="full", rtol=1e-13).omega
        e = err(zero_order(t, I, M, w0), ref)
        assert np.all(e <= b + 1e-13)
        assert b[0] == 0.0 and np.all(np.diff(b) >= 0)
        assert np.all(zero_order_error_bound(t, I, M, w0, printed=True) >= b * (1 - 1e-12))
        checked += np.count_nonzero(b < 10.0)
        assert b_end[1] == np.inf or b_end[1] > 0
    assert checked > 50  # the comparison was informative somewhere


def test_zero_order_error_bound_zero_for_symmetric_body():
    I = np.array([2000.0, 2000.0, 3000.0])
    assert np.all(zero_order_error_bound(np.linspace(0, 100, 5), I, M_TL, W_TL) == 0.0)


def test_first_order_error_estimate_right_order_of_magnitude():
    t = np.linspace(0.0, 400.0, 801)
    ref = propagate(t, I_TL, W_TL, torque=M_TL, model="full", rtol=1e-13).omega
    e1 = err(first_order(t, I_TL, M_TL, W_TL), ref)
    est = first_order_error_estimate(t, I_TL, M_TL, W_TL)
    # measured on the example: running max of the error / estimate in 0.67-1.16 (largest at t = 7.5 s)
    run = np.maximum.accumulate(e1)[1:] / est[1:]
    assert 0.3 <= run.min() and run.max() <= 1.5


def test_first_order_error_estimate_random_cases():
    rng = np.random.default_rng(99)
    t = np.linspace(0.0, 100.0, 201)
    ratios = []
    for _ in range(5):
        I, M, w0 = _random_asymmetric(rng, (0.1, 0.4))
        ref = propagate(t, I, w0, torque=M, model="full", rtol=1e-12).omega
        e1 = err(first_order(t, I, M, w0), ref).max()
        ratios.append(e1 / first_order_error_estimate(t, I, M, w0).max())
    # an estimate, not a bound: measured max-error / max-estimate 0.4-1.0 on such cases
    assert 0.25 <= min(ratios) and max(ratios) <= 1.5


# --------------------------------------------------------------------------
# validity
# --------------------------------------------------------------------------


def test_validity_warnings():
    t = np.linspace(0.0, 100.0, 11)
    w = validity_warnings(t, I_TL, M_TL, W_TL)
    assert len(w) == 1 and "asymmetric" in w[0] and "0.0119" in w[0]
    sym = np.array([3000.0, 3000.0, 4200.0])
    assert validity_warnings(t, sym, M_TL, W_TL) == []
    w = validity_warnings(t, sym, [40.0, 40.0, 13.5], W_TL)
    assert any("Eq. 2" in s and "45 deg" in s for s in w)
    assert any("rho_0" in s and "0.124" in s for s in w)
    w = validity_warnings(t, sym, M_TL, [2.0, 0.0, 0.33])
    assert any("angular momentum more than 45 deg" in s for s in w)
    w = validity_warnings(t, sym, [0.1, 0.1, -13.5], [0.0, 0.0, 0.2])
    assert any("spin-down" in s for s in w) and any("passes through zero" in s for s in w)
    w = validity_warnings(t, [1000.0, 3500.0, 4200.0], M_TL, W_TL)
    assert any("I3 > I1 >= I2" in s for s in w)
    w = validity_warnings(t, sym, M_TL, [0.0, 0.0, 0.01])
    assert any("1/(|rho| tau^2)" in s for s in w)


def test_zero_order_batch_rows_equal_zero_order():
    """Vectorised T&L Eq. 6: every row equals the scalar zero_order to <= 1e-13 relative; bad rows are NaN."""
    from rigidspin.analytic.spinup import zero_order_batch

    rng = np.random.default_rng(21)
    K = 30
    I = np.c_[rng.uniform(2500, 3000, K), rng.uniform(2500, 3000, K), rng.uniform(4000, 4400, K)]
    I[2] = (3000.0, 3200.0, 1500.0)  # minor axis
    M = np.c_[rng.normal(0, 1.5, (K, 2)), rng.uniform(-20, 20, K)]
    w = np.c_[rng.normal(0, 0.02, (K, 2)), rng.uniform(-0.5, 0.5, K)]
    M[5, 2] = 0.0  # refused by the batch (zero_order handles it separately)
    I[6] = (3000.0, 4183.0, 3500.0)  # intermediate axis
    t = np.linspace(0.0, 222.0, 7)
    out, errors = zero_order_batch(t, I, M, w)
    assert sorted(errors) == [5, 6]
    assert np.all(np.isnan(out[[5, 6]]))
    for k in set(range(K)) - {5, 6}:
        ref = zero_order(t, I[k], M[k], w[k])
        assert np.abs(out[k] - ref).max() <= 1e-13 * np.abs(ref).max()
    # one final time per case
    tf = rng.uniform(0, 300, K)[:, None]
    out1, _ = zero_order_batch(tf, I, M, w)
    assert np.abs(out1[0, 0] - zero_order(tf[0, 0], I[0], M[0], w[0])).max() <= 1e-13


def test_spinup_parameters_last_case_cache_follows_the_values():
    """spinup_parameters keeps the last case's result: a changed value (even in the same array, mutated in place)
    or -0.0 for 0.0 is another case; alternating cases each get their own parameters."""
    from rigidspin.analytic import spinup as sp

    I = np.array([2985.0, 2729.0, 4183.0])
    M = np.array([-1.253, -1.494, 13.5])
    w0 = np.array([0.0, 0.0, 0.33])
    a = sp.spinup_parameters(I, M, w0)
    assert sp.spinup_parameters(I, M, w0) is a  # the same case: the kept result
    M[2] = 27.0
    b = sp.spinup_parameters(I, M, w0)
    assert b.dtau_dt == 27.0 / 4183.0 and b.rho == a.rho / 2
    M[2] = 13.5
    assert sp.spinup_parameters(I, M, w0) == a
    fresh = sp._spinup_parameters(I, M, np.array([-0.0, 0.0, 0.33]))
    assert sp.spinup_parameters(I, M, [-0.0, 0.0, 0.33]) == fresh
    with pytest.raises(ValueError, match="largest \\(or least\\)"):
        sp.spinup_parameters([1.0, 3.0, 2.0], M, w0)  # refusals are not kept: raised every time
    with pytest.raises(ValueError, match="largest \\(or least\\)"):
        sp.spinup_parameters([1.0, 3.0, 2.0], M, w0)
