"""Complex Fresnel integrals against mpmath (40 digits) and identities.

Errors are relative, |computed - reference| / |reference|, on the complex value.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rigidspin.special import fresnel as F
from rigidspin.special.fresnel import (
    exp_i_pi_half_sq,
    fresnel_aux,
    fresnel_e,
    fresnel_e2,
    fresnel_e2_boersma,
    fresnel_e_bar,
    fresnel_e_boersma,
    fresnel_e_integral,
    fresnel_e_signed,
    fresnel_tail,
)

E_TOL = 2e-15  # issue target: relative error of E
TAIL_TOL = 1e-14  # issue target: relative error of E(x) - sgn(x)(1-i)/2


def mp_E(x, dps=40):
    """E(x) = C(x) - i S(x) in mpmath (same normalisation: pi u^2/2)."""
    with mp.workdps(dps):
        xm = mp.mpf(float(x))
        return mp.fresnelc(xm) - 1j * mp.fresnels(xm)


def mp_tail(x, dps=40):
    with mp.workdps(dps):
        return mp_E(x, dps) - mp.sign(mp.mpf(float(x))) * mp.mpc(1, -1) / 2


def rel(a, ref):
    return float(abs(mp.mpc(complex(a)) - ref) / abs(ref))


def sample(rng, lo, hi, n):
    """Log-uniform |x| in [lo, hi], random signs."""
    return np.exp(rng.uniform(np.log(lo), np.log(hi), n)) * rng.choice([-1.0, 1.0], n)


REGIONS = [
    (1e-9, 1e-3, 12),  # tiny: E ~ x
    (1e-3, 1.6, 20),  # small
    (1.6, 5.5, 30),  # transition (scipy's rational f, g)
    (5.5, 7.0, 30),  # start of the asymptotic branch (12 terms)
    (7.0, 50.0, 30),
    (50.0, 1e4, 20),
    (1e4, 1e8, 20),
]


@pytest.mark.parametrize("lo,hi,n", REGIONS)
def test_E_and_tail_against_mpmath(lo, hi, n):
    rng = np.random.default_rng(int(lo * 1000) + 17)
    x = sample(rng, lo, hi, n)
    E = fresnel_e(x)
    T = fresnel_tail(x)
    eE = max(rel(e, mp_E(xi)) for e, xi in zip(E, x))
    eT = max(rel(t, mp_tail(xi)) for t, xi in zip(T, x))
    assert eE <= E_TOL, (lo, hi, eE)
    assert eT <= TAIL_TOL, (lo, hi, eT)


def test_region_boundary_points():
    x = np.array([F._X_ASYM, np.nextafter(F._X_ASYM, 10), 7.0, 12.0, 50.0, 1.6, 1.6005])
    x = np.concatenate([x, -x])
    for e, t, xi in zip(fresnel_e(x), fresnel_tail(x), x):
        assert rel(e, mp_E(xi)) <= E_TOL
        assert rel(t, mp_tail(xi)) <= TAIL_TOL


@pytest.mark.parametrize("x", [1e4 + 0.123456789, 1e6 + 0.3183, 1e8 + 0.7071, 3.3e10 + 0.25,
                               1.234567e12, 9.87654321e13])
def test_tail_large_argument(x):
    # The phase pi x^2/2 needs ~2 log10(x) digits beyond double: dps 60.
    for s in (1.0, -1.0):
        t = fresnel_tail(s * x)
        ref = mp_tail(s * x, dps=60)
        assert rel(t, ref) <= TAIL_TOL
        # scipy's real fresnel, for contrast, loses the tail here
    if x > 1e5:
        S, C = __import__("scipy.special", fromlist=["fresnel"]).fresnel(x)
        assert rel(complex(C - 0.5, 0.5 - S), mp_tail(x, dps=60)) > 1e-10


def test_tail_beyond_2_53_is_exact_phase():
    # every double >= 2^53 is an even integer: x^2 = 0 mod 4, tail = i f - g ~ i/(pi x)
    for x in (2.0**53, 3.0 * 2.0**60, 1e20, 1e200):
        t = fresnel_tail(x)
        with mp.workdps(40):
            ref = 1j / (mp.pi * mp.mpf(x))  # g/f ~ 1/(pi x^2) < 1e-32 here
        assert rel(t, ref) <= TAIL_TOL
        assert fresnel_e(x) == pytest.approx(0.5 - 0.5j, abs=1e-16)


def test_odd_symmetry_and_limits():
    rng = np.random.default_rng(3)
    x = sample(rng, 1e-6, 1e9, 2000)
    np.testing.assert_array_equal(fresnel_e(-x), -fresnel_e(x))
    np.testing.assert_array_equal(fresnel_tail(-x), -fresnel_tail(x))
    np.testing.assert_array_equal(fresnel_aux(-x), -fresnel_aux(x))
    assert fresnel_e(np.inf) == 0.5 - 0.5j
    assert fresnel_e(-np.inf) == -0.5 + 0.5j
    assert fresnel_tail(np.inf) == 0
    assert fresnel_e(0.0) == 0
    assert fresnel_tail(0.0) == 0


def test_nan_and_inf_inside_arrays_do_not_raise():
    x = np.array([np.nan, 1.0, np.inf, -np.inf, 8.0, np.nan, 1e300])
    for fn in (fresnel_e, fresnel_tail, fresnel_aux, fresnel_e_signed):
        v = fn(x)
        assert v.shape == x.shape
        assert np.isnan(v[0]) and np.isnan(v[5])
        assert np.all(np.isfinite(v[[1, 2, 3, 4, 6]]))
    assert np.isnan(exp_i_pi_half_sq(np.array([np.nan, np.inf]))).all()
    v = fresnel_e_integral(x)
    assert np.isnan(v[[0, 2, 3, 5]]).all() and np.isfinite(v[[1, 4, 6]]).all()
    assert np.isnan(fresnel_e2(np.array([np.nan]))[0])
    assert fresnel_e2(np.inf) == 0.5 - 0.5j


def test_derivative_is_phase_factor_small_x():
    # 4th-order central difference: E'(x) = exp(-i pi x^2/2)
    x = np.linspace(-4.0, 4.0, 81)
    h = 2e-4
    d = (8 * (fresnel_e(x + h) - fresnel_e(x - h)) - (fresnel_e(x + 2 * h) - fresnel_e(x - 2 * h)))
    d /= 12 * h
    # truncation h^4 |E^(5)|/30 <~ 1.6e-15 (4 pi)^4 / 30 = 1.3e-12, rounding ~ 1e-16 / h
    np.testing.assert_allclose(d, np.exp(-0.5j * np.pi * x * x), rtol=0, atol=1e-11)


def test_derivative_of_tail_large_x():
    # at x ~ 1e4 the tail's phase must be consistent from point to point
    x0 = np.array([1e4 + 0.37, 2.5e5 + 0.11, -7.7e6 - 0.5])
    h = np.full(3, 2.0**-30)
    d = (fresnel_tail(x0 + h) - fresnel_tail(x0 - h)) / (2 * h)
    # truncation h^2 (pi x)^2/6 <= 1e-18 * 6e14 / 6
    np.testing.assert_allclose(d, exp_i_pi_half_sq(x0), rtol=0, atol=2e-4)
    ex = [complex(mp.expjpi(-mp.mpf(float(v)) ** 2 / 2)) for v in x0]
    np.testing.assert_allclose(d, ex, rtol=0, atol=2e-4)


def test_exp_i_pi_half_sq_against_mpmath():
    rng = np.random.default_rng(11)
    x = sample(rng, 1e-3, 1e15, 200)
    v = exp_i_pi_half_sq(x)
    with mp.workdps(60):
        err = max(abs(complex(vi) - mp.expjpi(-mp.mpf(float(xi)) ** 2 / 2)) for vi, xi in zip(v, x))
    assert float(err) <= 8e-16
    assert abs(abs(v) - 1).max() <= 3e-16


def test_aux_times_phase_is_tail():
    rng = np.random.default_rng(5)
    x = sample(rng, 1e-3, 1e6, 500)
    np.testing.assert_allclose(fresnel_aux(x) * exp_i_pi_half_sq(x), fresnel_tail(x),
                               rtol=3e-15, atol=0)
    # A(x) ~ i/(pi x) for large x (Tsiotras & Longuski Eq. 13, first term)
    xl = np.array([1e5, 3e7])
    np.testing.assert_allclose(fresnel_aux(xl), 1j / (np.pi * xl), rtol=1e-10)


def test_signed_form_equals_E():
    rng = np.random.default_rng(8)
    x = sample(rng, 1e-3, 1e3, 300)
    np.testing.assert_array_equal(fresnel_e_signed(x), fresnel_e(x))
    # literal reading sgn(x) E(x) would be even; the signed form is odd
    assert fresnel_e_signed(-2.0) == -fresnel_e(2.0)


def test_e_bar_beck_eq19():
    x = np.array([-3.0, 0.5, 9.0])
    np.testing.assert_array_equal(fresnel_e_bar(x, 2.0), fresnel_e(x))
    np.testing.assert_array_equal(fresnel_e_bar(x, -0.1), np.conj(fresnel_e(x)))
    # Beck & Longuski Eq. 20: int_0^x exp(-i rho u^2/2) du = sqrt(pi/|rho|) E-bar(sqrt(|rho|/pi) x)
    for rho in (0.7, -2.3):
        for xx in (-1.3, 2.2):
            with mp.workdps(30):
                ref = mp.quad(lambda u: mp.expj(-rho * u * u / 2), [0, xx])
            val = np.sqrt(np.pi / abs(rho)) * fresnel_e_bar(np.sqrt(abs(rho) / np.pi) * xx, rho)
            assert rel(val, ref) <= 5e-15
    with pytest.raises(ValueError, match="rho"):
        fresnel_e_bar(1.0, 0.0)


def test_e2_against_mpmath_and_eq59():
    rng = np.random.default_rng(13)
    y = np.exp(rng.uniform(np.log(1e-8), np.log(1e15), 150))
    v = fresnel_e2(y)
    for vi, yi in zip(v, y):
        with mp.workdps(60):
            xm = mp.sqrt(2 * mp.mpf(float(yi)) / mp.pi)
            ref = mp.fresnelc(xm) - 1j * mp.fresnels(xm)
        assert rel(vi, ref) <= E_TOL
    # Beck & Longuski Eq. 58 directly, by quadrature, at two points
    for yi in (0.3, 3.0):
        with mp.workdps(30):
            ref = mp.quad(lambda u: mp.expj(-u) / mp.sqrt(u), [0, yi]) / mp.sqrt(2 * mp.pi)
        assert rel(fresnel_e2(yi), ref) <= E_TOL
    with pytest.raises(ValueError, match=">= 0"):
        fresnel_e2(np.array([1.0, -1.0]))


def test_integral_of_E():
    # against quadrature of E (not the closed form the code uses)
    for x in (-0.01, 0.7, -2.9, 5.0, 6.3):
        with mp.workdps(25):
            ref = mp.quad(lambda u: mp.fresnelc(u) - 1j * mp.fresnels(u), [0, x])
        assert rel(fresnel_e_integral(x), ref) <= 3e-15
    # large x: closed form of Beck & Longuski Eq. 56 (conjugated) in 60-digit arithmetic
    rng = np.random.default_rng(21)
    x = sample(rng, 1e-6, 1e9, 60)
    v = fresnel_e_integral(x)
    for vi, xi in zip(v, x):
        with mp.workdps(60):
            xm = mp.mpf(float(xi))
            ref = xm * (mp.fresnelc(xm) - 1j * mp.fresnels(xm)) - (1j / mp.pi) * (
                mp.expjpi(-xm * xm / 2) - 1)
        assert rel(vi, ref) <= 3e-15
    # derivative of the integral is E
    x = np.linspace(-8, 8, 33)
    h = 2e-4
    G = fresnel_e_integral
    d = (8 * (G(x + h) - G(x - h)) - (G(x + 2 * h) - G(x - 2 * h))) / (12 * h)
    # truncation h^4 |E^(4)| / 30 <~ 1.6e-15 (8 pi)^3 / 30 = 8e-13; rounding ~ 4e-16 |G| / h
    np.testing.assert_allclose(d, fresnel_e(x), rtol=0, atol=2e-11)


def test_tsiotras_longuski_eq15():
    # int conj(E)(tau sqrt(2 rho/pi)) dtau = tau conj(E)(..) + i exp(i rho tau^2)/sqrt(2 rho pi)
    rho = 3.7
    a = np.sqrt(2 * rho / np.pi)
    tau0, tau1 = 0.2, 1.9
    prim = [t * np.conj(fresnel_e(a * t)) + 1j * np.exp(1j * rho * t * t) / np.sqrt(2 * rho * np.pi)
            for t in (tau0, tau1)]
    with mp.workdps(25):
        ref = mp.quad(lambda u: mp.conj(mp.fresnelc(a * u) - 1j * mp.fresnels(a * u)), [tau0, tau1])
    assert rel(prim[1] - prim[0], ref) <= 1e-14
    # the same through fresnel_e_integral
    v = np.conj(fresnel_e_integral(a * tau1) - fresnel_e_integral(a * tau0)) / a
    assert rel(v, ref) <= 1e-14


def test_boersma_coefficients_sanity():
    # leading terms follow from the series / asymptotics of E_2:
    # a_0 (y/4)^(1/2) ~ sqrt(2/pi) y^(1/2)  ->  a_0 = 2 sqrt(2/pi);  d_0 = 1 / (2 sqrt(2 pi))
    assert F._BOERSMA_A[0] == pytest.approx(2 * np.sqrt(2 / np.pi), abs=3e-8)
    assert F._BOERSMA_D[0] == pytest.approx(1 / (2 * np.sqrt(2 * np.pi)), abs=1e-9)
    assert F._BOERSMA_AB.shape == (12,) and F._BOERSMA_CD.shape == (12,)


def test_boersma_error_bound():
    # Boersma (1960) / Beck & Longuski: max error 1.6e-9 (Eq. 60), 0.5e-9 (Eq. 61).
    # Measured with Table 1 as printed (9 decimals): 2.8e-9 just below y = 4 and
    # 1.5e-9 just above it, <= 1.6e-9 on y < 2.5 and <= 0.6e-9 for y > 5.
    y = np.linspace(0.0, 4.0, 4001)
    e = np.abs(fresnel_e2_boersma(y) - fresnel_e2(y))
    assert e.max() <= 3.0e-9
    assert e[y <= 2.5].max() <= 1.7e-9
    assert e.max() >= 1e-10  # it is an approximation, not the exact function
    y = np.concatenate([np.linspace(4.0, 60.0, 5601)[1:], np.geomspace(60.0, 1e9, 500)])
    e = np.abs(fresnel_e2_boersma(y) - fresnel_e2(y))
    assert e.max() <= 1.6e-9
    assert e[y > 5].max() <= 0.6e-9
    x = np.array([-3.0, -0.5, 0.0, 0.8, 2.0, 10.0, 1e5 + 0.3, -3e7 - 0.1, 1e8 + 0.7, np.inf])
    np.testing.assert_allclose(fresnel_e_boersma(x), fresnel_e(x), rtol=0, atol=3e-9)
    # at large x the error is relative to the tail ~ 1/(pi x): Eq. 61's first term is exact
    x = np.array([1e5 + 0.3, 1e8 + 0.7])
    tb = fresnel_e_boersma(x) - (0.5 - 0.5j)
    np.testing.assert_allclose(tb, fresnel_tail(x), rtol=1e-6, atol=0)
    with pytest.raises(ValueError):
        fresnel_e2_boersma(-1.0)


def test_scalar_and_shape():
    assert isinstance(fresnel_e(1.0), complex)
    assert isinstance(fresnel_tail(7.0), complex)
    assert isinstance(exp_i_pi_half_sq(7.0), complex)
    x = np.linspace(-10, 10, 12).reshape(3, 4)
    for fn in (fresnel_e, fresnel_tail, fresnel_aux, fresnel_e_integral, exp_i_pi_half_sq,
               fresnel_e_boersma):
        assert fn(x).shape == (3, 4)
        np.testing.assert_array_equal(fn(x).ravel(), fn(x.ravel()))
        np.testing.assert_array_equal(fn(x.T), fn(x).T)  # non-contiguous input
    assert fresnel_e([1, 2]).shape == (2,)
    assert fresnel_e2(np.abs(x)).shape == (3, 4)
    assert fresnel_e(np.array([])).shape == (0,)


@settings(max_examples=300, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False, width=64))
def test_property_any_finite_double(x):
    e = fresnel_e(x)
    t = fresnel_tail(x)
    assert np.isfinite(e) and np.isfinite(t)
    assert fresnel_e(-x) == -e
    # |E| <= max over the real line (~0.9745 at x ~ 1.2 ... bounded by 1) and
    # for |x| > 1 the tail is bounded by its first asymptotic term ~ 1/(pi |x|)
    assert abs(e) <= 1.0
    if 1.0 < abs(x) < 1e300:
        assert abs(t) <= (1.0 + 1e-15) / (np.pi * abs(x))
    assert abs(abs(exp_i_pi_half_sq(x)) - 1.0) <= 3e-16


@pytest.mark.slow
@pytest.mark.parametrize("lo,hi", [(1e-12, 1.6), (1.6, 5.5), (5.5, 12.0), (12.0, 1e3),
                                   (1e3, 1e8), (1e8, 1e15)])
def test_sweep_against_mpmath(lo, hi):
    rng = np.random.default_rng(99)
    x = sample(rng, lo, hi, 3000)
    E = fresnel_e(x)
    T = fresnel_tail(x)
    dps = 40 if hi <= 1e8 else 60
    eE = max(rel(e, mp_E(xi, dps)) for e, xi in zip(E, x))
    eT = max(rel(t, mp_tail(xi, dps)) for t, xi in zip(T, x))
    assert eE <= E_TOL and eT <= TAIL_TOL, (eE, eT)
