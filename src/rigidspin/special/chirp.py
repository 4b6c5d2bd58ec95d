"""Chirp integrals of Beck & Longuski (1994): the I_n, J_n, I_un, I_dn families.

All functions take a *signed* real chirp rate and are vectorised over ``x``.
The notation follows the paper, with signs made explicit instead of the
paper's ``|rho|`` / conjugate-bar bookkeeping (their Eqs. 18-20, 39, 77):

=========================  ====================================================
``i_n(x, rho, n)``         I_n(x; rho) = int_0^x exp(-i rho u^2/2) u^n du   (Eq. 12)
``i_un(x, lam, n)``        I_un(x; lam) = int_0^x exp(+i lam u^2/2) u^n du  (Eq. 69)
``i_dn(x, lam, n)``        I_dn(x; lam) = int_x^inf exp(+i lam u^2/2) u^-n du (Eq. 73)
``j_n(x, mu, rho, n)``     J_n(x; mu, rho) = int_0^x exp(i mu u^2/2) I_n(u; rho) du (Eq. 40)
``int_i_n(x, rho, n)``     int_0^x I_n(u; rho) du   (Eqs. 78-80 for I_un = I_n(.; -lam))
``int_i_dn(x, lam, n)``    int_x^inf I_dn(u; lam) du (Eqs. 81-82)
``int_j0(x, mu, rho)``     int_0^x J_0(u; mu, rho) du
``chirp_int_j0(x, lam, mu, rho)``  int_0^x exp(-i lam w^2/2) J_0(w; mu, rho) dw
=========================  ====================================================

Two-point forms follow by differences, ``I_0(tau0, tau; rho) = I_0(tau) -
I_0(tau0)`` (Eqs. 10, 62, 72).

Numerical method (why not the paper's recurrences). The recurrences of
Eqs. 13, 41, 70, 74 are each stable in one direction only: forward Eq. 13
amplifies errors by ``(n-1)/(|rho| x^2)`` per step (unstable for small
``|rho| x^2``), forward Eq. 74 by ``|lam| x^2/(n-1)`` (unstable for large
``|lam| x^2``). Here

* ``I_n`` is ``x^(n+1) F_n(beta)``, ``beta = rho x^2/2``,
  ``F_n(beta) = int_0^1 exp(-i beta s^2) s^n ds``, evaluated by its power
  series for ``|beta| <= 1``, by the forward recurrence (Eq. 13) from the
  Fresnel integral where ``n - 1 <= 2|beta|`` and by the backward recurrence
  (started 40+ steps higher) otherwise: every step is then contracting.
* ``J_n`` uses ``v = s u`` in the inner integral, which gives
  ``J_n(x; mu, rho) = int_0^1 s^n I_{n+1}(x; rho s^2 - mu) ds`` (entire
  integrand), integrated by composite Gauss-Legendre with panels sized to
  the phase ``|rho| x^2 s^2 / 2`` (cost grows like ``|rho| x^2``; used for
  ``n >= 1`` and as the rare fallback below).
* ``J_0`` (:func:`j0_array`) at a cost independent of ``x``: for
  ``beta = |rho| x^2/2 <= 16`` a fixed 16- or 24-point rule; above, steepest
  descent of ``int_0^1 e^{-i beta s^2}/(p - s^2) ds`` (``p = mu/rho``): the
  ray from the stationary point in closed form (Faddeeva function), the
  endpoint path by 12-24 point Gauss-Laguerre; a pole ``p`` in (0, 1) is
  moved out by the by-parts identity
  ``J_0(x; a, b) = I_0(x; -a) I_0(x; b) - J_0(x; -b, -a)``.
* ``int_0^x J_0`` needs ``int_0^x u e^{i mu u^2/2} I_0(u; rho) du``, which is
  closed form by parts (:func:`n_integral_array`).
* ``chirp_int_j0`` (:func:`chirp_int_j0_array`) with ``mu - rho = lam`` (the
  case of Eq. 84) reduces to ``int_0^1 F_0(-beta (1 - s^2))/(p - s^2) ds``,
  and that double integral to the single one
  ``int_0^1 e^{i beta u^2} atan(c sqrt(1 - u^2)/u) du`` (the s-integral over the
  quarter disc is elementary). For ``beta > 8`` it is taken by steepest descent
  with elementary integrands (6-20 Gauss-Laguerre nodes per path,
  :func:`_t_sd`); below, with the pole near the paths, or for ``beta <= 16`` where
  the steepest descent would need its 20-node sets, as
  ``int_0^{pi/2} e^{i beta cos^2 psi} atan(c tan psi) sin psi dpsi`` by
  Gauss-Legendre (:func:`_t_psi`); other parameters by the growing quadrature.
* Measured against mpmath (30 digits, tests): <= 2e-15 relative for
  ``J_0`` at ``beta = 1e2 .. 1e8`` with exact (dyadic) inputs.
* ``I_dn`` rotates the contour of ``int_{w0}^inf e^{iw} w^{-(n+1)/2} dw``
  (``w = lam u^2/2``) to ``w = w0 + i y``: a smooth, exponentially decaying
  integrand, integrated by Gauss-Legendre in ``y = w0 (e^s - 1)``.

References
----------
R. A. Beck, J. M. Longuski, "Analytic solution for the velocity of a rigid
body during spinning-up maneuvers", AIAA (1994).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import roots_genlaguerre as _sp_roots_genlaguerre
from scipy.special import roots_laguerre as _sp_roots_laguerre
from scipy.special import wofz as _sp_wofz

from .fresnel import fresnel_e, fresnel_e_boersma
from .gauss import gauss_legendre


class QuadratureRefusedError(ValueError):
    """A chirp integral whose composite quadrature would pass MAX_QUADRATURE_NODES: refused (a ValueError, as the
    case's other refusals), and told apart where a caller has another way (the estimates' grid)."""

__all__ = [
    "i_0",
    "i_n",
    "i_un",
    "i_dn",
    "j_0",
    "j0_array",
    "n_integral_array",
    "chirp_int_j0_array",
    "j_n",
    "int_i_n",
    "int_i_un",
    "int_i_dn",
    "int_j0",
    "chirp_int_j0",
]

_PANEL_NODES = 16
_MAX_BLOCK = 2_000_000  # complex values per vectorised block
#: The most nodes one call of the growing composite quadrature (:func:`_s_quadrature`) may take, summed over its
#: points (about 5 s at 0.3 us a node); past it the evaluation is refused with a ValueError naming the cost.
MAX_QUADRATURE_NODES = 2**24


@lru_cache(maxsize=64)
def _gl01(n: int) -> tuple[NDArray, NDArray]:
    """Gauss-Legendre nodes and weights on [0, 1] (from :func:`rigidspin.special.gauss.gauss_legendre`:
    numpy's and scipy's weights are up to 2e-14 off, see there)."""
    t, w = gauss_legendre(n)
    return 0.5 * (t + 1.0), 0.5 * w


def _as_float(x: ArrayLike) -> NDArray[np.float64]:
    return np.asarray(x, dtype=float)


# ----------------------------------------------------------------------------
# I_0 and F_n(beta) = int_0^1 exp(-i beta s^2) s^n ds
# ----------------------------------------------------------------------------
def _fresnel_f0(beta: NDArray, fresnel: str = "exact") -> NDArray[np.complex128]:
    """``F_0(beta) = int_0^1 exp(-i beta s^2) ds`` for ``beta != 0``.

    Beck & Longuski Eqs. 14, 18-20: ``sqrt(pi/(2|beta|)) E(sqrt(2|beta|/pi))``,
    conjugated for ``beta < 0``.
    """
    ab = np.abs(beta)
    E = (fresnel_e if fresnel == "exact" else fresnel_e_boersma)(np.sqrt(2.0 * ab / np.pi))
    E = np.asarray(E, dtype=complex)
    out = np.sqrt(np.pi / (2.0 * ab)) * E
    return np.where(beta < 0, np.conj(out), out)


def _Fn(beta: NDArray, n: int) -> NDArray[np.complex128]:
    """``F_n(beta) = int_0^1 exp(-i beta s^2) s^n ds``, any real ``beta``, ``n >= 0``."""
    beta = np.asarray(beta, dtype=float)
    out = np.empty(beta.shape, dtype=complex)
    ab = np.abs(beta)
    ser = ab <= 1.0
    fwd = (~ser) & (n - 1 <= 2.0 * ab)
    bwd = ~(ser | fwd)
    if np.any(ser):
        # power series: F_n = sum_k (-i beta)^k / (k! (2k + n + 1))
        b = beta[ser]
        z = -1j * b
        term = np.ones_like(z)
        acc = term / (n + 1)
        for k in range(1, 30):
            term = term * z / k
            acc = acc + term / (2 * k + n + 1)
        out[ser] = acc
    if np.any(fwd):
        b = beta[fwd]
        e = np.exp(-1j * b)
        if n % 2 == 0:
            f = _fresnel_f0(b)
            m0 = 0
        else:
            # F_1 = (1 - exp(-i beta)) / (2 i beta)   (Beck & Longuski Eq. 15, scaled)
            f = (1.0 - e) / (2j * b)
            m0 = 1
        for m in range(m0 + 2, n + 1, 2):
            # Beck & Longuski Eq. 13 scaled by x^(n+1): F_m = i/(2 beta) [e^{-i beta} - (m-1) F_{m-2}]
            f = (1j / (2.0 * b)) * (e - (m - 1) * f)
        out[fwd] = f
    if np.any(bwd):
        b = beta[bwd]
        e = np.exp(-1j * b)
        K = 45 + int(np.ceil(np.abs(b).max()))
        N0 = n + 2 * K
        # endpoint asymptotics at s = 1 as the starting value (error damped below)
        f = e / (N0 + 1 - 2j * b)
        for m in range(N0, n, -2):
            # Eq. 13 run backward: F_{m-2} = [e^{-i beta} + 2 i beta F_m] / (m - 1)
            f = (e + 2j * b * f) / (m - 1)
        out[bwd] = f
    return out


def i_0(x: ArrayLike, rho: float, *, fresnel: str = "exact") -> NDArray[np.complex128]:
    """``I_0(x; rho) = int_0^x exp(-i rho u^2/2) du`` (Beck & Longuski Eqs. 11, 14, 20).

    Parameters
    ----------
    x : array_like
        Upper limit (rad/s when it is the paper's tau), any sign.
    rho : float
        Signed chirp rate (s^2 when x is in rad/s); ``rho = 0`` gives ``x``.
    fresnel : {"exact", "boersma"}
        Fresnel integral used: exact, or Boersma's approximation (Eqs. 60-61).

    Returns
    -------
    ndarray of complex
    """
    x = _as_float(x)
    rho = float(rho)
    if rho == 0.0:
        return x.astype(complex)
    c = np.sqrt(abs(rho) / np.pi)
    Ef = fresnel_e if fresnel == "exact" else fresnel_e_boersma
    # Eq. 14/20: sqrt(pi/|rho|) s(x) Ebar(sqrt(|rho|/pi) |x|) = sqrt(pi/|rho|) Ebar(c x), E odd
    val = np.sqrt(np.pi / abs(rho)) * np.asarray(Ef(c * x), dtype=complex)
    # Eq. 18-19: conjugate for rho < 0
    return np.conj(val) if rho < 0 else val


def i_n(x: ArrayLike, rho: float, n: int) -> NDArray[np.complex128]:
    """``I_n(x; rho) = int_0^x exp(-i rho u^2/2) u^n du`` (Beck & Longuski Eq. 12).

    Relative error <= ~4e-16 (1 + |rho| x^2/2) (measured against mpmath) for all
    real ``x``, signed ``rho`` and ``n >= 0``
    (stable direction of the Eq. 13 recurrence chosen per point).

    Parameters
    ----------
    x : array_like
        Upper limit, any sign.
    rho : float
        Signed chirp rate (1/x^2 units).
    n : int
        Power, ``n >= 0``.
    """
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    x = _as_float(x)
    return x ** (n + 1) * _Fn(0.5 * float(rho) * x * x, int(n))


def _i_n_arr(x: NDArray, rho: NDArray, n: int) -> NDArray[np.complex128]:
    """``I_n`` with array-valued ``rho`` broadcast against ``x``."""
    return x ** (n + 1) * _Fn(0.5 * rho * x * x, n)


def i_un(x: ArrayLike, lam: float, n: int) -> NDArray[np.complex128]:
    """``I_un(x; lam) = int_0^x exp(+i lam u^2/2) u^n du`` (Beck & Longuski Eqs. 69-71, 77).

    The 'upstairs' integral, ``I_un(x; lam) = I_n(x; -lam)``; ``lam`` signed
    (negative ``lam`` gives the conjugate, Eq. 77).
    """
    return i_n(x, -float(lam), n)


# ----------------------------------------------------------------------------
# I_dn: contour rotation
# ----------------------------------------------------------------------------
def i_dn(x: ArrayLike, lam: float, n: int) -> NDArray[np.complex128]:
    """``I_dn(x; lam) = int_x^inf exp(i lam u^2/2) u^-n du`` (Beck & Longuski Eqs. 73-77).

    Parameters
    ----------
    x : array_like
        Lower limit, ``x > 0`` (``x >= 0`` for ``n = 0``).
    lam : float
        Signed, nonzero chirp rate; ``lam < 0`` gives the conjugate (Eq. 77).
    n : int
        ``n >= 0``. ``I_d1 = Ei(lam x^2/2)/2`` (Eq. 75).

    Notes
    -----
    With ``w = |lam| u^2/2``,
    ``I_dn = (1/2) (|lam|/2)^((n-1)/2) int_{w0}^inf e^{iw} w^{-(n+1)/2} dw``,
    and on ``w = w0 + i y`` the integral is
    ``i e^{i w0} int_0^inf e^{-y} (w0 + i y)^{-(n+1)/2} dy``, integrated by
    Gauss-Legendre in ``y = w0 (e^s - 1)`` (or ``y = e^s - 1`` when ``w0 = 0``, n = 0).
    """
    x = _as_float(x)
    lam = float(lam)
    if lam == 0.0:
        raise ValueError("i_dn needs lam != 0 (the integral diverges)")
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    if np.any(x < 0) or (n > 0 and np.any(x <= 0)):
        raise ValueError("i_dn needs x > 0 (x >= 0 for n = 0)")
    a = abs(lam)
    w0 = 0.5 * a * x * x
    p = 0.5 * (n + 1)
    flat = w0.ravel()
    out = np.empty(flat.shape, dtype=complex)
    ymax = 50.0  # e^{-50}: negligible tail
    pos = flat > 0
    nodes, weights = _gl01(_PANEL_NODES)
    if np.any(pos):
        w = flat[pos]
        smax = np.log1p(ymax / w)
        P = int(max(48, np.ceil(smax.max() / 0.45)))
        sfrac = ((np.arange(P)[:, None] + nodes[None, :]) / P).ravel()
        wts = np.tile(weights, P) / P
        for sl in _blocks(w.size, sfrac.size):
            ww = w[sl, None]
            s = smax[sl, None] * sfrac[None, :]
            em1 = np.expm1(s)
            # y = w0 (e^s - 1), dy = w0 e^s ds, w0 + i y = w0 (1 + i (e^s - 1))
            g = np.exp(s - ww * em1) * (1.0 + 1j * em1) ** (-p)
            integ = (g * wts).sum(axis=1) * smax[sl] * w[sl] ** (1.0 - p)
            out[np.flatnonzero(pos)[sl]] = 1j * np.exp(1j * w[sl]) * integ
    if np.any(~pos):  # n = 0, x = 0: int_0^inf e^{-y} (i y)^{-1/2} dy = Gamma(1/2) e^{-i pi/4}
        out[~pos] = 1j * np.sqrt(np.pi) * np.exp(-0.25j * np.pi)
    out = 0.5 * (0.5 * a) ** (0.5 * (n - 1)) * out.reshape(w0.shape)
    return np.conj(out) if lam < 0 else out


def _wsum(vals: NDArray, w: NDArray) -> NDArray:
    """``vals @ w`` over the last axis (a quadrature's weighted sum) without BLAS: a matrix-vector product of
    these sizes went to OpenBLAS's threaded gemv, which on a busy machine made the zero order 1.75x slower with
    its default threads than with one (issue 23: results independent of OPENBLAS_NUM_THREADS)."""
    return np.einsum("...j,j->...", vals, w)


def _blocks(n_rows: int, n_cols: int):
    step = max(1, _MAX_BLOCK // max(n_cols, 1))
    for i in range(0, n_rows, step):
        yield slice(i, min(i + step, n_rows))


# ----------------------------------------------------------------------------
# J_n: composite Gauss-Legendre over s in [0, 1]
# ----------------------------------------------------------------------------
def _s_quadrature(x: NDArray, rate: float, integrand) -> NDArray[np.complex128]:
    """``int_0^1 integrand(s, x) ds`` by composite Gauss-Legendre.

    ``integrand(s, xcol)`` takes ``s`` of shape (1, M) and ``xcol`` (n, 1) and
    returns (n, M). The integrand's phase varies like ``rate x^2 s^2 / 2``;
    panels are sized so that each spans at most about ``4 pi`` of it.
    """
    x = np.asarray(x, dtype=float)
    flat = x.ravel()
    out = np.zeros(flat.shape, dtype=complex)
    with np.errstate(over="ignore", invalid="ignore"):
        need_f = np.ceil(abs(rate) * flat * flat / (4.0 * np.pi)) + 1.0
    # the work grows like |rate| x^2: bounded before anything is allocated (memory is bounded by the blocks)
    nodes_total = float(np.sum(need_f)) * _PANEL_NODES
    if not nodes_total <= MAX_QUADRATURE_NODES:
        raise QuadratureRefusedError(
            f"the composite quadrature of a chirp integral (Beck & Longuski Eqs. 40, 80-84 near the pole of "
            f"1/(mu - rho s^2)) would need {nodes_total:.3g} nodes here (its cost grows like |rho| x^2, about "
            f"0.3 us a node: ~{nodes_total * 3.3e-7:.3g} s), more than the bound of {MAX_QUADRATURE_NODES:.3g}; "
            "refused rather than run unbounded: method 'numerical' integrates this case")
    need = need_f.astype(np.int64)
    # bucket the panel counts to powers of two for vectorisation
    buckets = 2 ** np.ceil(np.log2(need)).astype(np.int64)
    nodes, weights = _gl01(_PANEL_NODES)
    # panels per chunk: one chunk of every bucket's panels fits a block (memory bounded for any panel count)
    per_chunk = max(1, _MAX_BLOCK // _PANEL_NODES)
    for P in np.unique(buckets):
        idx = np.flatnonzero(buckets == P)
        for p0 in range(0, int(P), per_chunk):
            p1 = min(int(P), p0 + per_chunk)
            s = ((np.arange(p0, p1)[:, None] + nodes[None, :]) / P).ravel()
            w = np.tile(weights, p1 - p0) / P
            for sl in _blocks(idx.size, s.size):
                ii = idx[sl]
                vals = integrand(s[None, :], flat[ii, None])
                out[ii] += _wsum(vals, w)
    return out.reshape(x.shape)


# ----------------------------------------------------------------------------
# Fixed-cost evaluation (steepest descent), array parameters
# ----------------------------------------------------------------------------
#: Below this beta = |b| x^2 / 2 the s-integrals are taken by a fixed
#: 32-point Gauss-Legendre rule on [0, 1] (measured <= 2e-15 relative up to
#: beta = 32 against mpmath); above it by steepest descent (cost independent of x).
_BETA_GL = 16.0
#: The steepest-descent rules need the pole s^2 = p of 1/(a - b s^2) away from
#: the paths: beta * min(|p|, |p - 1|) >= this (measured: 1e-15 at 8, 1e-11 at 1.7).
_POLE_MARGIN = 8.0


def _e_p(p: NDArray) -> NDArray[np.float64]:
    """``E(p) = int_0^1 ds / (p - s^2)`` for real ``p`` outside ``[0, 1]``."""
    r = np.sqrt(np.abs(p))
    with np.errstate(divide="ignore", invalid="ignore"):
        # p > 1: artanh(1/sqrt p)/sqrt p;  p < 0: -atan(1/sqrt|p|)/sqrt|p|
        return np.where(p > 1, np.arctanh(1.0 / np.where(p > 1, r, 2.0)) / r, -np.arctan(1.0 / r) / r)


def _g_p(p: NDArray) -> NDArray[np.float64]:
    """``G(p) = int_0^1 ds / (sqrt(1 - s^2) (p - s^2)) = sgn(p) pi / (2 sqrt(p (p - 1)))``, p outside [0, 1]."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.sign(p) * np.pi / (2.0 * np.sqrt(p * (p - 1.0)))


def _wofz(z):
    """Faddeeva function ``w(z) = e^{-z^2} erfc(-i z)`` (scipy)."""
    return _sp_wofz(z)


@lru_cache(maxsize=16)
def _lag(n: int) -> tuple[NDArray, NDArray]:
    """Gauss-Laguerre nodes and weights (weight e^{-z} on [0, inf))."""
    return _sp_roots_laguerre(n)


def _sqrt_1_iy(y: NDArray, sign: float) -> NDArray[np.complex128]:
    """``sqrt(1 + sign i y)`` (principal) for real ``y >= 0`` in real arithmetic.

    With ``r = hypot(1, y)``: ``sqrt((r + 1)/2) + sign i sqrt((r - 1)/2)``, and
    ``r - 1 = y^2/(r + 1)`` formed without cancellation; about 8x cheaper than numpy's
    complex square root and as accurate.
    """
    r1 = np.hypot(1.0, y) + 1.0
    out = np.empty(y.shape, dtype=complex)
    out.real = np.sqrt(0.5 * r1)
    out.imag = np.sqrt(0.5 * (y * y) / r1)
    if sign < 0:
        out.imag *= -1.0
    return out


def _q_sd(beta: NDArray, p: NDArray) -> NDArray[np.complex128]:
    """``Q(beta, p) = int_0^1 exp(-i beta s^2) / (p - s^2) ds`` by steepest descent, beta > 0.

    The segment [0, 1] is deformed into the ray ``s = e^{-i pi/4} r`` from 0
    (leg A) minus the path ``s^2 = 1 - i y`` from 1 (leg B); no pole lies
    between them for real p outside [0, 1]. Leg A in closed form,
    ``int_0^inf e^{-beta r^2}/(r^2 + q^2) dr = pi/(2q) w(i q sqrt(beta))``,
    ``q^2 = -i p`` (w: Faddeeva function); leg B by Gauss-Laguerre in
    ``z = beta y`` (8 nodes where both singularities, ``y = -i`` and the pole
    ``y = i (p - 1)``, are at ``beta min(1, |p - 1|) >= 40``; else 12 where
    ``beta |p - 1| >= 30``, else 24; measured <= 6e-16 relative down to 8, and
    8 nodes as accurate as 12 at 40 against mpmath).
    """
    q = np.sqrt(-1j * p)
    LA = -1j * np.exp(-0.25j * np.pi) * (np.pi / (2.0 * q)) * _wofz(1j * q * np.sqrt(beta))
    integ = np.empty(beta.shape, dtype=complex)

    def leg_b(m, n):
        z, w = _lag(n)
        y = z / beta[m, None]
        # ds = -i dy / (2 sqrt(1 - i y)), p - s^2 = p - 1 + i y
        return _wsum((-0.5j) / (_sqrt_1_iy(y, -1.0) * ((p[m] - 1.0)[:, None] + 1j * y)), w)

    near = beta * np.abs(p - 1.0)
    far = beta * np.minimum(1.0, np.abs(p - 1.0))  # both singularities (y = -i, y = i (p - 1)) far
    for m, n in ((far >= 40.0, 8), ((far < 40.0) & (near >= 30.0), 12), ((far < 40.0) & (near < 30.0), 24)):
        if np.any(m):
            integ[m] = leg_b(m, n)
    LB = np.exp(-1j * beta) * integ / beta
    return LA - LB


def _j0_gl(X: NDArray, a: NDArray, b: NDArray, n: int = 32) -> NDArray[np.complex128]:
    """``J_0 = int_0^1 [e^{i X (a - b s^2)} - 1] / (i (a - b s^2)) ds``, fixed n-point Gauss-Legendre.

    The integrand is entire in s; the points needed grow like ``0.4 beta + 24``
    (``beta = b X``; measured, see :func:`_j0_canonical`).
    """
    s, w = _gl01(n)
    h = (0.5 * X)[..., None] * (a[..., None] - b[..., None] * s * s)  # half the phase
    # [e^{2ih} - 1]/(i c) = X e^{ih} sin(h)/h, regular at c = 0 (sin h / h -> 1)
    sn = np.sin(h)
    nz = h != 0.0
    q = np.where(nz, sn / np.where(nz, h, 1.0), 1.0) * w
    return X * ((np.cos(h) * q).sum(axis=-1) + 1j * (sn * q).sum(axis=-1))


#: Largest beta for which the bucketed fixed Gauss-Legendre rule is used when
#: steepest descent is not (pole near the paths); beyond it, the growing quadrature.
_BETA_GL_MAX = 1024.0


def _j0_canonical(X, a, b, x):
    """``J_0`` for ``b >= 0`` (any a): GL, steepest descent, or the growing quadrature (rare)."""
    out = np.empty(X.shape, dtype=complex)
    beta = b * X
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(b > 0, a / np.where(b > 0, b, 1.0), 0.0)
    swap = (beta > _BETA_GL) & (p > 0) & (p < 1)
    margin = beta * np.minimum(np.abs(p), np.abs(p - 1.0))
    sd = (beta > _BETA_GL) & ~swap & (margin >= _POLE_MARGIN)
    gl = ~swap & ~sd & (beta <= _BETA_GL_MAX)
    if np.any(gl):
        # points: 16 for beta <= 8, 24 for beta <= 16, 8 ceil((0.4 beta + 24)/8) above (measured
        # against mpmath over p = a/b in [-10, 10]: the fewest reaching rounding level are 24 at
        # beta = 24, 32 at 32, 48 at 64, 72 at 128, 120 at 256; 232 and 440 hold at 512 and 1024)
        bg = beta[gl]
        nb = (8 * np.ceil((0.4 * bg + 24.0) / 8.0)).astype(np.int64)
        nb = np.where(bg <= 8.0, 16, np.where(bg <= _BETA_GL, 24, nb))
        idx = np.flatnonzero(gl)
        for n in np.unique(nb):
            ii = idx[nb == n]
            out[ii] = _j0_gl(X[ii], a[ii], b[ii], int(n))
    if np.any(sd):
        # J_0 = (1/(i b)) [e^{i X a} Q(b X, a/b) - E(a/b)]  (s-representation of Eq. 40, n = 0)
        Q = _q_sd(beta[sd], p[sd])
        out[sd] = (np.exp(1j * X[sd] * a[sd]) * Q - _e_p(p[sd])) / (1j * b[sd])
    if np.any(swap):
        # by parts: J_0(x; a, b) = I_0(x; -a) I_0(x; b) - J_0(x; -b, -a), and
        # J_0(x; -b, -a) = conj(J_0(x; b, a)) has p = b/a > 1
        xs = x[swap]
        i0a = xs * _Fn(-a[swap] * X[swap], 0)
        i0b = xs * _Fn(b[swap] * X[swap], 0)
        out[swap] = i0a * i0b - np.conj(_j0_canonical(X[swap], b[swap], a[swap], xs))
    slow = ~(gl | sd | swap)
    if np.any(slow):
        out[slow] = _j0_loop(x[slow], a[slow], b[slow])
    return out


def _j0_loop(x, a, b):
    """Fallback: the composite Gauss-Legendre of :func:`j_n` (cost grows like |b| x^2)."""
    out = np.empty(x.shape, dtype=complex)
    for ai, bi in set(zip(a.tolist(), b.tolist(), strict=True)):
        m = (a == ai) & (b == bi)

        def f(s, xc, ai=ai, bi=bi):
            return _i_n_arr(xc, bi * s * s - ai, 1)

        out[m] = _s_quadrature(x[m], bi, f)
    return out


def j0_array(x: ArrayLike, mu: ArrayLike, rho: ArrayLike) -> NDArray[np.complex128]:
    """``J_0(x; mu, rho)`` (Beck & Longuski Eqs. 40, 42) with ``x, mu, rho`` broadcast together.

    Cost per point does not grow with ``|rho| x^2``: a fixed 32-point
    Gauss-Legendre rule in ``s`` for ``|rho| x^2/2 <= 16``, else steepest
    descent (:func:`_q_sd`, one Faddeeva function and 32 rational terms);
    pole of ``1/(mu - rho s^2)`` in ``(0, 1)``: by-parts swap to ``J_0(x; -rho, -mu)``.
    Only ``mu/rho`` within ``8/(|rho| x^2/2)`` of 0 or 1 falls back to the
    growing quadrature of :func:`j_n`.
    """
    x, a, b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, mu, rho)))
    shape = x.shape
    x, a, b = x.ravel(), a.ravel(), b.ravel()
    X = 0.5 * x * x
    neg = b < 0
    # J_0(x; a, b) = conj(J_0(x; -a, -b))  (Eq. 39)
    out = _j0_canonical(X, np.where(neg, -a, a), np.where(neg, -b, b), x)
    out = np.where(neg, np.conj(out), out)
    return out.reshape(shape)


