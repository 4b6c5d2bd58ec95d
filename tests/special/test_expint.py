"""Oscillatory exponential integral Ei(x) = int_x^inf e^{iu}/u du against mpmath (40 digits)."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest

from rigidspin.special.expint import ei, ei_aux, ei_integral, ei_sq_integral
from rigidspin.special.fresnel import fresnel_e

EI_TOL = 1e-14  # issue target, relative


def mp_Ei(x, dps=40):
    """Ei(x) = -Ci(x) - i (Si(x) - pi/2) in mpmath."""
    with mp.workdps(dps):
        xm = x if isinstance(x, mp.mpf) else mp.mpf(float(x))
        return -mp.ci(xm) - 1j * (mp.si(xm) - mp.pi / 2)


def rel(a, ref):
    return float(abs(mp.mpc(complex(a)) - ref) / abs(ref))


REGIONS = [
    (1e-12, 1e-2, 20),
    (1e-2, 1.0, 30),  # includes the zero of Ci at 0.6165
    (1.0, 12.0, 40),  # sici
    (12.0, 20.0, 30),  # continued fraction, depth 20
    (20.0, 30.0, 30),
    (30.0, 60.0, 30),
    (60.0, 1e4, 30),
    (1e4, 1e15, 30),
]


@pytest.mark.parametrize("lo,hi,n", REGIONS)
def test_ei_against_mpmath(lo, hi, n):
    rng = np.random.default_rng(int(abs(np.log10(lo)) * 10) + 100)
    x = np.exp(rng.uniform(np.log(lo), np.log(hi), n))
    v = ei(x)
    a = ei_aux(x)
    e1 = max(rel(vi, mp_Ei(xi)) for vi, xi in zip(v, x))
    e2 = 0.0
    for ai, xi in zip(a, x):
        with mp.workdps(40):
            e2 = max(e2, rel(ai, mp_Ei(xi) * mp.expj(-mp.mpf(float(xi)))))
    assert e1 <= EI_TOL, e1
    assert e2 <= EI_TOL, e2


def test_region_boundaries_and_ci_zero():
    x = np.array([12.0, np.nextafter(12.0, 0), np.nextafter(12.0, 20), 20.0, 30.0, 60.0,
                  0.6165054856207162])
    for vi, xi in zip(ei(x), x):
        assert rel(vi, mp_Ei(xi)) <= EI_TOL


def test_against_exp1_definition():
    # Ei(x) = E_1(-i x) (DLMF 6.2.1 with z = -i x): an independent mpmath route
    for x in (0.3, 7.0, 25.0, 1e3):
        with mp.workdps(40):
            ref = mp.expint(1, -1j * mp.mpf(x))
        assert rel(ei(x), ref) <= EI_TOL


def test_derivative():
    # Ei'(x) = -exp(i x)/x, 4th-order central differences
    x = np.linspace(1.0, 40.0, 80)
    h = 1e-3
    # truncation h^4 |Ei^(5)| / 30 <= 1e-12 * 24 / 30 at x = 1
    d = (8 * (ei(x + h) - ei(x - h)) - (ei(x + 2 * h) - ei(x - 2 * h))) / (12 * h)
    np.testing.assert_allclose(d, -np.exp(1j * x) / x, rtol=0, atol=1e-11)


def test_special_values_and_domain():
    v = ei(np.array([0.0, np.inf, np.nan, 1.0]))
    assert v[0].real == np.inf and v[0].imag == pytest.approx(np.pi / 2, rel=1e-15)
    assert v[1] == 0
    assert np.isnan(v[2])
    assert np.isfinite(v[3])
    assert isinstance(ei(2.0), complex)
    assert ei(np.ones((2, 3))).shape == (2, 3)
    for fn in (ei, ei_aux, ei_integral):
        with pytest.raises(ValueError, match="x must be >= 0"):
            fn(np.array([1.0, -0.5]))
    # Ei -> 0 as x -> inf (used by Tsiotras & Longuski for A_2^1)
    assert abs(ei(1e12)) == pytest.approx(1e-12, rel=1e-10)


def test_ei_integral():
    for x in (1e-3, 0.5, 3.0, 11.0, 17.0, 44.0):
        with mp.workdps(30):
            ref = mp.quad(lambda u: -mp.ci(u) - 1j * (mp.si(u) - mp.pi / 2), [0, x])
        v = ei_integral(x)
        assert abs(complex(v) - complex(ref)) <= 2e-15 * max(1.0, abs(complex(ref)))
    assert ei_integral(0.0) == 0
    assert ei_integral(np.inf) == 1j
    # derivative is Ei
    x = np.linspace(0.5, 30.0, 40)
    h = 1e-3
    G = ei_integral
    d = (8 * (G(x + h) - G(x - h)) - (G(x + 2 * h) - G(x - 2 * h))) / (12 * h)
    np.testing.assert_allclose(d, ei(x), rtol=0, atol=1e-11)
    # large x: approaches i with an oscillating remainder ~ exp(ix)/x
    for x in (1e3 + 0.5, 1e7 + 0.25):
        with mp.workdps(40):
            xm = mp.mpf(x)
            ref = xm * mp_Ei(x) - 1j * (mp.expj(xm) - 1)
        assert abs(complex(ei_integral(x)) - complex(ref)) <= 2e-15


@pytest.mark.parametrize("rho", [0.37, 2.0, 55.0])
def test_ei_sq_integral_tsiotras_longuski_eq17(rho):
    # int_0^tau Ei(rho u^2/2) du; reference: T&L Eq. 17 evaluated in 50-digit arithmetic,
    # and by direct quadrature for moderate tau
    rng = np.random.default_rng(4)
    tau = np.concatenate([np.exp(rng.uniform(np.log(1e-4), np.log(1e3), 25)), [-0.8, -40.0]])
    v = ei_sq_integral(tau, rho)
    for vi, t in zip(v, tau):
        with mp.workdps(50):
            tm = mp.mpf(float(t))
            rm = mp.mpf(rho)
            sig = abs(tm) * mp.sqrt(rm / mp.pi)
            Ebar = mp.fresnelc(sig) + 1j * mp.fresnels(sig)  # conj(E)
            ref = mp.sign(tm) * (
                abs(tm) * mp_Ei(rm * tm * tm / 2, 50) + 2 * mp.sqrt(mp.pi / rm) * Ebar
            )
        assert rel(vi, ref) <= 5e-15, (t, rel(vi, ref))
    for t in (0.3, 1.7):
        with mp.workdps(25):
            q = mp.quad(lambda u: mp.expint(1, -1j * rho * u * u / 2), [0, t])
        assert rel(ei_sq_integral(t, rho), q) <= 1e-14
    # odd in tau, zero at 0, limit sqrt(pi/rho)(1+i)
    np.testing.assert_array_equal(ei_sq_integral(-tau, rho), -v)
    assert ei_sq_integral(0.0, rho) == 0
    assert ei_sq_integral(np.inf, rho) == pytest.approx(np.sqrt(np.pi / rho) * (1 + 1j), rel=1e-15)


def test_ei_sq_integral_derivative_and_errors():
    rho = 3.0
    tau = np.linspace(0.3, 12.0, 30)
    h = 1e-4
    G = lambda t: ei_sq_integral(t, rho)  # noqa: E731
    d = (8 * (G(tau + h) - G(tau - h)) - (G(tau + 2 * h) - G(tau - 2 * h))) / (12 * h)
    np.testing.assert_allclose(d, ei(0.5 * rho * tau * tau), rtol=0, atol=1e-9)
    # consistency with the Fresnel routine: 2 int_0^tau exp(i rho u^2/2) du part
    t = 2.5
    np.testing.assert_allclose(
        ei_sq_integral(t, rho) - t * ei(0.5 * rho * t * t),
        2 * np.sqrt(np.pi / rho) * np.conj(fresnel_e(t * np.sqrt(rho / np.pi))), rtol=1e-14)
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="rho"):
            ei_sq_integral(1.0, bad)


@pytest.mark.slow
@pytest.mark.parametrize("lo,hi", [(1e-12, 1.0), (1.0, 12.0), (12.0, 60.0), (60.0, 1e15)])
def test_sweep_against_mpmath(lo, hi):
    rng = np.random.default_rng(77)
    x = np.exp(rng.uniform(np.log(lo), np.log(hi), 5000))
    v = ei(x)
    e = max(rel(vi, mp_Ei(xi)) for vi, xi in zip(v, x))
    assert e <= EI_TOL, e
