"""Compiled (numba) kernel of the k < 10 route of Romano's sphere for K cases (issue 15).

The same evaluation as :func:`rigidspin.analytic.spherical._propagator_chi_batch` (the numpy
reference, tested against it to round-off in tests/analytic/test_spherical_nb.py), one case at a
time in a compiled loop instead of padded across cases:

* the 1/x expansion of (*) (spherical's module docstring): coefficients ``f_n, g_n`` by the
  recurrence ``g_n = (mu + 2in)(i mu - 2n + 1) g_{n-1} / (2n)``,
  ``f_n = k (i mu - 2n + 1) g_{n-1} / (4n)``, computed only as far as the radius search needs;
  the radius X(k) on the same grid ``8 * 1.1^j`` with the same acceptance test as
  :func:`spherical._asym_plan` (written on the terms themselves, not their logarithms:
  ``max(|f_n|, |g_n| / X) X^-2n`` below 4 up to the first term below 1e-17; the numpy test's
  third condition, a decreasing term there, always holds at the first small term);
* the phase ``Theta = s^2/(4U) + mu ln|x|`` in double-double (the operations of
  :mod:`rigidspin.special.eft` and of spherical's ``_dd_log``), reduced mod 2 pi;
* the Taylor-stepped middle with the nodes of :func:`spherical._node_offsets` (the step rule
  of :func:`spherical._step_size`), the nearest node to each point (same tie rules) and one
  last Taylor step from it; where the x-range reaches past X, each side of x = 0 walked from
  Phi_+(0) or from the expansion at +-X as the numpy path chooses, with Phi_+(0) and the
  connection N in closed form (:func:`_origin`, :func:`_arg_gamma`: the operations of
  spherical's ``_origin_column`` and ``_arg_gamma``).

Every fundamental matrix of (*) is ``c [[a, -conj b], [b, conj a]]`` (the generator
``(i/2)(x sz + k sx)`` is anti-Hermitian and traceless, and the asymptotic solutions are built
in that form), so a matrix is carried as its first column (a, b) and the Taylor series of each
step is summed for that column of F itself (two complex entries instead of the four of
``T`` and the product ``T F``): the same numbers in exact arithmetic, round-off apart.

The cases are shared among numba's threads in blocks of ``_BLOCK`` (``parallel=True``,
``numba.prange``; ``numba.get_num_threads()`` threads, set by ``NUMBA_NUM_THREADS`` or
``numba.set_num_threads``), each block with its own work arrays; every case is computed alone
by :func:`_one`, as in the one-thread loop, so the results are the same bit for bit (tested).

A case whose phase is ``2**52`` rad or more (or not finite) is flagged and left NaN (the numpy
path raises there; the batch callers re-run flagged cases through the scalar path, whose
ValueError is the message).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..special._eft_nb import dd_add as _dd_add
from ..special._eft_nb import dd_div as _dd_div
from ..special._eft_nb import dd_mul as _dd_mul
from ..special._eft_nb import dd_sqrt as _dd_sqrt
from ..special._eft_nb import reduce_2pi as _reduce_2pi
from ..special._eft_nb import two_prod as _two_prod
from ..special._eft_nb import two_sum as _two_sum
from ..special.eft import TWO_PI
from ._common import PARALLEL_LOCK, kernel_array
from .spherical import _PI4_HI, _PI4_LO, _R_STIRLING
from .spherical import _STIRLING as _STIRLING_T

__all__ = ["propagator_chi_batch", "attitude_batch"]

_C0, _C1, _C2 = TWO_PI
_LN2_HI = 0.6931471805599453
_LN2_LO = 2.3190468138462996e-17
_SPLIT = 134217729.0
_NCOEF = 140  # as spherical._NCOEF_BATCH


def _inv_n_table():
    """1/n, n = 1 .. 13, as double-double pairs (spherical._INV_N), computed as eft.dd_div does."""
    hi = np.empty(13)
    lo = np.empty(13)
    for n in range(1, 14):
        q1 = 1.0 / n
        p = q1 * n
        c = _SPLIT * q1
        ah = c - (c - q1)
        al = q1 - ah
        c = _SPLIT * float(n)
        bh = c - (c - n)
        bl = n - bh
        e = ((ah * bh - p) + ah * bl + al * bh) + al * bl
        rem = ((1.0 - p) - e) / n
        s = q1 + rem
        bb = s - q1
        hi[n - 1], lo[n - 1] = s, (q1 - (s - bb)) + (rem - bb)
    return hi, lo


_INV_HI, _INV_LO = _inv_n_table()


@njit(cache=True)
def _dd_exp_small(rh, rl):
    """spherical._dd_exp_small: exp(r/32) by 13 Taylor terms, squared 5 times."""
    rh, rl = rh / 32.0, rl / 32.0
    th, tl = 1.0, 0.0
    for j in range(12, -1, -1):
        th, tl = _dd_mul(th, tl, rh, rl)
        th, tl = _dd_mul(th, tl, _INV_HI[j], _INV_LO[j])
        th, tl = _dd_add(th, tl, 1.0, 0.0)
    for _ in range(5):
        th, tl = _dd_mul(th, tl, th, tl)
    return th, tl


@njit(cache=True)
def _dd_log(vh, vl):
    """spherical._dd_log: ln of a positive double-double by one Newton step on exp."""
    l0 = math.log(vh)
    n = np.rint(l0 / _LN2_HI)
    p, pe = _two_prod(n, _LN2_HI)
    rh, rl = _two_sum(l0, -p)
    eh, el = _dd_exp_small(rh, rl - pe - n * _LN2_LO)
    ni = int(n)
    eh, el = math.ldexp(eh, ni), math.ldexp(el, ni)
    dh, dl = _dd_add(vh, vl, -eh, -el)
    return _two_sum(l0, (dh + dl) / eh)


_STIRLING = np.array(_STIRLING_T)


@njit(cache=True)
def _arg_gamma(x0, yh, yl):
    """spherical._arg_gamma for one y: Im ln Gamma(x0 + i y) as a double-double pair."""
    R = _R_STIRLING
    n = max(0.0, math.ceil(math.sqrt(max(R * R - yh * yh, 0.0)) - x0))
    sh, sl = 0.0, 0.0
    j = 0
    while j < n:
        a = x0 + j
        if j + 1 < n:
            re, im = a * (a + 1.0) - yh * yh, yh * (2.0 * a + 1.0)
        else:
            re, im = a, yh
        sh, sl = _dd_add(sh, sl, math.atan2(im, re), 0.0)
        j += 2
    r = x0 + n
    qh, ql = _two_prod(r, r)
    ph, pl = _two_prod(yh, yh)
    qh, ql = _dd_add(qh, ql, ph, pl)  # |w|^2
    lh, ll = _dd_log(qh, ql)
    th, tl = _dd_mul(yh, yl, 0.5 * lh, 0.5 * ll)  # y ln|w|
    ph, pl = _two_prod(r - 0.5, math.atan2(yh, r))
    th, tl = _dd_add(th, tl, ph, pl)
    th, tl = _dd_add(th, tl, -yh, -yl)
    th, tl = _dd_add(th, tl, -sh, -sl)
    u = 1.0 / complex(r, yh)
    u2 = u * u
    c = complex(_STIRLING[-1], 0.0)
    for m in range(_STIRLING.size - 2, -1, -1):
        c = c * u2 + _STIRLING[m]
    return _dd_add(th, tl, (c * u).imag, 0.0)


@njit(cache=True)
def _origin(muh, mul):
    """spherical._origin_column for one mu: (a, b) of Phi_+(0), and N's first column (real, complex)."""
    yh, yl = 0.5 * muh, 0.5 * mul
    lh, ll = _dd_mul(yh, yl, _LN2_HI, _LN2_LO)
    gh, gl = _arg_gamma(0.5, yh, yl)
    al = _reduce_2pi(*_dd_add(lh, ll, gh, gl))
    gh, gl = _arg_gamma(1.0, yh, yl)
    gh, gl = _dd_add(lh, ll, gh, gl)
    be = _reduce_2pi(*_dd_add(gh, gl, -_PI4_HI, -_PI4_LO))
    pm = math.pi * (yh + yh)
    e = math.exp(-pm)
    a = math.sqrt(0.5 + 0.5 * e) * complex(math.cos(al), math.sin(al))
    b = math.sqrt(-0.5 * math.expm1(-pm)) * complex(math.cos(be), math.sin(be))
    return a, b, e, 2.0 * a * b


