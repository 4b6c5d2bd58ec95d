"""special.levin: Levin collocation of integrals of polynomials in a chirped triangular linear system, against
closed forms in 30-digit mpmath (a single chirp: Fresnel integrals) and a tight integration of a coupled system."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rigidspin.special import levin

mp.mp.dps = 30


def _integral(pl, T, w0, lam, c_of, x_at, sigma=0.0, params=()):
    """``int_0^T c.X dt`` by the plan: panels, collocation, the sums of [p.X] over them."""
    pn = levin.panels(T, w0, lam, float(np.max(np.abs(pl.bs * sigma + pl.b1))))
    c = c_of(pn)
    p = levin.solve(pl, pn, c, sigma, np.asarray(params, dtype=complex))
    X = x_at(pn.t)  # (P + 1, nv)
    Y = np.array([np.prod(X ** np.array(e)[None, :], axis=1) for e in pl.exps])  # (n, P + 1)
    return np.sum(p[:, :, -1, 0] * Y[:, 1:]) - np.sum(p[:, :, 0, 0] * Y[:, :-1]), pn


def _chirp_exact(d, w0, lam, T):
    """int_0^T exp(i d (w0 t + t^2 / (2 lam))) dt in mpmath: a completed square and Fresnel integrals."""
    a, b = mp.mpf(d) / (2 * mp.mpf(lam)), mp.mpf(d) * mp.mpf(w0)
    sgn = 1 if a > 0 else -1
    a_abs = abs(a)
    u0, u1 = b / (2 * a), mp.mpf(T) + b / (2 * a)
    k = mp.sqrt(2 * a_abs / mp.pi)
    F = lambda u: mp.fresnelc(k * u) + 1j * sgn * mp.fresnels(k * u)  # noqa: E731
    return complex(mp.exp(-1j * b * b / (4 * a)) * mp.sqrt(mp.pi / (2 * a_abs)) * (F(u1) - F(u0)))


@pytest.mark.parametrize("d, w0, lam, T", [
    (1.0, 0.33, 310.0, 1e3),  # spin-up: 1,900 rad of phase, 6 panels
    (2.5, 0.33, 310.0, 1e6),  # 4e9 rad
    (-1.0, 1.2, -600.0, 600.0),  # spin-down, not through zero
    (1.5, 0.2, -650.0, 2700.0),  # spin-down through zero and up again
    (0.7, 0.0, 50.0, 30.0),  # from omega = 0
    (1.0, 5.0, 1e9, 1e3),  # a weak torque: one long panel, 5,000 rad
])
def test_one_chirp_against_its_fresnel_form(d, w0, lam, T):
    """x' = i d w x, x(0) = 1: the integral of x against its closed form, relative 1e-8 (measured 8e-14 to
    2.7e-9 with 10 nodes a panel, 1e-13 to 2.5e-11 with 14)."""
    pl = levin.plan((0.0,), (d,), (0,), (), (), [(1,)])

    def c_of(pn):
        return np.ones((1,) + pn.s.shape + (1,), dtype=complex)

    def x_at(t):
        return np.exp(1j * d * (w0 * t + t * t / (2 * lam)))[:, None]

    got, pn = _integral(pl, T, w0, lam, c_of, x_at)
    ref = _chirp_exact(d, w0, lam, T)
    assert abs(got - ref) <= 1e-8 * abs(ref), (got, ref, pn.t.size - 1)


def test_coupled_system_against_integration():
    """x1' = i w x1 + f, x2' = -i 0.6 w x2 + n x1 (x1(0) = 0.3, x2(0) = 0.1i): int_0^T (x1 x2 + w x2^2) dt
    against DOP853 at rtol 1e-13 of the system with the integral as a state (about 180 rad of phase),
    relative 3e-8 (measured 8.8e-9 with 10 nodes a panel, below 1e-9 with 14)."""
    w0, lam, T, f, n = 0.4, 120.0, 150.0, 0.05 + 0.02j, 0.7
    pl = levin.plan((0.0, 0.0), (1.0, -0.6), (1, 2), ((1, 0, 1),), ((0, 0),), [(1, 1), (0, 2)])

    def c_of(pn):
        c = np.zeros((len(pl.exps),) + pn.s.shape + (1,), dtype=complex)
        c[pl.index[(1, 1)], :, :, 0] = 1.0
        c[pl.index[(0, 2)], :, :, 0] = pn.w
        return c

    def rhs(t, y):
        x1, x2 = y[0] + 1j * y[1], y[2] + 1j * y[3]
        w = w0 + t / lam
        d1 = 1j * w * x1 + f
        d2 = -0.6j * w * x2 + n * x1
        q = x1 * x2 + w * x2 * x2
        return [d1.real, d1.imag, d2.real, d2.imag, q.real, q.imag]

    sol = solve_ivp(rhs, (0.0, T), [0.3, 0.0, 0.0, 0.1, 0.0, 0.0], method="DOP853", rtol=1e-13, atol=1e-15,
                    dense_output=True)

    def x_at(t):
        y = sol.sol(t)
        return np.stack([y[0] + 1j * y[1], y[2] + 1j * y[3]], axis=-1)

    got, _pn = _integral(pl, T, w0, lam, c_of, x_at, 0.0, (f, n))
    ref = sol.y[4, -1] + 1j * sol.y[5, -1]
    assert abs(got - ref) <= 3e-8 * abs(ref), (got, ref)


def test_panels_cover_the_horizon_in_order():
    """Panel ends from 0 to T, increasing, through zero of w once; the count grows like log T."""
    counts = []
    for T in (1e3, 1e5, 1e7):
        pn = levin.panels(T, 0.33, 310.0, 5.0)
        assert pn.t[0] == 0.0 and pn.t[-1] == T and np.all(np.diff(pn.t) > 0)
        counts.append(pn.t.size - 1)
    assert counts[1] - counts[0] == pytest.approx(counts[2] - counts[1], abs=1)
    pn = levin.panels(2700.0, 0.2, -650.0, 5.0)  # w = 0 at t = 130 s
    assert np.any(np.isclose(pn.t, 130.0, rtol=1e-12))