def j_n(x: ArrayLike, mu: float, rho: float, n: int) -> NDArray[np.complex128]:
    """``J_n(x; mu, rho) = int_0^x exp(i mu u^2/2) I_n(u; rho) du`` (Beck & Longuski Eqs. 40-45).

    ``J_n(tau0, tau) = J_n(tau) - J_n(tau0)`` (Eq. 62). ``mu`` and ``rho`` are
    signed and independent (the paper's case is ``mu = lam + rho``; its
    conjugate case, Eqs. 38-39, is ``j_n(x, kappa, -rho, n)``).

    Evaluated as ``int_0^1 s^n I_{n+1}(x; rho s^2 - mu) ds`` (substitution
    ``v = s u`` in ``I_n(u; rho)``), an entire integrand in ``s``.
    """
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    x = _as_float(x)
    mu = float(mu)
    rho = float(rho)

    def f(s, xc):
        return s**n * _i_n_arr(xc, rho * s * s - mu, n + 1)

    return _s_quadrature(x, rho, f)


def j_0(x: ArrayLike, mu: float, rho: float) -> NDArray[np.complex128]:
    """``J_0(x; mu, rho) = int_0^x exp(i mu u^2/2) I_0(u; rho) du`` (Beck & Longuski Eqs. 42, 44, 63).

    ``= int_0^1 [exp(i x^2 (mu - rho s^2)/2) - 1] / (i (mu - rho s^2)) ds``,
    evaluated at a cost independent of ``x`` by :func:`j0_array`.
    """
    return j0_array(_as_float(x), float(mu), float(rho))