@njit(cache=True, inline="always")
def _sweep(x, k):
    """spherical._sweep_phase for one point."""
    x = abs(x)
    if k > 0:
        return 0.25 * (x * math.sqrt(x * x + k * k) + k * k * math.asinh(x / k))
    return 0.25 * x * x


# ---------------------------------------------------------------------------
# (*) for one case: expansion, Taylor steps, walks
# ---------------------------------------------------------------------------
@njit(cache=True)
def _plan(k, fc, gc):
    """X(k), nt and the number of coefficients filled (spherical._asym_plan / _asym_coeffs_batch)."""
    mu = 0.25 * k * k
    fa = np.empty(_NCOEF)
    ga = np.empty(_NCOEF)
    fc[0] = 1.0
    gc[0] = 0.5 * k
    fa[0], ga[0] = 1.0, abs(0.5 * k)
    nc = 1  # coefficients computed
    stop = _NCOEF  # first index past the 1e250 stop (those entries are inf in the numpy path)
    # From n0 on, the ratios |f_n / f_{n-1}| and |g_n / g_{n-1}| of the recurrence do not decrease
    # (checked for k in [1e-8, 10] on a grid of 2e4 values, up to n = 140): once both parts of the
    # term grow there, every later term is larger, so a radius without a term below 1e-17 by then
    # never gets one, and is rejected as the numpy path rejects it after all 140 terms.
    n0 = max(2, int(math.ceil(mu)))
    Xc = 8.0
    while Xc < 1e8:
        xi2 = 1.0 / (Xc * Xc)
        pw = 1.0
        tmin = np.inf
        ap = bp = np.inf
        for n in range(_NCOEF):
            if n >= stop:
                break
            if n >= nc:
                gp = gc[n - 1]
                c = complex(-2.0 * n + 1.0, mu)  # i mu - 2n + 1
                # complex / real as numpy's division does it (Smith's algorithm with a zero imaginary part)
                z = k * c * gp
                fc[n] = complex(z.real / (4 * n), z.imag / (4 * n))
                z = complex(mu, 2.0 * n) * c * gp
                gc[n] = complex(z.real / (2 * n), z.imag / (2 * n))
                fa[n], ga[n] = _cabs(fc[n]), _cabs(gc[n])
                nc = n + 1
                if ga[n] > 1e250 or fa[n] > 1e250:
                    stop = n + 1
            ta, tb = fa[n] * pw, ga[n] / Xc * pw
            term = max(ta, tb)
            if not term < 4.0:
                break
            if term < 1e-17:
                return Xc, n + 1
            if n >= n0 and ta > ap and tb > bp:
                break
            ap, bp = ta, tb
            # past its smallest term the divergent series only grows (term ratio ~ 2n / X^2): a radius
            # whose terms have grown 1e3-fold from their minimum never reaches 1e-17 (saves the
            # numpy path's evaluation of all 140 terms for a rejected radius)
            tmin = min(tmin, term)
            if term > 1e3 * tmin:
                break
            pw *= xi2
        Xc *= 1.1
    return np.inf, 0  # pragma: no cover - every k < 10 has a radius


@njit(cache=True, inline="always")
def _cabs(z):
    """|z| (hypot only where the squares could overflow)."""
    if abs(z.real) < 1e150 and abs(z.imag) < 1e150:
        return math.sqrt(z.real * z.real + z.imag * z.imag)
    return math.hypot(z.real, z.imag)


