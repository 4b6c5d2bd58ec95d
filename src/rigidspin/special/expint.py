"""Oscillatory exponential integral Ei(x) and the integrals built on it.

Tsiotras & Longuski (1996, after Eq. 13) and Beck & Longuski (1994, Eq. 76)
write

    Ei(x) = int_x^inf exp(i u) / u du,   x > 0,

which is E_1(-i x) = -Ci(x) - i (Si(x) - pi/2) (DLMF 6.2.1, 6.5.5-6); it is
*not* the real exponential integral of DLMF 6.2.5 despite the name.

Method
------
- ``0 <= x <= 12``: ``scipy.special.sici``, Ei = -Ci - i (Si - pi/2).
  (For larger x the difference Si - pi/2 ~ -cos(x)/x loses ~ log10(x)
  digits: 1.1e-14 relative by x = 50.)
- ``x > 12``: the continued fraction of E_1 (DLMF 6.9.1, even contraction as
  in Numerical Recipes' ``expint``),
  E_1(z) = exp(-z) / (z + 1 - 1^2/(z + 3 - 2^2/(z + 5 - ...))), z = -i x,
  evaluated backwards at a fixed depth per x range (20 at x = 12 down to 8
  for x >= 60, each 2 deeper than the measured need), in real arithmetic.
  This yields the smooth auxiliary ei_aux(x) = Ei(x) exp(-i x) = g + i f
  (DLMF 6.2.17-18) directly, and Ei = ei_aux * exp(i x).

Accuracy (measured: ``benchmarks/bench_special.py --accuracy``, mpmath at
60 digits, 1000 log-uniform points per range; relative |error|/|Ei|)::

    x range          max      median
    1e-8 .. 1        2.7e-16  5.6e-17
    1 .. 6           2.9e-15  3.8e-16   (sici)
    6 .. 10          2.4e-15  5.5e-16   (sici)
    10 .. 1e3        3.7e-16  8.8e-17   (continued fraction above 12)
    1e3 .. 1e15      3.4e-16  8.4e-17

Target 1e-14. The slow test sweep repeats it with 5000 points per range.

Speed (``benchmarks/bench_special.py``, 1e6 points, process CPU time,
ns/point; "moderate" = x uniform on [0, 10], "wide" = log-uniform on
[1e-3, 1e8])::

    function                       moderate   wide
    scipy.special.sici (real)        51.9     51.8
    scipy.special.exp1(-1j x)      1301.7   1239.5
    ei                               64.9    190.6
    ei_aux                          166.6    153.2
    ei_integral                     231.0    228.5
    ei_sq_integral (rho = 2)        403.3    403.4
    mpmath ci + si (dps 20)         9.9e4    1.0e5

References
----------
.. [1] P. Tsiotras, J. M. Longuski, J. Appl. Mech. 63 (1996) 149-155, Eqs. 13-17.
.. [2] R. A. Beck, J. M. Longuski, AIAA (1994), Eq. 76.
.. [3] NIST DLMF, Chapter 6 (Exponential, logarithmic, sine and cosine integrals).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special as _sc

from .fresnel import _X_ASYM, _core, _put_complex, exp_i_pi_half_sq

__all__ = ["ei", "ei_aux", "ei_integral", "ei_sq_integral"]

_X_CF = 12.0
# (lower edge, depth) for the continued fraction; measured needs 18, 12, 8, 6.
_CF_BINS = ((12.0, 20), (20.0, 14), (30.0, 10), (60.0, 8))


def _check_x(xa: NDArray[np.float64], name: str) -> None:
    if np.any(xa < 0):
        bad = xa[xa < 0].ravel()[0]
        raise ValueError(
            f"{name}: x must be >= 0 (Ei(x) = int_x^inf exp(iu)/u du crosses the pole "
            f"at u = 0 for x < 0), got {bad!r}"
        )


def _split(mask: NDArray[np.bool_]):
    """(indices where mask, indices where not): index arrays, not boolean masks (faster)."""
    return np.flatnonzero(mask), np.flatnonzero(~mask)


def _cf_aux(x: NDArray[np.float64]) -> NDArray[np.complex128]:
    """Ei(x) exp(-i x) = 1/t for x > _X_CF by the backward continued fraction.

    Two groups at most: x < 60 at the depth its smallest x needs, x >= 60 at 8.
    """
    x = np.ascontiguousarray(x)
    if x.size == 0:
        return np.empty(x.shape, dtype=np.complex128)
    amin = np.fmin.reduce(x, axis=None)
    if not amin < 60.0:  # all >= 60 (or NaN)
        return _cf_eval(x, _CF_BINS[-1][1])
    near = x < 60.0
    if near.all():
        return _cf_eval(x, _cf_depth(amin))
    i_near, i_far = _split(near)
    out = np.empty(x.shape, dtype=np.complex128)
    out.put(i_near, _cf_eval(x.take(i_near), _cf_depth(amin)))
    out.put(i_far, _cf_eval(x.take(i_far), _CF_BINS[-1][1]))
    return out


def _cf_depth(xmin: float) -> int:
    depth = _CF_BINS[0][1]
    for lo, n in _CF_BINS:
        if xmin >= lo:
            depth = n
    return depth


def _cf_eval(xs: NDArray[np.float64], n: int) -> NDArray[np.complex128]:
    """1/t, t = z + 1 - 1^2/(z + 3 - 2^2/(z + 5 - ...)), z = -i x, depth n (DLMF 6.9.1)."""
    # t = p + i q; tail of the fraction started at z + 2n + 1
    p = np.full(xs.shape, 2.0 * n + 1.0)
    q = -xs
    d = np.empty_like(p)
    w = np.empty_like(p)
    for k in range(n, 0, -1):
        # even form: t_k = z + (2k - 1) - k^2 / t_{k+1};  k^2/t = (k^2/|t|^2) conj(t)
        np.multiply(p, p, out=d)
        np.multiply(q, q, out=w)
        d += w
        np.divide(float(k * k), d, out=w)
        p *= w
        np.subtract(2.0 * k - 1.0, p, out=p)
        q *= w
        q -= xs
    np.multiply(p, p, out=d)
    np.multiply(q, q, out=w)
    d += w
    o = np.empty(xs.shape, dtype=np.complex128)
    o.real = p / d  # E_1(z) exp(z) = 1/t
    o.imag = -q / d
    inf = np.isinf(xs)
    if inf.any():
        o[inf] = 0.0
    return o


def _ei_parts(xa: NDArray[np.float64], want: str) -> NDArray[np.complex128]:
    with np.errstate(invalid="ignore"):
        return _ei_parts_raw(xa, want)


def _ei_parts_raw(xa: NDArray[np.float64], want: str) -> NDArray[np.complex128]:
    xa = np.ascontiguousarray(xa)
    out = np.empty(xa.shape, dtype=np.complex128)
    small = xa <= _X_CF
    n_small = int(np.count_nonzero(small))
    if n_small == xa.size:
        idx_s, idx_l = None, None
    elif n_small == 0:
        idx_s, idx_l = None, None
    else:
        idx_s, idx_l = _split(small)
    if n_small:
        xs = xa if idx_s is None else xa.take(idx_s)
        si, ci = _sc.sici(xs)
        re = -ci  # Ei = -Ci - i (Si - pi/2)   (DLMF 6.2.1 with z = -i x, 6.5.5-6)
        im = 0.5 * np.pi - si
        if want == "aux":
            c, s = np.cos(xs), np.sin(xs)
            re, im = re * c + im * s, im * c - re * s  # times exp(-i x)
            zero = xs == 0
            if zero.any():
                re[zero] = np.inf
                im[zero] = np.nan
        if idx_s is None:
            out.real, out.imag = re, im
            return out
        _put_complex(out, idx_s, re, im)
    xl = xa if idx_l is None else xa.take(idx_l)
    a = _cf_aux(xl)
    if want != "aux":
        fin = np.isfinite(xl)
        all_fin = bool(fin.all())
        xf = xl if all_fin else np.where(fin, xl, 0.0)
        c, s = np.cos(xf), np.sin(xf)
        # Ei = (g + i f) exp(i x)   (DLMF 6.2.17-20), a = g + i f
        ar, ai = a.real, a.imag
        re = ar * c - ai * s
        im = ar * s + ai * c
        if not all_fin:
            inf = np.isinf(xl)
            re[inf] = 0.0
            im[inf] = 0.0
        a = np.empty(xl.shape, dtype=np.complex128)
        a.real, a.imag = re, im
    if idx_l is None:
        return a
    out.put(idx_l, a)
    return out


def ei(x: ArrayLike) -> NDArray[np.complex128] | complex:
    """Ei(x) = int_x^inf exp(i u)/u du for x >= 0 (Tsiotras & Longuski, after Eq. 13).

    Parameters
    ----------
    x : array_like of float
        Lower limit (dimensionless phase), x >= 0. Any negative entry raises
        ValueError before anything is computed.

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        Ei(x) = -Ci(x) - i (Si(x) - pi/2). Ei(0) = inf + i pi/2 (the real
        part diverges like -gamma - ln x), Ei(inf) = 0, NaN for NaN.
        Relative error <= 1e-14 (|error| / |Ei|).
    """
    xa = np.asarray(x, dtype=np.float64)
    _check_x(xa, "ei")
    scalar = xa.ndim == 0
    out = _ei_parts(np.atleast_1d(xa), "ei")
    return out[0] if scalar else out


def ei_aux(x: ArrayLike) -> NDArray[np.complex128] | complex:
    """Smooth part of Ei: Ei(x) exp(-i x) = g(x) + i f(x) (DLMF 6.2.17-20).

    For large x it is ~ i/x (1 + i/x - 2/x^2 ...) and does not oscillate, so
    products of Ei with other phases can be formed without losing the phase.

    Parameters
    ----------
    x : array_like of float
        x >= 0 (negative raises ValueError).

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        0 at inf, NaN for NaN, inf + i NaN at 0.
    """
    xa = np.asarray(x, dtype=np.float64)
    _check_x(xa, "ei_aux")
    scalar = xa.ndim == 0
    out = _ei_parts(np.atleast_1d(xa), "aux")
    return out[0] if scalar else out


def ei_integral(x: ArrayLike) -> NDArray[np.complex128] | complex:
    """int_0^x Ei(u) du = x Ei(x) - i (exp(i x) - 1) (by parts; Ei'(x) = -exp(ix)/x).

    Parameters
    ----------
    x : array_like of float
        Upper limit, x >= 0 (negative raises ValueError).

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        0 at x = 0, i at x = inf (the limit), NaN for NaN. Absolute error
        <= 2e-15 (|value| <~ 1; measured max 2e-15 for 1 < x < 12, where
        sici's error enters, 3e-16 elsewhere). For large x it is
        i + exp(i x) (x ei_aux(x) - i); the oscillating part ~ exp(i x)/x
        has absolute, not relative, accuracy.
    """
    xa = np.asarray(x, dtype=np.float64)
    _check_x(xa, "ei_integral")
    scalar = xa.ndim == 0
    xa = np.atleast_1d(xa)
    fin = np.isfinite(xa)
    xf = np.where(fin, xa, 0.0)
    ph = np.cos(xf) + 1j * np.sin(xf)
    with np.errstate(invalid="ignore"):
        a = _ei_parts(xa, "aux")
        # x Ei(x) - i (exp(ix) - 1) = exp(ix) (x A(x) - i) + i,  A = Ei exp(-ix)
        out = ph * (xa * a - 1j) + 1j
    out[xa == 0] = 0.0
    out[np.isinf(xa)] = 1j
    return out[0] if scalar else out


def ei_sq_integral(tau: ArrayLike, rho: float) -> NDArray[np.complex128] | complex:
    """int_0^tau Ei(rho u^2 / 2) du, rho > 0 (Tsiotras & Longuski Eq. 17).

    By parts (their Eq. 17, checked by differentiation):
    int_0^tau Ei(rho u^2/2) du = tau Ei(rho tau^2/2) + 2 int_0^tau exp(i rho u^2/2) du
                               = tau Ei(rho tau^2/2) + 2 sqrt(pi/rho) conj(E(tau sqrt(rho/pi))).

    Parameters
    ----------
    tau : array_like of float
        Upper limit (rad/s in the paper: tau = omega_3^0), any sign (the
        integrand is even, the result odd).
    rho : float
        rho = k I3/M3 > 0 (s^2/rad in the paper's scaling); rho <= 0 raises
        ValueError (for rho < 0 the integrand is conj(Ei(|rho| u^2/2)):
        take the conjugate of the rho = |rho| result).

    Returns
    -------
    ndarray of complex128 (or complex for scalar input)
        Odd in tau, -> sgn(tau) sqrt(pi/rho) (1 + i) as |tau| -> inf.

    Notes
    -----
    For sigma = |tau| sqrt(rho/pi) > 5.5 both terms oscillate with the same
    phase rho tau^2/2 and cancel to leading order; they are combined as
    sgn(tau) [sqrt(pi/rho)(1 + i) + exp(i t)(|tau| ei_aux(rho tau^2/2)
    + 2 sqrt(pi/rho) conj(A(sigma)))] with one exactly reduced phase
    t = pi sigma^2/2 (A = fresnel_aux), so no phase error is amplified.
    """
    r = float(rho)
    if not (r > 0 and np.isfinite(r)):
        raise ValueError(f"ei_sq_integral: rho must be finite and > 0, got {rho!r}")
    ta = np.asarray(tau, dtype=np.float64)
    scalar = ta.ndim == 0
    ta = np.atleast_1d(ta)
    at = np.abs(ta)
    sg = np.sign(ta)
    c = np.sqrt(np.pi / r)
    sigma = at * np.sqrt(r / np.pi)
    xarg = 0.5 * r * at * at
    out = np.empty(ta.shape, dtype=np.complex128)
    small = sigma <= _X_ASYM
    if small.any():
        # Tsiotras & Longuski Eq. 17 (tau >= 0 form, then odd extension)
        with np.errstate(invalid="ignore"):
            v = at[small] * _ei_parts(xarg[small], "ei") + 2.0 * c * np.conj(
                _core(sigma[small], "E")
            )
        v[at[small] == 0] = 0.0
        out[small] = sg[small] * v
    large = ~small
    if large.any():
        s_l = sigma[large]
        with np.errstate(invalid="ignore"):  # tau = +-inf handled just below
            ph = np.conj(exp_i_pi_half_sq(s_l))  # exp(+i pi sigma^2/2) = exp(i rho tau^2/2)
            br = at[large] * _ei_parts(xarg[large], "aux") + 2.0 * c * np.conj(_core(s_l, "aux"))
            v = c * (1.0 + 1j) + ph * br
        v[np.isinf(s_l)] = c * (1.0 + 1j)
        out[large] = sg[large] * v
    return out[0] if scalar else out