def int_i_n(x: ArrayLike, rho: float, n: int) -> NDArray[np.complex128]:
    """``int_0^x I_n(u; rho) du = x I_n(x; rho) - I_{n+1}(x; rho)`` (by parts).

    For the upstairs family ``int_0^x I_un(u; lam) du = int_i_n(x, -lam, n)``
    (Beck & Longuski Eqs. 78-80).
    """
    x = _as_float(x)
    return x * i_n(x, rho, n) - i_n(x, rho, n + 1)


def int_i_un(x: ArrayLike, lam: float, n: int) -> NDArray[np.complex128]:
    """``int_0^x I_un(u; lam) du`` (Beck & Longuski Eqs. 78-80)."""
    return int_i_n(x, -float(lam), n)


def int_i_dn(x: ArrayLike, lam: float, n: int) -> NDArray[np.complex128]:
    """``int_x^inf I_dn(u; lam) du`` (Beck & Longuski Eqs. 81-82), ``x > 0``.

    ``= I_{d,n-1}(x) - x I_dn(x)`` for ``n >= 1`` (Eq. 81 reduces to this).
    Erratum: Eq. 82 prints ``x I_d1 - I_d0``, the negative of the integral.
    For ``n = 0`` (Abel sense) ``(i/lam) exp(i lam x^2/2) - x I_d0(x)``.
    """
    x = _as_float(x)
    lam = float(lam)
    if n == 0:
        return (1j / lam) * np.exp(0.5j * lam * x * x) - x * i_dn(x, lam, 0)
    return i_dn(x, lam, n - 1) - x * i_dn(x, lam, n)


