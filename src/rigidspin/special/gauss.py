"""Gauss-Legendre nodes and weights rounded correctly to float64.

Why not ``numpy.polynomial.legendre.leggauss`` or ``scipy.special.roots_legendre``:
their nodes are within 1 ulp, but their weights are not. Measured against
40-digit mpmath (tests/special/test_gauss.py), the largest weight error is
1e-15 .. 2e-14 absolute at every n from 8 to 440 (relative: 6e-13 at n = 32,
1e-9 at n = 440, largest at the end nodes), which set the accuracy of the
quadratures built on them: the psi rule of :func:`rigidspin.special.chirp.chirp_int_j0_array`
was 2e-15 .. 6e-15 relative off with scipy's tables and is 1e-16 .. 6e-16 off
with these.

Method: start from scipy's nodes (within 1 ulp of the roots), carry the
three-term recurrence ``j P_j = (2j - 1) x P_{j-1} - (j - 1) P_{j-2}`` in
double-double (:mod:`rigidspin.special.eft`) at each node, take one Newton
step ``x* = x - P_n(x)/P_n'(x)`` held as a double-double, and form the weight
``w = 2 (1 - x*^2) / (n P_{n-1}(x*))^2`` in double-double, with
``P_{n-1}(x*) = P_{n-1}(x) + P_{n-1}'(x) (x* - x)`` (the correction is about
1 ulp, so its first order is exact to far below rounding). Nodes and weights
are then rounded once. The result is the correctly rounded pair for every n
checked (8 .. 96 and 440).

Cost: the recurrence is O(n^2) per rule; :func:`gauss_legendre_many` runs
several rules in one pass (the 55 rules of 8 .. 440 nodes in about 0.3 s). Those 55 rules
(``n = 8, 16, ..., 440``: every rule of the chirp quadratures and their compiled kernel) ship
precomputed in ``gauss_legendre.npz`` (their non-negative halves, 93 kB), written by
``python -m rigidspin.special.gauss`` and read once, in about a millisecond, on first use: the
0.3 s were paid by every process that loaded the compiled Beck & Longuski kernel. The tests
check the file against this computation (the same bits) and against mpmath.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.special import roots_legendre

from .eft import dd_add, dd_div, dd_mul, two_sum

__all__ = ["gauss_legendre", "gauss_legendre_many"]


#: rules computed (or read from the shipped table) so far, n -> (nodes, weights)
_CACHE: dict[int, tuple[NDArray, NDArray]] = {}

#: the rules shipped precomputed in :data:`TABLE_FILE` (:func:`_compute`'s numbers, tested)
TABLE_NS = tuple(range(8, 441, 8))
TABLE_FILE = Path(__file__).with_name("gauss_legendre.npz")


def gauss_legendre_many(ns) -> list[tuple[NDArray, NDArray]]:
    """``[gauss_legendre(n) for n in ns]``: the rules of the shipped table read from it (all of them, once), the
    others not yet computed in one vectorised pass (the same numbers)."""
    ns = [int(n) for n in ns]
    todo = sorted({n for n in ns if n not in _CACHE})
    if todo and TABLE_NS[0] not in _CACHE and not set(todo).isdisjoint(TABLE_NS):
        _CACHE.update(zip(TABLE_NS, _read_table(), strict=True))
        todo = [n for n in todo if n not in _CACHE]
    if todo:
        for n, rule in zip(todo, _compute(todo), strict=True):
            _CACHE[n] = rule
    return [_CACHE[n] for n in ns]


def _read_table(path: Path = TABLE_FILE) -> list[tuple[NDArray, NDArray]]:
    """The rules of :data:`TABLE_NS` from their non-negative halves in ``path`` (every n even: the rule is
    symmetric, ``t = -t[::-1]``, ``w = w[::-1]``, exactly)."""
    with np.load(path, allow_pickle=False) as f:
        half_t, half_w = f["nodes"], f["weights"]
    out = []
    for s in np.split(np.arange(half_t.size), np.cumsum([n // 2 for n in TABLE_NS])[:-1]):
        t_ = np.concatenate([-half_t[s][::-1], half_t[s]])
        w_ = np.concatenate([half_w[s][::-1], half_w[s]])
        t_.setflags(write=False)
        w_.setflags(write=False)
        out.append((t_, w_))
    return out


def write_table(path: Path = TABLE_FILE) -> None:
    """Compute the rules of :data:`TABLE_NS` (:func:`_compute`) and write their non-negative halves to ``path``."""
    rules = _compute(list(TABLE_NS))
    for (t_, w_), n in zip(rules, TABLE_NS, strict=True):
        if not (np.array_equal(t_, -t_[::-1]) and np.array_equal(w_, w_[::-1]) and t_[n // 2] > 0):
            raise ArithmeticError(f"gauss_legendre({n}) is not exactly symmetric: not stored as a half")
    halves = [(t_[n // 2:], w_[n // 2:]) for (t_, w_), n in zip(rules, TABLE_NS, strict=True)]
    np.savez_compressed(path, nodes=np.concatenate([h[0] for h in halves]),
                        weights=np.concatenate([h[1] for h in halves]))


def _compute(ns: list[int]) -> list[tuple[NDArray, NDArray]]:
    """The rules of ``ns`` (distinct, ascending), nodes and weights rounded once from double-double."""
    if ns[0] < 2:
        raise ValueError("gauss_legendre: n must be >= 2")
    x = np.concatenate([roots_legendre(n)[0] for n in ns])
    n_of = np.repeat(ns, ns)  # ascending: the nodes still recurring at step j are a suffix
    p0 = [np.ones_like(x), np.zeros_like(x)]  # P_{j-2}, double-double
    p1 = [x.copy(), np.zeros_like(x)]  # P_{j-1}
    for j in range(2, ns[-1] + 1):
        a = int(np.searchsorted(n_of, j))  # nodes of rules with n >= j; the others keep P_n, P_{n-1}
        q0, q1 = (p0[0][a:], p0[1][a:]), (p1[0][a:], p1[1][a:])
        t = dd_mul(dd_mul(q1, (x[a:], 0.0)), (float(2 * j - 1), 0.0))
        u = dd_mul(q0, (float(j - 1), 0.0))
        pj = dd_div(dd_add(t, (-u[0], -u[1])), (float(j), 0.0))
        for k in (0, 1):
            p0[k][a:] = p1[k][a:]
            p1[k][a:] = pj[k]
    n = n_of.astype(float)
    pn, pm = p1[0] + p1[1], p0[0] + p0[1]  # P_n, P_{n-1} at the rounded nodes
    pm2 = ((2.0 * n - 1.0) * x * pm - n * pn) / (n - 1.0)  # P_{n-2}: the recurrence backwards (only for P_{n-1}')
    omx2 = dd_mul(two_sum(1.0, -x), two_sum(1.0, x))  # 1 - x^2, exact products of exact sums
    dpn = n * (pm - x * pn) / omx2[0]  # P_n' (x) (1 - x^2) = n (P_{n-1} - x P_n)
    delta = -pn / dpn  # Newton step, about 1 ulp of x
    xs_ = two_sum(x, delta)
    dpm = (n - 1.0) * (pm2 - x * pm) / omx2[0]  # P_{n-1}'(x)
    pm_s = dd_add((p0[0], p0[1]), two_sum(dpm * delta, 0.0))
    omx2s = dd_mul(dd_add((1.0, 0.0), (-xs_[0], -xs_[1])), dd_add((1.0, 0.0), xs_))
    den = dd_mul(dd_mul(pm_s, pm_s), (n * n, 0.0))
    w = dd_div((2.0 * omx2s[0], 2.0 * omx2s[1]), den)
    nodes, weights = xs_[0] + xs_[1], w[0] + w[1]
    out = []
    for s in np.split(np.arange(x.size), np.cumsum(ns)[:-1]):
        t_, w_ = nodes[s], weights[s]
        t_.setflags(write=False)
        w_.setflags(write=False)
        out.append((t_, w_))
    return out


def gauss_legendre(n: int) -> tuple[NDArray, NDArray]:
    """n-point Gauss-Legendre nodes (ascending) and weights on [-1, 1], rounded correctly (read-only arrays)."""
    return gauss_legendre_many([n])[0]


if __name__ == "__main__":  # python -m rigidspin.special.gauss: (re)write the shipped table
    write_table()
    print(f"wrote {TABLE_FILE} ({TABLE_FILE.stat().st_size} bytes): Gauss-Legendre n = {TABLE_NS[0]} .. {TABLE_NS[-1]}")
