"""Compiled (numba) kernel of the torque-free asymmetric body (Euler-Poinsot motion, issue 13).

The same evaluation as the numpy path of :mod:`rigidspin.analytic.torque_free` (the reference:
``_setup``, ``_prepare``, ``_evaluate``, ``_angles``, ``_euler313``, ``_attitude`` and
``final_state_batch``; tested against it to round-off in tests/analytic/test_torque_free_nb.py),
with the special functions of :mod:`rigidspin.special.elliptic` it uses (``ellipj_reduced`` through
``_jacobi``, ``_k_dd``, ``_kernel``, ``_kernel_duplication``, ``_kernel_landen``,
``_kernel_asymptotic``; ``_elliprj`` with ``_rc_ratio``) written as scalar code, and the double-double
scalars of :mod:`rigidspin.special._eft_nb`. Every formula and its derivation is in the module
docstrings of torque_free and elliptic; the comments below name the equation and the numpy function
each line follows.

* :func:`evaluate`: one body at N times. The per-case constants (``_setup`` and ``_prepare``: the
  order of the axes, the invariants in double-double, ``m``, ``mc``, ``lambda'``, ``K(m)``, the
  initial phase, ``Pi(n | m) - K``, ``M(0)``) are computed once, in scalars; then the times, in
  blocks of ``_LANES``: ``u = u0 + lambda' t`` in double-double reduced modulo ``2K``, sn, cn, dn
  of the reduced argument, ``R_J`` for the bounded part of ``Pi(n; am u)``, the angle ``phi`` in
  double-double reduced modulo 2 pi, omega and ``R_NB``. Each of these is one pass over the
  block's times (one lane each), so that the independent duplication chains of neighbouring times
  overlap in the processor and the two inner loops (the doublings of sn, cn, dn and the steps of
  ``R_J``) run 4 lanes per vector instruction; each lane's numbers are those of a loop over the
  times one by one.
* :func:`final_state_batch`: K cases at one time each; a block's lanes are its cases (the same
  passes, each lane with its own constants), so that a case gives bit for bit the row that
  :func:`evaluate` gives at the same time (tested).

Where the kernel departs from the numpy path (all at round-off; measured in the tests):

* ``R_F`` is Carlson's duplication algorithm carried in double-double (the numpy path calls
  ``scipy.special.elliprf``);
* the duplication kernel of sn, cn, dn takes its number of doublings from each time's own
  argument, and Carlson's ``R_J`` stops by his rule for each time (the numpy functions take the
  largest argument, or the slowest element, of the whole call);
* ``R_C(rho^2, 1)`` in ``R_J`` is summed as its Maclaurin series in ``v = 1 - rho^2`` where
  ``|v| <= 1/16`` (all but the first duplication steps, ``rho`` near 1), truncation below 1.4e-18.

The blocks of :func:`final_state_batch` are shared among numba's threads (``parallel=True``,
``numba.prange``; ``numba.get_num_threads()`` threads, set by ``NUMBA_NUM_THREADS`` or
``numba.set_num_threads``); every case is computed from its own inputs by the same code as on one
thread, with no reduction across cases, so the results are the same bit for bit (tested). A time
whose phase is ``2**52`` rad or more (the numpy path raises or refuses it there), or any non-finite
or invalid input (non-positive moments: the caller refuses those first), is flagged ``ok = False``
and its rows are left NaN.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..special import _eft_nb as _eft
from ..special._eft_nb import reduce_2pi as _reduce_2pi
from ..special.eft import MAX_PHASE
from ..special.elliptic import _ASYM_ZMAX, _MC_ASYM, _MC_DUP, _PI_HALF, _RJ_TOL, _U0, _rj_tail
from ._common import PARALLEL_LOCK, kernel_array

__all__ = ["evaluate", "final_state_batch"]

# the constants of rigidspin.special.elliptic: _U0 (duplication from w / 2**N <= _U0), _MC_ASYM (below: the
# k'^2 expansion about tanh/sech), _MC_DUP (at and above: duplication; below: ascending Landen steps),
# _ASYM_ZMAX (sinh clipped), _RJ_TOL (Carlson's r for R_J), pi/2 in double-double
_PI_HALF_HI, _PI_HALF_LO = _PI_HALF[0], _PI_HALF[1]
_RJ_Q = (_RJ_TOL / 4.0) ** (-1.0 / 6.0)  # Carlson 1995: Q = (r/4)^(-1/6) max |A0 - x_i| for R_J
_RF_TOL = 1e-18  # Carlson's r for R_F, as for R_J
_RF_Q = (3.0 * _RF_TOL) ** (-1.0 / 6.0)  # Carlson 1995 Eq. 2.2: Q = (3r)^(-1/6) max |A0 - x_i| for R_F
# R_C(rho^2, 1) = sum_k c_k v^k for |v| <= _RC_VMAX, v = 1 - rho^2: c_k = binom(2k, k) / (4^k (2k + 1)),
# the coefficients of asin(s)/s in s^2 (DLMF 4.24.1) and of asinh(s)/s in -s^2 (DLMF 4.38.1; checked
# against mpmath in the tests). Truncation after c_12: c_13 |v|^13 / (1 - |v|) <= 1.4e-18 at |v| = 1/16.
_RC_VMAX = 2.0**-4
_RC = (1.0, 1.0 / 6.0, 3.0 / 40.0, 5.0 / 112.0, 35.0 / 1152.0, 63.0 / 2816.0, 231.0 / 13312.0, 143.0 / 10240.0,
       6435.0 / 557056.0, 12155.0 / 1245184.0, 46189.0 / 5505024.0, 88179.0 / 12058624.0, 676039.0 / 104857600.0)

# regimes of one case
_GEN, _SEP, _STAT, _BAD = 0, 1, 2, 3

# the per-case constants (torque_free._setup / _prepare), one float64 array of _NP entries per case
_KIND = 0  # _GEN (periodic), _SEP (separatrix), _STAT (stationary rotation), _BAD (invalid input)
_IA, _IB, _IC, _PAR = 1, 2, 3, 4  # user indices of the axes a, b, c; the sign of axis c in B'
_A, _B, _C = 5, 6, 7  # moments about a, b, c
_MC, _KH, _KL = 8, 9, 10  # mc (complement of m) and K(m) in double-double (1, 0 when mc = 0)
_NL, _KP1, _KP2, _KP3 = 11, 12, 13, 14  # Landen steps for mc < _MC_DUP: their count and k_2' (at most 3)
_N, _COEF, _JC, _SN0 = 15, 16, 17, 18  # characteristic n; H (C - A) / (A C lambda'); Pi(n|m) - K; sn u0
_CSEP, _RNU, _TH0 = 19, 20, 21  # separatrix: coef sqrt(nu)/(1+nu), sqrt(nu), tanh u0
_LAMH, _LAML, _U0P = 22, 23, 24  # signed rate lambda' (double-double), initial phase u0
_HAH, _HAL, _HBH, _HBL = 25, 26, 27, 28  # H / A and H / B in double-double
_S1, _S3, _ALA, _ALB, _ALC, _GA, _GB = 29, 30, 31, 32, 33, 34, 35  # signs, amplitudes, psi factors
_WNH, _WNL, _AX, _W0 = 36, 37, 38, 41  # stationary: |omega| (double-double), its axis (3), omega0 (3)
_L = 44  # 9 entries, row-major: R0 Qp^T M(0)^T (periodic, separatrix) or R0 (stationary)
# the major-axis form of phi (torque_free's "two forms of phi"): _FORM 0 (H t / A + coef J, C < A), 1 (H t / C
# + coef Pi, Pi = F + J), 2 (H t / C + coef Pi, Pi of torque_free._pi_big_n, n < -1); the characteristic
# in the R_J of each time (n, or om = m / n for _FORM 2); Pi(n|m); H / C in double-double
_FORM, _NRJ, _OM, _PC, _HCH, _HCL = 53, 54, 55, 56, 57, 58
_NP = 59

# The double-double scalars of special._eft_nb (inline="always" there) called through one plain function
# each: numba then inlines each once instead of at every use (its IR inlining of the ~80 uses took most of
# the compile time); the machine code is the same after LLVM's own inlining.


@njit(cache=True, error_model="numpy")
def _two_sum(a, b):
    """eft.two_sum (special._eft_nb)."""
    return _eft.two_sum(a, b)


@njit(cache=True, error_model="numpy")
def _two_prod(a, b):
    """eft.two_prod (special._eft_nb)."""
    return _eft.two_prod(a, b)


@njit(cache=True, error_model="numpy")
def _dd_add(ah, al, bh, bl):
    """eft.dd_add (special._eft_nb)."""
    return _eft.dd_add(ah, al, bh, bl)


@njit(cache=True, error_model="numpy")
def _dd_mul(ah, al, bh, bl):
    """eft.dd_mul (special._eft_nb)."""
    return _eft.dd_mul(ah, al, bh, bl)


@njit(cache=True, error_model="numpy")
def _dd_div(ah, al, bh, bl):
    """eft.dd_div (special._eft_nb)."""
    return _eft.dd_div(ah, al, bh, bl)


@njit(cache=True, error_model="numpy")
def _dd_sqrt(ah, al):
    """eft.dd_sqrt (special._eft_nb)."""
    return _eft.dd_sqrt(ah, al)


# ---------------------------------------------------------------------------
# special functions (scalar forms of rigidspin.special.elliptic)
# ---------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def _k_dd(mc, mc_lo):
    """elliptic._k_dd for one mc + mc_lo in (0, 1]: K = pi / (2 M(1, k')) (DLMF 19.8.5), AGM in double-double."""
    # elliptic._agm_iterations: steps for the relative gap 1e-9, then two more (1e-19, 1e-39)
    a, b = 1.0, math.sqrt(mc)
    steps = 2
    while (a - b) > 1e-9 * a:
        a, b = 0.5 * (a + b), math.sqrt(a * b)
        steps += 1
    bh, bl = _dd_sqrt(mc, mc_lo)
    ah, al = 1.0, 0.0
    for _ in range(steps):
        sh, sl = _dd_add(ah, al, bh, bl)
        ph, pl = _dd_mul(ah, al, bh, bl)
        bh, bl = _dd_sqrt(ph, pl)
        ah, al = 0.5 * sh, 0.5 * sl
    return _dd_div(_PI_HALF_HI, _PI_HALF_LO, ah, al)


@njit(cache=True, error_model="numpy")
def _elliprf(x, y, z):
    """Carlson's R_F(x, y, z) for x, y, z >= 0, at most one 0 (Carlson 1995, Sec. 2, Eqs. 2.2-2.7).

    Duplication until Carlson's stopping rule ``4^-m Q < |A_m|`` holds, then his fifth-order series. The
    duplication (x, y, z, lambda_m, A_m) is carried in double-double: in double its rounding reached
    5e-16 relative against mpmath, and the initial phase u0 = F four to five ulps of the numpy path's
    (scipy.special.elliprf, 4.3e-16); in double-double 1.1e-16 (the tests hold it to 2.5e-16).
    """
    # A_0 = (x + y + z) / 3 (Carlson 1995 Eq. 2.2)
    sh, sl = _two_sum(x, y)
    sh, sl = _dd_add(sh, sl, z, 0.0)
    Ah, Al = _dd_div(sh, sl, 3.0, 0.0)
    A0 = Ah
    Q = _RF_Q * max(abs(A0 - x), abs(A0 - y), abs(A0 - z))
    xh, xl, yh, yl, zh, zl = x, 0.0, y, 0.0, z, 0.0
    fac = 1.0  # 4^-m
    for _ in range(200):  # 200 steps shrink Q by 4**-200
        if not fac * Q >= abs(Ah):
            break
        sxh, sxl = _dd_sqrt(xh, xl)
        syh, syl = _dd_sqrt(yh, yl)
        szh, szl = _dd_sqrt(zh, zl)
        # lambda = sqrt(x) sqrt(y) + sqrt(x) sqrt(z) + sqrt(y) sqrt(z) (Carlson 1995 Eq. 2.3)
        p1h, p1l = _dd_mul(sxh, sxl, syh, syl)
        p2h, p2l = _dd_mul(sxh, sxl, szh, szl)
        p3h, p3l = _dd_mul(syh, syl, szh, szl)
        lh, ll = _dd_add(p1h, p1l, p2h, p2l)
        lh, ll = _dd_add(lh, ll, p3h, p3l)
        # x_{m+1} = (x_m + lambda_m) / 4, likewise y, z, A (Eq. 2.4; the quarter is exact)
        xh, xl = _dd_add(xh, xl, lh, ll)
        yh, yl = _dd_add(yh, yl, lh, ll)
        zh, zl = _dd_add(zh, zl, lh, ll)
        Ah, Al = _dd_add(Ah, Al, lh, ll)
        xh, xl, yh, yl, zh, zl, Ah, Al = (0.25 * xh, 0.25 * xl, 0.25 * yh, 0.25 * yl, 0.25 * zh, 0.25 * zl,
                                          0.25 * Ah, 0.25 * Al)
        fac *= 0.25
    # X = (A_0 - x_0) / (4^m A_m), Y likewise, Z = -(X + Y) (Eq. 2.5); tiny, so double suffices
    X = fac * (A0 - x) / Ah
    Y = fac * (A0 - y) / Ah
    Z = -(X + Y)
    E2 = X * Y - Z * Z
    E3 = X * Y * Z
    # Carlson 1995 Eq. 2.7 (DLMF 19.36.1): R_F = A_m^(-1/2) (1 + d), d = -E2/10 + E3/14 + E2^2/24 - 3 E2 E3/44
    d = -E2 / 10.0 + E3 / 14.0 + E2 * E2 / 24.0 - 3.0 * E2 * E3 / 44.0
    qh, ql = _dd_sqrt(Ah, Al)
    oh, ol = _two_sum(1.0, d)
    return _dd_div(oh, ol, qh, ql)[0]


@njit(cache=True, error_model="numpy")
def _rc_series(v):
    """R_C(rho^2, 1) for |v| <= 1/16, v = 1 - rho^2: sum_{k <= 12} c_k v^k (asin(s)/s = asinh(i s)/(i s),
    DLMF 4.24.1, 4.38.1; Horner)."""
    return _RC[0] + v * (_RC[1] + v * (_RC[2] + v * (_RC[3] + v * (_RC[4] + v * (_RC[5] + v * (_RC[6] + v * (
        _RC[7] + v * (_RC[8] + v * (_RC[9] + v * (_RC[10] + v * (_RC[11] + v * _RC[12])))))))))))


@njit(cache=True, error_model="numpy")
def _rc_closed(rho):
    """R_C(rho^2, 1) for rho > 0 (elliptic._rc_ratio, DLMF 19.2.18-19): acos(rho)/sqrt(1 - rho^2),
    acosh(rho)/sqrt(rho^2 - 1), 1 - rho^2 and rho^2 - 1 formed as (1 - rho)(1 + rho) (exact in 1 - rho)."""
    if rho < 1.0:
        return math.acos(rho) / math.sqrt((1.0 - rho) * (1.0 + rho))  # DLMF 19.2.18
    return math.acosh(rho) / math.sqrt((rho - 1.0) * (rho + 1.0))  # DLMF 19.2.19


@njit(cache=True, error_model="numpy")
def _rc_ratio(rho):
    """elliptic._rc_ratio: R_C(rho^2, 1), rho > 0, by its series where |1 - rho^2| <= 1/16 (1 at rho = 1)."""
    v = (1.0 - rho) * (1.0 + rho)
    return _rc_series(v) if abs(v) <= _RC_VMAX else _rc_closed(rho)


@njit(cache=True, error_model="numpy")
def _pi_big_n(sn, c2, d2, n, om, rj):
    """torque_free._pi_big_n: Pi(n; phi | m) for n < -1 without cancellation (DLMF 19.7.9 in Carlson's form),
    sn R_C(c2 d2, p p') - (om/3) sn^3 R_J(c2, d2, 1, p'), p = 1 - n sn^2, p' = 1 - om sn^2, om = m / n; ``rj`` is
    that R_J; R_C(x, y) = R_C(x/y, 1) / sqrt(y) (DLMF 19.2.17)."""
    y = (1.0 - n * sn * sn) * (1.0 - om * sn * sn)
    return sn * _rc_ratio(math.sqrt(c2 * d2 / y)) / math.sqrt(y) - om / 3.0 * sn**3 * rj


@njit(cache=True, error_model="numpy")
def _addition_term(s1, s2, d2, s3, c3, n, m):
    """torque_free._addition_term: Pi(n; am u) + Pi(n; am v) - Pi(n; am (u + v)) = -n S R_C(X, G) (n <= 0) from
    s1 = sn u, s2 = sn v, d2 = dn v, s3 = sn(u + v), c3 = cn(u + v) (derived from DLMF 19.26.9)."""
    a = -n
    q1, q2, q3 = s1 * s1, s2 * s2, s3 * s3
    X = 1.0 + a * (q1 * (1.0 - m * q2 * q3) + q2 + q3) + a * a * (q1 * q2 * c3 * c3 + q1 * q3 * d2 * d2 + q2 * q3)
    G = (1.0 + a * q1) * (1.0 + a * q2) * (1.0 + a * q3)
    return -n * (s1 * s2 * s3) * _rc_ratio(math.sqrt(min(X, G) / G)) / math.sqrt(G)


@njit(cache=True, error_model="numpy")
def _rj_start(x, y, z, p):
    """A_0 and Q of Carlson's R_J (Carlson 1995, Sec. 2; elliptic._elliprj): Q = (r/4)^(-1/6) max |A_0 - x_i|."""
    A0 = (x + y + z + 2.0 * p) / 5.0
    return A0, _RJ_Q * max(abs(A0 - x), abs(A0 - y), abs(A0 - z), abs(A0 - p))


@njit(cache=True, error_model="numpy")
def _rj_step(x, y, z, p, A, S, fac):
    """One duplication step of elliptic._elliprj (``fac`` = 4^-m): the new x, y, z, p, A, S, fac."""
    sx, sy, sz, sp = math.sqrt(x), math.sqrt(y), math.sqrt(z), math.sqrt(p)
    lam = sx * sy + sx * sz + sy * sz
    # Carlson 1995 Eq. 2.19-2.20: alpha_m = p (sqrt x + sqrt y + sqrt z) + sqrt(x y z),
    # beta_m = sqrt(p) (p + lambda), both positive; R_C(alpha^2, beta^2) = R_C((alpha/beta)^2, 1) / beta
    # (homogeneity, DLMF 19.2.17)
    alpha = p * (sx + sy + sz) + sx * sy * sz
    beta = sp * (p + lam)
    S += fac * _rc_ratio(alpha / beta) / beta
    return (0.25 * (x + lam), 0.25 * (y + lam), 0.25 * (z + lam), 0.25 * (p + lam), 0.25 * (A + lam), S,
            fac * 0.25)


#: R_J from the last duplication step: elliptic._rj_tail itself, compiled (one source for both engines)
_rj_end = njit(cache=True, error_model="numpy")(_rj_tail)


@njit(cache=True, error_model="numpy")
def _elliprj(x, y, z, p):
    """elliptic._elliprj for one point: Carlson's R_J(x, y, z, p), x, y, z >= 0 (at most one 0), p > 0
    (Carlson 1995, Sec. 2), the duplication steps stopped by his rule ``4^-m Q < |A_m|`` for this point."""
    A0, Q = _rj_start(x, y, z, p)
    x0, y0, z0 = x, y, z
    A, S, fac = A0, 0.0, 1.0
    for _ in range(200):  # 200 steps shrink Q by 4**-200
        if not fac * Q >= abs(A):
            break
        x, y, z, p, A, S, fac = _rj_step(x, y, z, p, A, S, fac)
    return _rj_end(x0, y0, z0, A0, A, S, fac)


@njit(cache=True, error_model="numpy")
def _dup_doublings(w):
    """elliptic._kernel_duplication's N = ceil(log2(w / 2**-6)) (0 for w <= 2**-6), for this w alone."""
    return max(0, math.ceil(math.log2(w / _U0))) if w > 0.0 else 0


@njit(cache=True, error_model="numpy")
def _dup_start(w, N, m):
    """sn, cn, dn of w / 2**N <= 2**-6 by their Maclaurin series (DLMF 22.10.1-3, continued to u^9 / u^8;
    elliptic._kernel_duplication)."""
    u = w * 2.0**-N  # exact
    x = u * u
    s = u * (1.0 - x * ((1.0 + m) / 6.0 - x * ((1.0 + m * (14.0 + m)) / 120.0 - x * (
        (1.0 + m * (135.0 + m * (135.0 + m))) / 5040.0
        - x * (1.0 + m * (1228.0 + m * (5478.0 + m * (1228.0 + m)))) / 362880.0))))
    c8 = (1.0 + m * (408.0 + m * (912.0 + 64.0 * m))) / 20160.0
    bc = 0.5 * x * (1.0 - x * ((1.0 + 4.0 * m) / 12.0 - x * ((1.0 + m * (44.0 + 16.0 * m)) / 360.0 - x * c8)))
    d8 = (64.0 + m * (912.0 + m * (408.0 + m))) / 20160.0
    bd = 0.5 * m * x * (1.0 - x * ((4.0 + m) / 12.0 - x * ((16.0 + m * (44.0 + m)) / 360.0 - x * d8)))
    return s, 1.0 - bc, 1.0 - bd


@njit(cache=True, error_model="numpy")
def _dup_step(s, c, d, m, mc):
    """sn, cn, dn of 2u from those of u (elliptic._kernel_duplication: DLMF 22.8.2-4, every term a sum of
    positive quantities, the complements 1 - cn, 1 - dn while cn, dn > 1/2)."""
    s2 = s * s
    c2 = c * c
    c4 = c2 * c2
    mcs4 = mc * s2 * s2
    D = c2 * (1.0 + s2) + mcs4  # = 1 - m s^4
    rD = 1.0 / D
    bc = 2.0 * s2 * (d * d) * rD  # 1 - cn 2u
    bd = 2.0 * m * s2 * c2 * rD  # 1 - dn 2u
    c_new = 1.0 - bc if bc <= 0.5 else (c4 - mcs4) * rD
    d_new = 1.0 - bd if bd <= 0.5 else (c4 + mc * s2 * (1.0 + c2)) * rD
    return 2.0 * s * c * d * rD, c_new, d_new  # DLMF 22.8.2


@njit(cache=True, error_model="numpy")
def _kernel_asymptotic(w, mc):
    """elliptic._kernel_asymptotic: sn, cn, dn for mc < 2**-54, |w| <= K/2 (DLMF 22.10.4-6, k'^2 = mc)."""
    z = abs(w)
    t = math.tanh(z)
    e = math.exp(-z)
    sech = 2.0 * e / (1.0 + e * e)
    zc = min(z, _ASYM_ZMAX)
    sh = math.sinh(zc)
    q = 0.25 * mc
    s = t + q * (t - zc * sech * sech)  # DLMF 22.10.4
    c = sech - q * t * (sh - zc * sech)  # DLMF 22.10.5
    d = sech + q * t * (sh + zc * sech)  # DLMF 22.10.6
    sg = 1.0 if w > 0.0 else (-1.0 if w < 0.0 else 0.0)  # np.sign
    return sg * s, c, d


@njit(cache=True, error_model="numpy")
def _kernel_landen(w, wlo, mc, nl, kp1, kp2, kp3):
    """elliptic._kernel_landen for one point: ``nl`` ascending Landen steps (DLMF 22.7.4-6) with the
    k_2' of the case (``kp1..kp3``, from :func:`_landen_moduli`), the k'^2 expansion, and back."""
    hi, lo = w, wlo
    mcj = mc
    for j in range(nl):
        kp = kp1 if j == 0 else (kp2 if j == 1 else kp3)
        t = hi * kp / (1.0 + kp)  # w - w / (1 + k_2'), small beside w
        h2, e2 = _two_sum(hi, -t)
        hi, lo = h2, e2 + lo / (1.0 + kp)
        mcj = kp * kp
    s, c, d = _kernel_asymptotic(hi, mcj)
    # the low part: one Taylor step, DLMF 22.13.1-3 (sn' = cn dn, cn' = -sn dn, dn' = -m sn cn)
    s, c, d = s + c * d * lo, c - s * d * lo, d - (1.0 - mcj) * s * c * lo
    for j in range(nl - 1, -1, -1):
        kp = kp1 if j == 0 else (kp2 if j == 1 else kp3)
        k2 = 1.0 - kp * kp
        rd = 1.0 / d
        d2 = d * d
        s, c, d = ((1.0 + kp) * s * c * rd,  # DLMF 22.7.4
                   (1.0 + kp) / k2 * (d2 - kp) * rd,  # DLMF 22.7.5
                   (1.0 - kp) / k2 * (d2 + kp) * rd)  # DLMF 22.7.6
    return s, c, d


@njit(cache=True, error_model="numpy")
def _landen_moduli(mc):
    """The k_2' = mc / (1 + k)^2 of elliptic._kernel_landen's steps for one mc (each step: mc -> k_2'^2),
    taken while mc >= 2**-54: at most 3 for mc < 0.05."""
    kps = [0.0, 0.0, 0.0]
    nl = 0
    mcj = mc
    while mcj >= _MC_ASYM and nl < 3:
        kp = mcj / (1.0 + math.sqrt(1.0 - mcj)) ** 2
        kps[nl] = kp
        mcj = kp * kp
        nl += 1
    return nl, kps[0], kps[1], kps[2]


# ---------------------------------------------------------------------------
# one case: constants (torque_free._setup, _prepare) and one time (_evaluate, _attitude)
# ---------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def _dd_sq_term(I1, dh, dl, w):
    """``I1 (I_j - I_k) w^2`` in double-double as torque_free._setup forms it: dd_mul(dd_mul(I1, d), w w)."""
    ph, pl = _dd_mul(I1, 0.0, dh, dl)
    qh, ql = _two_prod(w, w)
    return _dd_mul(ph, pl, qh, ql)


@njit(cache=True, error_model="numpy")
def _angles(A, B, C, s1, ga, gb, wa, wb, wc, cn, sn):
    """torque_free._angles: cos, sin of theta and sin, cos of psi (L&L Eqs. 37.12-37.13)."""
    hx, hy, hz = A * wa, B * wb, C * wc
    ht = math.hypot(hx, hy)
    r = math.hypot(ht, hz)
    if not r > 0.0:
        r = 1.0
    # (sin psi, cos psi) ~ (A w_a, B w_b) ~ (s1 sqrt(A/|C-A|) cn, sqrt(B/|C-B|) sn) (L&L 37.13)
    x = s1 * ga * cn
    y = gb * sn
    q = math.hypot(x, y)
    if not q > 0.0:
        q = 1.0
    return hz / r, ht / r, x / q, y / q  # cos theta = h_c / H (L&L 37.12)


@njit(cache=True, error_model="numpy")
def _euler313(cph, sph, cth, sth, cps, sps):
    """torque_free._euler313: ``Rz(phi) Rx(theta) Rz(psi)`` (body B' to invariable frame), row-major 9-tuple."""
    # Rx(theta) Rz(psi) = [[cps, -sps, 0], [cth sps, cth cps, -sth], [sth sps, sth cps, cth]]: rows r1, r2, r3;
    # M = [cph r1 - sph r2; sph r1 + cph r2; r3]
    q0, q1, q2 = cth * sps, cth * cps, -sth  # r2
    return (cph * cps - sph * q0, cph * -sps - sph * q1, cph * 0.0 - sph * q2,
            sph * cps + cph * q0, sph * -sps + cph * q1, sph * 0.0 + cph * q2,
            sth * sps, sth * cps, cth)


@njit(cache=True, error_model="numpy")
def _setup(I, w, R0, P):
    """torque_free._setup and _prepare for one case: its constants into P (_NP entries).

    ``I`` (3,) moments in any order, ``w`` (3,) initial rate, ``R0`` (3, 3); a non-finite input or a
    non-positive moment gives ``P[_KIND] = _BAD`` (refused by the caller; NaN rows here).
    """
    finite = True
    for k in range(3):
        finite &= math.isfinite(I[k]) and I[k] > 0.0 and math.isfinite(w[k])
        for j in range(3):
            finite &= math.isfinite(R0[k, j])
    if not finite:  # neutral constants: the lane passes run through, _finish writes NaN
        P[:] = 0.0
        P[_KIND], P[_MC], P[_KH] = _BAD, 1.0, 1.0
        return
    # stable argsort of the moments (np.argsort kind="stable"): lo, mid, hi
    o0, o1, o2 = 0, 1, 2
    if I[o1] < I[o0]:
        o0, o1 = o1, o0
    if I[o2] < I[o1]:
        o1, o2 = o2, o1
        if I[o1] < I[o0]:
            o0, o1 = o1, o0
    Ilo, Imid, Ihi = I[o0], I[o1], I[o2]
    # S = H^2 - 2 T I_mid = I_hi (I_hi - I_mid) w_hi^2 - I_lo (I_mid - I_lo) w_lo^2 (double-double)
    dh, dl = _two_sum(Ihi, -Imid)
    th_, tl_ = _dd_sq_term(Ihi, dh, dl, w[o2])
    dh, dl = _two_sum(Imid, -Ilo)
    sh_, sl_ = _dd_sq_term(Ilo, dh, dl, w[o0])
    circ_hi = _dd_add(th_, tl_, -sh_, -sl_)[0] >= 0.0  # S = 0: separatrix, written with c = major axis
    ia = o0 if circ_hi else o2
    ib = o1
    ic = o2 if circ_hi else o0
    even = ((ib - ia) % 3 == 1) and ((ic - ib) % 3 == 1)
    par = 1.0 if even else -1.0  # B' = (e_a, e_b, par e_c) is right-handed
    A, B, C = I[ia], I[ib], I[ic]
    wa, wb, wc = w[ia], w[ib], par * w[ic]

    # stationary rotation: omega an eigenvector of the inertia, (I_j - I_k) w_j w_k = 0 for all pairs
    stat = True
    for j, k in ((0, 1), (1, 2), (0, 2)):
        stat &= (I[j] == I[k]) or (w[j] == 0.0) or (w[k] == 0.0)

    dcah, dcal = _two_sum(C, -A)
    dcbh, dcbl = _two_sum(C, -B)
    dbah, dbal = _two_sum(B, -A)
    t1h, t1l = _dd_sq_term(A, dcah, dcal, wa)
    t2h, t2l = _dd_sq_term(B, dcbh, dcbl, wb)
    Qh, Ql = _dd_add(t1h, t1l, t2h, t2l)  # 2TC - H^2
    t1h, t1l = _dd_sq_term(B, dbah, dbal, wb)
    t2h, t2l = _dd_sq_term(C, dcah, dcal, wc)
    Ph, Pl = _dd_add(t1h, t1l, t2h, t2l)  # H^2 - 2TA
    t1h, t1l = _dd_sq_term(C, dcbh, dcbl, wc)
    t2h, t2l = _dd_sq_term(A, dbah, dbal, wa)
    Sh, Sl = _dd_add(t1h, t1l, -t2h, -t2l)  # H^2 - 2TB
    sep = (Sh == 0.0) and not stat
    gen = not stat and not sep
    # neutral values where a formula does not apply (torque_free._setup)
    if stat:
        cbPh, cbPl = 1.0, 0.0
    else:
        cbPh, cbPl = _dd_mul(dcbh, dcbl, Ph, Pl)
    mc = 1.0
    mc_lo = 0.0
    if gen:
        # mc = (C - A) S / ((C - B) P)  (derived from L&L 37.9, torque_free._setup), and its low part for
        # the K of the reduction modulo 2K (torque_free._setup: mc_lo)
        nh, nl_ = _dd_mul(dcah, dcal, Sh, Sl)
        mch, mcl = _dd_div(nh, nl_, cbPh, cbPl)
        mc = min(max(mch, 0.0), 1.0)
        mc_lo = mcl if 0.0 < mch < 1.0 else 0.0
    elif sep:
        mc = 0.0
    # m = (B - A) Q / ((C - B) P)  (L&L Eq. 37.9)
    m = 0.0
    if not stat:
        nh, nl_ = _dd_mul(dbah, dbal, Qh, Ql)
        m = min(max(_dd_div(nh, nl_, cbPh, cbPl)[0], 0.0), 1.0)
    # lambda^2 = (C - B) P / (A B C)  (L&L Eq. 37.10)
    ABh, ABl = _dd_mul(A, 0.0, B, 0.0)
    ABCh, ABCl = _dd_mul(ABh, ABl, C, 0.0)
    qh, ql = _dd_div(cbPh, cbPl, ABCh, ABCl)
    lamh, laml = _dd_sqrt(qh, ql)
    # H^2 = sum (I w)^2, in double-double from error-free products
    Awh, Awl = _two_prod(A, wa)
    Bwh, Bwl = _two_prod(B, wb)
    Cwh, Cwl = _two_prod(C, wc)
    aah, aal = _dd_mul(Awh, Awl, Awh, Awl)
    bbh, bbl = _dd_mul(Bwh, Bwl, Bwh, Bwl)
    cch, ccl = _dd_mul(Cwh, Cwl, Cwh, Cwl)
    H2h, H2l = _dd_add(aah, aal, bbh, bbl)
    H2h, H2l = _dd_add(H2h, H2l, cch, ccl)
    Hh, Hl = _dd_sqrt(H2h, H2l)
    H = Hh
    # amplitudes (L&L Eq. 37.10, any ordering: ratios of same-sign factors)
    sA = 1.0 if stat else dcah * A
    sB = 1.0 if stat else dcbh * B
    sC = 1.0 if stat else dcah * C
    al_a = math.sqrt(max(Qh / sA, 0.0))
    al_b = math.sqrt(max(Qh / sB, 0.0))
    al_c = math.sqrt(max(Ph / sC, 0.0))
    # amplitude-free phase: (cn0, sn0) ~ (w_a sqrt(A |C-A|), w_b sqrt(B |C-B|))
    x0 = wa * math.sqrt(abs(sA))
    y0 = wb * math.sqrt(abs(sB))
    r0 = math.hypot(x0, y0)
    pure_c = r0 == 0.0  # pure spin about c (Q = 0)
    r0s = 1.0 if pure_c else r0
    # separatrix: independent signs s1 = sign(w_a), s3 = sign(w_c) (torque_free._setup, Leroy's correction)
    s1 = (-1.0 if wa < 0.0 else 1.0) if sep else 1.0
    s3 = -1.0 if wc < 0.0 else 1.0
    cn0 = 1.0 if pure_c else s1 * x0 / r0s
    sn0 = 0.0 if pure_c else y0 / r0s
    sgn_cb = -1.0 if dcbh < 0.0 else 1.0
    sl = s1 * s3 * sgn_cb
    # lambda' = s1 s3 sign(C - B) lambda from A w_a' = (B - C) w_b w_c with cn' = -sn dn (derived)
    lamph, lampl = sl * lamh, sl * laml
    # characteristic n = -C (B - A) / (A (C - B)) <= 0 of phi (derived from L&L Eq. 37.14)
    n = 0.0 if stat else -C * dbah / (A * dcbh)

    Kh, Kl = 1.0, 0.0
    nl, kp1, kp2, kp3 = 0, 0.0, 0.0, 0.0
    Jc = 0.0
    u0 = 0.0
    form, om, Pc = 0, 0.0, 0.0
    if gen:
        # complete integrals (periodic regime): K(m) from mc in double-double (elliptic._k_dd)
        if mc > 0.0:
            Kh, Kl = _k_dd(mc, mc_lo)
        if mc < _MC_DUP:
            nl, kp1, kp2, kp3 = _landen_moduli(mc)
        # Pi(n | m) - K = (n/3) R_J(0, mc, 1, 1 - n) (DLMF 19.25.2); initial phase u0 (DLMF 19.25.5)
        dn0 = math.sqrt(mc + m * cn0 * cn0)  # dn^2 = mc + m cn^2
        c2, d2 = cn0 * cn0, dn0 * dn0
        Fr = sn0 * _elliprf(c2, d2, 1.0)
        Jc = n / 3.0 * _elliprj(0.0, mc, 1.0, 1.0 - n)
        back = cn0 < 0.0
        sgs = math.copysign(1.0, sn0)
        # F(pi - phi) = 2K - F(phi)
        u0 = sgs * 2.0 * Kh - Fr if back else Fr
        if C > A:  # major regime: Pi(n | m) itself (torque_free._setup)
            if n < -1.0:
                form = 2
                om = m / n
                Pc = 0.5 * math.pi / math.sqrt((1.0 - n) * (1.0 - om)) - om / 3.0 * _elliprj(0.0, mc, 1.0, 1.0 - om)
            else:
                form = 1
                Pc = Kh + Jc
    elif sep:
        # separatrix: sn = tanh, cn = dn = sech, u0 = asinh(sinh u0) with sinh = tanh/sech
        u0 = math.asinh(sn0 / abs(cn0))
    # phi rate constants: H / C (periodic), H / B (separatrix) in double-double
    HAh, HAl = _dd_div(Hh, Hl, A, 0.0)
    HBh, HBl = _dd_div(Hh, Hl, B, 0.0)
    HCh, HCl = _dd_div(Hh, Hl, C, 0.0)
    lamp_safe = 1.0 if stat else lamph
    coef = H * dcah / (A * C * lamp_safe)  # H (C - A) / (A C lambda')
    nu = -n
    # separatrix: coef sqrt(nu) / (1 + nu) = H (C - B) sqrt(nu) / (B C lambda')
    coef_sep = H * dcbh * math.sqrt(max(nu, 0.0)) / (B * C * lamp_safe)
    # stationary: |omega| in double-double and its axis (user frame)
    p0h, p0l = _two_prod(w[0], w[0])
    p1h, p1l = _two_prod(w[1], w[1])
    p2h, p2l = _two_prod(w[2], w[2])
    wnh, wnl = _dd_add(p0h, p0l, p1h, p1l)
    wnh, wnl = _dd_add(wnh, wnl, p2h, p2l)
    wnh, wnl = _dd_sqrt(wnh, wnl)
    wsafe = wnh if wnh > 0.0 else 1.0
    # amplitude-free factors of psi (L&L Eq. 37.13)
    ga = math.sqrt(abs(A / (1.0 if stat else dcah)))
    gb = math.sqrt(abs(B / (1.0 if stat else dcbh)))

    P[_KIND] = _STAT if stat else (_SEP if sep else _GEN)
    P[_IA], P[_IB], P[_IC], P[_PAR] = ia, ib, ic, par
    P[_A], P[_B], P[_C] = A, B, C
    P[_MC], P[_KH], P[_KL] = mc, Kh, Kl
    P[_NL], P[_KP1], P[_KP2], P[_KP3] = nl, kp1, kp2, kp3
    P[_N], P[_COEF], P[_JC], P[_SN0] = n, coef, Jc, sn0
    P[_CSEP], P[_RNU], P[_TH0] = coef_sep, math.sqrt(max(nu, 0.0)), math.tanh(u0)
    P[_LAMH], P[_LAML], P[_U0P] = lamph, lampl, u0
    P[_HAH], P[_HAL], P[_HBH], P[_HBL] = HAh, HAl, HBh, HBl
    P[_S1], P[_S3], P[_ALA], P[_ALB], P[_ALC], P[_GA], P[_GB] = s1, s3, al_a, al_b, al_c, ga, gb
    P[_WNH], P[_WNL] = wnh, wnl
    P[_FORM], P[_NRJ], P[_OM], P[_PC], P[_HCH], P[_HCL] = form, (om if form == 2 else n), om, Pc, HCh, HCl
    for k in range(3):
        P[_AX + k] = w[k] / wsafe
        P[_W0 + k] = w[k]
    if stat:
        for i in range(3):
            for j in range(3):
                P[_L + 3 * i + j] = R0[i, j]
        return
    # M(0) from the initial state (phi = 0; torque_free._prepare), L = R0 Qp^T M(0)^T (_attitude);
    # R0 Qp^T takes the columns ia, ib and par ic of R0 (exact)
    cth, sth, sps, cps = _angles(A, B, C, s1, ga, gb, wa, wb, wc, cn0, sn0)
    M0 = _euler313(1.0, 0.0, cth, sth, cps, sps)
    for i in range(3):
        g0, g1, g2 = R0[i, ia], R0[i, ib], par * R0[i, ic]
        for j in range(3):
            P[_L + 3 * i + j] = g0 * M0[3 * j] + g1 * M0[3 * j + 1] + g2 * M0[3 * j + 2]


# ---------------------------------------------------------------------------
# the times: lanes (torque_free._evaluate and _attitude, one column of W per time)
# ---------------------------------------------------------------------------
# A block of up to _LANES times is evaluated pass by pass (phase and reduction; sn, cn, dn; R_J; angle and
# attitude), the lanes of each pass one after another: the same operations for each time as in a loop over
# the times, but the serial chains of the duplication steps of neighbouring times are independent and
# overlap, and the doublings and R_J steps are vectorised (issue 13's body, 1000 times, shared 2-core
# machine: 0.40 ms one time after another, 0.26 ms in lanes). Lane r of a block uses the constants
# P[r * rs] (rs = 0: one body, rs = 1: one case per lane).

#: Times (or cases) per block of lanes.
_LANES = 64

# rows of the lane work array W (_NW, _LANES)
_WUH, _WUL, _WJ, _WSG, _WCMP, _WW, _WWL, _WND = 0, 1, 2, 3, 4, 5, 6, 7  # u; u = 2K j + r; sign r; K - |r|; w; N
_WMC, _WS, _WC, _WD = 8, 9, 10, 11  # mc of the lane; sn, cn, dn (of w, then of r)
_WX, _WY, _WZ, _WP, _WA, _WSUM, _WFAC = 12, 13, 14, 15, 16, 17, 18  # R_J duplication state
_WX0, _WY0, _WZ0, _WA0, _WQ = 19, 20, 21, 22, 23  # R_J start values and Q
_WRHO, _WBETA, _WEX, _WRJ = 24, 25, 26, 27  # this step's alpha/beta and beta, 1 where R_C is the closed form; R_J
_WUR = 28  # the reduced argument u_r = r (rounded; F(am u_r) = u_r)
# Delta = lambda' t = 2K j_d + d_r reduced on its own (torque_free._evaluate): sn, cn, dn of d_r, j_d, d_r
_WDS, _WDC, _WDD, _WDJ, _WDR = 29, 30, 31, 32, 33
_NW = 34


@njit(cache=True, error_model="numpy")
def _lanes_reduce(P, rs, t, o, nl, W, u0):
    """u = u0 + lambda' t (L&L 37.10; ``u0`` False: Delta = lambda' t) of each lane in double-double, reduced
    modulo 2K (elliptic._jacobi): u = 2K j + r, |r| <= K, and the kernel's argument w = |r| or K - |r|."""
    for r in range(nl):
        row = r * rs
        W[_WUH, r], W[_WUL, r], W[_WJ, r], W[_WSG, r] = 0.0, 0.0, 0.0, 1.0
        W[_WCMP, r], W[_WW, r], W[_WWL, r], W[_WND, r] = 0.0, 0.0, 0.0, 0.0
        W[_WUR, r] = 0.0
        W[_WMC, r] = P[row, _MC]
        kind = P[row, _KIND]
        if kind == _BAD or kind == _STAT:
            continue
        lth, ltl = _dd_mul(P[row, _LAMH], P[row, _LAML], t[o + r], 0.0)
        uh, ul = _dd_add(P[row, _U0P] if u0 else 0.0, 0.0, lth, ltl)
        W[_WUH, r], W[_WUL, r] = uh, ul
        if kind != _GEN or not abs(uh) < MAX_PHASE:  # separatrix; refused (the numpy path evaluates u = 0)
            continue
        mc, Kh, Kl = P[row, _MC], P[row, _KH], P[row, _KL]
        zero = mc == 0.0  # no reduction (K infinite); Kh = 1, Kl = 0 there
        n = 0.0 if zero else np.rint(uh / (2.0 * Kh))
        # u - 2K n in double-double (two_prod exact; uh - p exact by Sterbenz)
        p, e = _two_prod(n, 2.0 * Kh)
        s1, e1 = _two_sum(uh - p, ul)
        rh, rl = _two_sum(s1, (e1 - e) - n * (2.0 * Kl))
        sg = -1.0 if rh < 0.0 else 1.0
        ah, al = sg * rh, sg * rl
        if ah > 0.5 * Kh and not zero:
            W[_WCMP, r] = 1.0
            ah, al = _dd_add(Kh, Kl, -ah, -al)  # K - |r|
        W[_WJ, r], W[_WSG, r], W[_WW, r], W[_WWL, r] = n, sg, ah, al
        W[_WUR, r] = rh + rl
        if mc >= _MC_DUP:
            W[_WND, r] = _dup_doublings(ah)


@njit(cache=True, error_model="numpy")
def _lanes_dup_step(k, nl, W):
    """Doubling k of :func:`_dup_step` for every lane with more than k doublings (the others keep their
    values); one loop without calls or branches, vectorised by the compiler (see :func:`_lanes_rj_step`)."""
    for r in range(nl):
        mc = W[_WMC, r]  # (one load a line: unpacking a tuple of loads stops the vectorisation)
        s = W[_WS, r]
        c = W[_WC, r]
        d = W[_WD, r]
        s2, c2, d2 = _dup_step(s, c, d, 1.0 - mc, mc)
        act = k < W[_WND, r]
        W[_WS, r] = s2 if act else s
        W[_WC, r] = c2 if act else c
        W[_WD, r] = d2 if act else d


@njit(cache=True, error_model="numpy")
def _lanes_sncndn(P, rs, nl, W):
    """sn, cn, dn of each lane's reduced argument r with relative accuracy (elliptic._jacobi, _kernel):
    the kernel on w in [0, K/2] (duplication for mc >= 0.05, each lane with its own number of doublings;
    Landen steps below), DLMF Table 22.4.3 for w = K - |r|; (0, 1, 1) for the lanes that are not periodic."""
    nmax = 0
    for r in range(nl):
        N = int(W[_WND, r])
        W[_WS, r], W[_WC, r], W[_WD, r] = _dup_start(W[_WW, r], N, 1.0 - W[_WMC, r])
        nmax = max(nmax, N)
    for k in range(nmax):
        _lanes_dup_step(k, nl, W)
    for r in range(nl):
        row = r * rs
        if P[row, _KIND] != _GEN or not abs(W[_WUH, r]) < MAX_PHASE:
            W[_WS, r], W[_WC, r], W[_WD, r] = 0.0, 1.0, 1.0
            continue
        mc = W[_WMC, r]
        w, wlo = W[_WW, r], W[_WWL, r]
        if mc >= _MC_DUP:
            s, c, d = W[_WS, r], W[_WC, r], W[_WD, r]
            m = 1.0 - mc
            # the low part: one Taylor step, DLMF 22.13.1-3 (elliptic._kernel)
            s, c, d = s + c * d * wlo, c - s * d * wlo, d - m * s * c * wlo
        else:
            s, c, d = _kernel_landen(w, wlo, mc, int(P[row, _NL]), P[row, _KP1], P[row, _KP2], P[row, _KP3])
        if W[_WCMP, r] != 0.0:
            kp = math.sqrt(mc)
            rd = 1.0 / d
            # DLMF Table 22.4.3 (z -> -v): sn(K - v) = cd v, cn(K - v) = k' sd v, dn(K - v) = k' nd v
            s, c, d = c * rd, kp * s * rd, kp * rd
        W[_WS, r], W[_WC, r], W[_WD, r] = W[_WSG, r] * s, c, d


@njit(cache=True, error_model="numpy")
def _lanes_rj_step(nl, W):
    """One step of :func:`_rj_step` for every lane still going (Carlson's rule), R_C by its series where
    ``|v| <= 1/16`` and flagged ``W[_WEX] = 1`` for its closed form otherwise; the number of lanes stepped.

    One loop without branches around calls, in a function of its own: the compiler vectorises it (4 lanes
    per instruction, 2.5x faster than the lanes one by one; a call inside a condition, or a tuple of loads,
    stopped that)."""
    nact = 0
    for r in range(nl):
        x = W[_WX, r]  # (one load a line: unpacking a tuple of loads stops the vectorisation)
        y = W[_WY, r]
        z = W[_WZ, r]
        p = W[_WP, r]
        A = W[_WA, r]
        S = W[_WSUM, r]
        fac = W[_WFAC, r]
        act = fac * W[_WQ, r] >= abs(A)  # Carlson's rule: go on while 4^-m Q >= |A_m|
        # _rj_step (Carlson 1995 Eq. 2.19-2.20)
        sx = math.sqrt(x)
        sy = math.sqrt(y)
        sz = math.sqrt(z)
        sp = math.sqrt(p)
        lam = sx * sy + sx * sz + sy * sz
        alpha = p * (sx + sy + sz) + sx * sy * sz
        beta = sp * (p + lam)
        rho = alpha / beta
        v = (1.0 - rho) * (1.0 + rho)
        rc = _rc_series(v)  # (for every lane: inside the condition below it stops the vectorisation)
        series = abs(v) <= _RC_VMAX
        W[_WSUM, r] = S + fac * rc / beta if (act and series) else S
        W[_WEX, r] = 1.0 if (act and not series) else 0.0
        W[_WRHO, r] = rho
        W[_WBETA, r] = beta
        W[_WX, r] = 0.25 * (x + lam) if act else x
        W[_WY, r] = 0.25 * (y + lam) if act else y
        W[_WZ, r] = 0.25 * (z + lam) if act else z
        W[_WP, r] = 0.25 * (p + lam) if act else p
        W[_WA, r] = 0.25 * (A + lam) if act else A
        W[_WFAC, r] = fac * 0.25 if act else fac
        nact += act
    return nact


@njit(cache=True, error_model="numpy")
def _lanes_elliprj(P, rs, nl, W):
    """:func:`_elliprj` (cn^2, dn^2, 1, 1 - n sn^2) of each lane's reduced d_r (DLMF 19.25.14), each lane
    stopped by Carlson's rule for itself (R_J(1, 1, 1, 1) = 1 at once for the lanes that are not periodic):
    the same terms, added in the same order, as :func:`_elliprj` of each lane alone."""
    for r in range(nl):
        n = P[r * rs, _NRJ]  # n, or om = m / n (torque_free._pi_big_n)
        s, c, d = W[_WDS, r], W[_WDC, r], W[_WDD, r]
        x, y, z, p = c * c, d * d, 1.0, 1.0 - n * s * s
        A0, Q = _rj_start(x, y, z, p)
        W[_WX, r], W[_WY, r], W[_WZ, r], W[_WP, r] = x, y, z, p
        W[_WX0, r], W[_WY0, r], W[_WZ0, r], W[_WA0, r], W[_WQ, r] = x, y, z, A0, Q
        W[_WA, r], W[_WSUM, r], W[_WFAC, r] = A0, 0.0, 1.0
    for _ in range(201):  # 200 steps shrink Q by 4**-200 (and one pass that finds every lane done)
        if _lanes_rj_step(nl, W) == 0:
            break
        for r in range(nl):
            if W[_WEX, r] != 0.0:  # the step's factor 4^-m is 4 times the new one (exact)
                W[_WSUM, r] += 4.0 * W[_WFAC, r] * _rc_closed(W[_WRHO, r]) / W[_WBETA, r]
    for r in range(nl):
        W[_WRJ, r] = _rj_end(W[_WX0, r], W[_WY0, r], W[_WZ0, r], W[_WA0, r], W[_WA, r], W[_WSUM, r], W[_WFAC, r])


@njit(cache=True, error_model="numpy")
def _refuse(i, b, omega, R, big, ok):
    """Row i flagged: the phase magnitude b (NaN for invalid input), NaN state."""
    big[i] = b
    ok[i] = False
    omega[i, :] = np.nan
    R[i, :, :] = np.nan


@njit(cache=True, error_model="numpy")
def _stationary(P, row, t, i, omega, R, big, ok):
    """Stationary rotation: omega0, R0 exp([omega]x t) with the angle |omega| t (torque_free._attitude,
    rotations.axis_angle_dcm), into row i."""
    ph_hi, ph_lo = _dd_mul(P[row, _WNH], P[row, _WNL], t, 0.0)
    if not abs(ph_hi) < MAX_PHASE:
        _refuse(i, abs(ph_hi), omega, R, big, ok)
        return
    phi = _reduce_2pi(ph_hi, ph_lo)
    a0, a1, a2 = P[row, _AX], P[row, _AX + 1], P[row, _AX + 2]
    s = math.sin(phi)
    c1 = 2.0 * math.sin(0.5 * phi) ** 2  # 1 - cos, no cancellation
    # I + sin K + (1 - cos) K^2, K = skew(axis) (Rodrigues), K^2 summed as K @ K
    D = (1.0 + c1 * (0.0 * 0.0 + (-a2) * a2 + a1 * -a1), s * -a2 + c1 * (0.0 * -a2 + (-a2) * 0.0 + a1 * a0),
         s * a1 + c1 * (0.0 * a1 + (-a2) * -a0 + a1 * 0.0),
         s * a2 + c1 * (a2 * 0.0 + 0.0 * a2 + (-a0) * -a1), 1.0 + c1 * (a2 * -a2 + 0.0 * 0.0 + (-a0) * a0),
         s * -a0 + c1 * (a2 * a1 + 0.0 * -a0 + (-a0) * 0.0),
         s * -a1 + c1 * ((-a1) * 0.0 + a0 * a2 + 0.0 * -a1), s * a0 + c1 * ((-a1) * -a2 + a0 * 0.0 + 0.0 * a0),
         1.0 + c1 * ((-a1) * a1 + a0 * -a0 + 0.0 * 0.0))
    for k in range(3):
        omega[i, k] = P[row, _W0 + k]
    for a in range(3):
        g0, g1, g2 = P[row, _L + 3 * a], P[row, _L + 3 * a + 1], P[row, _L + 3 * a + 2]
        for b in range(3):
            R[i, a, b] = g0 * D[b] + g1 * D[3 + b] + g2 * D[6 + b]
    big[i] = abs(ph_hi)
    ok[i] = True


@njit(cache=True, error_model="numpy")
def _lanes_finish(P, rs, t, o, nl, W, omega, R, big, ok):
    """phi (double-double, reduced mod 2 pi), omega and R_NB of each lane (torque_free._evaluate, _attitude)
    into the rows o + r of the outputs."""
    for r in range(nl):
        row, i, ti = r * rs, o + r, t[o + r]
        kind = P[row, _KIND]
        if kind == _BAD or not math.isfinite(ti):
            _refuse(i, np.nan, omega, R, big, ok)
            continue
        if kind == _STAT:
            _stationary(P, row, ti, i, omega, R, big, ok)
            continue
        uh = W[_WUH, r]
        if kind == _GEN:
            j, snr, cnr, dnr = W[_WJ, r], W[_WS, r], W[_WC, r], W[_WD, r]
            flip = 1.0 if int(j) % 2 == 0 else -1.0  # sn, cn change sign over each half period 2K (|j| < 2**51)
            sn, cn, dn = flip * snr, flip * cnr, dnr
            # phi = H t / A + coef (2 j_d (Pi(n|m) - K) + J(d_r) - T) (C < A), or H t / C + coef (2 j_d Pi(n|m)
            # + Pi(n; am d_r) - T) (C > A), J = Pi(n; am .) - F, T of the addition theorem (torque_free._evaluate,
            # _addition_term); J(d_r) = (n/3) sn^3 R_J(cn^2, dn^2, 1, 1 - n sn^2) (DLMF 19.25.14)
            jd, sd, cd, ddn = W[_WDJ, r], W[_WDS, r], W[_WDC, r], W[_WDD, r]
            flipd = 1.0 if int(jd) % 2 == 0 else -1.0
            n = P[row, _N]
            T = _addition_term(P[row, _SN0], sd, ddn, flipd * sn, cn, n, 1.0 - P[row, _MC])
            coef = P[row, _COEF]
            form = P[row, _FORM]
            if form == 0:
                bd = n / 3.0 * sd**3 * W[_WRJ, r] - T
                hth, htl = _dd_mul(P[row, _HAH], P[row, _HAL], ti, 0.0)
                jph, jpl = _two_prod(jd, coef * 2.0 * P[row, _JC])
            else:
                if form == 1:
                    bd = W[_WDR, r] + n / 3.0 * sd**3 * W[_WRJ, r] - T  # F(am d_r) = d_r
                else:
                    bd = _pi_big_n(sd, cd * cd, ddn * ddn, n, P[row, _OM], W[_WRJ, r]) - T
                hth, htl = _dd_mul(P[row, _HCH], P[row, _HCL], ti, 0.0)
                jph, jpl = _two_prod(jd, coef * 2.0 * P[row, _PC])
            ph_hi, ph_lo = _dd_add(hth, htl, jph, jpl)
            ph_hi, ph_lo = _dd_add(ph_hi, ph_lo, coef * bd, 0.0)
        else:
            # separatrix (mc = 0): sn = tanh u, cn = dn = sech u
            us = uh + W[_WUL, r]
            sn = math.tanh(us)
            cn = dn = 1.0 / math.cosh(min(abs(us), 710.0))
            # H t / B + coef sqrt(nu)/(1+nu) (atan(sqrt(nu) tanh u) - atan(sqrt(nu) tanh u0))
            rnu = P[row, _RNU]
            hth, htl = _dd_mul(P[row, _HBH], P[row, _HBL], ti, 0.0)
            ph_hi, ph_lo = _dd_add(hth, htl, P[row, _CSEP] * (math.atan(rnu * sn) - math.atan(rnu * P[row, _TH0])),
                                   0.0)
        b1, b2 = abs(ph_hi), abs(uh)
        if not (b1 < MAX_PHASE and b2 < MAX_PHASE):
            _refuse(i, np.nan if (math.isnan(b1) or math.isnan(b2)) else max(b1, b2), omega, R, big, ok)  # np.maximum
            continue
        phi = _reduce_2pi(ph_hi, ph_lo)
        # omega in B' (L&L 37.10 with signs), then in the user's frame: w_B = Qp^T w_B'
        s1 = P[row, _S1]
        wa = s1 * P[row, _ALA] * cn
        wb = P[row, _ALB] * sn
        wc = P[row, _S3] * P[row, _ALC] * dn
        ia, ib, ic, par = int(P[row, _IA]), int(P[row, _IB]), int(P[row, _IC]), P[row, _PAR]
        omega[i, ia] = wa
        omega[i, ib] = wb
        omega[i, ic] = par * wc
        cth, sth, sps, cps = _angles(P[row, _A], P[row, _B], P[row, _C], s1, P[row, _GA], P[row, _GB],
                                     wa, wb, wc, cn, sn)
        M = _euler313(math.cos(phi), math.sin(phi), cth, sth, cps, sps)
        # R_NB = (R0 Qp^T M(0)^T) M(t) Qp: the columns 0, 1, 2 of L M go to ia, ib and (times par) ic
        for a in range(3):
            g0, g1, g2 = P[row, _L + 3 * a], P[row, _L + 3 * a + 1], P[row, _L + 3 * a + 2]
            R[i, a, ia] = g0 * M[0] + g1 * M[3] + g2 * M[6]
            R[i, a, ib] = g0 * M[1] + g1 * M[4] + g2 * M[7]
            R[i, a, ic] = par * (g0 * M[2] + g1 * M[5] + g2 * M[8])
        big[i] = max(b1, b2)
        ok[i] = True


@njit(cache=True, error_model="numpy")
def _block(P, rs, t, o, nl, W, omega, R, big, ok):
    """The times t[o : o + nl] (lane r: constants P[r * rs]) into the rows o .. o + nl - 1 of the outputs."""
    _lanes_reduce(P, rs, t, o, nl, W, False)  # Delta = lambda' t, for phi
    _lanes_sncndn(P, rs, nl, W)
    for r in range(nl):
        W[_WDS, r], W[_WDC, r], W[_WDD, r] = W[_WS, r], W[_WC, r], W[_WD, r]
        W[_WDJ, r], W[_WDR, r] = W[_WJ, r], W[_WUR, r]
    _lanes_reduce(P, rs, t, o, nl, W, True)  # u = u0 + lambda' t, for omega
    _lanes_sncndn(P, rs, nl, W)
    _lanes_elliprj(P, rs, nl, W)
    _lanes_finish(P, rs, t, o, nl, W, omega, R, big, ok)


# ---------------------------------------------------------------------------
# loops
# ---------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def _batch_block(blk, t, I, w, R0, omega, R, big, ok):
    """Cases blk * _LANES .. (one lane each, case i at time t[i]): their constants, then their times."""
    o = blk * _LANES
    nl = min(_LANES, t.size - o)
    P = np.empty((_LANES, _NP))
    for r in range(nl):
        _setup(I[o + r], w[o + r], R0[o + r], P[r])
    _block(P, 1, t, o, nl, np.empty((_NW, _LANES)), omega, R, big, ok)


@njit(cache=True, error_model="numpy")
def _serial(t, I, w, R0, one, omega, R, big, ok):
    """On the calling thread: one body (``one``: the constants of I[0], w[0], R0[0] once, then every time of
    t in blocks of lanes) or case i at time t[i] (blocks of cases, in order)."""
    if one:
        P = np.empty((1, _NP))
        _setup(I[0], w[0], R0[0], P[0])
        W = np.empty((_NW, _LANES))
        for o in range(0, t.size, _LANES):
            _block(P, 0, t, o, min(_LANES, t.size - o), W, omega, R, big, ok)
        return
    for blk in range((t.size + _LANES - 1) // _LANES):
        _batch_block(blk, t, I, w, R0, omega, R, big, ok)


@njit(cache=True, parallel=True, error_model="numpy")
def _threaded(t, I, w, R0, omega, R, big, ok):
    """Case i at time t[i], the blocks of cases shared among numba's threads."""
    for blk in prange((t.size + _LANES - 1) // _LANES):
        _batch_block(blk, t, I, w, R0, omega, R, big, ok)


def _outputs(N):
    """omega (N, 3), R_NB (N, 3, 3), big (N,), ok (N,), to be filled."""
    return np.empty((N, 3)), np.empty((N, 3, 3)), np.empty(N), np.empty(N, np.bool_)


def evaluate(t, I, w, R0):
    """Euler-Poinsot motion of one body at N times (torque_free._prepare, _evaluate and _attitude).

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s.
    I : array_like, shape (3,)
        Principal moments, kg m^2, any order (positive, finite: the caller checks).
    w : array_like, shape (3,)
        Initial body rate, rad/s.
    R0 : array_like, shape (3, 3)
        ``R_NB(0)``, body to inertial.

    Returns
    -------
    omega : ndarray, shape (N, 3)
        Body rate, body components, rad/s.
    R_NB : ndarray, shape (N, 3, 3)
        Attitude, body to inertial.
    big : ndarray, shape (N,)
        The largest phase of the time, rad (the numpy path's ``big``: the angle about the angular
        momentum, or the elliptic argument ``u``; the angle ``|omega| t`` of a stationary rotation).
    ok : ndarray of bool, shape (N,)
        ``big < 2**52`` (and finite inputs); the rows of the other times are NaN.
    """
    t = kernel_array(t, dtype=np.float64).reshape(-1)
    out = _outputs(t.size)
    _serial(t, kernel_array(I, dtype=np.float64).reshape(1, 3),
            kernel_array(w, dtype=np.float64).reshape(1, 3),
            kernel_array(R0, dtype=np.float64).reshape(1, 3, 3), True, *out)
    return out


_LOCK = PARALLEL_LOCK  # shared by every compiled kernel


def final_state_batch(t, I, w, R0, threads=True):
    """Euler-Poinsot states of K bodies at one time each (the rows of torque_free.final_state_batch).

    Parameters
    ----------
    t : array_like, shape (K,)
        Time of each case, s.
    I : array_like, shape (K, 3)
        Principal moments, kg m^2, any order (positive, finite: the caller checks).
    w : array_like, shape (K, 3)
        Initial body rates, rad/s.
    R0 : array_like, shape (K, 3, 3)
        ``R_NB(0)`` of each case, body to inertial.
    threads : bool, optional
        Share the cases among numba's threads (default), or run them in order on the calling
        thread. Each case is computed alone by the same code either way: the results are the same,
        bit for bit (tested).

    Returns
    -------
    omega : ndarray, shape (K, 3)
    R_NB : ndarray, shape (K, 3, 3)
    big : ndarray, shape (K,)
    ok : ndarray of bool, shape (K,)
        As in :func:`evaluate`, one row per case.
    """
    t = kernel_array(t, dtype=np.float64).reshape(-1)
    args = (t, kernel_array(I, dtype=np.float64).reshape(-1, 3),
            kernel_array(w, dtype=np.float64).reshape(-1, 3),
            kernel_array(R0, dtype=np.float64).reshape(-1, 3, 3))
    if not args[1].shape[0] == args[2].shape[0] == args[3].shape[0] == t.size:
        raise ValueError(f"final_state_batch: t, I, w, R0 need K = {t.size} rows each, got "
                         f"{args[1].shape[0]}, {args[2].shape[0]}, {args[3].shape[0]}")
    out = _outputs(t.size)
    if threads:
        with _LOCK:  # one threaded kernel at a time (numba's workqueue layer aborts on concurrent launches)
            _threaded(*args, *out)
    else:
        _serial(*args, False, *out)
    return out