def _n_integral(x: NDArray, mu: float, rho: float) -> NDArray[np.complex128]:
    """``int_0^x u exp(i mu u^2/2) I_0(u; rho) du`` (see :func:`n_integral_array`)."""
    return n_integral_array(x, mu, rho)


def n_integral_array(x: ArrayLike, mu: ArrayLike, rho: ArrayLike) -> NDArray[np.complex128]:
    """``N(x; mu, rho) = int_0^x u exp(i mu u^2/2) I_0(u; rho) du``, arguments broadcast.

    By parts with ``u e^{i mu u^2/2} = d/du[e^{i mu u^2/2}]/(i mu)`` (derived
    here; replaces the quadrature of the series split of Beck & Longuski
    Eqs. 78-82): ``N = [e^{i mu x^2/2} I_0(x; rho) - I_0(x; rho - mu)] / (i mu)``.
    Used where ``|mu| x^2/2 >= 1`` (cancellation below that); else the
    fixed-rule quadrature ``int_0^1 I_2(x; rho s^2 - mu) ds``.
    """
    x, a, b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, mu, rho)))
    shape = x.shape
    x, a, b = x.ravel(), a.ravel(), b.ravel()
    X = 0.5 * x * x
    out = np.empty(x.shape, dtype=complex)
    cf = np.abs(a) * X >= 1.0
    if np.any(cf):
        xc, ac, bc, Xc = x[cf], a[cf], b[cf], X[cf]
        out[cf] = (np.exp(1j * ac * Xc) * xc * _Fn(bc * Xc, 0) - xc * _Fn((bc - ac) * Xc, 0)) / (1j * ac)
    gl = ~cf & (np.abs(b) * X <= _BETA_GL)
    if np.any(gl):
        s_, w_ = _gl01(32)
        xg = x[gl, None]
        out[gl] = _wsum(_i_n_arr(xg, b[gl, None] * s_ * s_ - a[gl, None], 2), w_)
    slow = ~cf & ~gl
    for ai, bi in set(zip(a[slow].tolist(), b[slow].tolist(), strict=True)):
        m = slow & (a == ai) & (b == bi)

        def f(s, xc, ai=ai, bi=bi):
            return _i_n_arr(xc, bi * s * s - ai, 2)

        out[m] = _s_quadrature(x[m], bi, f)
    return out.reshape(shape)


