"""1F1(a; b; z) against mpmath.hyp1f1 at 40 digits.

Domain of Romano (2008) Eqs. 8-14: a = alpha + i beta, b in {1/2, 3/2, 5/2},
z = i y; target <= 1e-13 relative for |beta| <= 50, |y| <= 1e8.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

from rigidspin.special.hyp1f1 import hyp1f1


def _mp(a, b, z):
    with mpmath.workdps(40):
        return complex(mpmath.hyp1f1(mpmath.mpc(a), mpmath.mpc(b), mpmath.mpc(z)))


def _relerr(v, a, b, z):
    ref = np.array([_mp(a, b, zi) for zi in np.ravel(z)])
    return np.abs(np.ravel(v) - ref) / np.abs(ref)


@pytest.mark.parametrize("beta", [0.0, 0.25, -2.0, 7.5, -12.0, 30.0, -50.0, 50.0])
@pytest.mark.parametrize("b", [0.5, 1.5, 2.5])
def test_romano_domain_imaginary_axis(beta, b):
    rng = np.random.default_rng(int(1000 * abs(beta) + 10 * b + (beta < 0)))
    alpha = rng.choice([0.5, 1.0, 1.5, 2.0])
    a = complex(alpha, beta)
    # all three routes: series, stepping, asymptotic; both signs of y
    y = np.concatenate([[1e-3, 0.3, 2.0, 15.0, 80.0], 10 ** rng.uniform(0, 8, 7)])
    y = np.concatenate([y, -y[::2]])
    v = hyp1f1(a, b, 1j * y)
    err = _relerr(v, a, b, 1j * y)
    assert err.max() <= 1e-13, (err.max(), y[err.argmax()])


def test_romano_parameter_set():
    """The four first parameters of Romano Eq. 9 for nu = -1 - i k^2/4."""
    k2 = 9.0
    nu = -1 - 1j * k2 / 4
    y = np.array([0.7, 40.0, 3e3, 1e6])
    for a, b in [((3 - nu) / 2, 2.5), (1 - nu / 2, 1.5), ((1 - nu) / 2, 1.5), (-nu / 2, 0.5)]:
        err = _relerr(hyp1f1(a, b, 1j * y), a, b, 1j * y)
        assert err.max() <= 1e-13


def test_general_complex_arguments_and_kummer_transform():
    rng = np.random.default_rng(5)
    a = rng.normal(size=8) * 3 + 1j * rng.normal(size=8) * 3
    b = rng.uniform(0.3, 4, size=8) + 1j * rng.normal(size=8)
    z = rng.normal(size=8) * 20 + 1j * rng.normal(size=8) * 20  # Re z < 0 too
    v, notes = hyp1f1(a, b, z, full_output=True)
    assert notes == []
    ref = np.array([_mp(*p) for p in zip(a, b, z)])
    assert np.max(np.abs(v - ref) / np.abs(ref)) <= 1e-12


def test_special_values():
    z = 1j * np.array([0.0, 0.5, 30.0, 4e4])
    # M(a, a, z) = e^z (DLMF 13.6.1)
    assert np.abs(hyp1f1(1.5, 1.5, z) - np.exp(z)).max() <= 1e-14
    # M(a, b, 0) = 1; polynomial for a = -n: M(-2, b, z) = 1 - 2z/b + z^2/(b(b+1))
    b = 1.5
    assert hyp1f1(0.3 + 2j, b, 0.0) == 1.0
    poly = 1 - 2 * z / b + z**2 / (b * (b + 1))
    assert np.max(np.abs(hyp1f1(-2.0, b, z) - poly) / np.abs(poly)) <= 1e-13


def test_broadcast_shapes_and_errors():
    v = hyp1f1(np.array([[0.5 + 1j], [1 + 2j]]), 1.5, 1j * np.array([1.0, 100.0, 1e5]))
    assert v.shape == (2, 3)
    assert hyp1f1(1 + 1j, 0.5, 2j).shape == ()
    with pytest.raises(ValueError):
        hyp1f1(1.0, -2.0, 1.0)
    with pytest.raises(ValueError):
        hyp1f1(1.0, 1.0, np.nan)


def test_fallback_is_reported():
    """Outside the fast domain: mpmath, flagged in the returned notes."""
    a, b, z = 150 + 10j, 1.5, 3j
    v, notes = hyp1f1(a, b, z, full_output=True)
    assert len(notes) == 1 and "mpmath" in notes[0]
    assert abs(v - _mp(a, b, z)) <= 1e-14 * abs(_mp(a, b, z))


@pytest.mark.slow
def test_sweep_romano_domain():
    """Exhaustive: 400 random (alpha, beta, b, y) in the Romano domain."""
    rng = np.random.default_rng(77)
    worst = 0.0
    for _ in range(400):
        a = complex(rng.uniform(0, 2.5), rng.uniform(-50, 50))
        b = rng.choice([0.5, 1.5, 2.5])
        y = rng.choice([-1, 1]) * 10 ** rng.uniform(-2, 8)
        worst = max(worst, _relerr(hyp1f1(a, b, 1j * y), a, b, 1j * y).max())
    assert worst <= 1e-13