@njit(cache=True, inline="always")
def _asym(x, fc, gc, nt, th):
    """First column (a, b) of spherical._asym_fund at x with the reduced phase th."""
    y = 1.0 / (x * x)
    F = 0j
    G = 0j
    for n in range(nt - 1, -1, -1):  # Horner in 1/x^2
        F = F * y + fc[n]
        G = G * y + gc[n]
    G = G / x
    e = complex(math.cos(th), math.sin(th))
    return e * F, e * G


@njit(cache=True, inline="always")
def _mul(a1, b1, a2, b2):
    """First column of [[a1, -b1*], [b1, a1*]] [[a2, -b2*], [b2, a2*]]."""
    return a1 * a2 - b1.conjugate() * b2, b1 * a2 + a1.conjugate() * b2


@njit(cache=True, inline="always")
def _inv(a, b):
    """First column of the inverse of c [[a, -b*], [b, a*]] (spherical._inv_su2)."""
    det = a.real * a.real + a.imag * a.imag + b.real * b.real + b.imag * b.imag
    return a.conjugate() / det, -b / det


@njit(cache=True)
def _tstep(a, b, c, h, k):
    """spherical._taylor_step for the column (a, b): ``(n+1) v_{n+1} = (i h/2)(A0 v_n + h sz v_{n-1})``,
    ``A0 = [[c, k], [k, -c]]``, summed until two successive terms are each < 0.5e-18 of the start
    (the numpy path's rule, their sum < 1e-18, made a little stricter so that it needs no square
    roots: compared as squares; it can only add a term)."""
    q0r, q0i, q1r, q1i = a.real, a.imag, b.real, b.imag
    p0r = p0i = p1r = p1i = 0.0
    o0r, o0i, o1r, o1i = q0r, q0i, q1r, q1i
    scale = max(_cabs(a), _cabs(b))
    tol2 = (0.5e-18 * scale) ** 2
    for n in range(200):
        sig = 0.5 * h / (n + 1)
        u0r = c * q0r + k * q1r + h * p0r
        u0i = c * q0i + k * q1i + h * p0i
        u1r = k * q0r - c * q1r - h * p1r
        u1i = k * q0i - c * q1i - h * p1i
        n0r, n0i, n1r, n1i = -sig * u0i, sig * u0r, -sig * u1i, sig * u1r  # times i sig
        o0r += n0r
        o0i += n0i
        o1r += n1r
        o1i += n1i
        mq2 = max(n0r * n0r + n0i * n0i, n1r * n1r + n1i * n1i)
        mp2 = max(q0r * q0r + q0i * q0i, q1r * q1r + q1i * q1i)
        p0r, p0i, p1r, p1i = q0r, q0i, q1r, q1i
        q0r, q0i, q1r, q1i = n0r, n0i, n1r, n1i
        if n > 4 and max(mq2, mp2) < tol2:
            break
    return complex(o0r, o0i), complex(o1r, o1i)


@njit(cache=True, inline="always")
def _step_size(c, k):
    """spherical._step_size_batch for one point."""
    w = 0.5 * math.sqrt(c * c + k * k)
    h = 1.5 / max(w, 1e-3)
    return min(min(h, 1.5 / max(0.5 * math.sqrt((abs(c) + h) ** 2 + k * k), 1e-3)), 2.0)


@njit(cache=True)
def _walk(xa, db, k, a, b, dq, isq, upward, bd, ba, bb):
    """spherical._walk for one case: step from offset 0 towards ``db`` until the nodes are done
    or have passed every query ``dq[j]`` (``isq[j]``); record per query the nearest node and F
    there (``bd``, ``ba``, ``bb``)."""
    sg = 1.0 if db > 0 else -1.0
    tol = 1e-13 * max(abs(db), 1e-300)
    beyond = -np.inf
    for j in range(dq.size):
        if isq[j]:
            bd[j], ba[j], bb[j] = 0.0, a, b
            beyond = max(beyond, sg * dq[j])
    d = 0.0
    active = sg * (db - d) > tol
    while active:
        h = min(_step_size(xa + d, k), sg * (db - d))
        dn = db if sg * (db - (d + sg * h)) <= tol else d + sg * h
        a, b = _tstep(a, b, xa + d, dn - d, k)
        d = dn
        for j in range(dq.size):
            if isq[j]:
                nd = abs(dn - dq[j])
                od = abs(bd[j] - dq[j])
                if (nd <= od) if upward else (nd < od):
                    bd[j], ba[j], bb[j] = dn, a, b
        active = (sg * (db - dn) > tol) and (sg * dn <= beyond)


@njit(cache=True)
def _one(i, t1, r0h, r0l, g2h, g2l, Uh, Ul, k, W, bad, ta, sh, sl, x, dm, oa, ob, mid, isq, bd, ba, bb, bd2, ba2,
         bb2, fc, gc, xp):
    """Case i into ``W[i]`` and ``bad[i]`` (the rest: scratch arrays of P = N + 1 entries, and the
    expansion's coefficients): :func:`_one_x`, the asymptotic points (:func:`_asym_points`), then the middle
    (:func:`_one_mid`)."""
    X, nt, lo, hi = _one_x(i, r0h, r0l, Uh, Ul, k, ta, sh, sl, x, fc, gc)
    ok = _asym_points(0, x.size, 1, i, g2h, g2l, Uh, Ul, X, nt, sh, sl, x, mid, oa, ob, fc, gc)
    _one_mid(i, t1, g2h, g2l, Uh, Ul, k, W, bad, X, nt, lo, hi, ok, sh, sl, x, dm, oa, ob, mid, isq, bd, ba, bb,
             bd2, ba2, bb2, fc, gc, xp)


