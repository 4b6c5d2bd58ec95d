"""Gauss-Legendre rules (rigidspin.special.gauss) against 40-digit mpmath: correctly rounded nodes and weights.

Reference: Newton's method on the Legendre recurrence in mpmath at 40 digits, from Tricomi's
initial guesses, weights ``2 / ((1 - x^2) P_n'(x)^2)``; the exact moments ``int x^(2k) dx``
confirm the reference itself. The rules must equal the reference rounded to float64 (0 ulp);
numpy's and scipy's rules, for comparison, are more than 1e-15 off in absolute weight.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from scipy.special import roots_legendre

from rigidspin.special import chirp, gauss
from rigidspin.special.gauss import gauss_legendre, gauss_legendre_many


def _mp_legendre(n, x):
    """P_n(x) and P_n'(x) in mpmath by the three-term recurrence."""
    p0, p1 = mp.mpf(1), x
    for k in range(2, n + 1):
        p0, p1 = p1, ((2 * k - 1) * x * p1 - (k - 1) * p0) / k
    return p1, n * (x * p1 - p0) / (x * x - 1)


def _mp_node(n, x, iterations=60):
    """A root of P_n by Newton's method from x, and its weight 2 / ((1 - x^2) P_n'(x)^2), 40 digits."""
    mp.mp.dps = 40
    for _ in range(iterations):
        p, dp = _mp_legendre(n, x)
        dx = p / dp
        x -= dx
        if abs(dx) < mp.mpf(10) ** -36:
            break
    dp = _mp_legendre(n, x)[1]
    return x, 2 / ((1 - x * x) * dp * dp)


def _mp_rule(n: int):
    """The n-point rule from Tricomi's initial guesses, ascending."""
    mp.mp.dps = 40
    rule = sorted(_mp_node(n, mp.cos(mp.pi * (i - mp.mpf(1) / 4) / (n + mp.mpf(1) / 2))) for i in range(1, n + 1))
    return [x for x, _ in rule], [w for _, w in rule]


@pytest.mark.parametrize("n", [2, 3, 8, 16, 24, 31, 32, 40, 64, 96])
def test_rules_are_correctly_rounded(n):
    xs, ws = _mp_rule(n)
    # the reference integrates x^(2k) exactly for 2k < 2n
    for k in (0, n // 2, n - 1):
        assert abs(sum(w * x ** (2 * k) for x, w in zip(xs, ws, strict=True)) - mp.mpf(2) / (2 * k + 1)) < 1e-35
    t, w = gauss_legendre(n)
    assert np.array_equal(t, np.array([float(x) for x in xs]))
    assert np.array_equal(w, np.array([float(v) for v in ws]))
    if n >= 24:  # why the module exists: numpy's and scipy's weights are off by more than rounding
        wr = np.array([float(v) for v in ws])
        assert np.abs(np.polynomial.legendre.leggauss(n)[1] - wr).max() > 1e-16
        assert np.abs(roots_legendre(n)[1] - wr).max() > 1e-16


def test_many_equals_single_and_caches():
    ns = [440, 8, 17, 64, 8]
    rules = gauss_legendre_many(ns)
    for n, (t, w) in zip(ns, rules, strict=True):
        t1, w1 = gauss_legendre(n)
        assert t.shape == (n,) and np.array_equal(t, t1) and np.array_equal(w, w1)
        assert not t.flags.writeable and not w.flags.writeable
        assert np.array_equal(t, -t[::-1]) and np.array_equal(w, w[::-1])  # symmetric, as the exact rule
        assert abs(w.sum() - 2.0) <= 2e-15
    assert rules[1][0] is rules[4][0]


def test_large_rule_spot_check():
    """n = 440 (the largest rule of the J_0 quadrature): the end and middle nodes against mpmath."""
    n = 440
    t, w = gauss_legendre(n)
    for i in (0, 1, 219):
        x, wx = _mp_node(n, mp.mpf(t[i]), iterations=5)  # Newton from the rounded node
        assert t[i] == float(x)
        assert w[i] == float(wx)


def test_chirp_tables_use_these_rules():
    s, w = chirp._gl01(24)
    t, wt = gauss_legendre(24)
    assert np.array_equal(s, 0.5 * (t + 1.0)) and np.array_equal(w, 0.5 * wt)
    sp, _cp, _c2, wp = chirp._gl_psi(32)
    t, wt = gauss_legendre(32)
    assert np.array_equal(wp, 0.25 * np.pi * wt) and np.array_equal(sp, np.sin(0.25 * np.pi * (t + 1.0)))


def test_refusal():
    with pytest.raises(ValueError, match="n must be >= 2"):
        gauss_legendre(1)


def test_shipped_table_is_this_computation():
    """gauss_legendre.npz (read by gauss_legendre for n = 8, 16, ..., 440) holds _compute's rules, bit for bit, and
    is what gauss_legendre returns: a stale or damaged file fails here (python -m rigidspin.special.gauss rewrites
    it). The mpmath checks above (n = 8 .. 96, 440) then test the shipped numbers themselves."""
    computed = gauss._compute(list(gauss.TABLE_NS))
    shipped = gauss._read_table()
    assert len(shipped) == len(gauss.TABLE_NS) == 55
    for n, (t, w), (tc, wc) in zip(gauss.TABLE_NS, shipped, computed, strict=True):
        assert t.shape == w.shape == (n,)
        assert np.array_equal(t, tc) and np.array_equal(w, wc), n
        t1, w1 = gauss_legendre(n)
        assert np.array_equal(t1, tc) and np.array_equal(w1, wc), n
    # a rule outside the table is computed as before
    t, w = gauss_legendre(20)
    assert np.array_equal(t, gauss._compute([20])[0][0]) and np.array_equal(w, gauss._compute([20])[0][1])
