"""Integrals of polynomials in the solution of a chirped triangular linear system, by Levin collocation.

The system: variables ``x_i(t)`` with

    x_i' = i d_i w(t) x_i + sum_l n_il x_l + f_i,     w(t) = w0 + t / lam   (linear in t),

where the couplings ``n_il`` go from a variable to variables of lower level (a triangular
system). Beck & Longuski's small-angle model is one (Omega, phi and exp(i phi_z), with
``w = omega_z``): its solution is a sum of chirps whose phase grows like t^2, so an integral of a
product of them over [0, T] takes ~T^2 grid points by any rule that follows the oscillation.

Levin's method (D. Levin, Math. Comp. 38 (1982); S. Olver, IMA J. Numer. Anal. 30 (2010)) avoids
that. A monomial ``x^a`` of the variables obeys ``(x^a)' = i b_a w x^a + sum_g c_ag x^g`` with
``b_a = sum_i a_i d_i`` and the ``x^g`` of lower level, so the monomials themselves form a triangular
linear system, ``X' = B(t) X``. For a target ``int c(t).X dt`` any solution ``p`` of

    p' + B(t)^T p = c(t)

gives ``int_a^b c.X dt = [p.X]_a^b``, and one ``p`` is *not* oscillatory: per monomial (highest level
first) ``p_a' + i b_a w p_a = c_a - sum_g c_ga p_g``, whose slowly varying solution is close to
``(c_a - ...) / (i b_a w)``. Collocated with a polynomial of degree m - 1 on each panel (Chebyshev-
Lobatto nodes), it costs the same at any frequency. Where a monomial's phase over a panel is small
(``|b_a| int |w| dt <= IVP_PHASE``), its slowly varying solution is not singled out, and that component
is solved instead as the initial-value problem ``p_a(a) = 0`` (any solution serves).

Panels: the slowly varying solution has a pole where ``w = 0`` (tau = 0), so the panels grow
geometrically in ``|tau|`` (ratio ``RATIO``: the pole then lies at least 2/(RATIO - 1) = 4 half-lengths
from every panel, and a Chebyshev interpolant of m nodes converges like ``9.9^-m``), from one panel
about ``tau = 0`` where every monomial's phase is at most IVP_PHASE. The count grows like
``log(tau_end / tau_start)``: 6 panels for the Galileo spin-up to 1e3 s, 34 to 1e8 s. Measured on
Beck & Longuski's estimates (10 nodes against 16 and 20): 3e-9 of the drift, 2e-7 of the velocity error.

This numpy path is the reference of the compiled one (``analytic._thrusting_nb._levin_all``). Checks:
``tests/special/test_levin.py`` (closed forms in mpmath, a tight integration) and
``tests/analytic/test_thrusting_levin.py`` (Beck & Longuski's estimates against a dense grid).
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

#: Chebyshev-Lobatto nodes per panel.
NODES = 10
#: Ratio of consecutive panel ends in |tau|.
RATIO = 1.5
#: A monomial whose phase over a panel is at most this (rad) is solved as an initial-value problem there (10
#: nodes resolve its oscillation there to about 0.25^10/10! ~ 3e-13; at 1 rad the single chirp of
#: tests/special/test_levin.py was 2e-7 off).
IVP_PHASE = 0.25


@lru_cache(maxsize=8)
def cheb_lobatto(m: int) -> tuple[NDArray, NDArray, NDArray]:
    """Chebyshev-Lobatto nodes on [-1, 1] (increasing), their differentiation matrix and barycentric weights."""
    k = np.arange(m)
    x = -np.cos(np.pi * k / (m - 1))
    w = (-1.0) ** k
    w[0] *= 0.5
    w[-1] *= 0.5
    X = x[:, None] - x[None, :] + np.eye(m)
    D = (w[None, :] / w[:, None]) / X
    np.fill_diagonal(D, 0.0)
    np.fill_diagonal(D, -D.sum(axis=1))
    return x, D, w


class Plan(NamedTuple):
    """The monomials that a set of targets needs, highest level first, and their couplings, without the
    coefficients' values (a plan serves every case of one structure): ``beta_a = bs_a sigma + b1_a`` and each
    coupling ``mult x params[param]`` where :func:`solve` is given ``sigma`` and ``params``."""

    exps: tuple  # exponent tuples
    index: dict  # exponent tuple -> row
    bs: NDArray  # (n,) beta's multiple of sigma
    b1: NDArray  # (n,) beta's constant part
    level: NDArray  # (n,) int
    groups: tuple  # rows of each level, highest level first
    down: tuple  # per group: (dst rows, src rows, mult, param): p_dst -= mult params[param] p_src before the solve


def plan(ds, d1, level_of, couplings, forcing, targets) -> Plan:
    """The closure of the monomials ``targets`` (exponent tuples over the variables) under differentiation.

    The variables' rates ``x_i' = i (ds_i sigma + d1_i) w x_i + ...``; ``level_of`` (nv,) int, each coupling
    going to a lower level; ``couplings``: (i, l, param) for ``x_i' += params[param] x_l``; ``forcing``: (i,
    param) for ``x_i' += params[param]``."""
    nv = len(ds)
    exps: list = []
    index: dict = {}
    deriv: dict = {}
    todo = [tuple(int(v) for v in a) for a in targets]
    while todo:
        a = todo.pop()
        if a in index:
            continue
        index[a] = len(exps)
        exps.append(a)
        out: dict = {}
        for i in range(nv):
            if a[i] == 0:
                continue
            base = list(a)
            base[i] -= 1
            terms = [(l, q) for (ii, l, q) in couplings if ii == i] + [(None, q) for (ii, q) in forcing if ii == i]
            for l, q in terms:
                g = list(base)
                if l is not None:
                    g[l] += 1
                key = (tuple(g), q)
                out[key] = out.get(key, 0) + a[i]
        deriv[a] = out
        todo.extend(g for (g, _q) in out if g not in index)
    bs = np.array([sum(a[i] * ds[i] for i in range(nv)) for a in exps], dtype=float)
    b1 = np.array([sum(a[i] * d1[i] for i in range(nv)) for a in exps], dtype=float)
    level = np.array([sum(a[i] * level_of[i] for i in range(nv)) for a in exps], dtype=np.int64)
    groups, down = [], []
    for L in sorted(set(level.tolist()), reverse=True):
        rows = np.flatnonzero(level == L)
        groups.append(rows)
        dst, src, mult, par = [], [], [], []
        for k_src, a in enumerate(exps):  # (x^a)' holds mult q x^g: p_g gets -mult q p_a (B^T p)
            for (g, q), c in deriv[a].items():
                if level[index[g]] == L:
                    dst.append(index[g])
                    src.append(k_src)
                    mult.append(c)
                    par.append(q)
        down.append((np.array(dst, dtype=np.int64), np.array(src, dtype=np.int64), np.array(mult, dtype=float),
                     np.array(par, dtype=np.int64)))
    return Plan(tuple(exps), index, bs, b1, level, tuple(groups), tuple(down))