@njit(cache=True)
def _one_x(i, r0h, r0l, Uh, Ul, k, ta, sh, sl, x, fc, gc):
    """Case i's expansion (``X``, ``nt``, its coefficients into ``fc``, ``gc``) and ``s = r0 + U t``,
    ``x = s / sqrt(U)`` at the P points into ``sh``, ``sl``, ``x``: ``(X, nt, min x, max x)``."""
    uh, ul = Uh[i], Ul[i]
    sq = math.sqrt(uh)
    X, nt = _plan(k[i], fc, gc)
    lo, hi = np.inf, -np.inf
    for j in range(x.size):
        ph, pl = _two_prod(uh, ta[j])
        ph, pl = _two_sum(ph, pl + ul * ta[j])  # dd_mul(U, (t, 0))
        sh[j], sl[j] = _dd_add(r0h[i], r0l[i], ph, pl)  # s = r0 + U t
        x[j] = (sh[j] + sl[j]) / sq
        lo, hi = min(lo, x[j]), max(hi, x[j])
    return X, nt, lo, hi


@njit(cache=True)
def _asym_points(j0, j1, step, i, g2h, g2l, Uh, Ul, X, nt, sh, sl, x, mid, oa, ob, fc, gc):
    """Points ``range(j0, j1, step)`` of case i: ``mid[j]`` (inside the middle |x| < X) and, outside it, the asymptotic
    expansion into ``oa[j]``, ``ob[j]`` (each point alone); False if a phase there is unresolvable."""
    uh, ul = Uh[i], Ul[i]
    sqh, sql = _dd_sqrt(uh, ul)
    muh, mul = _dd_div(g2h[i], g2l[i], 4.0 * uh, 4.0 * ul)  # mu = k^2 / 4 = g^2 / (4U)
    ok = True
    for j in range(j0, j1, step):
        pos, neg = x[j] >= X, x[j] <= -X
        mid[j] = not (pos or neg)
        if pos or neg:
            # Theta = s^2/(4U) + mu ln|x| in double-double, reduced mod 2 pi (spherical._Chi.F_at)
            qh, ql = _dd_mul(sh[j], sl[j], sh[j], sl[j])
            qh, ql = _dd_div(qh, ql, 4.0 * uh, 4.0 * ul)
            xh, xl = _dd_div(sh[j], sl[j], sqh, sql)
            if xh < 0:
                xh, xl = -xh, -xl
            lh, ll = _dd_log(xh, xl)
            lh, ll = _dd_mul(muh, mul, lh, ll)
            th = _reduce_2pi(*_dd_add(qh, ql, lh, ll))
            ok &= not np.isnan(th)
            oa[j], ob[j] = _asym(x[j], fc, gc, nt, th)
    return ok


#: Interleaved chunks of the threaded asymptotic points of one case (:func:`_asym_threaded`).
_CHUNKS = 16


@njit(cache=True, parallel=True)
def _asym_threaded(g2h, g2l, Uh, Ul, X, nt, sh, sl, x, mid, oa, ob, fc, gc):
    """:func:`_asym_points` of case 0 over all its points, shared among numba's threads in ``_CHUNKS``
    interleaved chunks (point j in chunk j mod _CHUNKS: the middle's points, which this step skips, lie
    together in time, so contiguous chunks would leave a thread idle); each point alone, the same bits as the
    serial loop."""
    oks = np.ones(_CHUNKS, np.bool_)
    for c in prange(_CHUNKS):
        oks[c] = _asym_points(c, x.size, _CHUNKS, 0, g2h, g2l, Uh, Ul, X, nt, sh, sl, x, mid, oa, ob, fc, gc)
    return oks.all()


@njit(cache=True)
def _one_mid(i, t1, g2h, g2l, Uh, Ul, k, W, bad, X, nt, lo, hi, ok, sh, sl, x, dm, oa, ob, mid, isq, bd, ba, bb,
             bd2, ba2, bb2, fc, gc, xp):
    """The rest of :func:`_one` once the asymptotic points are done: the middle's walk, the points' values
    relative to t = 0, into ``W[i]`` (or ``bad[i]`` where ``ok`` is False)."""
    N = t1.size
    P = N + 1
    kk = k[i]
    uh, ul = Uh[i], Ul[i]
    sq = math.sqrt(uh)
    muh, mul = _dd_div(g2h[i], g2l[i], 4.0 * uh, 4.0 * ul)  # mu = k^2 / 4 = g^2 / (4U)
    one_side = (hi >= X and lo >= X) or (hi <= -X and lo <= -X)
    full = (not one_side) and (hi >= X or lo <= -X)
    if not ok:
        bad[i] = True
        W[i] = np.nan
        return
    na, nb = 1.0 + 0j, 0j  # N of Phi_- N (x <= -X)
    if full:
        # per side of x = 0, the walk starts at x = 0 (Phi_+(0) in closed form) or at the end
        # x = +-X of the middle (the expansion there), whichever sweeps less phase
        a0, b0, nr, nb = _origin(muh, mul)
        na = complex(nr, 0.0)
        qh, ql = _two_prod(X, X)
        lh, ll = _dd_log(X, 0.0)
        lh, ll = _dd_mul(muh, mul, lh, ll)
        thX = _reduce_2pi(*_dd_add(0.25 * qh, 0.25 * ql, lh, ll))  # Theta(X)
        sX = _sweep(X, kk)
        for side in (1.0, -1.0):
            has = False
            near, far = np.inf, -np.inf
            for j in range(P):
                isq[j] = mid[j] and ((x[j] >= 0) if side > 0 else (x[j] < 0))
                if isq[j]:
                    has = True
                    near, far = min(near, side * x[j]), max(far, side * x[j])
            if not has:
                continue
            if sX - _sweep(near, kk) < _sweep(far, kk):
                xw, db = side * X, side * (near - X)
                pa, pb = _asym(side * X, fc, gc, nt, thX)
                if side < 0:
                    pa, pb = _mul(pa, pb, na, nb)
            else:
                xw, db, pa, pb = 0.0, side * far, a0, b0
            ah = xw * sq
            for j in range(P):
                if isq[j]:
                    dh, dl = _dd_add(sh[j], sl[j], -ah, -0.0)
                    dm[j] = (dh + dl) / sq
                    xp[j] = xw
            _walk(xw, db, kk, pa, pb, dm, isq, db > 0, bd, ba, bb)
    elif not one_side:
        # all points inside the middle: anchored at the t = 0 point (last entry), F = 1 there
        ah, al, xa = sh[P - 1], sl[P - 1], x[P - 1]
        up_to, dn_to = 0.0, 0.0
        for j in range(P):
            if mid[j]:
                dh, dl = _dd_add(sh[j], sl[j], -ah, -al)
                dm[j] = (dh + dl) / sq
                xp[j] = xa
                up_to, dn_to = max(up_to, dm[j]), min(dn_to, dm[j])
        for j in range(P):
            isq[j] = mid[j] and dm[j] >= 0
        _walk(xa, up_to, kk, 1.0 + 0j, 0j, dm, isq, True, bd, ba, bb)
        for j in range(P):
            isq[j] = mid[j] and dm[j] < 0
        _walk(xa, dn_to, kk, 1.0 + 0j, 0j, dm, isq, False, bd2, ba2, bb2)
        for j in range(P):
            if isq[j]:
                bd[j], ba[j], bb[j] = bd2[j], ba2[j], bb2[j]
    for j in range(P):
        if mid[j]:
            oa[j], ob[j] = _tstep(ba[j], bb[j], xp[j] + bd[j], dm[j] - bd[j], kk)
        elif x[j] <= -X:
            oa[j], ob[j] = _mul(oa[j], ob[j], na, nb)
    ia, ib = _inv(oa[P - 1], ob[P - 1])
    for j in range(N):
        a, b = _mul(oa[j], ob[j], ia, ib)
        W[i, j, 0, 0] = a
        W[i, j, 1, 0] = b
        W[i, j, 0, 1] = -b.conjugate()
        W[i, j, 1, 1] = a.conjugate()


