"""Romano (2008) Sec. 3: a spherical rigid body under a constant body-fixed torque.

For ``I1 = I2 = I3 = I`` Euler's equations (Romano Eq. 3) give
``omega(t) = omega0 + (m / I) t`` and the attitude obeys Romano Eq. 4,
``dR_NB/dt = R_NB Omega(omega)``.  Romano solves Eq. 4 through the Riccati
equation (Eq. 7) of the stereographic variables w_k, with 1F1 of complex first
parameter (Eqs. 8-14).  This module computes the *same* exact solution through
the linear SU(2) (spinor) form of Eq. 7, which is finite everywhere (papers'
erratum 3: no pole of w_k) and handles any initial attitude directly
(erratum 1: no constants c_k to invert).

The reduction
-------------
Corollary 2 (Romano Eqs. 15-19): in a body-fixed frame K whose third axis is
the torque direction u (``R_KB u = e3``, Eq. 17), the body rate is
``omega_K = (p0, q0, r0 + U t)`` with ``U = |omega_dot|``.  Writing the
attitude quaternion of R_NK as an SU(2) matrix ``Q = w I - i (x sx + y sy + z sz)``
the kinematics ``dq/dt = q (x) [omega, 0] / 2`` become ``Q' = -(i/2) Q (omega . s)``.
Its adjoint ``W = V^H`` (``Q = Q0 V``) solves ``W' = (i/2) H W`` with
``H = [[s, conj(gamma)], [gamma, -s]]``, ``s = r0 + U t``, ``gamma = p0 + i q0``:
a Landau-Zener problem.  With ``x = s / sqrt(U)``, ``k = |gamma| / sqrt(U)`` and
the phase of gamma removed by a constant rotation about e3, it is the
one-parameter system

    chi'(x) = (i/2) (x sz + k sx) chi(x),                                (*)

whose components solve Weber's equation ``chi1'' + (x^2/4 + k^2/4 - i/2) chi1 = 0``,
i.e. D_nu(e^{i pi/4} x) with Romano's ``nu = -1 - i k^2/4`` (Eq. 10).  Romano's
``w_k`` (Eq. 8) is the ratio chi2/chi1 of a solution of (*) (in his scaling).

How (*) is solved (the best-conditioned route, cost independent of t)
--------------------------------------------------------------------
Two exact representations of the same solution, switched at
``k = _K_ADIABATIC = 10`` (Romano's ``beta* = k^2/8 = 12.5``):

* ``k < 10``:

  - ``|x| >= X(k)``: the exact solutions with the large-|x| asymptotic
    expansion (the 2x2 form of DLMF 12.9.1 for D_nu),
    ``chi_A = exp(i Theta) (f, g)``, ``Theta = x^2/4 + mu ln|x|``, ``mu = k^2/4``,
    ``f = sum f_n x^-2n``, ``g = sum g_n x^-(2n+1)``, with the recurrence
    ``g_0 = k/2``, ``g_n = (mu + 2in)(i mu - 2n + 1) g_{n-1} / (2n)``,
    ``f_n = k (i mu - 2n + 1) g_{n-1} / (4n)`` (derived here by substituting
    into (*)), and ``chi_B = (-conj g, conj f) exp(-i Theta)``.  X(k) (8.8 to
    ~14) is chosen so that the truncated series is accurate to < 1e-17.  The
    phase ``Theta = s^2/(4U) + mu ln|x|`` is formed in double-double (``s``,
    ``U``, ``mu`` from the inputs in double-double, ``ln`` by a Newton step on
    a double-double exp) and reduced mod 2 pi.
  - ``|x| < X(k)``: Taylor stepping of (*) (polynomial coefficients, an exact
    three-term recurrence for the Taylor coefficients; DLMF 13.29 style),
    local phase <= 1.5 rad per step.  Where the call's x-range reaches past
    X, the stepping starts from x = 0, where ``Phi_+`` (the solution of the
    1/x expansion at +inf) is known in closed form from the Weber functions
    at the origin (complex Gamma functions, :func:`_origin_column`), as is
    the connection ``N`` to the expansion at -inf (the Landau-Zener
    amplitude ``e^{-pi mu}``); a batch case starts each side's walk at 0 or
    at the end +-X of the middle, whichever sweeps less phase (the scalar
    path steps the middle from 0 once per k, cached).  Calls whose whole
    range lies inside it are stepped from t = 0 with offsets formed in
    double-double.

* ``k >= 10`` (weak torque / strong transverse rate, including U -> 0): the
  uniform superadiabatic (WKB) solution.  The slow solution of the Riccati
  form of Romano's Eq. 7, ``w = chi2/chi1 = tan(theta/2) + sum_n lam^-n
  S^(2n-1) P_n(C)``, ``lam = k^2/2``, ``C = cos theta``, ``S = sin theta``,
  ``theta = atan2(|omega_perp|, omega_u)``, with polynomials P_n from an exact
  recursion (:func:`_adiabatic_polys`), truncated where the terms are < 1e-17
  (~15 terms at k = 10, 7 at k = 30).  Its only neglected part is the
  Landau-Zener (Stokes) term ``~exp(-pi k^2/4) < 1e-34``.  The phase is
  ``(1/2) int |omega| dt`` (closed form, evaluated in double-double in a
  cancellation-free difference form that tends to ``|omega0| t / 2`` as U -> 0,
  with a double-double asinh) plus polynomial corrections in C.  Cost O(1) per time, any horizon.
  Phases are reduced modulo 2 pi by :func:`rigidspin.special.eft.reduce_2pi`
  (double-double, shared with the axisymmetric module); a phase of
  ``2**52`` rad (4.5e15) or more is refused with ValueError, since there one
  rounding step of ``t`` turns the body by about a radian.

* Limits: ``|gamma| = 0`` (rate along the torque: rotation about u by
  ``r0 t + U t^2/2``, elementary); ``U t^2/2 <= 2^-54`` rad
  (:data:`TORQUE_FREE_THRESHOLD`; torque-free, ``R = R0 expm(skew(omega0) t)``,
  exact to rounding there, and the superadiabatic route is smooth across it);
  r0 = 0 and the stereographic pole need nothing special (no w_k, no c_k).

Double-double inputs of the phases: every scalar that multiplies an unbounded
power of t, ``|omega0|``, ``U = |M| / I`` (from the torque and the inertia
themselves in :func:`sphere`), ``r0 = omega0 . u`` and
``g^2 = |omega0 x u|^2``, is formed in double-double from the double inputs
(exact products, :func:`rigidspin.special.eft.dd_dot`), as are ``t^2`` and
``s = r0 + U t``.  The torque axis u and the frame K are rounded doubles; they
enter only through conjugations, which cost ~1e-16 rad at any t.

Measured against the solution of the same double inputs at 50 digits (mpmath:
closed forms for the fixed-axis and torque-free paths, Weber functions
``D_nu`` for the oblique case, the leading adiabatic form for k >= 1e8), at
t = 1e6 and 1e8 s: fixed axis (omega0 = 0 or parallel to the torque) and
torque-free <= 5e-16 rad; oblique, 1/x expansion only <= 1.2e-15 rad,
superadiabatic route (k = 42, and weak torques k = 1e8, 4e10) <= 1.3e-15 rad;
a 1F1/Taylor x-range that crosses the stepped middle carries a bounded
error, the same at t = 1e2 s (40 random such cases: max 3.1e-14, median
3.8e-15 rad with the middle stepped from x = 0; the rest is the rounding of
k to a double; before the double-double phases: 1e-8 rad at 1e6 s and up to
2.6e-4 rad at 1e8 s on these paths).

Measured accuracy (tests/analytic/test_spherical.py; reference DOP853 at
rtol 1e-13, i.e. the integrator's own error dominates): attitude error
<= 1e-11 rad over >= 100 revolutions on random cases, <= 4e-13 rad on the
k sweep (k = 0.05 ... 1e4); omega exact (<= 1e-12 relative); both routes
agree to <= 1e-13 (1 + angle) at the switch; flow property to 1e6 s (and 1e8 s)
within ~1e-16 x angle turned; ODE residual by 4th-order central differences
<= 5e-13 relative at t = 1e2 ... 1e8 s.  Romano's own Eqs. 8-12 evaluated with
:func:`rigidspin.special.hyp1f1.hyp1f1` (constants by Moebius inversion,
erratum 1) agree with this solution to <= 1e-14.

Measured cost (benchmarks/bench_hyp1f1.py, shared 2-core machine): 7-14 us
per time in batches of 1000 at t = 1e2, 1e4, 1e6 s (flat within 1.9x); a
single-time call costs 1.4-4.6 ms (numpy overhead; the double-double phase).

References
----------
M. Romano, "Exact analytic solutions for the rotation of an axially symmetric
rigid body subjected to a constant torque", Celest. Mech. Dyn. Astr. 101 (2008)
375-390, Sec. 3.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..rotations import axis_angle_dcm, dcm_from_quaternion
from ..special.eft import MAX_PHASE, dd_add, dd_div, dd_dot, dd_mul, dd_norm, dd_sqrt, reduce_2pi
from ..special.eft import two_prod as _two_prod
from ..special.eft import two_sum as _two_sum
from ._common import as_times, numpy_work, resolve_engine

__all__ = ["sphere_attitude", "sphere", "frame_K", "attitude_batch", "sphere_batch"]

_SZ = np.array([[1.0, 0.0], [0.0, -1.0]], dtype=complex)
_SX = np.array([[0.0, 1.0], [1.0, 0.0]], dtype=complex)
_TWO_PI = 2.0 * np.pi
#: beyond this k = |gamma|/sqrt(U) the 1/x expansion needs X ~ 0.1 k^2 > 1e4
_K_ASYM_MAX = 300.0
#: torque-free switch: if U t^2 / 2 (the largest rotation the torque can add) is
#: below this (rad), R0 expm(skew(omega0) t) is exact to rounding
TORQUE_FREE_THRESHOLD = 2.0**-54


# --------------------------------------------------------------------------
# double-double helpers (error-free transformations) for the huge phases
# --------------------------------------------------------------------------


_LN2_HI = 0.6931471805599453
_LN2_LO = 2.3190468138462996e-17


#: 1/n for n = 1 .. 13 as double-double pairs (the Taylor coefficients of exp)
_INV_N = tuple(dd_div((1.0, 0.0), (float(n), 0.0)) for n in range(1, 14))


def _dd_exp_small(r):
    """exp(r) for a double-double ``r``, ``|r| <= 0.36``: exp(r/32) by 13 Taylor terms
    (remainder < 1e-35), then squared 5 times (each squaring doubles the relative
    error: ~1e-31 in all)."""
    r = (r[0] / 32.0, r[1] / 32.0)  # exact
    t = (np.ones_like(r[0]), np.zeros_like(r[0]))
    for inv_n in _INV_N[::-1]:
        t = dd_add(dd_mul(dd_mul(t, r), inv_n), (1.0, 0.0))
    for _ in range(5):
        t = dd_mul(t, t)
    return t


def _dd_log(v):
    """ln of a positive double-double: Newton on exp, l = l0 + (v - e^l0) e^-l0."""
    l0 = np.log(v[0])
    n = np.round(l0 / _LN2_HI)
    # r = l0 - n ln2 (double-double)
    p, pe = _two_prod(n, _LN2_HI)
    rh, rl = _two_sum(l0, -p)
    eh, el = _dd_exp_small(_two_sum(rh, rl - pe - n * _LN2_LO))
    eh, el = np.ldexp(eh, n.astype(int)), np.ldexp(el, n.astype(int))
    dh, dl = dd_add(v, (-eh, -el))
    return _two_sum(l0, (dh + dl) / eh)


def _asinh_series_coeffs(n=12):
    """a_j of asinh(y) / y = sum_j a_j y^(2j), a_j = (-1)^j C(2j, j) / (4^j (2j + 1)), as dd pairs."""
    from math import comb

    return tuple(dd_div(((-1.0) ** j * comb(2 * j, j), 0.0), (4.0**j * (2 * j + 1), 0.0))
                 for j in range(n + 1))


_ASINH_A = _asinh_series_coeffs()
#: below this |y| asinh(y) / y is summed as its series (12 terms: remainder < 2**-120)
_ASINH_SERIES_MAX = 2.0**-5


def _dd_asinh_ratio(y):
    """asinh(y) / y (1 at y = 0) for a double-double ``y``, to ~1e-30 relative at every y.

    Series for ``|y| < 2**-5``; else ``ln(|y| + sqrt(y^2 + 1)) / |y|`` (no cancellation:
    the log is >= 0.031 there).
    """
    yh = np.abs(np.asarray(y[0], dtype=float))
    yl = np.where(np.asarray(y[0]) < 0, -np.asarray(y[1], dtype=float), y[1])
    oh, ol = np.empty_like(yh), np.empty_like(yh)
    small = yh < _ASINH_SERIES_MAX
    if np.any(small):  # series (Horner in y^2, double-double)
        ys = (yh[small], yl[small])
        y2 = dd_mul(ys, ys)
        acc = _ASINH_A[-1]
        for a in _ASINH_A[-2::-1]:
            acc = dd_add(dd_mul(acc, y2), a)
        oh[small], ol[small] = acc
    big = ~small
    if np.any(big):  # log form
        yb = (yh[big], yl[big])
        r = dd_sqrt(dd_add(dd_mul(yb, yb), (1.0, 0.0)))
        oh[big], ol[big] = dd_div(_dd_log(dd_add(yb, r)), yb)
    return oh, ol


def _dd_asinh(y):
    """asinh(y) for a double-double ``y`` (odd, relative accuracy ~1e-30)."""
    return dd_mul(_dd_asinh_ratio(y), y)


# --------------------------------------------------------------------------
# the scaled Landau-Zener system (*)
# --------------------------------------------------------------------------
def _taylor_step(F, c, h, k):
    """Propagate fundamental matrices ``F`` (N,2,2) from ``x = c`` to ``c + h``.

    Taylor coefficients of (*) about c: with ``A0 = c sz + k sx`` and
    ``b_n = T_n h^n``, ``(n+1) b_{n+1} = (i h / 2)(A0 b_n + h sz b_{n-1})``.
    ``c``, ``h`` shape (N,).  Requires ``|h| * sqrt(c^2 + k^2) / 2`` moderate
    (<= ~3); terms are summed until negligible.
    """
    c = np.asarray(c, dtype=float)
    h = np.asarray(h, dtype=float)
    A0 = c[:, None, None] * _SZ + k * _SX
    ih2 = 0.5j * h[:, None, None]
    b_prev = np.zeros_like(F)
    b = F.astype(complex)
    out = b.copy()
    scale = np.abs(F).max()
    for n in range(200):
        b_next = ih2 * (A0 @ b + h[:, None, None] * (_SZ @ b_prev)) / (n + 1)
        out = out + b_next
        b_prev, b = b, b_next
        if n > 4 and np.abs(b).max() + np.abs(b_prev).max() < 1e-18 * scale:
            break
    return out


def _step_size(c, k):
    """Step with local phase ``|h| sqrt(c^2 + k^2 + |h| |c|) / 2 <= 1.5``."""
    w = 0.5 * np.sqrt(c * c + k * k)
    h = 1.5 / max(w, 1e-3)
    # allow for the growth of |x| across the step
    return min(h, 1.5 / max(0.5 * np.sqrt((abs(c) + h) ** 2 + k * k), 1e-3), 2.0)


@functools.lru_cache(maxsize=64)
def _full_middle(k, mu_hi, mu_lo):
    """Nodes (offsets from x = 0, -X to X), F there with F(0) = Phi_+(0), and N, for k and
    ``mu = k^2/4`` (double-double): the middle stepped from its centre, where
    :func:`_origin_column` gives Phi_+ and N in closed form."""
    X, _ = _asym_plan(k)
    a, b, na, nb = (np.asarray(v).reshape(()) for v in _origin_column((np.array([mu_hi]), np.array([mu_lo]))))
    P0 = _su2(a, b)
    up = _node_offsets(0.0, X, k)
    dn = _node_offsets(0.0, -X, k)
    ds = np.concatenate([dn[::-1], up[1:]])
    Fs = np.concatenate([_stepped(0.0, dn, P0, k)[::-1], _stepped(0.0, up, P0, k)[1:]])
    N = _su2(na, nb)
    for arr in (ds, Fs, N):
        arr.setflags(write=False)
    return ds, Fs, N


@functools.lru_cache(maxsize=64)
def _asym_coeffs(k, nmax=400):
    """f_n, g_n of the large-|x| expansion (recurrence in the module docstring)."""
    mu = 0.25 * k * k
    f = [1.0 + 0j]
    g = [0.5 * k + 0j]
    for n in range(1, nmax):
        gp = g[-1]
        f.append(k * (1j * mu - 2 * n + 1) * gp / (4 * n))
        g.append((mu + 2j * n) * (1j * mu - 2 * n + 1) * gp / (2 * n))
        if abs(g[-1]) > 1e250 or abs(f[-1]) > 1e250:
            break
    f, g = np.array(f), np.array(g)
    f.setflags(write=False)
    g.setflags(write=False)
    return f, g


@functools.lru_cache(maxsize=64)
def _asym_plan(k):
    """Radius X(k) and number of terms for the asymptotic expansion at |x| >= X.

    Chosen so that the smallest term is < 1e-17 while the largest term stays
    <= 4 (no cancellation beyond a couple of bits).  X grows like ~0.1 k^2
    (k = 20: X = 44); for k > _K_ASYM_MAX no expansion is used (X = inf) and
    the whole range is Taylor-stepped.
    """
    if k > _K_ASYM_MAX:
        return np.inf, 0
    f, g = _asym_coeffs(k)
    X = 8.0
    while X < 1e8:
        mag = np.maximum(np.abs(f), np.abs(g) / X)
        logt = np.log(mag + 1e-300) - 2 * np.arange(mag.size) * np.log(X)
        small = np.nonzero(logt < np.log(1e-17))[0]
        if small.size:
            nt = int(small[0])
            if np.all(logt[: nt + 1] < np.log(4.0)) and (
                nt == 0 or np.all(np.diff(logt[nt - 1 : nt + 1]) < 0)
            ):
                return X, nt + 1
        X *= 1.1
    return np.inf, 0  # pragma: no cover - k <= _K_ASYM_MAX always succeeds


def _asym_fund(x, k, nt, theta_red):
    """Fundamental matrix ``[[a, -conj b], [b, conj a]]`` of (*) at |x| >= X.

    ``theta_red`` = Theta(x) = x^2/4 + mu ln|x| reduced mod 2 pi, given by caller.
    """
    f, g = _asym_coeffs(k)
    f, g = f[:nt], g[:nt]
    x = np.asarray(x, dtype=float)
    y = 1.0 / (x * x)
    F = np.zeros(x.shape, complex)
    G = np.zeros(x.shape, complex)
    for n in range(nt - 1, -1, -1):  # Horner in 1/x^2
        F = F * y + f[n]
        G = G * y + g[n]
    G = G / x
    e = np.exp(1j * theta_red)
    return _su2(e * F, e * G)


def _inv_su2(F):
    """Inverse of a matrix ``c * SU(2)`` (c > 0): ``F^H / det``."""
    det = (F[..., 0, 0] * F[..., 1, 1] - F[..., 0, 1] * F[..., 1, 0]).real
    return np.conj(np.swapaxes(F, -1, -2)) / det[..., None, None]


#: Stirling's series of ln Gamma (DLMF 5.11.1): B_2m / (2m (2m - 1)), m = 1 .. 8; at |w| >= 10
#: the first omitted term is < 2e-18
_STIRLING = (1 / 12, -1 / 360, 1 / 1260, -1 / 1680, 1 / 1188, -691 / 360360, 1 / 156, -3617 / 122400)
_R_STIRLING = 10.0
_PI4_HI, _PI4_LO = 0.7853981633974483, 3.061616997868383e-17  # pi / 4 as a double-double


def _arg_gamma(x0, y):
    """Im ln Gamma(x0 + i y) (the branch continuous from 0 at y = 0) as a double-double pair.

    ``x0 > 0`` a float, ``y = (hi, lo)`` double-double arrays (M,) with ``hi >= 0``. The
    recurrence ``ln Gamma(z) = ln Gamma(z + n) - sum_j ln(z + j)`` shifts to ``|w| >= 10``,
    ``w = z + n`` (the arguments of the ``z + j`` summed two at a time: a product of two has
    an argument below pi), then Stirling's series,
    ``Im ln Gamma(w) = y ln|w| + (Re w - 1/2) arg w - y + Im sum_m c_m w^(1 - 2m)``.
    ``ln|w|`` is a double-double (``|w|^2`` formed exactly), and the sum is carried in
    double-double, so the result's error is that of the few arctangents, ~1e-15 absolute for
    ``y <= 12.5`` where the value reaches ~20 (tests/analytic/test_spherical.py, against
    mpmath); a plain double sum would be off by an ulp of the larger partial terms (~35).
    """
    yh, yl = (np.asarray(v, dtype=float) for v in y)
    R = _R_STIRLING
    n = np.maximum(0.0, np.ceil(np.sqrt(np.maximum(R * R - yh * yh, 0.0)) - x0))
    sh, sl = np.zeros_like(yh), np.zeros_like(yh)
    for j in range(0, int(n.max(initial=0.0)), 2):
        a = x0 + j
        two = j + 1 < n
        # (a + i y)(a + 1 + i y), or a + i y alone for the last of an odd count
        re = np.where(two, a * (a + 1.0) - yh * yh, a)
        im = np.where(two, yh * (2.0 * a + 1.0), yh)
        sh, sl = dd_add((sh, sl), (np.where(j < n, np.arctan2(im, re), 0.0), 0.0))
    r = x0 + n
    q = dd_add(_two_prod(r, r), _two_prod(yh, yh))  # |w|^2
    lh, ll = _dd_log(q)
    t = dd_mul((yh, yl), (0.5 * lh, 0.5 * ll))  # y ln|w|
    t = dd_add(t, _two_prod(r - 0.5, np.arctan2(yh, r)))
    t = dd_add(t, (-yh, -yl))
    t = dd_add(t, (-sh, -sl))
    u = 1.0 / (r + 1j * yh)
    u2 = u * u
    s = np.full(yh.shape, _STIRLING[-1], dtype=complex)
    for c in _STIRLING[-2::-1]:
        s = s * u2 + c
    return dd_add(t, ((s * u).imag, 0.0))


def _origin_column(mu):
    """First column ``(a, b)`` of ``Phi_+(0)`` and of the connection ``N = Phi_-^-1 Phi_+``.

    ``mu = k^2 / 4`` as a double-double pair of arrays. ``Phi_+`` is the solution of (*) whose
    1/x expansion holds at ``x -> +inf``; its first component is
    ``exp(-pi mu / 4) D_{i mu}(e^{-i pi/4} x)`` (the D_nu of DLMF 12.9.1 with
    ``z^{i mu} exp(-z^2/4) = exp(pi mu/4) exp(i Theta)``), and the second follows from (*),
    ``chi2 = (2 / (i k)) chi1' - x chi1 / k``. With DLMF 12.2.6-7 at ``z = 0`` and
    ``|Gamma(1/2 + i y)|^2 = pi / cosh(pi y)``, ``|Gamma(i y)|^2 = pi / (y sinh(pi y))``
    (DLMF 5.4.3-4, ``y = mu/2``):

        a = sqrt((1 + e^{-pi mu}) / 2) exp(i (mu/2 ln 2 + arg Gamma(1/2 + i mu/2))),
        b = sqrt((1 - e^{-pi mu}) / 2) exp(i (mu/2 ln 2 + arg Gamma(1 + i mu/2) - pi/4)).

    ``Phi_-(x) = sz Phi_+(-x) sz`` (``sz chi(-x)`` solves (*) and the expansion's f is even,
    g odd in x), so ``N = sz Phi_+(0)^-1 sz Phi_+(0)`` has the first column
    ``(|a|^2 - |b|^2, 2 a b) = (e^{-pi mu}, 2 a b)``: the Landau-Zener amplitude in closed
    form. Checked against mpmath's ``pcfd`` and against stepping (*) from the expansion at X
    (tests/analytic/test_spherical.py). Returns ``a, b, na, nb`` (complex, complex, float, complex).
    """
    yd = (0.5 * np.asarray(mu[0], dtype=float), 0.5 * np.asarray(mu[1], dtype=float))
    l2 = dd_mul(yd, (_LN2_HI, _LN2_LO))
    al = reduce_2pi(*dd_add(l2, _arg_gamma(0.5, yd)))
    be = reduce_2pi(*dd_add(dd_add(l2, _arg_gamma(1.0, yd)), (-_PI4_HI, -_PI4_LO)))
    pm = np.pi * (yd[0] + yd[0])
    e = np.exp(-pm)
    a = np.sqrt(0.5 + 0.5 * e) * np.exp(1j * al)
    b = np.sqrt(-0.5 * np.expm1(-pm)) * np.exp(1j * be)
    return a, b, e, 2.0 * a * b


def _su2(a, b):
    """The matrices ``[[a, -conj b], [b, conj a]]`` of first columns (a, b)."""
    a, b = np.asarray(a, dtype=complex), np.asarray(b, dtype=complex)
    out = np.empty(a.shape + (2, 2), complex)
    out[..., 0, 0], out[..., 1, 0] = a, b
    out[..., 0, 1], out[..., 1, 1] = -np.conj(b), np.conj(a)
    return out


def _sweep_phase(x, k):
    """``(1/2) int_0^|x| sqrt(s^2 + k^2) ds``, the phase a Taylor walk from 0 to x sweeps (its cost)."""
    x = np.abs(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        v = 0.25 * (x * np.sqrt(x * x + k * k) + k * k * np.arcsinh(x / k))
    return np.where(k > 0, v, 0.25 * x * x)


def _node_offsets(xa, db, k):
    """Taylor-step node offsets d (from 0 to db inclusive) about x = xa + d."""
    ds = [0.0]
    d = 0.0
    sg = 1.0 if db > 0 else -1.0
    tol = 1e-13 * max(abs(db), 1e-300)
    while sg * (db - d) > tol:
        h = min(_step_size(xa + d, k), sg * (db - d))
        d = db if sg * (db - (d + sg * h)) <= tol else d + sg * h
        ds.append(d)
    return np.array(ds)


def _stepped(xa, ds, Fa, k):
    """Fundamental matrices at ``x = xa + ds`` (``ds[0] = 0``, where F = Fa)."""
    n = ds.size - 1
    Fs = np.empty((ds.size, 2, 2), complex)
    Fs[0] = Fa
    if n:
        T = _taylor_step(np.broadcast_to(np.eye(2, dtype=complex), (n, 2, 2)),
                         xa + ds[:-1], np.diff(ds), k)
        for j in range(n):
            Fs[j + 1] = T[j] @ Fs[j]
    return Fs


class _Chi:
    """A fundamental matrix F(x) of (*) on the x-range of one call.

    F = Phi_+ (asymptotic) for x >= X and Phi_- N for x <= -X; in between
    Taylor-stepped nodes: over the whole middle from Phi_+(0) (closed form) when
    the call reaches past X, or over the part the call needs from its t = 0
    point when all points lie inside it (so the cost is bounded by the middle
    region, and by the phase actually swept).  Any fundamental matrix gives the same propagator
    ``F(x1) F(x0)^-1``.  Points are given as ``s = s_hi + s_lo`` (rad/s,
    ``x = s / sqrt(U)``); inside the middle region they are located by their
    offset from an anchor, formed in double-double, so that tiny x-ranges far
    from x = 0 (weak torques) keep full relative accuracy.
    """

    def __init__(self, k, U, s_hi, s_lo, mu=None):
        # U (and mu = k^2/4 = g^2/(4U)) as double-double pairs: they scale the
        # unbounded phase Theta; plain doubles are accepted (lo = 0)
        self.Ud = (float(U[0]), float(U[1])) if isinstance(U, tuple) else (float(U), 0.0)
        self.k = float(k)
        self.U = self.Ud[0]
        self.sq = np.sqrt(self.U)
        self.sqd = dd_sqrt(self.Ud)
        self.X, self.nt = _asym_plan(self.k)
        self.mu = 0.25 * self.k**2
        self.mud = (self.mu, 0.0) if mu is None else (float(mu[0]), float(mu[1]))
        k, X = self.k, self.X
        x = (s_hi + s_lo) / self.sq
        lo, hi = float(np.min(x)), float(np.max(x))
        self._N = np.eye(2, dtype=complex)
        self._nodes = None
        if (hi >= X and lo >= X) or (hi <= -X and lo <= -X):
            return  # one asymptotic side only
        if hi >= X or lo <= -X:
            # the whole middle, stepped once per k from x = 0 and cached
            self._anchor = (0.0, 0.0, 0.0)
            ds, Fs, self._N = _full_middle(k, *self.mud)
        else:
            # anchor at the last point (the initial state, t = 0)
            self._anchor = (float(s_hi[-1]), float(s_lo[-1]), float(x[-1]))
            xa = float(x[-1])
            d = self._offset(s_hi, s_lo)
            I2 = np.eye(2, dtype=complex)
            up = _node_offsets(xa, max(float(d.max()), 0.0), k)
            dn = _node_offsets(xa, min(float(d.min()), 0.0), k)
            Fu, Fd = _stepped(xa, up, I2, k), _stepped(xa, dn, I2, k)
            ds = np.concatenate([dn[::-1], up[1:]])
            Fs = np.concatenate([Fd[::-1], Fu[1:]])
        order = np.argsort(ds)
        self._nodes = (ds[order], Fs[order])

    def _offset(self, s_hi, s_lo):
        ah, al, _ = self._anchor
        dh, dl = dd_add((s_hi, s_lo), (-ah, -al))
        return (dh + dl) / self.sq

    def F_at(self, s_hi, s_lo):
        """F at ``x = (s_hi + s_lo) / sqrt(U)`` (s in rad/s, double-double)."""
        s_hi = np.atleast_1d(np.asarray(s_hi, dtype=float))
        s_lo = np.atleast_1d(np.asarray(s_lo, dtype=float))
        x = (s_hi + s_lo) / self.sq
        out = np.empty(x.shape + (2, 2), complex)
        pos = x >= self.X
        neg = x <= -self.X
        mid = ~(pos | neg)
        for sel in (pos, neg):
            if np.any(sel):
                # Theta = s^2/(4U) + mu ln|x| (x = s / sqrt(U)), all in
                # double-double (s^2/(4U) grows like U t^2/4, mu ln|x| like
                # ln t), reduced mod 2 pi
                ss = (s_hi[sel], s_lo[sel])
                q = dd_div(dd_mul(ss, ss), (4.0 * self.Ud[0], 4.0 * self.Ud[1]))
                xd = dd_div(ss, self.sqd)
                ax = (np.abs(xd[0]), np.where(xd[0] < 0, -xd[1], xd[1]))
                th = reduce_2pi(*dd_add(q, dd_mul(self.mud, _dd_log(ax))))
                out[sel] = _asym_fund(x[sel], self.k, self.nt, th)
        if np.any(neg):
            out[neg] = out[neg] @ self._N
        if np.any(mid):
            dn, Fn = self._nodes
            dm = self._offset(s_hi[mid], s_lo[mid])
            j = np.clip(np.searchsorted(dn, dm), 0, dn.size - 1)
            jm = np.maximum(j - 1, 0)
            j = np.where(np.abs(dn[jm] - dm) < np.abs(dn[j] - dm), jm, j)
            xa = self._anchor[2]
            out[mid] = _taylor_step(Fn[j], xa + dn[j], dm - dn[j], self.k)
        return out


# --------------------------------------------------------------------------
# large k: the uniform adiabatic (superadiabatic WKB) solution of (*)
# --------------------------------------------------------------------------
def _adiabatic_polys(nmax=40):
    """P_n(C) of the slow Riccati solution ``w = w0 + sum_n lam^-n S^(2n-1) P_n(C)``.

    Derivation (this module; not in Romano): w = chi2/chi1 solves Romano's
    Eq. 7 in the scaled form ``dw/dxi = i lam (1 - 2 xi w - w^2)``, ``xi = x/k``,
    ``lam = k^2/2``.  With ``C = cos(theta) = xi/rho``, ``S = sin(theta) = 1/rho``,
    ``rho = sqrt(1 + xi^2)``, the adiabatic root is ``w0 = tan(theta/2)`` and the
    formal series in 1/lam has ``d_n = S^(2n-1) P_n(C)`` with
    ``P_1 = -i (1 - C)/2`` and
    ``P_n = [i(-(2n-3) C P_{n-1} + (1 - C^2) P_{n-1}') - sum_{j=1}^{n-1} P_j P_{n-j}] / 2``.
    Even n: real; odd n: imaginary.  The phase correction
    ``lam int d_2m dxi = lam int (1 - C^2)^(2m-2) P_2m(C) dC`` is a polynomial too.
    """
    from numpy.polynomial import polynomial as npp

    Ps = [None, np.array([-0.5j, 0.5j])]
    for n in range(2, nmax + 1):
        q = Ps[n - 1]
        t1 = -(2 * n - 3) * npp.polymulx(q)
        t2 = npp.polymul([1.0, 0.0, -1.0], npp.polyder(q))
        acc = np.zeros(1, complex)
        for j in range(1, n):
            acc = npp.polyadd(acc, npp.polymul(Ps[j], Ps[n - j]))
        Ps.append(0.5 * npp.polysub(1j * npp.polyadd(t1, t2), acc))
    Qs = {}
    for m in range(1, nmax // 2 + 1):
        integrand = npp.polymul(npp.polypow([1.0, 0.0, -1.0], 2 * m - 2), Ps[2 * m].real)
        Qs[m] = npp.polyint(integrand)  # zero at C = 0
    Cg = np.linspace(-1.0, 1.0, 801)
    Sg = np.sqrt(1.0 - Cg**2)
    mx = np.array([0.0] + [np.abs(Sg ** (2 * n - 1) * npp.polyval(Cg, Ps[n])).max()
                           for n in range(1, nmax + 1)])
    return Ps, Qs, mx


_ADI = None
#: k above which the adiabatic series (error ~ exp(-pi k^2/4)) is used
_K_ADIABATIC = 10.0


def _adiabatic_plan(k):
    global _ADI
    if _ADI is None:
        _ADI = _adiabatic_polys()
    Ps, Qs, mx = _ADI
    lam = 0.5 * k * k
    n = np.arange(mx.size)
    terms = mx * np.exp(-n * np.log(lam))
    small = np.nonzero((terms < 1e-17) & (n > 0))[0]
    if not small.size:  # pragma: no cover - k >= _K_ADIABATIC
        raise RuntimeError(f"adiabatic series does not converge for k = {k:g}")
    nmax = int(small[0])
    if nmax % 2:
        nmax += 1
    return lam, nmax


@functools.lru_cache(maxsize=64)
def _adiabatic_combined(k):
    """For one k: R(C) = sum lam^-n (1-C^2)^(n-1) P_n(C) and the phase
    correction K(C) = lam sum_m lam^-2m Q_m(C), each as one polynomial."""
    from numpy.polynomial import polynomial as npp

    lam, nmax = _adiabatic_plan(k)
    Ps, Qs, _ = _ADI
    R = np.zeros(1, complex)
    K = np.zeros(1)
    one_m_c2 = np.array([1.0, 0.0, -1.0])
    for n in range(1, nmax + 1):
        R = npp.polyadd(R, lam**-n * npp.polymul(npp.polypow(one_m_c2, n - 1), Ps[n]))
        if n % 2 == 0:
            K = npp.polyadd(K, lam ** (1 - n) * Qs[n // 2])
    R.setflags(write=False)
    K.setflags(write=False)
    return R, K


def _su2_of_w(w):
    """The SU(2) matrix [[a, -a w*], [a w, a]], a = 1/sqrt(1 + |w|^2), of a stereographic variable w."""
    a = 1.0 / np.sqrt(1.0 + np.abs(w) ** 2)
    M = np.empty(np.shape(w) + (2, 2), complex)
    M[..., 0, 0] = a
    M[..., 0, 1] = -a * np.conj(w)
    M[..., 1, 0] = a * w
    M[..., 1, 1] = a
    return M


def _adiabatic_frame(s, g, k):
    """M(x) = [[a, -a conj(w)], [a w, a]] and the phase correction at s (rad/s).

    ``theta = atan2(g, s)`` is the angle of omega from the torque axis; all
    quantities depend on s, g only through C, S (no large intermediate numbers).
    """
    Rpoly, Kpoly = _adiabatic_combined(float(k))
    from numpy.polynomial import polynomial as npp

    s = np.asarray(s, dtype=float)
    E = np.hypot(s, g)
    C = s / E
    S = g / E
    # w0 = tan(theta/2), without cancellation on either side
    w0 = np.where(s >= 0, g / (E + s), (E - s) / g)
    # delta = sum_n lam^-n S^(2n-1) P_n(C) = S R(C)
    delta = S * npp.polyval(C, Rpoly)
    corr = npp.polyval(C, Kpoly)
    return _su2_of_w(w0 + delta), corr


def _dd_half_angle(r0, s1, g, g2, U, t):
    """``J = (1/2) int_0^t |omega| dt'`` = ``(F(s1) - F(r0)) / (2U)`` in double-double.

    ``F(s) = (s E + g^2 asinh(s/g)) / 2``, ``E = sqrt(s^2 + g^2)`` (the leading
    adiabatic phase, ``(1/4)(x E_x + k^2 asinh(x/k))``), written without the
    1/U cancellation (so that U -> 0 gives ``|omega0| t / 2``):
    ``s1 E1 - s0 E0 = (ds/2)[(E1+E0) + (s1+s0)^2/(E1+E0)]`` and, for s0 s1 > 0,
    ``asinh(s1/g) - asinh(s0/g) = asinh(D)``, ``D = ds (s1+s0)/(s1 E0 + s0 E1)``
    (``ds = s1 - s0 = U t``); for s0 s1 <= 0 the two asinh add.  Every
    quantity is a double-double pair (``r0``, ``g``, ``g2 = g^2``, ``U`` from
    the inputs, ``s1 = r0 + U t``; ``t`` double), so J, which grows like
    ``|omega| t / 2``, is formed to ~1e-30 relative: no step cancels.
    """
    n = t.shape
    r0 = (float(r0[0]), float(r0[1]))
    E0 = dd_sqrt(dd_add(dd_mul(r0, r0), g2))
    E1 = dd_sqrt(dd_add(dd_mul(s1, s1), g2))
    sp = dd_add(s1, r0)
    Es = dd_add(E1, E0)
    term1 = dd_mul(dd_add(Es, dd_div(dd_mul(sp, sp), Es)), (0.125 * t, np.zeros(n)))
    same = r0[0] * s1[0] > 0
    g2q = (0.25 * g2[0], 0.25 * g2[1])
    th, tl = np.empty(n), np.empty(n)
    if np.any(same):
        a, b, c, e = (x[same] for x in (*s1, *E1))
        ts = (t[same], np.zeros(a.size))
        den = dd_add(dd_mul((a, b), E0), dd_mul(r0, (c, e)))  # s1 E0 + s0 E1
        DoverU = dd_div(dd_mul(ts, (sp[0][same], sp[1][same])), den)
        ratio = _dd_asinh_ratio(dd_mul(U, DoverU))
        th[same], tl[same] = dd_mul(dd_mul(g2q, ratio), DoverU)
    if not np.all(same):
        d = ~same
        sd = (s1[0][d], s1[1][d])
        r0d = (np.full(sd[0].shape, r0[0]), np.full(sd[0].shape, r0[1]))
        dif = dd_add(_dd_asinh(dd_div(sd, g)), _dd_asinh(dd_div(r0d, (-g[0], -g[1]))))
        th[d], tl[d] = dd_div(dd_mul(g2q, dif), U)
    term2 = (th, tl)
    return dd_add(term1, term2)


def _propagator_adiabatic(t, r0, g, g2, U):
    """W_chi(t) = F(x1) F(x0)^-1 from the adiabatic solution (k >= _K_ADIABATIC).

    ``r0``, ``g``, ``g2 = g^2``, ``U`` are double-double pairs (of the given
    double inputs); ``t`` (N,) s.
    """
    k = g[0] / np.sqrt(U[0])
    s1 = dd_add(r0, dd_mul(U, (t, np.zeros_like(t))))  # s = r0 + U t
    M1, c1 = _adiabatic_frame(s1[0] + s1[1], g[0], k)
    M0, c0 = _adiabatic_frame(np.array([r0[0] + r0[1]]), g[0], k)
    # J = (1/2) int |omega| dt: the unbounded phase, in double-double, reduced
    # modulo 2 pi; the corrections c(C) are bounded (polynomials in C)
    J_red = reduce_2pi(*_dd_half_angle(r0, s1, g, g2, U, t))
    dphi = J_red + (c1 - c0[0])
    e = np.exp(1j * dphi)
    Dg = np.zeros(t.shape + (2, 2), complex)
    Dg[..., 0, 0] = e
    Dg[..., 1, 1] = np.conj(e)
    M0h = np.conj(np.swapaxes(M0[0], -1, -2))
    return M1 @ Dg @ M0h


# --------------------------------------------------------------------------
# frames and SU(2) -> DCM
# --------------------------------------------------------------------------
def frame_K(u: ArrayLike) -> NDArray[np.float64]:
    """A constant rotation ``R_KB`` with ``R_KB u = e3`` (Romano Eq. 17).

    Built from Romano Eq. 18 with the papers' erratum 2
    (``beta = atan2(sqrt(u1^2 + u2^2), u3)``), i.e.
    ``R_KB = Ry(-beta) Rz(-alpha)`` as printed (passive elementary rotations).
    """
    u = np.asarray(u, dtype=float)
    u = u / np.linalg.norm(u)
    alpha = np.arctan2(u[1], u[0])  # Romano Eq. 18
    beta = np.arctan2(np.hypot(u[0], u[1]), u[2])  # erratum 2
    ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    Rb = np.array([[cb, 0.0, -sb], [0.0, 1.0, 0.0], [sb, 0.0, cb]])
    Ra = np.array([[ca, sa, 0.0], [-sa, ca, 0.0], [0.0, 0.0, 1.0]])
    return Rb @ Ra  # Romano Eq. 18


def _dcm_from_su2(V):
    """DCM of ``V = w I - i (x sx + y sy + z sz)`` (quaternion [x, y, z, w])."""
    w = V[..., 0, 0].real
    z = -V[..., 0, 0].imag
    y = -V[..., 0, 1].real
    x = -V[..., 0, 1].imag
    return dcm_from_quaternion(np.stack([x, y, z, w], axis=-1))


def sphere_attitude(
    t: ArrayLike,
    omega0: ArrayLike,
    omega_dot: ArrayLike,
    R0: ArrayLike | None = None,
    *,
    engine: str = "auto",
) -> NDArray[np.float64]:
    """Attitude for a body rate linear in time, ``omega(t) = omega0 + omega_dot t``.

    Exact closed-form solution of Romano Eq. 4 (``dR_NB/dt = R_NB Omega(omega)``)
    for ``omega`` in body components, linear in t: Romano Theorem 1 /
    Corollaries 1-2, evaluated through the SU(2) form (see module docstring).

    Parameters
    ----------
    t : array_like, shape (N,) or scalar
        Times, s (any real; t = 0 is the initial state; negative t runs backwards).
    omega0 : array_like, shape (3,)
        Body rate at t = 0, body components, rad/s.
    omega_dot : array_like, shape (3,)
        Constant body-frame angular acceleration, rad/s^2 (may be zero or
        parallel to ``omega0``).
    R0 : array_like, shape (3, 3), optional
        ``R_NB(0)`` (maps body to inertial components); identity by default.
    engine : {"auto", "numpy", "numba"}, optional
        "numba": the compiled route of :mod:`rigidspin.analytic._spherical_nb` (the same
        evaluation, equal to the numpy path to round-off, tests/analytic/test_spherical_nb.py),
        where it covers the case (the numpy path otherwise, and for every refusal's message);
        "numpy": the reference; "auto" (default): as :func:`._common.resolve_engine` chooses
        (numpy for a one-off call, compiled once the process's work pays for loading it).

    Returns
    -------
    R_NB : ndarray, shape (N, 3, 3) (or (3, 3) for scalar t)
        Rotation matrices mapping body to inertial components.
    """
    t1, scalar = as_times(t)
    w0 = np.asarray(omega0, dtype=float).reshape(3)
    wd = np.asarray(omega_dot, dtype=float).reshape(3)
    R0m = np.eye(3) if R0 is None else np.asarray(R0, dtype=float).reshape(3, 3)
    if not (np.all(np.isfinite(w0)) and np.all(np.isfinite(wd)) and np.all(np.isfinite(R0m))):
        raise ValueError(
            f"omega0, omega_dot and R0 must be finite, got omega0={w0}, omega_dot={wd}"
        )
    if t1.size == 0:
        return np.empty((0, 3, 3))
    R = _attitude_engine(t1, w0, wd, 1.0, R0m, engine)
    return R[0] if scalar else R


def _dd_cross(a, b):
    """``a x b`` of double 3-vectors, each component a double-double pair (exact
    products; exactly (0, 0) where the component is exactly zero)."""
    out = []
    for i, j in ((1, 2), (2, 0), (0, 1)):
        ph, pl = _two_prod(a[j], b[i])
        out.append(dd_add(_two_prod(a[i], b[j]), (-ph, -pl)))
    return out


def _attitude_engine(t1, w0, m, I, R0m, engine):
    """:func:`_attitude` on ``engine``: "numba" (or "auto" with numba) takes the compiled route of
    :func:`._spherical_nb.attitude_batch` for this one case (its fixed cost about a tenth of the numpy
    path's double-double arithmetic on small arrays) where it covers the case and no phase is refused;
    everything else (k >= 10, torque-free or parallel spin, a refusal and its message) is :func:`_attitude`'s."""
    if t1.size and _engine(engine, numpy_work("spherical", times=t1.size)) == "numba":
        from ._spherical_nb import attitude_one

        R = attitude_one(t1, w0, np.asarray(m, dtype=float), float(I), R0m)  # attitude_batch of one case
        if R is not None:
            return R
    return _attitude(t1, w0, m, I, R0m)


def _attitude(t1, w0, m, I, R0m):
    """R_NB at times ``t1`` (N,) for ``omega = w0 + (m / I) t`` (double inputs).

    The rate slope is ``m / I`` in exact arithmetic (``I = 1`` for
    :func:`sphere_attitude`; torque and inertia for :func:`sphere`, whose
    ``M / I`` would otherwise be rounded before the norms are taken).  Every
    scalar that multiplies an unbounded power of t, ``|omega0|``,
    ``U = |m| / I``, ``r0 = omega0 . u`` and ``g^2 = |omega0 x u|^2``, is
    formed in double-double from the inputs (exact products, :func:`dd_dot`),
    so the phases carry the solution of the given doubles to ~1e-30 relative
    before their reduction modulo 2 pi; the axis ``u`` and the frame K only
    enter through bounded conjugations (their rounding costs ~1e-16 rad at
    any t).
    """
    mn = dd_norm(m)  # |m|
    U = dd_div(mn, (I, 0.0))  # U = |omega_dot| = |m| / I
    if 0.5 * U[0] * float(np.max(t1 * t1)) <= TORQUE_FREE_THRESHOLD:
        # torque-free (Romano Thm 5 for the sphere): Romano Eq. 6 is exact for
        # constant omega, a rotation by |omega0| t about omega0; the neglected
        # torque adds at most U t^2 / 2 rad
        wn = dd_norm(w0)
        if wn[0] == 0.0:
            E = np.broadcast_to(np.eye(3), (t1.size, 3, 3)).copy()
        else:
            E = axis_angle_dcm(w0 / wn[0], reduce_2pi(*dd_mul(wn, (t1, np.zeros_like(t1)))))
        return R0m @ E
    zero = np.zeros_like(t1)
    # r0 = omega0 . u (Romano Eq. 19, third component), u = m / |m|
    r0 = dd_div(dd_dot(w0, m), mn)
    c = _dd_cross(w0, m)  # |omega0 x m| = g |m|
    if all(ci[0] == 0.0 and ci[1] == 0.0 for ci in c):
        # omega0 exactly parallel to the torque (or zero): rotation about u by
        # r0 t + U t^2 / 2 (Romano Eq. 3 integrated; Theorem 1 excludes it)
        ang = dd_add(dd_mul(r0, (t1, zero)), dd_mul((0.5 * U[0], 0.5 * U[1]), _two_prod(t1, t1)))
        return R0m @ axis_angle_dcm(m / mn[0], reduce_2pi(*ang))
    c2 = (0.0, 0.0)
    for ci in c:
        c2 = dd_add(c2, dd_mul(ci, ci))
    g2 = dd_div(c2, dd_dot(m, m))  # g^2 = p0^2 + q0^2 = |omega0 x m|^2 / |m|^2
    g = dd_sqrt(g2)
    RKB = frame_K(m)
    # phase of gamma = p0 + i q0 from R_KB (omega0 x m) = |m| (q0, -p0, 0)
    # (accurate even where omega0 is nearly along u, unlike R_KB omega0)
    cK = RKB @ np.array([ci[0] for ci in c])
    phi = np.arctan2(cK[0], -cK[1])
    k = g[0] / np.sqrt(U[0])
    if k >= _K_ADIABATIC:
        Wchi = _propagator_adiabatic(t1, r0, g, g2, U)
    else:
        ta = np.append(t1, 0.0)
        # s = r0 + U t (last entry: t = 0), double-double
        s_hi, s_lo = dd_add(r0, dd_mul(U, (ta, np.zeros_like(ta))))
        mu = dd_div(g2, (4.0 * U[0], 4.0 * U[1]))  # mu = k^2 / 4 (Romano: |nu + 1|)
        chi = _Chi(k, U, s_hi, s_lo, mu=mu)
        Fall = chi.F_at(s_hi, s_lo)
        F1, F0 = Fall[:-1], Fall[-1]
        Wchi = F1 @ _inv_su2(F0)
    # undo the phase of gamma: psi = D chi, D = diag(e^{-i phi/2}, e^{i phi/2})
    D = np.diag([np.exp(-0.5j * phi), np.exp(0.5j * phi)])
    Wpsi = D @ Wchi @ np.conj(D)
    V = np.conj(np.swapaxes(Wpsi, -1, -2))
    EK = _dcm_from_su2(V)
    return R0m @ RKB.T @ EK @ RKB  # Romano Eq. 16 (R_NB = R_BN^T)


def sphere(
    t: ArrayLike,
    I: float,
    torque: ArrayLike,
    omega0: ArrayLike,
    R0: ArrayLike | None = None,
    *,
    engine: str = "auto",
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Spherical body (I1 = I2 = I3 = I) under a constant body-fixed torque.

    Romano Theorem 1 / Corollary 2: ``omega(t) = omega0 + (torque / I) t``
    (Romano Eq. 3 with equal moments) and ``R_NB(t)`` from :func:`sphere_attitude`.

    Parameters
    ----------
    t : array_like, shape (N,) or scalar
        Times, s.
    I : float
        Moment of inertia, kg m^2 (> 0).
    torque : array_like, shape (3,)
        Body-fixed torque, N m.
    omega0 : array_like, shape (3,)
        Initial body rate, body components, rad/s.
    R0 : array_like, shape (3, 3), optional
        ``R_NB(0)``, body to inertial; identity by default.
    engine : {"auto", "numpy", "numba"}, optional
        As in :func:`sphere_attitude`.

    Returns
    -------
    omega : ndarray, shape (N, 3)
        Body rate, body components, rad/s.
    R_NB : ndarray, shape (N, 3, 3)
        Body-to-inertial rotation matrices.
    """
    I = float(I)
    if not I > 0:
        raise ValueError(f"I must be positive, got {I!r}")
    t1, scalar = as_times(t)
    M = np.asarray(torque, dtype=float).reshape(3)
    w0 = np.asarray(omega0, dtype=float).reshape(3)
    R0m = np.eye(3) if R0 is None else np.asarray(R0, dtype=float).reshape(3, 3)
    if not (np.isfinite(I) and np.all(np.isfinite(M)) and np.all(np.isfinite(w0))
            and np.all(np.isfinite(R0m))):
        raise ValueError(f"I, torque, omega0 and R0 must be finite, got I={I!r}, "
                         f"torque={M}, omega0={w0}")
    omega = w0 + (M / I) * t1[:, None]  # Romano Eq. 3 with I1 = I2 = I3
    # the attitude from M and I themselves: U = |M| / I in double-double
    R = _attitude_engine(t1, w0, M, I, R0m, engine) if t1.size else np.empty((0, 3, 3))
    if scalar:
        return omega[0], R[0]
    return omega, R


# --------------------------------------------------------------------------
# K cases at once (solve_batch): the same evaluation, vectorised over cases
# --------------------------------------------------------------------------
def _reduce_rows(hi, lo):
    """:func:`reduce_2pi` of (K, N) phases row by row; rows with a phase of ``2**52`` rad or more
    (or not finite) are returned as NaN and flagged (the caller re-runs them through the scalar
    path, whose ValueError is their message)."""
    bad = ~(np.max(np.abs(hi), axis=-1, initial=0.0) < MAX_PHASE)
    hi = np.where(bad[:, None], 0.0, hi)
    lo = np.where(bad[:, None], 0.0, lo)
    red = reduce_2pi(hi, lo)
    red[bad] = np.nan
    return red, bad


def _frame_K_batch(m):
    """:func:`frame_K` of each row of ``m`` (K, 3): ``R_KB`` (K, 3, 3), Romano Eq. 18 with erratum 2."""
    u = m / np.linalg.norm(m, axis=-1, keepdims=True)
    alpha = np.arctan2(u[:, 1], u[:, 0])  # Romano Eq. 18
    beta = np.arctan2(np.hypot(u[:, 0], u[:, 1]), u[:, 2])  # erratum 2
    ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    z, o = np.zeros_like(ca), np.ones_like(ca)
    Rb = np.stack([np.stack([cb, z, -sb], -1), np.stack([z, o, z], -1), np.stack([sb, z, cb], -1)], -2)
    Ra = np.stack([np.stack([ca, sa, z], -1), np.stack([-sa, ca, z], -1), np.stack([z, z, o], -1)], -2)
    return Rb @ Ra  # Romano Eq. 18


def _dd_half_angle_full(r0, s1, g2, U, t):
    """:func:`_dd_half_angle` elementwise: every argument a double-double pair of arrays of
    one shape (``t`` a plain array), the same operations in the same order."""
    E0 = dd_sqrt(dd_add(dd_mul(r0, r0), g2))
    E1 = dd_sqrt(dd_add(dd_mul(s1, s1), g2))
    sp = dd_add(s1, r0)
    Es = dd_add(E1, E0)
    z = np.zeros_like(t)
    term1 = dd_mul(dd_add(Es, dd_div(dd_mul(sp, sp), Es)), (0.125 * t, z))
    same = r0[0] * s1[0] > 0
    g2q = (0.25 * g2[0], 0.25 * g2[1])
    th, tl = np.empty_like(t), np.empty_like(t)

    def sel(p, m):
        return p[0][m], p[1][m]

    if np.any(same):
        den = dd_add(dd_mul(sel(s1, same), sel(E0, same)), dd_mul(sel(r0, same), sel(E1, same)))
        DoverU = dd_div(dd_mul((t[same], z[same]), sel(sp, same)), den)
        ratio = _dd_asinh_ratio(dd_mul(sel(U, same), DoverU))
        th[same], tl[same] = dd_mul(dd_mul(sel(g2q, same), ratio), DoverU)
    if not np.all(same):
        d = ~same
        gd = dd_sqrt(sel(g2, d))
        dif = dd_add(_dd_asinh(dd_div(sel(s1, d), gd)), _dd_asinh(dd_div(sel(r0, d), (-gd[0], -gd[1]))))
        th[d], tl[d] = dd_div(dd_mul(sel(g2q, d), dif), sel(U, d))
    return dd_add(term1, (th, tl))


def _adiabatic_coeffs_batch(k):
    """Per case (k (K,)): the polynomials R(C), K(C) of :func:`_adiabatic_combined` as rows of
    coefficient matrices, zero-padded (so Horner gives the same numbers as for each case alone)."""
    from numpy.polynomial import polynomial as npp

    global _ADI
    if _ADI is None:
        _ADI = _adiabatic_polys()
    Ps, Qs, mx = _ADI
    lam = 0.5 * k * k
    n = np.arange(mx.size)
    terms = mx[None, :] * np.exp(-n[None, :] * np.log(lam)[:, None])
    small = (terms < 1e-17) & (n > 0)
    nmax = np.argmax(small, axis=1)  # as _adiabatic_plan, per case
    nmax = nmax + nmax % 2
    one_m_c2 = np.array([1.0, 0.0, -1.0])
    top = int(nmax.max())
    Rp = [npp.polymul(npp.polypow(one_m_c2, j - 1), Ps[j]) for j in range(1, top + 1)]
    Rc = np.zeros((k.size, max(p.size for p in Rp)), complex)
    Kc = np.zeros((k.size, max(Qs[m].size for m in range(1, top // 2 + 1))))
    for j in range(1, top + 1):
        on = j <= nmax
        Rc[:, : Rp[j - 1].size] += np.where(on, lam**-j, 0.0)[:, None] * Rp[j - 1]
        if j % 2 == 0:
            q = Qs[j // 2]
            Kc[:, : q.size] += np.where(on, lam ** (1 - j), 0.0)[:, None] * q
    return Rc, Kc


def _horner_rows(c, x):
    """``npp.polyval(x[k], c[k])`` for each row k (c (K, D), x (K, N)), same operations."""
    acc = c[:, -1, None] + x * 0
    for i in range(2, c.shape[1] + 1):
        acc = c[:, -i, None] + acc * x
    return acc


def _adiabatic_frame_batch(s, g, Rc, Kc):
    """:func:`_adiabatic_frame` for K cases: ``s`` (K, N), ``g`` (K, 1)."""
    E = np.hypot(s, g)
    C = s / E
    S = g / E
    with np.errstate(divide="ignore", invalid="ignore"):
        w0 = np.where(s >= 0, g / (E + s), (E - s) / g)
    delta = S * _horner_rows(Rc, C)
    corr = _horner_rows(Kc, C)
    return _su2_of_w(w0 + delta), corr


def _propagator_adiabatic_batch(t, r0, g, g2, U):
    """:func:`_propagator_adiabatic` for K cases (pairs of (K,) arrays), times ``t`` (N,):
    W_chi (K, N, 2, 2) and the rows whose phase could not be reduced."""
    K, N = r0[0].size, t.size

    def col(p):
        return np.broadcast_to(p[0][:, None], (K, N)), np.broadcast_to(p[1][:, None], (K, N))

    k = g[0] / np.sqrt(U[0])
    tt = np.broadcast_to(t, (K, N))
    r0f, gf, g2f, Uf = col(r0), col(g), col(g2), col(U)
    s1 = dd_add(r0f, dd_mul(Uf, (tt, np.zeros((K, N)))))  # s = r0 + U t
    Rc, Kc = _adiabatic_coeffs_batch(k)
    M1, c1 = _adiabatic_frame_batch(s1[0] + s1[1], gf[0], Rc, Kc)
    M0, c0 = _adiabatic_frame_batch((r0[0] + r0[1])[:, None], g[0][:, None], Rc, Kc)
    J_red, bad = _reduce_rows(*_dd_half_angle_full(r0f, s1, g2f, Uf, tt))
    dphi = J_red + (c1 - c0)
    e = np.exp(1j * dphi)
    Dg = np.zeros((K, N, 2, 2), complex)
    Dg[..., 0, 0] = e
    Dg[..., 1, 1] = np.conj(e)
    M0h = np.conj(np.swapaxes(M0, -1, -2))
    return M1 @ Dg @ M0h, bad


def _attitude_batch(t1, w0, m, I, R0m, engine="numpy"):
    """:func:`_attitude` for K cases at shared times ``t1`` (N,): ``w0``, ``m`` (K, 3), ``I`` (K,).

    Returns R_NB (K, N, 3, 3) and a (K,) mask of cases left NaN (non-finite inputs or a phase
    of ``2**52`` rad or more), which the caller re-runs through the scalar path for its message.
    Each branch of :func:`_attitude` is evaluated for its cases at once (masks). With
    ``engine="numba"`` the k < 10 cases are computed end to end (set-up, kernel, finish) by
    :func:`rigidspin.analytic._spherical_nb.attitude_batch` and the others by the numpy branches.
    """
    if engine == "numba":
        from ._spherical_nb import attitude_batch as compiled

        R, covered, bad = compiled(t1, w0, m, I, R0m)
        rest = np.flatnonzero(~covered)
        if rest.size:
            R[rest], bad[rest] = _attitude_batch(t1, w0[rest], m[rest], I[rest], R0m, "numpy")
        return R, bad
    K, N = w0.shape[0], t1.size
    R = np.full((K, N, 3, 3), np.nan)
    bad = ~(np.all(np.isfinite(w0), 1) & np.all(np.isfinite(m), 1) & np.isfinite(I) & (I > 0))
    w0 = np.where(bad[:, None], 0.0, w0)
    m = np.where(bad[:, None], 0.0, m)
    I = np.where(bad, 1.0, I)
    zK = np.zeros(K)
    wc, mc = [w0[:, i] for i in range(3)], [m[:, i] for i in range(3)]
    mn = dd_norm(mc)  # |m|
    U = dd_div(mn, (I, zK))  # U = |omega_dot| = |m| / I
    tz = (np.broadcast_to(t1, (K, N)), np.zeros((K, N)))
    free = (0.5 * U[0] * float(np.max(t1 * t1, initial=0.0)) <= TORQUE_FREE_THRESHOLD) & ~bad
    if np.any(free):
        # torque-free (Romano Thm 5 for the sphere): rotation by |omega0| t about omega0
        f = np.flatnonzero(free)
        wn = dd_norm([x[f] for x in wc])
        ph, pb = _reduce_rows(*dd_mul((wn[0][:, None], wn[1][:, None]), (tz[0][f], tz[1][f])))
        bad[f] |= pb
        nz = wn[0] > 0
        axis = np.divide(w0[f], wn[0][:, None], out=np.zeros((f.size, 3)), where=nz[:, None])
        E = axis_angle_dcm(axis[:, None, :], np.where(nz[:, None], ph, 0.0))
        R[f] = R0m @ E
    rest = np.flatnonzero(~free & ~bad)
    if not rest.size:
        return R, bad
    wr, mr = [x[rest] for x in wc], [x[rest] for x in mc]
    mnr, Ur = (mn[0][rest], mn[1][rest]), (U[0][rest], U[1][rest])
    r0 = dd_div(dd_dot(wr, mr), mnr)  # r0 = omega0 . u (Romano Eq. 19), u = m / |m|
    c = _dd_cross(wr, mr)  # |omega0 x m| = g |m|
    par = np.all([(ci[0] == 0.0) & (ci[1] == 0.0) for ci in c], axis=0)
    if np.any(par):
        # omega0 parallel to the torque (or zero): rotation about u by r0 t + U t^2 / 2
        p = np.flatnonzero(par)
        t2 = _two_prod(tz[0][: p.size], tz[0][: p.size])
        ang = dd_add(dd_mul((r0[0][p, None], r0[1][p, None]), (tz[0][: p.size], tz[1][: p.size])),
                     dd_mul((0.5 * Ur[0][p, None], 0.5 * Ur[1][p, None]), t2))
        red, pb = _reduce_rows(*ang)
        bad[rest[p]] |= pb
        R[rest[p]] = R0m @ axis_angle_dcm((m[rest[p]] / mnr[0][p, None])[:, None, :], red)
    o = np.flatnonzero(~par)
    if not o.size:
        return R, bad
    idx = rest[o]
    co = [(ci[0][o], ci[1][o]) for ci in c]
    c2 = (0.0, 0.0)
    for ci in co:
        c2 = dd_add(c2, dd_mul(ci, ci))
    g2 = dd_div(c2, dd_dot([x[o] for x in mr], [x[o] for x in mr]))  # g^2 = |omega0 x m|^2 / |m|^2
    g = dd_sqrt(g2)
    Uo, r0o = (Ur[0][o], Ur[1][o]), (r0[0][o], r0[1][o])
    RKB = _frame_K_batch(m[idx])
    # phase of gamma = p0 + i q0 from R_KB (omega0 x m) = |m| (q0, -p0, 0)
    cK = RKB @ np.stack([ci[0] for ci in co], -1)[..., None]
    phi = np.arctan2(cK[:, 0, 0], -cK[:, 1, 0])
    k = g[0] / np.sqrt(Uo[0])
    Wchi = np.empty((o.size, N, 2, 2), complex)
    adi = k >= _K_ADIABATIC
    if np.any(adi):
        a = np.flatnonzero(adi)
        Wchi[a], pb = _propagator_adiabatic_batch(t1, *[(p[0][a], p[1][a]) for p in (r0o, g, g2, Uo)])
        bad[idx[a]] |= pb
    if not np.all(adi):
        b = np.flatnonzero(~adi)
        if engine == "numba":  # the compiled kernel of the same evaluation (_spherical_nb)
            from ._spherical_nb import propagator_chi_batch

            Wchi[b], pb = propagator_chi_batch(t1, *[np.ascontiguousarray(p[j][b]) for p in (r0o, g2, Uo)
                                                     for j in (0, 1)], np.ascontiguousarray(k[b]))
            bad[idx[b]] |= pb
        else:
            Wchi[b] = _propagator_chi_batch(t1, *[(p[0][b], p[1][b]) for p in (r0o, g2, Uo)], k[b])
    # undo the phase of gamma: psi = D chi, D = diag(e^{-i phi/2}, e^{i phi/2})
    d0, d1 = np.exp(-0.5j * phi)[:, None], np.exp(0.5j * phi)[:, None]
    Wpsi = np.empty_like(Wchi)
    Wpsi[..., 0, 0] = d0 * Wchi[..., 0, 0] * np.conj(d0)
    Wpsi[..., 0, 1] = d0 * Wchi[..., 0, 1] * np.conj(d1)
    Wpsi[..., 1, 0] = d1 * Wchi[..., 1, 0] * np.conj(d0)
    Wpsi[..., 1, 1] = d1 * Wchi[..., 1, 1] * np.conj(d1)
    V = np.conj(np.swapaxes(Wpsi, -1, -2))
    EK = _dcm_from_su2(V)
    Ro = R0m @ np.swapaxes(RKB, -1, -2)[:, None] @ EK @ RKB[:, None]  # Romano Eq. 16
    Ro[bad[idx]] = np.nan
    R[idx] = Ro
    return R, bad


def _engine(engine, work=0.0):
    """Resolve ``engine`` ("auto", "numpy", "numba") for ``work`` seconds of numpy path:
    :func:`._common.resolve_engine` of the "spherical" family."""
    return resolve_engine(engine, "spherical", work)


def attitude_batch(t, omega0, omega_dot, R0=None, engine="auto"):
    """:func:`sphere_attitude` for K cases at once (shared times).

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s.
    omega0, omega_dot : array_like, shape (K, 3)
        Body rate at t = 0 (rad/s) and its constant rate of change (rad/s^2) per case.
    R0 : array_like, shape (3, 3), optional
        ``R_NB(0)`` shared by the cases (body to inertial); identity by default.
    engine : {"auto", "numpy", "numba"}, optional
        Evaluation of the k < 10 route: "numba" the compiled kernel of
        :mod:`rigidspin.analytic._spherical_nb` (equal to the numpy path to round-off, tested),
        "numpy" the vectorised reference; "auto" (default) "numba" where numba is importable.

    Returns
    -------
    R_NB : ndarray, shape (K, N, 3, 3)
        Body-to-inertial rotation matrices; NaN for flagged cases.
    bad : ndarray of bool, shape (K,)
        Cases not evaluated (non-finite inputs, a phase of ``2**52`` rad or more): the scalar
        :func:`sphere_attitude` gives their error.
    """
    t1, _ = as_times(t)
    w0 = np.asarray(omega0, dtype=float).reshape(-1, 3)
    wd = np.asarray(omega_dot, dtype=float).reshape(-1, 3)
    R0m = np.eye(3) if R0 is None else np.asarray(R0, dtype=float).reshape(3, 3)
    return _attitude_batch(t1, w0, wd, np.ones(w0.shape[0]), R0m,
                           _engine(engine, numpy_work("spherical", cases=w0.shape[0] * t1.size)))


def sphere_batch(t, I, torque, omega0, R0=None, engine="auto"):
    """:func:`sphere` for K cases at once (no Python loop over cases except in one branch, below).

    Parameters
    ----------
    t : array_like, shape (N,)
        Times shared by the cases, s.
    I : array_like, shape (K,)
        Moments of inertia, kg m^2.
    torque, omega0 : array_like, shape (K, 3)
        Body torques (N m) and initial body rates (rad/s).
    R0 : array_like, shape (3, 3), optional
        Shared ``R_NB(0)``, body to inertial.
    engine : {"auto", "numpy", "numba"}, optional
        As in :func:`attitude_batch`.

    Returns
    -------
    omega : ndarray, shape (K, N, 3)
        Body rates, rad/s (Romano Eq. 3).
    R_NB : ndarray, shape (K, N, 3, 3)
        Body-to-inertial attitude.
    bad : ndarray of bool, shape (K,)
        Cases left NaN (invalid inputs or a phase of ``2**52`` rad or more): :func:`sphere`
        on that case gives the error message.

    Notes
    -----
    The branches of :func:`sphere` (torque-free, rate along the torque, the superadiabatic
    route for k >= 10) are each evaluated over all their cases at once, by the same
    operations as the scalar path (round-off agreement, tested).  The k < 10 route
    (1/x expansion with a Taylor-stepped middle, :class:`_Chi`) is padded across cases with
    ``engine="numpy"``, or run case by case in the compiled kernel of
    :mod:`rigidspin.analytic._spherical_nb` with ``engine="numba"`` (the default where numba
    imports; equal to the numpy path to round-off, tests/analytic/test_spherical_nb.py).
    """
    t1, _ = as_times(t)
    I = np.asarray(I, dtype=float).reshape(-1)
    M = np.asarray(torque, dtype=float).reshape(-1, 3)
    w0 = np.asarray(omega0, dtype=float).reshape(-1, 3)
    R0m = np.eye(3) if R0 is None else np.asarray(R0, dtype=float).reshape(3, 3)
    omega = w0[:, None, :] + (M / I[:, None])[:, None, :] * t1[None, :, None]  # Romano Eq. 3
    R, bad = _attitude_batch(t1, w0, M, I, R0m, _engine(engine, numpy_work("spherical", cases=w0.shape[0] * t1.size)))
    omega[bad] = np.nan
    return omega, R, bad


# --------------------------------------------------------------------------
# the k < 10 route (1/x expansion and Taylor-stepped middle) for K cases
# --------------------------------------------------------------------------
#: coefficients of the 1/x expansion computed per case (the recurrence passes 1e250 before
#: n = 130 for every k < _K_ADIABATIC, where :func:`_asym_coeffs` stops)
_NCOEF_BATCH = 140


def _asym_coeffs_batch(k):
    """:func:`_asym_coeffs` for K cases: f, g (K, _NCOEF_BATCH), inf past the scalar's 1e250 stop."""
    mu = 0.25 * k * k
    f = np.empty((k.size, _NCOEF_BATCH), complex)
    g = np.empty_like(f)
    f[:, 0], g[:, 0] = 1.0, 0.5 * k
    alive = np.ones(k.size, bool)
    for n in range(1, _NCOEF_BATCH):  # past a case's stop its entries are inf (unused)
        gp = np.where(alive, g[:, n - 1], 0.0)
        f[:, n] = k * (1j * mu - 2 * n + 1) * gp / (4 * n)
        g[:, n] = (mu + 2j * n) * (1j * mu - 2 * n + 1) * gp / (2 * n)
        f[~alive, n] = g[~alive, n] = np.inf
        alive &= ~((np.abs(g[:, n]) > 1e250) | (np.abs(f[:, n]) > 1e250))
    return f, g


def _asym_plan_batch(k, f, g):
    """:func:`_asym_plan` for K cases (k < _K_ASYM_MAX): X (K,), nt (K,), same candidate radii
    and tests."""
    X = np.full(k.size, np.inf)
    nt = np.zeros(k.size, int)
    todo = np.ones(k.size, bool)
    n = np.arange(f.shape[1])
    Xc = 8.0
    while Xc < 1e8 and np.any(todo):
        i = np.flatnonzero(todo)
        with np.errstate(invalid="ignore", over="ignore"):
            mag = np.maximum(np.abs(f[i]), np.abs(g[i]) / Xc)
            logt = np.log(mag + 1e-300) - 2 * n * np.log(Xc)
        small = logt < np.log(1e-17)
        has = small.any(1)
        n0 = np.argmax(small, 1)
        below4 = np.cumprod(logt < np.log(4.0), axis=1).astype(bool)
        pre = below4[np.arange(i.size), n0]
        dec = (n0 == 0) | (logt[np.arange(i.size), n0] - logt[np.arange(i.size), np.maximum(n0 - 1, 0)] < 0)
        got = has & pre & dec
        X[i[got]], nt[i[got]] = Xc, n0[got] + 1
        todo[i[got]] = False
        Xc *= 1.1
    return X, nt


def _asym_fund_batch(x, f, g, nt, theta_red):
    """:func:`_asym_fund` for points ``x`` (M,) of cases with coefficient rows f, g (M, n) and
    term counts nt (M,): Horner with the rows zero-padded past nt (the same numbers)."""
    n_top = int(nt.max(initial=0))
    cols = np.arange(n_top)
    fz = np.where(cols < nt[:, None], f[:, :n_top], 0.0)
    gz = np.where(cols < nt[:, None], g[:, :n_top], 0.0)
    y = 1.0 / (x * x)
    F = np.zeros(x.shape, complex)
    G = np.zeros(x.shape, complex)
    for j in range(n_top - 1, -1, -1):  # Horner in 1/x^2
        F = F * y + fz[:, j]
        G = G * y + gz[:, j]
    G = G / x
    e = np.exp(1j * theta_red)
    return _su2(e * F, e * G)


def _taylor_step_batch(F, c, h, k):
    """:func:`_taylor_step` with a k per matrix (F (M,2,2), c, h, k (M,)), written out in the
    matrix entries: ``A0 = [[c, k], [k, -c]]``, ``sz b = [[b00, b01], [-b10, -b11]]``."""
    b = [F[:, 0, 0].astype(complex), F[:, 0, 1].astype(complex), F[:, 1, 0].astype(complex),
         F[:, 1, 1].astype(complex)]
    bp = [np.zeros_like(b[0]) for _ in range(4)]
    out = [x.copy() for x in b]
    ih2 = 0.5j * h
    scale = np.abs(F).max(initial=0.0)
    for n in range(200):
        s = ih2 / (n + 1)
        nb = [s * (c * b[0] + k * b[2] + h * bp[0]), s * (c * b[1] + k * b[3] + h * bp[1]),
              s * (k * b[0] - c * b[2] - h * bp[2]), s * (k * b[1] - c * b[3] - h * bp[3])]
        for i in range(4):
            out[i] += nb[i]
        bp, b = b, nb
        if n > 4 and (max(np.abs(x).max(initial=0.0) for x in b) + max(np.abs(x).max(initial=0.0) for x in bp)
                      < 1e-18 * scale):
            break
    res = np.empty(F.shape, complex)
    res[:, 0, 0], res[:, 0, 1], res[:, 1, 0], res[:, 1, 1] = out
    return res


def _step_size_batch(c, k):
    """:func:`_step_size` elementwise."""
    w = 0.5 * np.sqrt(c * c + k * k)
    h = 1.5 / np.maximum(w, 1e-3)
    return np.minimum(np.minimum(h, 1.5 / np.maximum(0.5 * np.sqrt((np.abs(c) + h) ** 2 + k * k), 1e-3)), 2.0)


def _walk(xa, db, k, F0, dq, upward_ties):
    """Taylor-step J cases at once from offset 0 towards ``db`` (the nodes of :func:`_node_offsets`,
    the products of :func:`_stepped`), padded: a case stops when its nodes are done or have
    passed all its query offsets ``dq`` (J, Q; NaN = none).

    Returns, per query, the node nearest to it (ties to the larger offset, as the scalar's
    search does) and F there.
    ``upward_ties`` (a bool, or one per case) is False for walks towards lower offsets.
    """
    J, Q = dq.shape
    up_t = np.broadcast_to(np.asarray(upward_ties, dtype=bool), (J,))
    sg = np.where(db > 0, 1.0, -1.0)
    tol = 1e-13 * np.maximum(np.abs(db), 1e-300)
    d = np.zeros(J)
    F = F0.copy()
    best_d = np.zeros((J, Q))
    best_F = np.broadcast_to(F0[:, None], (J, Q, 2, 2)).copy()
    dist = np.abs(dq)
    beyond = np.where(np.isnan(dq), -np.inf, sg[:, None] * dq).max(axis=1, initial=-np.inf)  # farthest query
    active = sg * (db - d) > tol
    eye = np.broadcast_to(np.eye(2, dtype=complex), (J, 2, 2))
    while np.any(active):
        a = np.flatnonzero(active)
        da, dba, sga, tla = d[a], db[a], sg[a], tol[a]
        h = np.minimum(_step_size_batch(xa[a] + da, k[a]), sga * (dba - da))
        dn = np.where(sga * (dba - (da + sga * h)) <= tla, dba, da + sga * h)
        T = _taylor_step_batch(eye[: a.size], xa[a] + da, dn - da, k[a])
        F[a] = T @ F[a]
        d[a] = dn
        nd = np.abs(dn[:, None] - dq[a])
        upd = np.where(up_t[a][:, None], nd <= dist[a], nd < dist[a])
        upd &= ~np.isnan(dq[a])
        ai, qi = np.nonzero(upd)
        best_d[a[ai], qi] = dn[ai]
        best_F[a[ai], qi] = F[a[ai]]
        dist[a[ai], qi] = nd[ai, qi]
        active[a] = (sga * (dba - dn) > tla) & (sga * dn <= beyond[a])
    return best_d, best_F


def _propagator_chi_batch(t1, r0, g2, U, k):
    """W_chi (K, N, 2, 2) for k < _K_ADIABATIC, vectorised over the K cases: each case's 1/x
    expansion (radius X(k), term count and coefficients as :func:`_asym_plan`) and a
    Taylor-stepped middle, stepped for all cases at once and padded (a case stops stepping when
    its nodes pass its last point): where a case's x-range reaches past X, each side of x = 0
    is walked from Phi_+(0) (:func:`_origin_column`) or from the expansion at the end +-X,
    whichever sweeps less phase (:func:`_sweep_phase`); otherwise from the t = 0 point (the
    nodes of :class:`_Chi` there)."""
    K, N = k.size, t1.size
    P = N + 1
    ta = np.append(t1, 0.0)
    Ud = (U[0][:, None], U[1][:, None])
    s_hi, s_lo = dd_add((r0[0][:, None], r0[1][:, None]), dd_mul(Ud, (np.broadcast_to(ta, (K, P)), np.zeros((K, P)))))
    mud = dd_div(g2, (4.0 * U[0], 4.0 * U[1]))
    sq = np.sqrt(U[0])
    sqd = dd_sqrt(U)
    f, g = _asym_coeffs_batch(k)
    X, nt = _asym_plan_batch(k, f, g)
    x = (s_hi + s_lo) / sq[:, None]
    lo, hi = x.min(1), x.max(1)
    one_side = ((hi >= X) & (lo >= X)) | ((hi <= -X) & (lo <= -X))
    full = ~one_side & ((hi >= X) | (lo <= -X))
    inside = ~one_side & ~full
    pos, neg = x >= X[:, None], x <= -X[:, None]
    mid = ~(pos | neg)
    out = np.empty((K, P, 2, 2), complex)
    cK = np.broadcast_to(np.arange(K)[:, None], (K, P))
    for sel in (pos, neg):
        if np.any(sel):
            # Theta = s^2/(4U) + mu ln|x| in double-double, reduced mod 2 pi (as _Chi.F_at)
            ci = cK[sel]
            ss = (s_hi[sel], s_lo[sel])
            q = dd_div(dd_mul(ss, ss), (4.0 * U[0][ci], 4.0 * U[1][ci]))
            xd = dd_div(ss, (sqd[0][ci], sqd[1][ci]))
            ax = (np.abs(xd[0]), np.where(xd[0] < 0, -xd[1], xd[1]))
            th = reduce_2pi(*dd_add(q, dd_mul((mud[0][ci], mud[1][ci]), _dd_log(ax))))
            out[sel] = _asym_fund_batch(x[sel], f[ci], g[ci], nt[ci], th)
    # anchors: inside, the t = 0 point; for the full middle, per side of x = 0, either x = 0
    # (Phi_+(0) in closed form, _origin_column) or the end x = +-X of the middle (the 1/x
    # expansion there), whichever leaves the shorter walk to that side's points
    xa_c = x[:, -1]
    ah = np.broadcast_to(s_hi[:, -1:], (K, P)).copy()
    al = np.broadcast_to(s_lo[:, -1:], (K, P)).copy()
    xap = np.broadcast_to(xa_c[:, None], (K, P)).copy()  # x of each point's anchor
    Nmat = np.broadcast_to(np.eye(2, dtype=complex), (K, 2, 2)).copy()
    node_d = np.full((K, P), np.nan)
    node_F = np.zeros((K, P, 2, 2), complex)
    fi = np.flatnonzero(full)
    walks = []
    if fi.size:
        Xf, kf = X[fi], k[fi]
        a0, b0, na, nb = _origin_column((mud[0][fi], mud[1][fi]))
        P0 = _su2(a0, b0)
        Nmat[fi] = _su2(na, nb)
        # Theta(X) = X^2/4 + mu ln X in double-double, reduced mod 2 pi
        thX = reduce_2pi(*dd_add(dd_mul(_two_prod(Xf, Xf), (0.25, 0.0)),
                                 dd_mul((mud[0][fi], mud[1][fi]), _dd_log((Xf, np.zeros_like(Xf))))))
        ends = {1.0: _asym_fund_batch(Xf, f[fi], g[fi], nt[fi], thX),
                -1.0: _asym_fund_batch(-Xf, f[fi], g[fi], nt[fi], thX) @ Nmat[fi]}  # F(+-X)
        xm = np.where(mid[fi], x[fi], np.nan)
        sX = _sweep_phase(Xf, kf)
        for side in (1.0, -1.0):
            q = np.where((xm >= 0) if side > 0 else (xm < 0), side * xm, np.nan)  # |x| of the side's points
            has = ~np.all(np.isnan(q), 1)
            near = np.nanmin(np.where(has[:, None], q, 0.0), 1)
            far = np.nanmax(np.where(has[:, None], q, 0.0), 1)
            from_end = sX - _sweep_phase(near, kf) < _sweep_phase(far, kf)
            sel = q == q
            rows, cols = np.nonzero(sel)
            ci = fi[rows]
            fe = from_end[rows]
            xap[ci, cols] = np.where(fe, side * Xf[rows], 0.0)
            ah[ci, cols] = np.where(fe, side * Xf[rows] * sq[ci], 0.0)
            al[ci, cols] = 0.0
            h = np.flatnonzero(has)
            db = np.where(from_end, side * (near - Xf), side * far)[h]
            F0 = np.where(from_end[h, None, None], ends[side][h], P0[h])
            walks.append((fi[h], np.where(from_end, side * Xf, 0.0)[h], db, F0, sel[h]))
    with np.errstate(invalid="ignore"):
        dh, dl = dd_add((s_hi, s_lo), (-ah, -al))
        dm = np.where(mid, (dh + dl) / sq[:, None], np.nan)
    for ci, xw, db, F0, sel in walks:
        bd, bF = _walk(xw, db, k[ci], F0, np.where(sel, dm[ci], np.nan), upward_ties=db > 0)
        node_d[ci] = np.where(sel, bd, node_d[ci])
        node_F[ci] = np.where(sel[..., None, None], bF, node_F[ci])
    ii = np.flatnonzero(inside)
    if ii.size:
        dq = dm[ii]
        I2 = np.broadcast_to(np.eye(2, dtype=complex), (ii.size, 2, 2)).copy()
        up_q = np.where(dq >= 0, dq, np.nan)
        dn_q = np.where(dq < 0, dq, np.nan)
        bu, Fu = _walk(xa_c[ii], np.maximum(np.nanmax(dq, 1), 0.0), k[ii], I2, up_q, upward_ties=True)
        bdn, Fd = _walk(xa_c[ii], np.minimum(np.nanmin(dq, 1), 0.0), k[ii], I2, dn_q, upward_ties=False)
        upside = ~np.isnan(up_q)
        node_d[ii] = np.where(upside, bu, bdn)
        node_F[ii] = np.where(upside[..., None, None], Fu, Fd)
    if np.any(neg):
        out[neg] = out[neg] @ Nmat[cK[neg]]
    if np.any(mid):
        ci = cK[mid]
        out[mid] = _taylor_step_batch(node_F[mid], xap[mid] + node_d[mid], dm[mid] - node_d[mid], k[ci])
    return out[:, :-1] @ _inv_su2(out[:, -1])[:, None]