def int_j0(
    x: ArrayLike, mu: float, rho: float, *, j0: ArrayLike | None = None
) -> NDArray[np.complex128]:
    """``int_0^x J_0(u; mu, rho) du = x J_0(x) - int_0^x u e^{i mu u^2/2} I_0(u; rho) du`` (by parts).

    The integral of ``J_0`` needed by the transverse velocity under axial force
    (Beck & Longuski Eqs. 53-54, 78-82, evaluated without their series split).
    ``j0``: ``J_0(x; mu, rho)`` if already computed.
    """
    x = _as_float(x)
    J = j_0(x, mu, rho) if j0 is None else np.asarray(j0, dtype=complex)
    return x * J - _n_integral(x, float(mu), float(rho))


def _dquot(x: NDArray, lam: float, c: NDArray, i0l: NDArray | None = None) -> NDArray[np.complex128]:
    """``D = [I_0(x; lam - c) - I_0(x; lam)] / (i c) = int_0^x e^{-i lam w^2/2} (e^{i c w^2/2} - 1)/(i c) dw``.

    Direct difference for ``|c| x^2 > 1``, else the series
    ``sum_k (i c/2)^k / (2 (k+1)!) I_{2k+2}(x; lam)``. ``i0l`` is
    ``I_0(x; lam)`` if already known (broadcastable to ``x``).
    """
    if i0l is None:
        i0l = x * _Fn(0.5 * lam * x * x, 0)
    x, c, i0l = np.broadcast_arrays(x, c, i0l)
    out = np.empty(x.shape, dtype=complex)
    small = np.abs(c) * x * x <= 1.0
    big = ~small
    if np.any(big):
        xb, cb = x[big], c[big]
        d = lam - cb
        # I_0(x; d) with array d: x F_0(d x^2/2)
        i0d = xb * _Fn(0.5 * d * xb * xb, 0)
        out[big] = (i0d - i0l[big]) / (1j * cb)
    if np.any(small):
        xs, cs = x[small], c[small]
        acc = np.zeros(xs.shape, dtype=complex)
        coef = np.ones(xs.shape, dtype=complex)
        fact = 1.0
        for k in range(0, 22):
            fact *= k + 1
            acc = acc + coef / (2.0 * fact) * i_n(xs, lam, 2 * k + 2)
            coef = coef * (0.5j * cs)
        out[small] = acc
    return out