@njit(cache=True)
def _scratch(t1):
    """Work arrays of one thread for :func:`_one` (P = N + 1 points: the times and t = 0)."""
    N = t1.size
    P = N + 1
    ta = np.zeros(P)
    ta[:N] = t1
    return (ta, np.empty(P), np.empty(P), np.empty(P), np.empty(P), np.empty(P, np.complex128),
            np.empty(P, np.complex128), np.empty(P, np.bool_), np.empty(P, np.bool_), np.empty(P),
            np.empty(P, np.complex128), np.empty(P, np.complex128), np.empty(P), np.empty(P, np.complex128),
            np.empty(P, np.complex128), np.empty(_NCOEF, np.complex128), np.empty(_NCOEF, np.complex128),
            np.empty(P))


#: Output times from which one solve runs its times on numba's threads (:func:`_single`'s asymptotic points and
#: finish, :func:`_body_kernel`; fewer would spend more on the threads' start than they save).
_THREADED_POINTS = 256

#: Cases per block of the threaded loop (one set of work arrays per block).
_BLOCK = 64


@njit(cache=True, parallel=True)
def _chi_threaded(t1, r0h, r0l, g2h, g2l, Uh, Ul, k, W, bad):
    """:func:`_one` over all cases, blocks of ``_BLOCK`` cases shared among numba's threads."""
    K = k.size
    nblk = (K + _BLOCK - 1) // _BLOCK
    for blk in prange(nblk):
        s = _scratch(t1)
        for i in range(blk * _BLOCK, min(K, (blk + 1) * _BLOCK)):
            _one(i, t1, r0h, r0l, g2h, g2l, Uh, Ul, k, W, bad, *s)


@njit(cache=True)
def _chi_serial(t1, r0h, r0l, g2h, g2l, Uh, Ul, k, W, bad):
    """:func:`_one` over all cases in order, on one thread (the reference of the threaded loop's tests)."""
    s = _scratch(t1)
    for i in range(k.size):
        _one(i, t1, r0h, r0l, g2h, g2l, Uh, Ul, k, W, bad, *s)


_LOCK = PARALLEL_LOCK  # shared by every compiled kernel


def propagator_chi_batch(t1, r0h, r0l, g2h, g2l, Uh, Ul, k, threads=True):
    """W_chi (K, N, 2, 2) of the k < 10 route for K cases, and a (K,) flag of unresolvable phases.

    Parameters
    ----------
    t1 : ndarray, shape (N,)
        Times, s.
    r0h, r0l, g2h, g2l, Uh, Ul : ndarray, shape (K,)
        ``r0 = omega0 . u`` (rad/s), ``g^2 = |omega0 x u|^2`` (rad^2/s^2) and ``U = |omega_dot|``
        (rad/s^2) as double-double pairs (hi, lo).
    k : ndarray, shape (K,)
        ``k = g / sqrt(U)`` (< 10).
    threads : bool, optional
        Share the cases among numba's threads (``numba.get_num_threads()``, set by
        ``NUMBA_NUM_THREADS`` or ``numba.set_num_threads``; default), or run them in order on
        the calling thread. Each case is computed alone by the same code either way: the
        results are the same, bit for bit (tested).

    Returns
    -------
    W : ndarray of complex, shape (K, N, 2, 2)
        ``F(x(t)) F(x(0))^-1`` of (*) (spherical's module docstring).
    bad : ndarray of bool, shape (K,)
        Cases whose phase is ``2**52`` rad or more (left NaN).
    """
    t1 = kernel_array(t1, dtype=float)
    K, N = k.size, t1.size
    W = np.empty((K, N, 2, 2), np.complex128)
    bad = np.zeros(K, np.bool_)
    if threads:
        with _LOCK:  # one threaded kernel at a time (numba's workqueue layer aborts on concurrent launches)
            _chi_threaded(t1, r0h, r0l, g2h, g2l, Uh, Ul, k, W, bad)
    else:
        _chi_serial(t1, r0h, r0l, g2h, g2l, Uh, Ul, k, W, bad)
    return W, bad


# ---------------------------------------------------------------------------
# the rest of spherical._attitude_batch's k < 10 route: its set-up (the double-double scalars
# r0, g^2, U, k and the frame K of each case) and its finish (the phase of gamma undone, the
# SU(2) matrix turned into R_NB), compiled so that a batch does not spend as long in numpy's
# per-array passes as in the kernel above
# ---------------------------------------------------------------------------
_TF_THRESHOLD = 2.0**-54  # spherical.TORQUE_FREE_THRESHOLD
_K_ADI = 10.0  # spherical._K_ADIABATIC