def beta_keys(*plans: Plan) -> NDArray:
    """The distinct ``(bs, b1)`` of the plans' monomials (k, 2): one collocation matrix each per panel."""
    return np.unique(np.concatenate([np.stack([q.bs, q.b1], axis=1) for q in plans]), axis=0)


def flatten(pl: Plan, keys: NDArray) -> tuple:
    """The plan as flat arrays for the compiled solve: rows in solve order; couplings by destination row (CSR:
    ``ptr``, ``src``, ``mult``, ``param``); each row's beta as its row in ``keys`` (:func:`beta_keys`)."""
    order = np.concatenate(pl.groups).astype(np.int64)
    n = len(pl.exps)
    dst = np.concatenate([d[0] for d in pl.down])
    src = np.concatenate([d[1] for d in pl.down])
    mult = np.concatenate([d[2] for d in pl.down])
    par = np.concatenate([d[3] for d in pl.down])
    by = np.argsort(dst, kind="stable")
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.add.at(ptr, dst + 1, 1)
    row = {(float(a), float(b)): i for i, (a, b) in enumerate(keys)}
    bkey = np.array([row[(float(a), float(b))] for a, b in zip(pl.bs, pl.b1, strict=True)], dtype=np.int64)
    return (order, np.cumsum(ptr), src[by].astype(np.int64), mult[by], par[by].astype(np.int64), bkey)


def tau_edges(tau0: float, tau1: float, tc: float) -> NDArray:
    """Panel ends in tau from tau0 to tau1 (either order, either sign): one panel within ``|tau| <= tc``, then
    ends in geometric progression of ``|tau|`` (ratio RATIO)."""

    def up(a, b):  # 0 <= a < b, increasing |tau|
        e = [a]
        while e[-1] < b:
            nxt = tc if e[-1] < tc else e[-1] * RATIO
            e.append(min(nxt, b))
        return np.array(e)

    s0, s1 = np.sign(tau0), np.sign(tau1)
    if tau0 == tau1:
        return np.array([tau0, tau1])
    if s0 * s1 >= 0:  # no crossing of zero
        s = s1 if s0 == 0 else s0
        a, b = abs(tau0), abs(tau1)
        return s * (up(a, b) if a < b else up(b, a)[::-1])
    down_part = s0 * up(0.0, abs(tau0))[::-1]
    up_part = s1 * up(0.0, abs(tau1))
    return np.concatenate([down_part, up_part[1:]])