def chirp_int_j0(x: ArrayLike, lam: float, mu: float, rho: float) -> NDArray[np.complex128]:
    """``int_0^x exp(-i lam w^2/2) J_0(w; mu, rho) dw``: the double integral behind Eq. 84.

    Needed for the axial velocity with the small transverse angles kept
    (Beck & Longuski Eq. 84, 'integrating phi directly'). See
    :func:`chirp_int_j0_array` (fixed cost when ``mu - rho = lam``, the case
    of Eq. 84); otherwise evaluated as
    ``int_0^1 [I_0(x; lam - c) - I_0(x; lam)] / (i c) ds``, ``c = mu - rho s^2``.
    """
    return chirp_int_j0_array(_as_float(x), float(lam), float(mu), float(rho))


def _chirp_int_j0_loop(x, lam, mu, rho):
    """Composite Gauss-Legendre in s (cost grows like |rho| x^2), scalar parameters."""

    def f(s, xc):
        c = mu - rho * s * s
        i0l = xc * _Fn(0.5 * lam * xc * xc, 0)  # I_0(x; lam), once per x
        return _dquot(xc, lam, c, i0l)

    # phase in s: (rho s^2) x^2 / 2 plus the lam - c shift; rate |rho| covers it
    return _s_quadrature(x, max(abs(rho), 1e-300), f)


@lru_cache(maxsize=8)
def _lag_gen(n: int, alpha: float) -> tuple[NDArray, NDArray]:
    """Generalised Gauss-Laguerre nodes and weights (weight z^alpha e^{-z} on [0, inf))."""
    return _sp_roots_genlaguerre(n, alpha)