@njit(cache=True, inline="always")
def _dd_dot3(a0, a1, a2, b0, b1, b2):
    """eft.dd_dot of two 3-vectors of doubles (exact products, double-double sum, same order)."""
    h, l = 0.0, 0.0
    for x, y in ((a0, b0), (a1, b1), (a2, b2)):
        ph, pl = _two_prod(x, y)
        h, l = _dd_add(h, l, ph, pl)
    return h, l


@njit(cache=True)
def _setup_one(w, m, I, tmax2, out, RKB):
    """spherical._attitude_batch's set-up of one case; False where that case takes another branch
    (invalid input, torque-free, omega0 parallel to the torque, k >= 10: the numpy path does it).

    ``out`` receives ``r0, g^2, U`` as (hi, lo) pairs, ``k`` and the phase ``phi`` of gamma;
    ``RKB`` the frame K (Romano Eq. 18 with erratum 2)."""
    for v in (w[0], w[1], w[2], m[0], m[1], m[2], I):
        if not math.isfinite(v):
            return False
    if not I > 0:
        return False
    mmh, mml = _dd_dot3(m[0], m[1], m[2], m[0], m[1], m[2])  # |m|^2
    mnh, mnl = _dd_sqrt(mmh, mml)
    Uh, Ul = _dd_div(mnh, mnl, I, 0.0)  # U = |omega_dot| = |m| / I
    if 0.5 * Uh * tmax2 <= _TF_THRESHOLD:
        return False  # torque-free branch
    dh, dl = _dd_dot3(w[0], w[1], w[2], m[0], m[1], m[2])
    r0h, r0l = _dd_div(dh, dl, mnh, mnl)  # r0 = omega0 . u (Romano Eq. 19)
    # omega0 x m, each component exact in double-double (spherical._dd_cross)
    ch = np.empty(3)
    cl = np.empty(3)
    for n, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):
        ph, pl = _two_prod(w[j], m[i])
        qh, ql = _two_prod(w[i], m[j])
        ch[n], cl[n] = _dd_add(qh, ql, -ph, -pl)
    if ch[0] == 0.0 and cl[0] == 0.0 and ch[1] == 0.0 and cl[1] == 0.0 and ch[2] == 0.0 and cl[2] == 0.0:
        return False  # omega0 parallel to the torque (or zero)
    c2h, c2l = 0.0, 0.0
    for n in range(3):
        sh, sl = _dd_mul(ch[n], cl[n], ch[n], cl[n])
        c2h, c2l = _dd_add(c2h, c2l, sh, sl)
    g2h, g2l = _dd_div(c2h, c2l, mmh, mml)  # g^2 = |omega0 x m|^2 / |m|^2
    gh, _ = _dd_sqrt(g2h, g2l)
    k = gh / math.sqrt(Uh)
    if not k < _K_ADI:
        return False  # the superadiabatic route
    # frame K (spherical._frame_K_batch): R_KB = Rb(beta) Ra(alpha), Romano Eq. 18 with erratum 2
    nm = math.sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2])
    u0, u1, u2 = m[0] / nm, m[1] / nm, m[2] / nm
    al = math.atan2(u1, u0)
    be = math.atan2(math.hypot(u0, u1), u2)
    ca, sa, cb, sb = math.cos(al), math.sin(al), math.cos(be), math.sin(be)
    RKB[0, 0], RKB[0, 1], RKB[0, 2] = cb * ca, cb * sa, -sb
    RKB[1, 0], RKB[1, 1], RKB[1, 2] = -sa, ca, 0.0
    RKB[2, 0], RKB[2, 1], RKB[2, 2] = sb * ca, sb * sa, cb
    # phase of gamma = p0 + i q0 from R_KB (omega0 x m) = |m| (q0, -p0, 0)
    k0 = RKB[0, 0] * ch[0] + RKB[0, 1] * ch[1] + RKB[0, 2] * ch[2]
    k1 = RKB[1, 0] * ch[0] + RKB[1, 1] * ch[1] + RKB[1, 2] * ch[2]
    out[0], out[1], out[2], out[3], out[4], out[5] = r0h, r0l, g2h, g2l, Uh, Ul
    out[6] = k
    out[7] = math.atan2(k0, -k1)
    return True


@njit(cache=True, parallel=True)
def _setup_all(w0, m, I, tmax2, par, RKB, covered):
    for i in prange(I.size):
        covered[i] = _setup_one(w0[i], m[i], I[i], tmax2, par[i], RKB[i])


@njit(cache=True)
def _finish_one(W, phi, RKB, R0m, R):
    """R_NB at each time of one case from W_chi (spherical._attitude_batch's finish): psi = D chi,
    ``D = diag(e^{-i phi/2}, e^{i phi/2})``, ``V = W_psi^H``, its quaternion (spherical._dcm_from_su2),
    ``R_NB = R0 R_KB^T E_K R_KB`` (Romano Eq. 16)."""
    _finish_range(0, W.shape[0], W, phi, RKB, R0m, R)


