"""Complex Fresnel integrals for the spin-up solutions.

The papers (Tsiotras & Longuski 1996, Eq. 6; Beck & Longuski 1994, Eq. 17)
use the complex Fresnel integral of the first kind

    E(x) = int_0^x exp(-i pi u^2 / 2) du = C(x) - i S(x),

with C, S the real Fresnel integrals (``scipy.special.fresnel`` returns
``(S, C)``). E is odd, E(+-inf) = +-(1 - i)/2.

Method
------
- ``|x| <= 5.5``: ``scipy.special.fresnel`` (Cephes), E = C - i S.
- ``|x| > 5.5``: E(x) = sgn(x) (1 - i)/2 + sgn(x) (i f - g) exp(-i pi x^2/2)
  (DLMF 7.5.3-7.5.4 rearranged), with the auxiliary functions f, g from
  their asymptotic expansions (DLMF 7.12.2-7.12.3), truncated where the
  next term is below 5e-18 relative, and the phase pi x^2 / 2 reduced
  exactly: x^2 = hi + lo without rounding (Dekker / Veltkamp two-product),
  each part reduced modulo 4 exactly (period of exp(-i pi r / 2)), so the
  oscillating tail keeps full relative accuracy up to |x| ~ 1e153 (beyond
  2^53 every double is an even integer and the phase is exactly 0 mod 2 pi).

scipy's ``fresnel`` alone rounds x*x before the sine, so its tail
E(x) - (1 - i)/2 has relative error ~ 1.7e-16 x^2 (1e-8 at x = 1e4).

Accuracy (measured: ``benchmarks/bench_special.py --accuracy``, mpmath at
60 digits, 1000 log-uniform points of both signs per range; the slow test
sweep repeats it with 3000 points per range)::

    |x| range        E max    E median   tail max  tail median
    1e-8 .. 1        2.9e-16  3.9e-18    5.8e-16   3.0e-17
    1 .. 6           4.5e-16  1.0e-16    3.3e-15   5.3e-16   (scipy branch)
    6 .. 10          1.1e-16  4.3e-17    4.8e-16   1.4e-16   (asymptotic)
    10 .. 1e3        1.1e-16  4.4e-17    5.0e-16   1.3e-16
    1e3 .. 1e6       1.0e-16  4.4e-17    5.3e-16   1.4e-16
    1e6 .. 1e8       1.1e-16  4.2e-17    5.0e-16   1.3e-16
    1e8 .. 1e15      1.0e-16  4.1e-17    4.8e-16   1.2e-16

(tail = E(x) - sgn(x)(1 - i)/2; all relative, |error|/|value|). Targets:
2e-15 for E, 1e-14 for the tail. The tail's worst case, 3.3e-15, is
scipy's rounded x*x just below the switch at |x| = 5.5.

Speed (``benchmarks/bench_special.py``, 1e6 points, process CPU time,
ns/point on a shared 2-core machine; "moderate" = uniform on [-10, 10],
"wide" = log-uniform |x| on [1e-3, 1e8])::

    function                  moderate   wide
    scipy.special.fresnel      106.5     85.6
    fresnel_e                  145.5    142.9   (1.4x, 1.7x scipy)
    fresnel_tail               146.5    160.2
    fresnel_aux                186.0    163.2
    exp_i_pi_half_sq            79.9     84.5
    fresnel_e_integral         254.5    222.1
    fresnel_e2                 186.2    222.9
    fresnel_e_boersma          258.8    258.4
    mpmath (dps 20)           3.1e5    1.7e6

Timings on this machine vary by +-20 % from run to run; two runs of the
present code gave 1.4x-1.7x scipy's time for fresnel_e.

References
----------
.. [1] P. Tsiotras, J. M. Longuski, "Analytic solution of Euler's equations
   of motion for an asymmetric rigid body", J. Appl. Mech. 63 (1996).
.. [2] R. A. Beck, J. M. Longuski, "Analytic solution for the velocity of a
   rigid body during spinning-up maneuvers", AIAA (1994).
.. [3] NIST DLMF, Chapter 7 (Error functions, Fresnel integrals).
.. [4] J. Boersma, "Computation of Fresnel integrals", Math. Comp. 14 (1960) 380.
.. [5] T. J. Dekker, "A floating-point technique for extending the available
   precision", Numer. Math. 18 (1971) 224-242.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special as _sc

__all__ = [
    "fresnel_e",
    "fresnel_tail",
    "fresnel_aux",
    "exp_i_pi_half_sq",
    "fresnel_e_signed",
    "fresnel_e_bar",
    "fresnel_e2",
    "fresnel_e_integral",
    "fresnel_e_boersma",
    "fresnel_e2_boersma",
]

# Below this |x| scipy's fresnel is used as is (its tail error is < 7e-15
# there); above it the asymptotic expansion reaches < 5e-18 with <= 12 terms.
_X_ASYM = 5.5

_SPLITTER = 134217729.0  # 2^27 + 1, Veltkamp splitting constant for float64
_TWO53 = 9007199254740992.0


def _dfact(n: int) -> int:
    """Double factorial n!! (1 for n <= 0)."""
    r = 1
    for k in range(n, 0, -2):
        r *= k
    return r


def _n_terms(x_low: float, tol: float = 5e-18) -> int:
    """Highest index m of the asymptotic series for f needed for |x| >= x_low."""
    z = math.pi * x_low * x_low
    K = 0
    while _dfact(4 * (K + 1) - 1) / z ** (2 * (K + 1)) >= tol:
        K += 1
    return K


# Coefficients of the asymptotic series in u = 1/(pi x^2)^2 (DLMF 7.12.2-3):
#   pi x f(x)        ~ sum_m (-1)^m (4m-1)!! u^m
#   pi^2 x^3 g(x)    ~ sum_m (-1)^m (4m+1)!! u^m
_KMAX = 12
_F_COEF = [(-1) ** m * float(_dfact(4 * m - 1)) for m in range(_KMAX + 1)]
_G_COEF = [(-1) ** m * float(_dfact(4 * m + 1)) for m in range(_KMAX + 1)]
_FG_COEF = [np.array([[f], [g]]) for f, g in zip(_F_COEF, _G_COEF, strict=True)]  # (2, 1) columns

# |x| bins for the asymptotic branch, with the number of terms each needs
# (the bin of the smallest |x| of a call sets the truncation for all of it).
_BIN_EDGES = (_X_ASYM, 7.0, 12.0, 50.0, np.inf)
_BIN_TERMS = tuple(_n_terms(e) for e in _BIN_EDGES[:-1])
assert max(_BIN_TERMS) <= _KMAX


def _as_float_1d(x: ArrayLike) -> tuple[NDArray[np.float64], bool]:
    """``x`` as a float64 array of at least one dimension, and whether it was a scalar."""
    a = np.asarray(x, dtype=np.float64)
    return np.atleast_1d(a), a.ndim == 0


def _out(a: NDArray, scalar: bool):
    return a[0] if scalar else a


def _reduced_half_square(ax: NDArray[np.float64]) -> NDArray[np.float64]:
    """r = x^2 reduced exactly modulo 4 into [-2.125, 2.125], for x >= 0 finite.

    exp(-i pi x^2 / 2) = exp(-i pi r / 2). x^2 = hi + lo exactly (Dekker's
    two-product with Veltkamp's split); hi and lo are each reduced modulo 4
    without rounding (Sterbenz), so r carries only the final rounding of
    (hi mod 4) + (lo mod 4), an absolute error <= 2.2e-16 (4.4e-16 when
    x^2 >= 2^50 and the sum is reduced once more).
    """
    if ax.size == 0:
        return ax.copy()
    amax = ax.max()
    if not amax < _TWO53:
        ax = np.where(ax < _TWO53, ax, 0.0)  # |x| >= 2^53: even integer, x^2 = 0 mod 4
    # Dekker two-product with Veltkamp split: x^2 = hi + lo exactly (in place for speed)
    hi = ax * ax
    xh = _SPLITTER * ax
    c = xh - ax
    xh -= c  # xh = c - (c - x): high 26 bits of x
    xl = ax - xh
    lo = xh * xh
    lo -= hi
    t = xh * xl
    t *= 2.0
    lo += t
    np.multiply(xl, xl, out=t)
    lo += t
    # hi mod 4, exact (Sterbenz): r_hi = hi - 4 rint(hi/4) in [-2, 2]
    np.multiply(hi, 0.25, out=t)
    np.rint(t, out=t)
    t *= 4.0
    hi -= t
    if amax < 2.0**25:  # x^2 < 2^50
        # |lo| <= ulp(hi)/2 <= 0.125: r = r_hi + lo in [-2.125, 2.125], one rounding
        hi += lo
        return hi
    np.multiply(lo, 0.25, out=t)  # lo mod 4, exact
    np.rint(t, out=t)
    t *= 4.0
    lo -= t
    hi += lo
    np.multiply(hi, 0.25, out=t)
    np.rint(t, out=t)
    t *= 4.0
    hi -= t
    return hi


def _cis_minus_pi_half(r: NDArray[np.float64]) -> NDArray[np.complex128]:
    """exp(-i pi r / 2) for reduced r in [-2.125, 2.125]."""
    th = r * (0.5 * np.pi)
    out = np.empty(r.shape, dtype=np.complex128)
    out.real = np.cos(th)
    np.sin(th, out=th)
    np.negative(th, out=th)
    out.imag = th
    return out


def _aux_asym(ax: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    with np.errstate(over="ignore"):  # |x| > 1e154: u -> 0, g -> 0, as they should
        return _aux_asym_raw(ax)


def _aux_asym_raw(ax: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """Auxiliary functions f(x), g(x) for x > _X_ASYM (DLMF 7.12.2-3, asymptotic).

    One truncation for the whole array, the one its smallest |x| needs
    (splitting by bins costs more in index arrays than the saved terms).
    """
    if ax.size == 0:
        return ax.copy(), ax.copy()
    amin = np.fmin.reduce(ax, axis=None)  # ignores NaN
    b = int(np.searchsorted(_BIN_EDGES, amin, side="right")) - 1 if amin == amin else 0
    return _aux_asym_terms(ax, _BIN_TERMS[min(max(b, 0), len(_BIN_TERMS) - 1)])


def _aux_asym_terms(a: NDArray[np.float64], K: int) -> tuple[NDArray, NDArray]:
    """f, g from the asymptotic series truncated after the u^K term (DLMF 7.12.2-3)."""
    z = np.pi * a * a  # pi x^2
    u = 1.0 / (z * z)
    # Horner in u for f and g together (rows of one (2, n) array: half the numpy calls), in place
    uf = u.reshape(1, -1)
    FG = np.empty((2, uf.shape[1]))
    FG[0] = _F_COEF[K]
    FG[1] = _G_COEF[K]
    for m in range(K - 1, -1, -1):
        FG *= uf
        FG += _FG_COEF[m]
    F, G = FG[0].reshape(a.shape), FG[1].reshape(a.shape)
    pa = np.pi * a
    F /= pa  # DLMF 7.12.2: f ~ (1/(pi x)) sum (-1)^m (4m-1)!!/(pi x^2)^(2m)
    z *= pa
    G /= z  # DLMF 7.12.3: g ~ (1/(pi x)) sum (-1)^m (4m+1)!!/(pi x^2)^(2m+1)
    return F, G


def _large_parts(a: NDArray[np.float64]):
    """For a = |x| > _X_ASYM (or inf/NaN): f, g, cos(t), sin(t) with t = pi a^2/2 reduced."""
    f, g = _aux_asym(a)
    fin = np.isfinite(a)
    all_fin = bool(fin.all())
    th = _reduced_half_square(a if all_fin else np.where(fin, a, 0.0))
    th *= 0.5 * np.pi
    cs = np.cos(th)
    sn = np.sin(th)
    if not all_fin:
        inf = np.isinf(a)
        f[inf] = 0.0
        g[inf] = 0.0
        cs[~fin] = np.nan
        sn[~fin] = np.nan
    return f, g, cs, sn


def _put_complex(out: NDArray[np.complex128], idx, re, im) -> None:
    """out[idx] = re + i im, through the float64 view (fast integer scatter)."""
    ov = out.view(np.float64)
    i2 = 2 * idx
    ov.put(i2, re)
    i2 += 1
    ov.put(i2, im)


def _core(x: NDArray[np.float64], mode: str) -> NDArray[np.complex128]:
    """E(x) (mode "E"), E(x) - sgn(x)(1-i)/2 ("tail") or the auxiliary A(x) ("aux").

    tail(x) = A(x) exp(-i pi x^2/2); A = sgn(x) (i f(|x|) - g(|x|)) is odd and smooth.
    """
    x = np.ascontiguousarray(x)
    out = np.empty(x.shape, dtype=np.complex128)
    ax = np.abs(x)
    is_small = ax <= _X_ASYM
    n_small = int(np.count_nonzero(is_small))
    if n_small:
        if n_small == x.size:
            idx_s = None
            xs = x
        else:
            idx_s = np.flatnonzero(is_small)
            xs = x.take(idx_s)
        S, C = _sc.fresnel(xs)
        if mode == "E":
            re, im = C, -S  # E = C - i S
        else:
            sg = np.sign(xs)
            re, im = C - 0.5 * sg, 0.5 * sg - S  # tail = (C - s/2) - i (S - s/2)
            if mode == "aux":
                th = _reduced_half_square(np.abs(xs))
                th *= 0.5 * np.pi
                cs, sn = np.cos(th), np.sin(th)
                re, im = re * cs - im * sn, re * sn + im * cs  # A = tail exp(+i t)
        if idx_s is None:
            out.real, out.imag = re, im
            return out
        _put_complex(out, idx_s, re, im)
    # large |x|, inf and NaN
    if n_small:
        idx_l = np.flatnonzero(~is_small)
        xl = x.take(idx_l)
        a = ax.take(idx_l)
    else:
        idx_l, xl, a = None, x, ax
    f, g, cs, sn = _large_parts(a)
    if mode == "aux":
        # DLMF 7.5.3-4 rearranged: E - (1-i)/2 = (i f - g) exp(-i t), t = pi x^2/2, x > 0
        re, im = np.copysign(g, -xl), np.copysign(f, xl)
    else:
        # (i f - g)(cos t - i sin t) = (f sin t - g cos t) + i (f cos t + g sin t)
        tr = f * sn
        tr -= g * cs
        ti = f * cs
        ti += g * sn
        if not np.isfinite(a).all():
            inf = np.isinf(a)
            tr[inf] = 0.0
            ti[inf] = 0.0
        if mode == "E":
            sg = np.sign(xl)
            tr += 0.5
            ti -= 0.5
            re, im = tr * sg, ti * sg  # E = sgn (1-i)/2 + sgn (i f - g) exp(-i t)
        else:
            sg = np.sign(xl)
            re, im = tr * sg, ti * sg
    if idx_l is None:
        out.real, out.imag = re, im
    else:
        _put_complex(out, idx_l, re, im)
    return out


def exp_i_pi_half_sq(x: ArrayLike) -> NDArray[np.complex128] | complex:
    """exp(-i pi x^2 / 2) with the phase reduced exactly.

    Parameters
    ----------
    x : array_like of float
        Real argument (dimensionless), any size up to the float64 range.

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        exp(-i pi x^2 / 2), absolute error <= 8e-16 for every finite x
        (measured max 6.5e-16, median 6e-17, on 20000 points up to 1e15):
        x^2 is split exactly into two doubles and reduced modulo 4 before
        the cosine and sine. NaN for NaN or infinite x (no limit).

    Notes
    -----
    This is the phase factor of the Fresnel integral, E'(x) = exp(-i pi x^2/2).
    The spin-up solutions multiply E by exp(+i rho tau^2 / 2) with
    sigma = tau sqrt(rho/pi) (Tsiotras & Longuski Eq. 6); the conjugate of
    this function at sigma is that factor with the same reduced phase.
    """
    xa, scalar = _as_float_1d(x)
    fin = np.isfinite(xa)
    if fin.all():
        return _out(_cis_minus_pi_half(_reduced_half_square(np.abs(xa))), scalar)
    out = np.full(xa.shape, np.nan + 1j * np.nan, dtype=np.complex128)
    out[fin] = _cis_minus_pi_half(_reduced_half_square(np.abs(xa[fin])))
    return _out(out, scalar)


def fresnel_e(x: ArrayLike) -> NDArray[np.complex128] | complex:
    """Complex Fresnel integral of the first kind, E(x).

    E(x) = int_0^x exp(-i pi u^2 / 2) du = C(x) - i S(x)
    (Tsiotras & Longuski 1996, definition after Eq. 6; Beck & Longuski 1994,
    Eq. 17).

    Parameters
    ----------
    x : array_like of float
        Real argument (dimensionless), any sign and size.

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        E(x). E(+-inf) = +-(1 - i)/2; NaN for NaN.

    Notes
    -----
    Relative error <= 2e-15 for every x (measured: see module docstring).
    For |x| >> 1 the oscillating part E(x) - sgn(x)(1 - i)/2 ~ 1/(pi x) is
    small against (1 - i)/2; use :func:`fresnel_tail` to get it with full
    relative accuracy.
    """
    xa, scalar = _as_float_1d(x)
    return _out(_core(xa, "E"), scalar)


def fresnel_tail(x: ArrayLike) -> NDArray[np.complex128] | complex:
    """Oscillating part of E: E(x) - sgn(x) (1 - i)/2.

    Parameters
    ----------
    x : array_like of float
        Real argument (dimensionless).

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        E(x) - sgn(x)(1 - i)/2, relative error <= 1e-14 for all x (the phase
        pi x^2/2 is reduced exactly). At x = 0, sgn(0) = 0 and the value is
        E(0) = 0. Zero at +-inf; NaN for NaN.

    Notes
    -----
    For |x| > 1, tail(x) ~ i exp(-i pi x^2/2) / (pi x) (Tsiotras & Longuski
    Eq. 13).
    """
    xa, scalar = _as_float_1d(x)
    return _out(_core(xa, "tail"), scalar)


def fresnel_aux(x: ArrayLike) -> NDArray[np.complex128] | complex:
    """Modulus-smooth auxiliary function A(x) = i f(|x|) - g(|x|) times sgn(x).

    E(x) = sgn(x) (1 - i)/2 + A(x) exp(-i pi x^2 / 2), with f, g the Fresnel
    auxiliary functions (DLMF 7.2.10, 7.5.3-4). A is odd, smooth and does not
    oscillate: A(x) ~ i / (pi x) for large |x|. Products such as
    exp(+i pi x^2/2) E(x) are best formed as sgn(x)(1-i)/2 exp(+i pi x^2/2) + A(x),
    which has no phase to lose.

    Parameters
    ----------
    x : array_like of float
        Real argument (dimensionless).

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        A(x); 0 at +-inf, NaN for NaN. Relative error <= 1e-14.
    """
    xa, scalar = _as_float_1d(x)
    return _out(_core(xa, "aux"), scalar)


def fresnel_e_signed(x: ArrayLike) -> NDArray[np.complex128] | complex:
    """Tsiotras & Longuski's signed form sgn(x) E(|x|).

    Their Eq. 6 (and Beck & Longuski Eqs. 14, 20) write sgn(tau) E(sigma),
    with sigma proportional to tau, for int_0^tau exp(-i rho u^2/2) du. Read
    with E evaluated at |sigma| this is exactly E(sigma), because E is odd:
    sgn(x) E(|x|) = E(x). This function returns that value; it exists so
    that code can follow the papers literally. (Applying sgn to an already
    signed argument, sgn(x) E(x), would be the even function E(|x|), which
    is not the integral for x < 0.)

    Parameters
    ----------
    x : array_like of float
        Real argument (dimensionless).

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        sgn(x) E(|x|) = E(x).
    """
    xa = np.asarray(x, dtype=np.float64)
    return np.sign(xa) * fresnel_e(np.abs(xa))


def fresnel_e_bar(x: ArrayLike, rho: ArrayLike) -> NDArray[np.complex128] | complex:
    """Beck & Longuski's E-bar (their Eq. 19): E(x) for rho > 0, conj(E(x)) for rho < 0.

    With it, int_0^x exp(-i rho u^2/2) du = sqrt(pi/|rho|) E-bar(sqrt(|rho|/pi) x)
    for either sign of rho (Beck & Longuski Eq. 20; the paper's s(x) factor
    with a signed argument is absorbed because E is odd, see
    :func:`fresnel_e_signed`). Note that Tsiotras & Longuski use the bar
    for plain complex conjugation (their h_0, Eq. 14-15): that is
    ``fresnel_e_bar(x, -1)``.

    Parameters
    ----------
    x : array_like of float
        Argument (dimensionless), typically sqrt(|rho|/pi) tau.
    rho : array_like of float
        Only its sign is used; broadcast against x. rho = 0 raises ValueError.

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
    """
    r = np.asarray(rho, dtype=np.float64)
    if np.any(r == 0) or np.any(np.isnan(r)):
        raise ValueError(f"fresnel_e_bar: rho must be nonzero and not NaN, got {rho!r}")
    e = fresnel_e(x)
    # Beck & Longuski Eq. 19
    return np.where(r > 0, e, np.conj(e))[()]


def fresnel_e2(y: ArrayLike) -> NDArray[np.complex128] | complex:
    """Complex Fresnel integral of the second kind E_2(y), y >= 0.

    E_2(y) = (1/sqrt(2 pi)) int_0^y exp(-i u) / sqrt(u) du (Beck & Longuski
    Eq. 58), related to E by E(x) = E_2(pi x^2/2) (their Eq. 59).

    Parameters
    ----------
    y : array_like of float
        Argument (radians of phase), y >= 0. Negative y raises ValueError.

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        E_2(y); (1 - i)/2 at +inf; NaN for NaN.

    Notes
    -----
    Computed as E_2(y) = (1 - i)/2 + A(x) exp(-i y), x = sqrt(2 y/pi), A the
    smooth auxiliary function of :func:`fresnel_aux`: the phase is y itself
    (accurately reduced by the C library), never pi x^2/2 recomputed from
    a rounded x. Relative error <= 2e-15.
    """
    ya, scalar = _as_float_1d(y)
    if np.any(ya < 0):
        bad = ya[ya < 0].ravel()[0]
        raise ValueError(f"fresnel_e2: y must be >= 0 (E_2 has sqrt(u) in it), got {bad!r}")
    xa = np.sqrt(ya / (0.5 * np.pi))  # Beck & Longuski Eq. 59: E_2(y) = E(x), y = pi x^2/2
    out = np.empty(ya.shape, dtype=np.complex128)
    small = xa <= _X_ASYM
    if small.any():
        out[small] = _core(xa[small], "E")
    large = ~small
    if large.any():
        yl = ya[large]
        f, g = _aux_asym(xa[large])
        fin = np.isfinite(yl)
        yf = np.where(fin, yl, 0.0)
        cs, sn = np.cos(yf), np.sin(yf)  # phase y as given (C library reduction)
        tr = f * sn - g * cs
        ti = f * cs + g * sn
        tr[~fin] = np.where(np.isinf(yl[~fin]), 0.0, np.nan)
        ti[~fin] = np.where(np.isinf(yl[~fin]), 0.0, np.nan)
        out.real[large] = 0.5 + tr
        out.imag[large] = ti - 0.5
    return _out(out, scalar)


def fresnel_e_integral(x: ArrayLike) -> NDArray[np.complex128] | complex:
    """Integral of E: int_0^x E(u) du.

    int_0^x E(u) du = x E(x) - (i/pi) [exp(-i pi x^2/2) - 1]
    (the conjugate of Beck & Longuski Eq. 56; Tsiotras & Longuski Eq. 15 is
    the same with x = tau sqrt(2 rho/pi): int conj E(tau sqrt(2 rho/pi)) dtau
    = tau conj E(..) + i exp(i rho tau^2) / sqrt(2 rho pi)).

    Parameters
    ----------
    x : array_like of float
        Upper limit (dimensionless), any sign.

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        Even function of x; ~ |x|(1 - i)/2 + i/pi for large |x|. Relative
        error <= 3e-15. For |x| > 5.5 the two oscillating terms, which cancel
        to leading order, are combined analytically (x A(x) - i/pi =
        i (pi x f - 1)/pi - x g); for |x| <= 5.5 as x C - sin(t)/pi +
        i (2 sin^2(t/2)/pi - x S), t = pi x^2/2, which has no cancellation
        at small x. NaN for NaN and +-inf (the integral diverges).
    """
    xa, scalar = _as_float_1d(x)
    ax = np.abs(xa)
    out = np.empty(xa.shape, dtype=np.complex128)
    small = ax <= _X_ASYM
    if small.any():
        xs = xa[small]
        S, C = _sc.fresnel(xs)
        r = _reduced_half_square(np.abs(xs))
        sin_t = np.sin((0.5 * np.pi) * r)  # sin(t), t = pi x^2/2
        sin_h = np.sin((0.25 * np.pi) * r)  # sin(t/2); 1 - cos t = 2 sin^2(t/2)
        # x E - (i/pi)(exp(-i t) - 1) = (x C - sin t/pi) + i (2 sin^2(t/2)/pi - x S)
        out.real[small] = xs * C - sin_t / np.pi
        out.imag[small] = 2.0 * sin_h * sin_h / np.pi - xs * S
    large = ~small
    if large.any():
        a = np.where(np.isinf(ax[large]), np.nan, ax[large])  # integral diverges at inf
        f, g, cs, sn = _large_parts(a)
        with np.errstate(over="ignore"):  # |x| > 1e77: u underflows to 0, as it should
            z = np.pi * a * a
            u = 1.0 / (z * z)
        Fm1 = np.zeros_like(a)  # pi x f - 1 = sum_{m>=1} (-1)^m (4m-1)!! u^m (DLMF 7.12.2)
        for m in range(_BIN_TERMS[0], 0, -1):
            Fm1 = (Fm1 + _F_COEF[m]) * u
        # x E - (i/pi)(exp(-i t) - 1) = |x|(1-i)/2 + i/pi + exp(-i t) [x A(x) - i/pi],
        # x A(x) - i/pi = i (pi |x| f - 1)/pi - |x| g: the 1/(pi x) terms cancel exactly.
        o_re = -a * g
        o_im = Fm1 / np.pi
        # (o_re + i o_im)(cs - i sn)
        re = o_re * cs + o_im * sn
        im = o_im * cs - o_re * sn
        out.real[large] = 0.5 * a + re
        out.imag[large] = -0.5 * a + 1.0 / np.pi + im
    return _out(out, scalar)


# ---------------------------------------------------------------------------
# Boersma's approximation (Beck & Longuski Eqs. 60-61, Table 1)

# Beck & Longuski Table 1 (from Boersma 1960), a_n + i b_n for y <= 4
_BOERSMA_A = np.array([
    +1.595769140, -0.000001702, -6.808568854, -0.000576361, +6.920691902, -0.016898657,
    -3.050485660, -0.075752419, +0.850663781, -0.025639041, -0.150230960, +0.034404779,
])
_BOERSMA_B = np.array([
    -0.000000033, +4.255387524, -0.000092810, -7.780020400, -0.009520895, +5.075161298,
    -0.138341947, -1.363729124, -0.403349276, +0.702222016, -0.216195929, +0.019547031,
])
# c_n + i d_n for y > 4
_BOERSMA_C = np.array([
    +0.000000000, -0.024933975, +0.000003936, +0.005770956, +0.000689892, -0.009497136,
    +0.011948809, -0.006748873, +0.000246420, +0.002102967, -0.001217930, +0.000233939,
])
_BOERSMA_D = np.array([
    +0.199471140, +0.000000023, -0.009351341, +0.000023006, +0.004851466, +0.001903218,
    -0.017122914, +0.029064067, -0.027928955, +0.016497308, -0.005598515, +0.000838386,
])
_BOERSMA_AB = _BOERSMA_A + 1j * _BOERSMA_B
_BOERSMA_CD = _BOERSMA_C + 1j * _BOERSMA_D


def fresnel_e2_boersma(y: ArrayLike) -> NDArray[np.complex128] | complex:
    """Boersma's approximation of E_2(y), y >= 0 (Beck & Longuski Eqs. 60-61).

    E_2(y) ~ exp(-i y) sum_{n=0}^{11} (a_n + i b_n) (y/4)^(n+1/2),  0 <= y <= 4   (Eq. 60)
    E_2(y) ~ (1 - i)/2 + exp(-i y) sum_{n=0}^{11} (c_n + i d_n) (4/y)^(n+1/2),  y > 4   (Eq. 61)

    with the coefficients of their Table 1. Kept for fidelity to the paper's
    numbers; :func:`fresnel_e2` is exact to round-off.

    Parameters
    ----------
    y : array_like of float
        Argument, y >= 0 (negative raises ValueError).

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)

    Notes
    -----
    Boersma's published maximum errors are 1.6e-9 (Eq. 60) and 0.5e-9
    (Eq. 61). Measured here against the exact E_2, absolute error of the
    complex value, with Table 1 exactly as printed: <= 1.6e-9 for y <= 2.5,
    rising to 2.8e-9 just below y = 4 (C: 1.9e-9, S: 2.6e-9); 1.5e-9 just
    above y = 4, <= 0.6e-9 for y > 5, ~1e-10 beyond y = 20. The excess
    over the published bounds sits at y ~ 4, where every power
    (y/4)^(n+1/2) is ~1 and the rounding of the 12 printed coefficients
    to 9 decimals (up to 12 * 5e-10 in the sum) shows; it is not a single
    mistyped coefficient (that would give errors of 1e-7 or more).
    ``tests/special/test_fresnel.py::test_boersma_error_bound`` pins these.
    """
    ya, scalar = _as_float_1d(y)
    if np.any(ya < 0):
        raise ValueError(f"fresnel_e2_boersma: y must be >= 0, got {ya[ya < 0].ravel()[0]!r}")
    fin = np.isfinite(ya)
    yf = np.where(fin, ya, 0.0)
    phase = np.cos(yf) - 1j * np.sin(yf)  # exp(-i y), y as given
    return _out(_boersma(ya, phase), scalar)


def _boersma(ya: NDArray[np.float64], phase: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """Beck & Longuski Eqs. 60-61 at y = ya >= 0, with exp(-i y) supplied as ``phase``."""
    out = np.full(ya.shape, np.nan + 1j * np.nan, dtype=np.complex128)
    small = ya <= 4.0
    large = ya > 4.0
    if small.any():
        t = ya[small] / 4.0
        p = np.zeros(t.shape, dtype=np.complex128)
        for n in range(11, -1, -1):
            p = p * t + _BOERSMA_AB[n]
        # Beck & Longuski Eq. 60
        out[small] = phase[small] * p * np.sqrt(t)
    if large.any():
        yl = ya[large]
        t = 4.0 / yl
        p = np.zeros(t.shape, dtype=np.complex128)
        for n in range(11, -1, -1):
            p = p * t + _BOERSMA_CD[n]
        ph = np.where(np.isinf(yl), 0.0, phase[large])
        # Beck & Longuski Eq. 61
        out[large] = (0.5 - 0.5j) + ph * p * np.sqrt(t)
    return out


def fresnel_e_boersma(x: ArrayLike) -> NDArray[np.complex128] | complex:
    """E(x) from Boersma's approximation: sgn(x) E_2(pi x^2/2) (Beck & Longuski Eqs. 59-61).

    Parameters
    ----------
    x : array_like of float
        Real argument (dimensionless), any sign.

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        Approximation of E(x); see :func:`fresnel_e2_boersma` for its error.
        The factor exp(-i y), y = pi x^2/2, is taken from
        :func:`exp_i_pi_half_sq` (exact phase), so the error is Boersma's
        alone, also at |x| ~ 1e8 where the rounded y would be off by ~1 rad.
    """
    xa, scalar = _as_float_1d(x)
    with np.errstate(over="ignore"):
        y = 0.5 * np.pi * xa * xa
    phase = np.where(np.isfinite(xa), exp_i_pi_half_sq(np.where(np.isfinite(xa), xa, 0.0)), np.nan)
    # Beck & Longuski Eq. 59 (E odd)
    return _out(np.sign(xa) * _boersma(y, phase), scalar)
