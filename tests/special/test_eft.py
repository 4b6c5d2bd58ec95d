"""Error-free transformations and double-double arithmetic against mpmath (50 digits)."""

import mpmath as mp
import numpy as np
import pytest

from rigidspin.special import eft

EPS = np.finfo(float).eps
DD_EPS = 2.0**-104  # unit of a double-double (hi, lo) pair, ~4.9e-32


def _mp(pair):
    return mp.mpf(float(pair[0])) + mp.mpf(float(pair[1]))


def _rand_dd(rng, n, lo_exp=-20, hi_exp=20, positive=False):
    """n random normalised double-double numbers over a wide range of magnitudes."""
    hi = rng.uniform(0.5, 1.0, n) * 2.0 ** rng.integers(lo_exp, hi_exp, n)
    if not positive:
        hi *= rng.choice([-1.0, 1.0], n)
    lo = hi * EPS * rng.uniform(-0.5, 0.5, n)
    return eft.two_sum(hi, lo)


@pytest.fixture(autouse=True)
def _dps():
    with mp.workdps(50):
        yield


def test_two_sum_two_prod_exact():
    rng = np.random.default_rng(1)
    a = rng.normal(size=300) * 10.0 ** rng.uniform(-10, 10, 300)
    b = rng.normal(size=300) * 10.0 ** rng.uniform(-10, 10, 300)
    for fn, op in ((eft.two_sum, lambda x, y: x + y), (eft.two_prod, lambda x, y: x * y)):
        s, e = fn(a, b)
        for x, y, si, ei in zip(a, b, s, e):
            assert mp.mpf(float(si)) + mp.mpf(float(ei)) == op(mp.mpf(float(x)), mp.mpf(float(y)))
            assert si == op(x, y)  # the high part is the rounded result
    s, e = eft.quick_two_sum(np.abs(a) + np.abs(b), np.minimum(np.abs(a), np.abs(b)))
    for x, y, si, ei in zip(np.abs(a) + np.abs(b), np.minimum(np.abs(a), np.abs(b)), s, e):
        assert mp.mpf(float(si)) + mp.mpf(float(ei)) == mp.mpf(float(x)) + mp.mpf(float(y))


@pytest.mark.parametrize("name", ["add", "mul", "div"])
def test_dd_arithmetic_relative_error(name):
    rng = np.random.default_rng({"add": 2, "mul": 3, "div": 4}[name])
    a = _rand_dd(rng, 300, positive=(name == "add"))  # same signs: no cancellation in the sum
    b = _rand_dd(rng, 300, positive=(name == "add"))
    fn = {"add": eft.dd_add, "mul": eft.dd_mul, "div": eft.dd_div}[name]
    op = {"add": lambda x, y: x + y, "mul": lambda x, y: x * y, "div": lambda x, y: x / y}[name]
    r = fn(a, b)
    worst = 0.0
    for i in range(300):
        exact = op(_mp((a[0][i], a[1][i])), _mp((b[0][i], b[1][i])))
        got = _mp((r[0][i], r[1][i]))
        worst = max(worst, float(abs(got - exact) / abs(exact)))
        assert abs(r[1][i]) <= 0.5 * EPS * abs(r[0][i])  # normalised
    assert worst <= 8 * DD_EPS, worst


def test_dd_add_cancelling_operands():
    """Opposite signs: the error stays below a few units of the larger operand."""
    rng = np.random.default_rng(5)
    a = _rand_dd(rng, 300, 0, 4, positive=True)
    b = (-(a[0] * (1 + EPS * rng.integers(-8, 8, 300))), a[1] * rng.uniform(-1, 1, 300))
    r = eft.dd_add(a, b)
    for i in range(300):
        exact = _mp((a[0][i], a[1][i])) + _mp((b[0][i], b[1][i]))
        assert abs(_mp((r[0][i], r[1][i])) - exact) <= 4 * DD_EPS * abs(a[0][i])


def test_dd_sqrt():
    rng = np.random.default_rng(6)
    a = _rand_dd(rng, 300, -60, 60, positive=True)
    r = eft.dd_sqrt(a)
    for i in range(300):
        exact = mp.sqrt(_mp((a[0][i], a[1][i])))
        assert abs(_mp((r[0][i], r[1][i])) - exact) <= 4 * DD_EPS * exact
    z = eft.dd_sqrt((np.zeros(2), np.zeros(2)))
    assert np.all(z[0] == 0.0) and np.all(z[1] == 0.0)


def test_reduce_2pi_against_mpmath():
    rng = np.random.default_rng(7)
    hi = rng.uniform(-1, 1, size=200) * 10.0 ** rng.uniform(-3, 15, size=200)
    lo = hi * EPS * rng.uniform(-0.5, 0.5, size=200)
    red = eft.reduce_2pi(hi, lo)
    for h, l, r in zip(hi, lo, red, strict=True):
        x = mp.mpf(float(h)) + mp.mpf(float(l))
        d = mp.fmod(x - mp.mpf(float(r)), 2 * mp.pi)
        d = min(abs(d), 2 * mp.pi - abs(d))
        assert d <= 1e-15
        assert abs(r) <= np.pi + 1e-15


def test_two_pi_parts():
    assert abs(sum(mp.mpf(c) for c in eft.TWO_PI) - 2 * mp.pi) <= mp.mpf(2) ** -155


@pytest.mark.parametrize("phase", [eft.MAX_PHASE, 1e300, np.inf, np.nan])
def test_reduce_2pi_refuses_unresolvable_phase(phase):
    # a finite phase says its size; one that overflowed on its way (inf, nan) says so, not "nan rad"
    match = "phase angle .* exceeds" if np.isfinite(phase) else "phase angle overflows double precision"
    with pytest.raises(ValueError, match=match):
        eft.reduce_2pi(np.array([1.0, phase]), np.zeros(2))


def test_dd_dot_and_norm_against_mpmath():
    """dd_dot within 4 units of 2**-104 of sum |a_i b_i|; dd_norm within 4 units of the norm."""
    rng = np.random.default_rng(7)
    n = 200
    a = [rng.normal(size=n) * 10.0 ** rng.uniform(-8, 8, n) for _ in range(3)]
    b = [rng.normal(size=n) * 10.0 ** rng.uniform(-8, 8, n) for _ in range(3)]
    dh, dl = eft.dd_dot(a, b)
    nh, nl = eft.dd_norm(a)
    for j in range(n):
        prods = [mp.mpf(float(x[j])) * mp.mpf(float(y[j])) for x, y in zip(a, b)]
        exact = mp.fsum(prods)
        scale = mp.fsum(abs(p) for p in prods)
        assert abs(_mp((dh[j], dl[j])) - exact) <= 4 * DD_EPS * scale
        norm = mp.sqrt(mp.fsum(mp.mpf(float(x[j])) ** 2 for x in a))
        assert abs(_mp((nh[j], nl[j])) - norm) <= 4 * DD_EPS * norm
    # plain floats, and an exactly cancelling dot product gives exactly zero
    assert eft.dd_dot([3.0, 0.1], [0.1, -3.0]) == (0.0, 0.0)
    h, lo = eft.dd_norm([3.0, 4.0, 12.0])
    assert (h, lo) == (13.0, 0.0)