def int_abs_tau(a, b):
    """``int_a^b |tau| dtau`` (a <= b or not: the absolute value)."""
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    return np.where(lo * hi >= 0, 0.5 * np.abs(hi * hi - lo * lo), 0.5 * (lo * lo + hi * hi))


class Panels(NamedTuple):
    t: NDArray  # (P + 1,) panel ends in t, increasing from 0
    s: NDArray  # (P, m) nodes in t
    w: NDArray  # (P, m) w(t) at the nodes
    h: NDArray  # (P,) panel lengths
    phase: NDArray  # (P,) int |w| dt over each panel
    x: NDArray  # (m,) reference nodes on [-1, 1]
    bw: NDArray  # (m,) barycentric weights
    D: NDArray  # (m, m) d/dx on [-1, 1] (on a panel: times 2/h)


def panels(T: float, w0: float, lam: float, beta_max: float) -> Panels:
    """Panels of [0, T] for ``w(t) = w0 + t/lam``, NODES nodes each: ends from :func:`tau_edges` (``tc`` so that
    every monomial's phase on ``|tau| <= tc`` is at most IVP_PHASE), mapped to t."""
    tc = (2.0 * IVP_PHASE / max(beta_max * abs(lam), 1e-300)) ** 0.5
    te = tau_edges(w0, w0 + T / lam, tc)
    t = np.maximum.accumulate(np.concatenate([[0.0], np.clip((te[1:-1] - w0) * lam, 0.0, T), [T]]))
    t = t[np.concatenate([[True], t[1:] > t[:-1]])] if T > 0 else np.array([0.0, 0.0])
    x, D, bw = cheb_lobatto(NODES)
    h = t[1:] - t[:-1]
    s = t[:-1, None] + (0.5 * h)[:, None] * (x + 1.0)
    s[:, -1] = t[1:]
    taus = w0 + t / lam
    phase = abs(lam) * int_abs_tau(taus[:-1], taus[1:])
    return Panels(t, s, w0 + s / lam, h, phase, x, bw, D)


def solve(pl: Plan, pn: Panels, c: NDArray, sigma: float, params: NDArray) -> NDArray:
    """The collocated ``p`` (n, P, m, R) for the targets ``c`` (n, P, m, R): the coefficients of each monomial at
    the nodes (``R`` targets at once); ``sigma`` and ``params`` the plan's coefficients (:class:`Plan`)."""
    n, P, m, R = c.shape
    beta = pl.bs * sigma + pl.b1
    params = np.asarray(params, dtype=complex)
    p = np.zeros((n, P, m, R), dtype=complex)
    eye0 = np.zeros(m)
    eye0[0] = 1.0
    for rows, (dst, src, mult, par) in zip(pl.groups, pl.down, strict=True):
        g = c[rows].astype(complex)
        if dst.size:
            coef = mult * params[par]
            loc = np.searchsorted(rows, dst)
            np.add.at(g, loc, -coef[:, None, None, None] * p[src])
        A = (pn.D[None, :, :] * (2.0 / pn.h)[:, None, None])[None] \
            + 1j * beta[rows][:, None, None, None] * np.eye(m)[None, None] * pn.w[None, :, :, None]
        ivp = np.abs(beta[rows])[:, None] * pn.phase[None, :] <= IVP_PHASE
        if np.any(ivp):
            A = A.copy()
            A[ivp, 0, :] = eye0
            g[ivp, 0, :] = 0.0
        p[rows] = np.linalg.solve(A, g)
    return p


def barycentric(pn: Panels, k: NDArray, t: NDArray) -> NDArray:
    """The barycentric interpolation weights (N, m) of times ``t`` (N,) in panels ``k`` (N,) on their nodes."""
    a, b = pn.t[k], pn.t[k + 1]
    xq = np.where(b > a, 2.0 * (t - a) / np.where(b > a, b - a, 1.0) - 1.0, -1.0)
    diff = xq[:, None] - pn.x[None, :]
    exact = diff == 0.0
    hit = exact.any(axis=1)
    q = pn.bw[None, :] / np.where(exact, 1.0, diff)
    q = q / q.sum(axis=1, keepdims=True)
    return np.where(hit[:, None], exact.astype(float), q)


def interp(pn: Panels, k: NDArray, t: NDArray, vals: NDArray) -> NDArray:
    """Node values ``vals`` (n, P, m, R) interpolated at times ``t`` (N,) in panels ``k`` (N,): (n, N, R)."""
    return np.einsum("nm,knmr->knr", barycentric(pn, k, t), vals[:, k])


def panel_of(pn: Panels, t: NDArray) -> NDArray:
    """The panel of each time (the last one for t = T)."""
    return np.clip(np.searchsorted(pn.t, t, side="right") - 1, 0, pn.t.size - 2)