def _t_sd(x, X, lam, b, p):
    """Canonical (``b > 0``, ``a - b = lam``, p = a/b outside [0, 1]) steepest-descent form.

    ``T = (x/(i b)) [D - F_0(lam X) E(p)]``, ``D = int_0^1 F_0(-beta (1 - s^2))/(p - s^2) ds``
    ``= (1/(c p)) R``, ``R = int_0^1 e^{i beta u^2} A(u) du``, ``A(u) = atan(c sqrt(1 - u^2)/u)``,
    ``c = sqrt((p - 1)/p)`` (the quarter-disc reduction of :func:`_t_psi` with ``u = cos psi``).
    Derived here: with ``A = pi/2 - B``, ``B = atan(zeta)``, ``zeta = u/(c sqrt(1 - u^2))``
    (analytic between [0, 1] and the paths below), deform [0, 1] into the ray
    ``u = e^{i pi/4} r`` minus the path ``u^2 = 1 + i y``; on the path ``B = pi/2 - atan(1/zeta)``
    and the Fresnel parts cancel, leaving
    ``R = (pi/4) e^{i pi/4} sqrt(pi/beta) - RAY - PATH``,
    ``RAY = (i/(2c)) int_0^inf e^{-beta v} S(zeta^2)/sqrt(1 - i v) dv``,
    ``zeta = e^{i pi/4} sqrt(v)/(c sqrt(1 - i v))``,
    ``PATH = (i/2) e^{i beta} c e^{-i pi/4} int_0^inf e^{-beta y} y^{1/2} S(w^2)/(1 + i y) dy``,
    ``w = c e^{-i pi/4} sqrt(y)/sqrt(1 + i y)``, ``S(q) = atan(sqrt q)/sqrt q``;
    Gauss-Laguerre (alpha = 0 and 1/2) with 6, 12 or 20 nodes where
    ``beta min(1, |p|, |p - 1|)`` is >= 40, >= 16 or below (the nearest singularities
    are at distance 1, |p - 1| and |p| from the real v, y axes). Elementary integrands, no
    oscillation: measured against mpmath <= 5e-16 relative for beta >= 16 and down to
    ``beta min(|p|, |p - 1|) = 8``, and at beta = 1e4, 1e5 (tests).
    """
    beta = b * X
    c = np.sqrt((p - 1.0) / p)
    e4 = np.exp(0.25j * np.pi)
    ray = np.empty(beta.shape, dtype=complex)
    path = np.empty(beta.shape, dtype=complex)
    d = np.minimum(1.0, np.minimum(np.abs(p), np.abs(p - 1.0)))
    bd = beta * d
    for m, n in ((bd >= 40.0, 6), ((bd >= 16.0) & (bd < 40.0), 12), (bd < 16.0, 20)):
        if not np.any(m):
            continue
        bm, cm = beta[m, None], c[m, None]
        z, w = _lag(n)
        v = z / bm
        s1 = _sqrt_1_iy(v, -1.0)
        zeta = e4 * np.sqrt(v) / (cm * s1)
        ray[m] = (0.5j / c[m]) * _wsum(np.arctan(zeta) / zeta / s1, w) / beta[m]
        z2, w2 = _lag_gen(n, 0.5)
        y = z2 / bm
        s2 = _sqrt_1_iy(y, 1.0)
        wv = cm * np.conj(e4) * np.sqrt(y) / s2
        path[m] = _wsum(np.arctan(wv) / wv / (1.0 + 1j * y), w2) * beta[m] ** -1.5
    path *= 0.5j * np.exp(1j * beta) * c * np.conj(e4)
    R = 0.25 * np.pi * e4 * np.sqrt(np.pi / beta) - ray - path
    return x / (1j * b) * (R / (c * p) - _Fn(lam * X, 0) * _e_p(p))