@njit(cache=True, parallel=True)
def _finish_threaded(W, phi, RKB, R0m, R):
    """:func:`_finish_one` in ``_CHUNKS`` contiguous chunks of times shared among numba's threads (each time
    alone: the same bits)."""
    n = W.shape[0]
    for c in prange(_CHUNKS):
        _finish_range(c * n // _CHUNKS, (c + 1) * n // _CHUNKS, W, phi, RKB, R0m, R)


@njit(cache=True)
def _finish_range(j0, j1, W, phi, RKB, R0m, R):
    """:func:`_finish_one` at the times j0 <= j < j1."""
    d0 = complex(math.cos(0.5 * phi), -math.sin(0.5 * phi))
    d1 = complex(math.cos(0.5 * phi), math.sin(0.5 * phi))
    L = np.empty((3, 3))  # R0 R_KB^T
    for a in range(3):
        for b in range(3):
            L[a, b] = R0m[a, 0] * RKB[b, 0] + R0m[a, 1] * RKB[b, 1] + R0m[a, 2] * RKB[b, 2]
    E = np.empty((3, 3))
    LE = np.empty((3, 3))
    for j in range(j0, j1):
        p00 = d0 * W[j, 0, 0] * d0.conjugate()
        p10 = d1 * W[j, 1, 0] * d0.conjugate()
        # V = conj(W_psi^T): w = Re V00, z = -Im V00, y = -Re V01, x = -Im V01 (V01 = conj W_psi10)
        w, z, y, x = p00.real, p00.imag, -p10.real, p10.imag
        nq = math.sqrt(x * x + y * y + z * z + w * w)
        x, y, z, w = x / nq, y / nq, z / nq, w / nq
        # rotations.dcm_from_quaternion
        E[0, 0] = 1 - 2 * (y * y + z * z)
        E[0, 1] = 2 * (x * y - z * w)
        E[0, 2] = 2 * (x * z + y * w)
        E[1, 0] = 2 * (x * y + z * w)
        E[1, 1] = 1 - 2 * (x * x + z * z)
        E[1, 2] = 2 * (y * z - x * w)
        E[2, 0] = 2 * (x * z - y * w)
        E[2, 1] = 2 * (y * z + x * w)
        E[2, 2] = 1 - 2 * (x * x + y * y)
        for a in range(3):
            for b in range(3):
                LE[a, b] = L[a, 0] * E[0, b] + L[a, 1] * E[1, b] + L[a, 2] * E[2, b]
        for a in range(3):
            for b in range(3):
                R[j, a, b] = LE[a, 0] * RKB[0, b] + LE[a, 1] * RKB[1, b] + LE[a, 2] * RKB[2, b]


@njit(cache=True, parallel=True)
def _finish_all(W, phi, RKB, R0m, bad, R):
    for i in prange(phi.size):
        if bad[i]:
            R[i] = np.nan
        else:
            _finish_one(W[i], phi[i], RKB[i], R0m, R[i])


@njit(cache=True)
def _single(t1, w0, m, I, tmax2, R0m, R):
    """:func:`attitude_batch` of one case in one call (set-up, W_chi, finish: the same functions, so the same
    bits; from ``_THREADED_POINTS`` times on its asymptotic points and its finish on numba's threads, each time
    alone): 0 computed into ``R`` (N, 3, 3), 1 not covered (the numpy path's), 2 an unresolvable phase."""
    par = np.zeros(8)
    RKB = np.zeros((3, 3))
    if not _setup_one(w0, m, I, tmax2, par, RKB):
        return 1
    N = t1.size
    threaded = N >= _THREADED_POINTS
    W = np.empty((1, N, 2, 2), np.complex128)
    bad = np.zeros(1, np.bool_)
    s = _scratch(t1)
    r0h, r0l, g2h, g2l, Uh, Ul, k = par[0:1], par[1:2], par[2:3], par[3:4], par[4:5], par[5:6], par[6:7]
    if not threaded:
        _one(0, t1, r0h, r0l, g2h, g2l, Uh, Ul, k, W, bad, *s)
    else:  # _one's three steps, its asymptotic points on numba's threads
        ta, sh, sl, x, dm, oa, ob, mid, isq, bd, ba, bb, bd2, ba2, bb2, fc, gc, xp = s
        X, nt, lo, hi = _one_x(0, r0h, r0l, Uh, Ul, k, ta, sh, sl, x, fc, gc)
        ok = _asym_threaded(g2h, g2l, Uh, Ul, X, nt, sh, sl, x, mid, oa, ob, fc, gc)
        _one_mid(0, t1, g2h, g2l, Uh, Ul, k, W, bad, X, nt, lo, hi, ok, sh, sl, x, dm, oa, ob, mid, isq, bd, ba,
                 bb, bd2, ba2, bb2, fc, gc, xp)
    if bad[0]:
        return 2
    if threaded:
        _finish_threaded(W[0], par[7], RKB, R0m, R)
    else:
        _finish_one(W[0], par[7], RKB, R0m, R)
    return 0


def attitude_one(t1, w0, m, I, R0m):
    """:func:`attitude_batch` of one case (``w0``, ``m`` (3,), ``I`` a float) without its per-batch set-up and its
    threaded launches over cases (a single solve's fixed cost; :func:`_single` threads a long one's times):
    R_NB (N, 3, 3), or None where the route does not cover the case or its phase is unresolvable (the numpy
    path then gives the result or the message)."""
    t1 = kernel_array(t1, dtype=np.float64)
    R = np.empty((t1.size, 3, 3))
    tmax2 = float(np.max(t1 * t1, initial=0.0))
    with _LOCK:  # threads from _THREADED_POINTS times on (numba's workqueue layer aborts on concurrent launches)
        code = _single(t1, kernel_array(w0, dtype=np.float64), kernel_array(m, dtype=np.float64), float(I), tmax2,
                       kernel_array(R0m, dtype=np.float64), R)
    return R if code == 0 else None


def attitude_batch(t1, w0, m, I, R0m):
    """spherical._attitude_batch's k < 10 route for the cases it covers, compiled end to end.

    Parameters
    ----------
    t1 : ndarray, shape (N,)
        Times, s.
    w0, m : ndarray, shape (K, 3)
        ``omega0`` (rad/s) and the torque-like slope numerator ``m`` (``omega_dot = m / I``).
    I : ndarray, shape (K,)
        The slope's denominator (1 for a given ``omega_dot``).
    R0m : ndarray, shape (3, 3)
        Shared ``R_NB(0)``.

    Returns
    -------
    R : ndarray, shape (K, N, 3, 3)
        R_NB of the covered cases (NaN where flagged or not covered).
    covered : ndarray of bool, shape (K,)
        Cases this route computed; the others (invalid inputs, torque-free, omega0 parallel to
        the torque, k >= 10) are left to the numpy path.
    bad : ndarray of bool, shape (K,)
        Covered cases with a phase of ``2**52`` rad or more (left NaN).
    """
    K, N = I.size, t1.size
    tmax2 = float(np.max(t1 * t1, initial=0.0))
    par = np.zeros((K, 8))
    RKB = np.zeros((K, 3, 3))
    covered = np.zeros(K, np.bool_)
    w0, m, I = (kernel_array(a, dtype=np.float64) for a in (w0, m, I))
    with _LOCK:
        _setup_all(w0, m, I, tmax2, par, RKB, covered)
    R = np.full((K, N, 3, 3), np.nan)
    bad = np.zeros(K, np.bool_)
    c = np.flatnonzero(covered)
    if c.size:
        p = par[c]
        W, b = propagator_chi_batch(t1, *(kernel_array(p[:, j]) for j in range(7)))
        Rc = np.empty((c.size, N, 3, 3))
        with _LOCK:
            _finish_all(W, kernel_array(p[:, 7]), kernel_array(RKB[c]),
                        kernel_array(R0m, dtype=np.float64), b, Rc)
        R[c] = Rc
        bad[c] = b
    return R, covered, bad


# ---------------------------------------------------------------------------
# axisymmetric.theorem2/3/5's step from the virtual sphere S to the body (Romano Eqs. 36-37 with the phase f of
# Eqs. 41/46, 50-52, 60), compiled for a single solve: the same double-double operations in the same order as the
# numpy path (eft.two_prod, dd_add, dd_mul, reduce_2pi), so the phase is the same to the last bit; cos, sin and
# the 3x3 product agree with numpy's to round-off
# ---------------------------------------------------------------------------


@njit(cache=True)
def _body_kernel(tt, quad, ah, al, bh, bl, kh, kl, p0, u1, q0, u2, r0, rd, R_NS, omega, R):
    """``quad``: f = k (a t + b t^2) with ``a`` a double (Theorem 2: dd_add(two_prod(a, t), dd_mul(b,
    two_prod(t, t))), then dd_mul(k, .)); else f = (ah, al) t (dd_mul((ah, al), (t, 0)): Theorems 3 and 5).
    pbar = p0 + u1 t, qbar = q0 + u2 t, r = r0 + rd t. False where a phase is 2**52 rad or more. From
    ``_THREADED_POINTS`` times on, the times (each alone) in chunks on numba's threads: the same bits."""
    if tt.size < _THREADED_POINTS:
        return _body_range(0, tt.size, tt, quad, ah, al, bh, bl, kh, kl, p0, u1, q0, u2, r0, rd, R_NS, omega, R)
    return _body_threaded(tt, quad, ah, al, bh, bl, kh, kl, p0, u1, q0, u2, r0, rd, R_NS, omega, R)


@njit(cache=True, parallel=True)
def _body_threaded(tt, quad, ah, al, bh, bl, kh, kl, p0, u1, q0, u2, r0, rd, R_NS, omega, R):
    """:func:`_body_range` over all times in ``_CHUNKS`` contiguous chunks shared among numba's threads."""
    n = tt.size
    oks = np.ones(_CHUNKS, np.bool_)
    for c in prange(_CHUNKS):
        oks[c] = _body_range(c * n // _CHUNKS, (c + 1) * n // _CHUNKS, tt, quad, ah, al, bh, bl, kh, kl, p0, u1, q0,
                             u2, r0, rd, R_NS, omega, R)
    return oks.all()


@njit(cache=True)
def _body_range(j0, j1, tt, quad, ah, al, bh, bl, kh, kl, p0, u1, q0, u2, r0, rd, R_NS, omega, R):
    """:func:`_body_kernel` at the times j0 <= j < j1."""
    for j in range(j0, j1):
        t = tt[j]
        if quad:
            gh, gl = _two_prod(ah, t)
            th, tl = _two_prod(t, t)
            sh, sl = _dd_mul(bh, bl, th, tl)
            gh, gl = _dd_add(gh, gl, sh, sl)
            fh, fl = _dd_mul(kh, kl, gh, gl)
        else:
            fh, fl = _dd_mul(ah, al, t, 0.0)
        f = _reduce_2pi(fh, fl)
        if not math.isfinite(f):
            return False
        c, s = math.cos(f), math.sin(f)
        pb = p0 + u1 * t
        qb = q0 + u2 * t
        omega[j, 0] = c * pb + s * qb
        omega[j, 1] = -s * pb + c * qb
        omega[j, 2] = r0 + rd * t
        for a in range(3):  # R_NS rot_z(f), rot_z = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
            x, y = R_NS[j, a, 0], R_NS[j, a, 1]
            R[j, a, 0] = x * c + y * s
            R[j, a, 1] = -x * s + y * c
            R[j, a, 2] = R_NS[j, a, 2]
    return True


def body_from_sphere(tt, R_NS, *, p0, q0, r0, u1=0.0, u2=0.0, rd=0.0, a=(0.0, 0.0), b=None, k=None):
    """omega (N, 3) and R_NB (N, 3, 3) of axisymmetric._body_from_sphere with the phase formed inside; None
    where a phase is 2**52 rad or more (the numpy path then gives its message). ``b`` and ``k`` (double-double
    pairs) given: Theorem 2's f = k (a t + b t^2) with ``a`` a double; else f = a t with ``a`` a pair."""
    tt = kernel_array(tt, dtype=np.float64)
    N = tt.size
    omega = np.empty((N, 3))
    R = np.empty((N, 3, 3))
    quad = b is not None
    ah, al = (float(a), 0.0) if quad else (float(a[0]), float(a[1]))
    bh, bl = (float(b[0]), float(b[1])) if quad else (0.0, 0.0)
    kh, kl = (float(k[0]), float(k[1])) if quad else (0.0, 0.0)
    with _LOCK:  # threaded from _THREADED_POINTS times on, as attitude_one
        ok = _body_kernel(tt, quad, ah, al, bh, bl, kh, kl, float(p0), float(u1), float(q0), float(u2), float(r0),
                          float(rd), kernel_array(R_NS, dtype=np.float64), omega, R)
    return (omega, R) if ok else None