@lru_cache(maxsize=8)
def _gl_psi(n: int) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Gauss-Legendre on psi in [0, pi/2]: nodes' ``sin psi``, ``cos psi``, ``cos^2 psi`` and weights.

    Nodes and weights rounded correctly (:func:`rigidspin.special.gauss.gauss_legendre`;
    ``scipy.special.roots_legendre``'s weights are up to 6e-13 relative off at n = 32, which
    made this rule 2e-15 .. 6e-15 relative off instead of 1e-16 .. 6e-16);
    ``cos^2 psi = (1 - sin(pi t/2))/2`` with ``psi = pi (t + 1)/4`` avoids forming psi near pi/2.
    """
    t, w = gauss_legendre(n)
    sin_psi = np.sin(0.25 * np.pi * (t + 1.0))
    cos_psi = np.cos(0.25 * np.pi * (t + 1.0))
    cos2 = 0.5 * (1.0 - np.sin(0.5 * np.pi * t))
    return sin_psi, cos_psi, cos2, 0.25 * np.pi * w


#: beta = b x^2/2 above which chirp_int_j0 takes the steepest descent (:func:`_t_sd`);
#: below it (or with the pole near the paths), the psi rule (:func:`_t_psi`) up to _BETA_PSI.
_BETA_SD_T = 8.0
_BETA_PSI = 64.0
#: Up to this beta the psi rule is also taken where the steepest descent would need its
#: 20-node sets (``beta min(1, |p|, |p - 1|) < 16``) and the psi rule applies
#: (``min(|p|, |p - 1|) >= 0.25``): 32-40 nodes of one real atan and one sin/cos pair each,
#: against 20 nodes of two complex atans on each of two paths (about 2.8x the time in the
#: compiled kernel, measured: 2.1 against 5.8 us for Eq. 84's pair). Accuracy there,
#: measured against mpmath: within 1.2e-15 relative (steepest descent: 2e-16 .. 4e-16).
_BETA_PSI_PREF = 16.0


def _psi_nodes(beta: NDArray) -> NDArray:
    """Nodes of :func:`_t_psi` for each beta: 24 for ``beta <= 8``, else ``8 ceil((beta/2 + 26)/8)``
    (32 to 64 for beta <= 64).

    Measured against mpmath for ``min(|p|, |p - 1|) >= 0.25``: the fewest nodes reaching
    ``4e-15 (1 + beta)`` relative are about ``beta/2 + 24`` (20 at beta = 4, 88 at 128);
    24 nodes are within 5.3e-16 relative up to beta = 7.9, but 5e-14 off at beta = 12; with
    these counts the rule is within 2.3e-15 for beta <= 64 (tests, at every bucket edge).
    """
    beta = np.asarray(beta)
    return np.where(beta <= 8.0, 24, 8 * np.ceil((0.5 * beta + 26.0) / 8.0)).astype(np.int64)


def _t_psi(x, X, lam, b, p, n: int):
    """Canonical form of :func:`_t_sd` (b > 0, a - b = lam, p outside [0, 1]) as one chirp integral.

    Derived here: in ``D = int_0^1 F_0(-beta (1 - s^2))/(p - s^2) ds`` put
    ``u = t sqrt(1 - s^2)`` in ``F_0``; ``D`` becomes an integral over the quarter disc
    ``s^2 + u^2 <= 1`` of ``e^{i beta u^2}/((p - s^2) sqrt(1 - s^2))``, and the s-integral is
    elementary (``s = sin phi``, ``int dphi/(p - sin^2 phi) = atan(c tan phi)/(c p)``,
    ``c = sqrt((p - 1)/p)``, real for p outside [0, 1]). With ``u = cos psi``:
    ``D = (1/(c p)) int_0^{pi/2} e^{i beta cos^2 psi} atan(c tan psi) sin psi dpsi``,
    a smooth integrand (no pole, no square-root end point), integrated by n-point
    Gauss-Legendre in psi (n from :func:`_psi_nodes`) (the weights ``atan(c tan psi) sin psi`` are real).
    Measured against mpmath with ``min(|p|, |p - 1|) >= 0.25``: within 2.3e-15 relative for
    beta <= 64 (3e-16 .. 1.3e-15 at most bucket edges; :func:`_t_sd`: 1e-16 .. 5e-16). With
    scipy's Gauss-Legendre weights it was 4e-15 (1 + beta), about 2e-14 at beta = 64: the
    weights, not the phase rounding, had set its accuracy (:mod:`rigidspin.special.gauss`).
    """
    sin_psi, cos_psi, cos2, w = _gl_psi(n)
    c = np.sqrt((p - 1.0) / p)
    beta = b * X
    # atan(c tan psi) = atan2(c sin psi, cos psi), also at psi -> pi/2
    W = w * np.arctan2(c[:, None] * sin_psi, cos_psi) * sin_psi
    # At beta = 0 the same derivation gives E(p) = (1/(c p)) int atan(c tan psi) sin psi dpsi,
    # so D - F_0 E(p) = (1/(c p)) int (e^{i beta cos^2 psi} - 1) ... - (F_0 - 1) E(p): both
    # differences are formed without cancellation (half angles; series of F_0 - 1), which
    # keeps the relative accuracy as beta -> 0.
    hh = (0.5 * beta)[:, None] * cos2
    sh, ch = np.sin(hh), np.cos(hh)
    # e^{2ih} - 1 = -2 sin^2 h + 2i sin h cos h
    R1 = -2.0 * (sh * sh * W).sum(axis=1) + 2j * (sh * ch * W).sum(axis=1)
    return x / (1j * b) * (R1 / (c * p) - _f0_minus_one(lam * X) * _e_p(p))


def _f0_minus_one(z: NDArray) -> NDArray[np.complex128]:
    """``F_0(z) - 1 = int_0^1 (e^{-i z t^2} - 1) dt``: series ``sum_{k>=1} (-iz)^k/(k! (2k+1))`` for |z| <= 1."""
    z = np.asarray(z, dtype=float)
    small = np.abs(z) <= 1.0
    out = np.empty(z.shape, dtype=complex)
    out[~small] = _Fn(z[~small], 0) - 1.0
    if np.any(small):
        iz = -1j * z[small]
        term = iz
        acc = term / 3.0
        for k in range(2, 30):
            term = term * iz / k
            acc = acc + term / (2 * k + 1)
        out[small] = acc
    return out


def _ct_rules(X, l, a, b):
    """The rules of :func:`chirp_int_j0_array` at points ``X = x^2/2`` with ``(lam, mu, rho) =
    (l, a, b)`` after the conjugation of Eq. 39 (``b >= 0``): ``p = a/b``, ``beta = b X`` and
    the masks of the steepest descent (``sd``) and the psi rule (``gl``); elsewhere the growing
    quadrature. (The compiled kernel's ``_thrusting_nb._ct_branch`` repeats these constants;
    tests/analytic/test_thrusting_nb.py checks that the two route alike.)"""
    with np.errstate(divide="ignore", invalid="ignore"):
        p = a / b
    matched = np.abs(l - a + b) <= 8 * np.finfo(float).eps * (np.abs(l) + np.abs(a) + np.abs(b))
    beta = b * X
    ok = matched & (b > 0) & ((p > 1) | (p < 0))
    mp_ = np.minimum(np.abs(p), np.abs(p - 1.0))
    psi_ok = mp_ >= 0.25
    pref = ok & psi_ok & (beta <= _BETA_PSI_PREF) & (beta * np.minimum(1.0, mp_) < 16.0)
    sd = ok & ~pref & (beta > _BETA_SD_T) & (beta * mp_ >= _POLE_MARGIN)
    gl = ok & ~sd & (beta <= _BETA_PSI) & psi_ok
    return p, beta, sd, gl


def chirp_int_j0_array(x: ArrayLike, lam: ArrayLike, mu: ArrayLike, rho: ArrayLike) -> NDArray[np.complex128]:
    """``int_0^x exp(-i lam w^2/2) J_0(w; mu, rho) dw`` with arguments broadcast.

    Fixed cost per point where ``mu - rho = lam`` (to rounding; both uses in
    Beck & Longuski Eq. 84 have it: ``mu - rho = kappa + rho = lambda``) and
    ``p = mu/rho`` is outside ``[0, 1]``: :func:`_t_sd` (6-20 nodes on each of two
    paths) for ``|rho| x^2/2 > 8`` with the pole margin ``beta min(|p|, |p - 1|) >= 8``,
    else :func:`_t_psi` (24 to 64 cosines and sines) for ``beta <= 64`` and
    ``min(|p|, |p - 1|) >= 0.25``; the psi rule also where the steepest descent would need
    its 20-node sets at ``beta <= 16`` (``_BETA_PSI_PREF``: cheaper there, 1.2e-15 relative).
    Other parameters use the growing quadrature.
    """
    x, l, a, b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, lam, mu, rho)))
    shape = x.shape
    x, l, a, b = x.ravel(), l.ravel(), a.ravel(), b.ravel()
    neg = b < 0
    # conj(T(x; lam, mu, rho)) = T(x; -lam, -mu, -rho)  (Eq. 39 applied inside)
    l, a, b = (np.where(neg, -v, v) for v in (l, a, b))
    X = 0.5 * x * x
    out = np.empty(x.shape, dtype=complex)
    p, beta, sd, gl = _ct_rules(X, l, a, b)
    if np.any(gl):
        idx = np.flatnonzero(gl)
        nodes = _psi_nodes(beta[idx])  # only where used: elsewhere beta may be too large for int64
        for n in np.unique(nodes):
            m = idx[nodes == n]
            out[m] = _t_psi(x[m], X[m], l[m], b[m], p[m], int(n))
    if np.any(sd):
        out[sd] = _t_sd(x[sd], X[sd], l[sd], b[sd], p[sd])
    slow = ~(gl | sd)
    for li, ai, bi in set(zip(l[slow].tolist(), a[slow].tolist(), b[slow].tolist(), strict=True)):
        m = slow & (l == li) & (a == ai) & (b == bi)
        out[m] = _chirp_int_j0_loop(x[m], li, ai, bi)
    out = np.where(neg, np.conj(out), out)
    return out.reshape(shape)
