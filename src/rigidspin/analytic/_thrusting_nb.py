"""Compiled (numba) final states of Beck & Longuski's thrusting solution, one case per loop pass.

The same formulas and the same evaluation branches as the numpy path
(:func:`rigidspin.analytic.thrusting.final_state_batch` with ``engine="numpy"``,
its :func:`_core_arr` and :func:`_velocity_arr`; the special functions of
:mod:`rigidspin.special.chirp` and :mod:`rigidspin.special.fresnel`; T&L's
zero order of :func:`rigidspin.analytic.spinup.zero_order_batch`), written as
scalar code so that each case is evaluated in registers instead of through
(K, N) temporaries, masks and gathers. It is a second implementation of the
numpy path, not of the papers: every equation comment below points to the
numpy function it follows, where the paper's equation is cited.

Covered (compiled): the Fresnel form of the angles (Beck & Longuski Eqs. 9,
23-35), the velocity (Eqs. 50-54, 84 with ``vz="full"``, 85 with
``vz="eq85"``), the zero-order omega (T&L Eqs. 3, 6), ``fresnel="exact"``,
for spin-up, spin-down and minor-axis spin, with and without a force.

Not covered, computed by the numpy path on those cases only (``status`` 1):
every case that the numpy path refuses (its messages are then the numpy
path's own), the small-phase series path (``thrusting._taylor_mask``), the
growing quadratures of ``J_0``, ``N`` and the chirp integral of ``J_0`` (the
``slow`` branches of :mod:`rigidspin.special.chirp`), and non-finite
intermediate values. ``fresnel="boersma"`` and ``estimate=True`` are not
covered at all (the caller uses the numpy path).

The node loops of the quadratures (the Gauss-Legendre rule of ``J_0``, the psi rule and the
steepest descent of the chirp integrals, leg B of ``chirp._q_sd``) use :func:`_sincos`,
:func:`_atan`, :func:`_log1p` and :func:`_catan` (straight-line code: polynomials, exact 0/1
blends for branches, a bitcast for the exponent; within 3 ulp, or 6e-16 relative for the
complex arctangent, of 30-40 digit mpmath, tested) instead of libm's calls, so that LLVM
vectorises them (four nodes per instruction with AVX2; the Gauss-Laguerre sets padded to 8k
nodes with zero weights); the terms go to scratch arrays on the stack (:func:`_stack_f64`: a
heap allocation costs as much as a 24-node loop) and are then summed in the numpy path's order.

The loop over cases runs on numba's threads (``parallel=True``, ``numba.prange``; their
number is ``numba.get_num_threads()``, set by ``NUMBA_NUM_THREADS`` or
``numba.set_num_threads``). Each case is computed from its own inputs by the same scalar
code as in the one-thread loop (:func:`_batch_serial`), with no sum or other reduction
across cases, so the results do not depend on the thread count, bit for bit (tested).
Calls from several Python threads take turns (a module lock), each using all of numba's
threads.

Two compiled routines of scipy are called through their C entry points in
``scipy.special.cython_special`` (their addresses are passed as arguments so
that the on-disk cache stays valid across processes): ``fresnel`` (the
numpy path's Fresnel integrals for ``|x| <= 5.5``) and ``wofz`` (Faddeeva,
leg A of ``chirp._q_sd``). ``wofz`` takes and returns a complex by value; the
binding assumes the platform passes it as two doubles (x86-64 System V,
AArch64), and :func:`available` checks it against scipy before first use.
"""

from __future__ import annotations

import math

import numpy as np

from ._common import PARALLEL_LOCK, kernel_array
from .thrusting import _TAYLOR_STEP_PHASE, _TAYLOR_TERMS, MAX_TAYLOR_STEPS

#: The numpy path's series settings (thrusting._TAYLOR_TERMS, _TAYLOR_STEP_PHASE, MAX_TAYLOR_STEPS), frozen into
#: the compiled code
_SERIES_TERMS = _TAYLOR_TERMS
_SERIES_STEP_PHASE = float(_TAYLOR_STEP_PHASE)
_SERIES_MAX_STEPS = float(MAX_TAYLOR_STEPS)

try:
    import numba
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import get_cython_function_address, intrinsic
except ImportError:  # a dependency, but the numpy path is used wherever it does not import
    numba = None

__all__ = ["available", "final_state_batch", "trajectory"]

_AVAILABLE: bool | None = None
_LOCK = PARALLEL_LOCK  # shared by every compiled kernel

if numba is not None:
    _FRESNEL_ADDR = get_cython_function_address("scipy.special.cython_special", "__pyx_fuse_1fresnel")
    _WOFZ_ADDR = get_cython_function_address("scipy.special.cython_special", "wofz")

    @intrinsic
    def _c_fresnel(typingctx, x, addr):
        """(S(x), C(x)) from scipy's ``void fresnel(double, double *, double *)`` at ``addr``."""

        def codegen(context, builder, signature, args):
            dbl = ir.DoubleType()
            fnty = ir.FunctionType(ir.VoidType(), [dbl, dbl.as_pointer(), dbl.as_pointer()])
            fn = builder.inttoptr(args[1], fnty.as_pointer())
            ps = cgutils.alloca_once(builder, dbl)
            pc = cgutils.alloca_once(builder, dbl)
            builder.call(fn, [args[0], ps, pc])
            return context.make_tuple(builder, signature.return_type, [builder.load(ps), builder.load(pc)])

        return types.UniTuple(types.float64, 2)(types.float64, types.int64), codegen

    @intrinsic
    def _c_wofz(typingctx, z, addr):
        """Faddeeva ``w(z)`` from scipy's ``double complex wofz(double complex, int skip_dispatch)`` at ``addr``."""

        def codegen(context, builder, signature, args):
            dbl = ir.DoubleType()
            i32 = ir.IntType(32)
            fnty = ir.FunctionType(ir.LiteralStructType([dbl, dbl]), [dbl, dbl, i32])
            fn = builder.inttoptr(args[1], fnty.as_pointer())
            cz = context.make_complex(builder, types.complex128, args[0])
            res = builder.call(fn, [cz.real, cz.imag, ir.Constant(i32, 0)])
            out = context.make_complex(builder, types.complex128)
            out.real = builder.extract_value(res, 0)
            out.imag = builder.extract_value(res, 1)
            return out._getvalue()

        return types.complex128(types.complex128, types.int64), codegen

    @intrinsic
    def _stack_f64(typingctx, n):
        """A pointer to ``n`` float64 of stack memory in the calling function's frame (``n`` a
        compile-time constant): scratch arrays of the node loops without a heap allocation each
        (one costs as much as a 24-node loop); viewed with ``numba.carray``, never returned."""
        if not isinstance(n, types.IntegerLiteral):
            return None
        size = n.literal_value

        def codegen(context, builder, signature, args):
            ptr = cgutils.alloca_once(builder, ir.ArrayType(ir.DoubleType(), size))
            return builder.bitcast(ptr, ir.DoubleType().as_pointer())

        return types.CPointer(types.float64)(n), codegen

    @intrinsic
    def _f64_bits(typingctx, x):
        """The bits of a float64 as an int64 (a bitcast: vectorised, unlike math.frexp's call)."""

        def codegen(context, builder, signature, args):
            return builder.bitcast(args[0], ir.IntType(64))

        return types.int64(types.float64), codegen

    @intrinsic
    def _bits_f64(typingctx, i):
        """The float64 of an int64's bits (the inverse of :func:`_f64_bits`)."""

        def codegen(context, builder, signature, args):
            return builder.bitcast(args[0], ir.DoubleType())

        return types.float64(types.int64), codegen

    _carray = numba.carray
    _jit = numba.njit(cache=True, fastmath=False, error_model="numpy")
    _jit_inline = numba.njit(cache=True, fastmath=False, error_model="numpy", inline="always")
    # the loop over cases only: each case's arithmetic is the serial kernel's (no reduction across cases)
    _jit_par = numba.njit(cache=True, fastmath=False, error_model="numpy", parallel=True)
    _prange = numba.prange
else:  # pragma: no cover - exercised only without numba
    def _jit(f):
        return f

    _jit_par = _jit
    _jit_inline = _jit
    _prange = range

    def _stack_f64(n):
        return n

    def _carray(n, shape):
        return np.empty(shape)

    def _f64_bits(x):
        return int(np.float64(x).view(np.int64))

    def _bits_f64(i):
        return float(np.int64(i).view(np.float64))


# ----------------------------------------------------------------------------
# sine and cosine in straight-line arithmetic, so that loops over quadrature nodes vectorise
# ----------------------------------------------------------------------------
#: pi/2 in three parts (Cody-Waite): the first two with 33 significant bits, so that n * part is
#: exact for |n| < 2**20 (tests/analytic/test_thrusting_nb.py checks the parts against mpmath)
_PIO2_1, _PIO2_2, _PIO2_3 = 1.5707963267341256, 6.077100506303966e-11, 2.0222662487959506e-21
_TWO_OVER_PI = 0.6366197723675814
#: |h| up to which :func:`_sincos` applies (|n| < 2**20 with margin)
_SINCOS_MAX = 1e6
# Taylor coefficients (-1)^k/(2k+1)!, k = 1..8, and (-1)^k/(2k)!, k = 2..9 (|r| <= pi/4: the
# first omitted terms are below 2e-19 relative), correctly rounded
_S3, _S5, _S7, _S9, _S11, _S13, _S15, _S17 = ((-1) ** k / math.factorial(2 * k + 1) for k in range(1, 9))
_C4, _C6, _C8, _C10, _C12, _C14, _C16, _C18 = ((-1) ** k / math.factorial(2 * k) for k in range(2, 10))


@_jit_inline
def _sincos(h):
    """(sin h, cos h) for |h| <= _SINCOS_MAX within 3 ulp of the correctly rounded values (tested;
    2 ulp of libm's): reduction by pi/2 in
    three parts, Taylor polynomials on |r| <= pi/4, the quadrant by exact 0/1 blends. No calls and
    no branches, so that a loop of it over quadrature nodes is vectorised by LLVM (libm's sin and cos
    are calls, one node at a time)."""
    n = np.rint(h * _TWO_OVER_PI)
    r = ((h - n * _PIO2_1) - n * _PIO2_2) - n * _PIO2_3
    z = r * r
    ps = _S3 + z * (_S5 + z * (_S7 + z * (_S9 + z * (_S11 + z * (_S13 + z * (_S15 + z * _S17))))))
    sr = r + (r * z) * ps
    pc = _C4 + z * (_C6 + z * (_C8 + z * (_C10 + z * (_C12 + z * (_C14 + z * (_C16 + z * _C18))))))
    hz = 0.5 * z
    w = 1.0 - hz
    cr = w + (((1.0 - w) - hz) + (z * z) * pc)  # 1 - z/2 with its rounding error carried
    # the quadrant n mod 4 = 2 g + f (exact in floats); blends by 0/1 and signs by +-1 are exact
    q4 = n - 4.0 * np.floor(0.25 * n)
    g = np.floor(0.5 * q4)
    f = q4 - 2.0 * g
    sg = 1.0 - 2.0 * g
    return (sr * (1.0 - f) + cr * f) * sg, (cr * (1.0 - f) - sr * f) * sg


#: (atan(u)/u - 1)/u^2 as a polynomial in z = u^2 on [0, tan(pi/8)^2] (degree 10, highest first):
#: mpmath's chebyfit at 50 digits, max error 3.2e-17 there, i.e. <= 5e-18 relative in atan u
_ATAN_P = (-0.019175404711104935, 0.03923044778479309, -0.050854078345894844, 0.05858140904866328,
           -0.06664510525508936, 0.07692183125376892, -0.0909090457530649, 0.11111111015187018,
           -0.14285714284665682, 0.19999999999995516, -0.3333333333333333)
_A10, _A9, _A8, _A7, _A6, _A5, _A4, _A3, _A2, _A1, _A0 = _ATAN_P
_TAN_PI_8 = 0.41421356237309503
_PI_2 = 1.5707963267948966
_PI_4 = 0.7853981633974483


@_jit_inline
def _atan(x):
    """atan(x) for real x within 2 ulp of the correctly rounded value (tested), in straight-line
    code (vectorised in loops, as :func:`_sincos`): |x| > 1 by pi/2 - atan(1/|x|), then
    u > tan(pi/8) by pi/4 + atan((u - 1)/(u + 1)), then ``u + u z P(z)``; the branches are
    exact 0/1 blends."""
    ax = abs(x)
    f = 1.0 * (ax > 1.0)
    a = ax * (1.0 - f) + (1.0 / max(ax, 1e-300)) * f
    g = 1.0 * (a > _TAN_PI_8)
    u = a * (1.0 - g) + ((a - 1.0) / (a + 1.0)) * g
    z = u * u
    pz = _A0 + z * (_A1 + z * (_A2 + z * (_A3 + z * (_A4 + z * (_A5 + z * (_A6 + z * (_A7 + z * (
        _A8 + z * (_A9 + z * _A10)))))))))
    t = u + (u * z) * pz
    t = t * (1.0 - g) + (_PI_4 + t) * g
    t = t * (1.0 - f) + (_PI_2 - t) * f
    return t * (1.0 - 2.0 * (x < 0.0))


_SQRT2 = 1.4142135623730951
_LN2_HI = 0.6931471803691238  # ln 2 in two parts, the first with 32 significant bits (e * _LN2_HI exact)
_LN2_LO = 1.9082149292705877e-10


@_jit_inline
def _log1p(t):
    """ln(1 + t) for t >= 0 (finite) in straight-line code, within 2 ulp (tested): u = 1 + t as
    ``m 2^e`` with m in [sqrt(1/2), sqrt(2)) from its bits, then ``e ln 2 + 2 atanh(s)``,
    ``s = (m - 1)/(m + 1)`` (|s| <= 0.172, 11 odd terms), plus the rounding of 1 + t,
    ``(t - (u - 1)) / u`` (Goldberg's correction)."""
    u = 1.0 + t
    c = (t - (u - 1.0)) / u
    bits = _f64_bits(u)
    e = 1.0 * ((bits >> 52) - 1023)  # u >= 1: sign bit 0, normal
    m = _bits_f64((bits & 0xFFFFFFFFFFFFF) | 0x3FF0000000000000)  # in [1, 2)
    f = 1.0 * (m > _SQRT2)
    m = m * (1.0 - 0.5 * f)
    e = e + f
    sv = (m - 1.0) / (m + 1.0)
    z = sv * sv
    q = 1 / 3 + z * (1 / 5 + z * (1 / 7 + z * (1 / 9 + z * (1 / 11 + z * (1 / 13 + z * (1 / 15 + z * (
        1 / 17 + z * (1 / 19 + z * (1 / 21)))))))))
    return (e * _LN2_HI + (e * _LN2_LO + (2.0 * sv * z) * q + c)) + 2.0 * sv


@_jit_inline
def _catan(x, y):
    """The principal atan(x + i y) as (real, imaginary) parts, off the cut (x = 0, |y| >= 1), in
    straight-line code (tested against mpmath): ``(1/2) atan2(2x, 1 - x^2 - y^2)`` and
    ``(sign y / 4) ln(1 + 4|y| / (x^2 + (1 - |y|)^2))``."""
    ay = abs(y)
    den = (1.0 - ay) * (1.0 + ay) - x * x
    r = _atan(2.0 * x / den)
    # atan2's quadrant: den < 0 adds pi with the sign of x (x = 0 there is the cut)
    r = r + (1.0 * (den < 0.0)) * (math.pi * (1.0 - 2.0 * (x < 0.0)))
    im = 0.25 * _log1p(4.0 * ay / (x * x + (1.0 - ay) * (1.0 - ay)))
    return 0.5 * r, im * (1.0 - 2.0 * (y < 0.0))


# ----------------------------------------------------------------------------
# rigidspin.special.fresnel, scalar
# ----------------------------------------------------------------------------
_X_ASYM = 5.5
_SPLITTER = 134217729.0
_TWO53 = 9007199254740992.0
_EPS = float(np.finfo(float).eps)


@_jit
def _reduced_half_square(a):
    """``fresnel._reduced_half_square`` for one ``a = |x|`` finite: x^2 reduced exactly mod 4."""
    if not a < _TWO53:
        a = 0.0
    hi = a * a
    xh = _SPLITTER * a
    c = xh - a
    xh = xh - c
    xl = a - xh
    lo = xh * xh - hi + 2.0 * (xh * xl) + xl * xl
    hi = hi - 4.0 * np.rint(hi * 0.25)
    if a < 2.0**25:
        return hi + lo
    lo = lo - 4.0 * np.rint(lo * 0.25)
    hi = hi + lo
    return hi - 4.0 * np.rint(hi * 0.25)


@_jit
def _large_fg(a):
    """``fresnel._aux_asym_terms`` (DLMF 7.12.2-3) with the truncation of ``a``'s own bin."""
    b = 0
    for i in range(_EDGES.size):
        if a >= _EDGES[i]:
            b = i
    K = _TERMS[b]
    z = math.pi * a * a
    u = 1.0 / (z * z)
    f = _F[K]
    g = _G[K]
    for m in range(K - 1, -1, -1):
        f = f * u + _F[m]
        g = g * u + _G[m]
    pa = math.pi * a
    return f / pa, g / (z * pa)


@_jit
def _fresnel_e(x, tab):
    """``fresnel_e(x)`` (E = C - i S) for finite x."""
    a = abs(x)
    if a <= _X_ASYM:
        S, C = _c_fresnel(x, tab[0])
        return complex(C, -S)
    f, g = _large_fg(a)
    th = _reduced_half_square(a) * (0.5 * math.pi)
    cs, sn = math.cos(th), math.sin(th)
    tr = f * sn - g * cs
    ti = f * cs + g * sn
    sg = 1.0 if x > 0 else -1.0
    return complex((tr + 0.5) * sg, (ti - 0.5) * sg)


@_jit
def _fresnel_tail(x, tab):
    """``fresnel_tail(x) = E(x) - sgn(x)(1 - i)/2`` for finite x."""
    a = abs(x)
    sg = 0.0 if x == 0 else (1.0 if x > 0 else -1.0)
    if a <= _X_ASYM:
        S, C = _c_fresnel(x, tab[0])
        return complex(C - 0.5 * sg, 0.5 * sg - S)
    f, g = _large_fg(a)
    th = _reduced_half_square(a) * (0.5 * math.pi)
    cs, sn = math.cos(th), math.sin(th)
    return complex((f * sn - g * cs) * sg, (f * cs + g * sn) * sg)


@_jit
def _exp_i_pi_half_sq(x):
    """``fresnel.exp_i_pi_half_sq(x) = exp(-i pi x^2/2)`` with the exact reduction."""
    th = _reduced_half_square(abs(x)) * (0.5 * math.pi)
    return complex(math.cos(th), -math.sin(th))


# ----------------------------------------------------------------------------
# rigidspin.special.chirp, scalar
# ----------------------------------------------------------------------------
@_jit
def _f0(beta, tab):
    """``chirp._fresnel_f0``: sqrt(pi/(2|beta|)) E(sqrt(2|beta|/pi)), conjugated for beta < 0."""
    ab = abs(beta)
    out = math.sqrt(math.pi / (2.0 * ab)) * _fresnel_e(math.sqrt(2.0 * ab / math.pi), tab)
    return out.conjugate() if beta < 0 else out


@_jit
def _fn(b, n, tab):
    """``chirp._Fn(beta, n) = int_0^1 exp(-i beta s^2) s^n ds`` (series, Eq. 13 forward or backward)."""
    ab = abs(b)
    if ab <= 1.0:
        z = complex(0.0, -b)
        term = complex(1.0, 0.0)
        acc = term / (n + 1)
        for k in range(1, 30):
            term = term * z / k
            acc = acc + term / (2 * k + n + 1)
        return acc
    e = complex(math.cos(b), -math.sin(b))
    if n - 1 <= 2.0 * ab:
        if n % 2 == 0:
            f = _f0(b, tab)
            m0 = 0
        else:
            f = (1.0 - e) / complex(0.0, 2.0 * b)  # Beck & Longuski Eq. 15, scaled
            m0 = 1
        for m in range(m0 + 2, n + 1, 2):
            f = complex(0.0, 1.0 / (2.0 * b)) * (e - (m - 1) * f)  # Eq. 13
        return f
    K = 45 + int(math.ceil(ab))
    N0 = n + 2 * K
    f = e / complex(N0 + 1, -2.0 * b)
    for m in range(N0, n, -2):
        f = (e + complex(0.0, 2.0 * b) * f) / (m - 1)  # Eq. 13 backward
    return f


@_jit
def _i0a(x, a, tab):
    """``thrusting._i0a``: I_0(x; a) = sqrt(pi/|a|) E(sqrt(|a|/pi) x), conjugated for a < 0 (Eqs. 14, 18-20)."""
    if a == 0.0:
        return complex(x, 0.0)
    ab = abs(a)
    v = math.sqrt(math.pi / ab) * _fresnel_e(math.sqrt(ab / math.pi) * x, tab)
    return v.conjugate() if a < 0 else v


@_jit
def _e_p(p):
    """``chirp._e_p``: int_0^1 ds/(p - s^2), p outside [0, 1]."""
    r = math.sqrt(abs(p))
    if p > 1:
        return math.atanh(1.0 / r) / r
    return -math.atan(1.0 / r) / r


@_jit_inline
def _sqrt_1_iy(y):
    """``chirp._sqrt_1_iy`` in parts, y >= 0: ``(r, u, w)`` with ``r = sqrt(1 + y^2)`` and
    ``sqrt(1 +- i y) = u +- i w`` (``u = sqrt((r + 1)/2)``, ``w = sqrt(y^2 / (2 (r + 1)))``, no
    cancellation); straight-line, for the vectorised node loops (sqrt(1 + y^2) for hypot: y <= 100/8)."""
    r = math.sqrt(1.0 + y * y)
    return r, math.sqrt(0.5 * (r + 1.0)), math.sqrt(0.5 * (y * y) / (r + 1.0))


@_jit_inline
def _csum(re, im):
    """``complex(sum re, sum im)``, the node terms of a vectorised loop summed in order."""
    a = 0.0
    b = 0.0
    for i in range(re.size):
        a += re[i]
        b += im[i]
    return complex(a, b)


@_jit
def _q_sd(beta, p, tab):
    """``chirp._q_sd``: int_0^1 exp(-i beta s^2)/(p - s^2) ds by steepest descent."""
    q = np.sqrt(complex(0.0, -p))
    LA = (complex(0.0, -1.0) * complex(math.cos(0.25 * math.pi), -math.sin(0.25 * math.pi))
          * (math.pi / (2.0 * q)) * _c_wofz(1j * q * math.sqrt(beta), tab[1]))
    near = beta * abs(p - 1.0)
    far = beta * min(1.0, abs(p - 1.0))
    if far >= 40.0:
        j = 0
    elif near >= 30.0:
        j = 1
    else:
        j = 2
    n = (_QSD_N[j] + 7) // 8 * 8  # the padded set (zero-weight nodes past _QSD_N[j])
    # leg B's terms (-i/2) w / (sqrt(1 - i y) (p - 1 + i y)) in a vectorised loop, the division as
    # conj(d) / |d|^2
    tr = _carray(_stack_f64(24), (n,))  # n <= 24 (_QSD_N)
    ti = _carray(_stack_f64(24), (n,))
    pm = p - 1.0
    for i in range(n):
        y = _QSD_Z[j, i] / beta
        _, sr, si = _sqrt_1_iy(y)
        si = -si  # sqrt(1 - i y) = sr + i si
        dr = sr * pm - si * y
        di = sr * y + si * pm
        g = (-0.5 * _QSD_W[j, i]) / (dr * dr + di * di)
        tr[i] = di * g
        ti[i] = dr * g
    LB = complex(math.cos(beta), -math.sin(beta)) * _csum(tr, ti) / beta
    return LA - LB


@_jit
def _j0_gl(X, a, b, n, tab):
    """``chirp._j0_gl`` with n Gauss-Legendre points on [0, 1]: the nodes' terms in a vectorised
    loop (:func:`_sincos`), then summed in order; libm's sine and cosine past ``_SINCOS_MAX``."""
    r = n // 8
    if 0.5 * X * max(abs(a), abs(a - b)) <= _SINCOS_MAX:  # |h| at s = 0 and s = 1 (h is monotone in s^2)
        if n <= 64:
            tr = _carray(_stack_f64(64), (n,))
            ti = _carray(_stack_f64(64), (n,))
        else:
            tr = np.empty(n)
            ti = np.empty(n)
        for i in range(n):
            s = _GL_S[r, i]
            h = (0.5 * X) * (a - b * s * s)
            sn, cs = _sincos(h)
            q = (sn / h if h != 0.0 else 1.0) * _GL_W[r, i]
            tr[i] = cs * q
            ti[i] = sn * q
        return X * _csum(tr, ti)
    cr = 0.0
    ci = 0.0
    for i in range(n):
        s = _GL_S[r, i]
        h = (0.5 * X) * (a - b * s * s)
        sn = math.sin(h)
        q = (sn / h if h != 0.0 else 1.0) * _GL_W[r, i]
        cr += math.cos(h) * q
        ci += sn * q
    return X * complex(cr, ci)


@_jit
def _j0_direct_branch(X, a, b):
    """Branch of :func:`_j0_direct` (b >= 0): (1 steepest descent / 2 Gauss-Legendre / 0 none, its points)."""
    beta = b * X
    p = a / b if b > 0 else 0.0
    margin = beta * min(abs(p), abs(p - 1.0))
    if beta > 16.0 and margin >= 8.0:
        return 1, 0
    if beta <= 1024.0:
        if beta <= 8.0:
            return 2, 16
        if beta <= 16.0:
            return 2, 24
        return 2, int(8 * math.ceil((0.4 * beta + 24.0) / 8.0))
    return 0, 0


@_jit
def _j0_direct(X, a, b, x, tab):
    """``chirp._j0_canonical`` without the swap branch (b >= 0): (value, ok)."""
    br, n = _j0_direct_branch(X, a, b)
    if br == 1:
        # J_0 = (1/(i b)) [e^{i X a} Q(b X, a/b) - E(a/b)]  (chirp._j0_canonical, Eq. 40 with n = 0)
        p = a / b
        Q = _q_sd(b * X, p, tab)
        return (complex(math.cos(X * a), math.sin(X * a)) * Q - _e_p(p)) / complex(0.0, b), True
    if br == 2:
        return _j0_gl(X, a, b, n, tab), True
    return 0j, False


@_jit
def _j0_args(x, a, b):
    """:func:`_j0`'s arguments after Eq. 39's conjugation: (X, a, b, conjugated?, by parts?)."""
    X = 0.5 * x * x
    neg = b < 0
    if neg:
        a, b = -a, -b  # Eq. 39: J_0(x; a, b) = conj(J_0(x; -a, -b))
    beta = b * X
    p = a / b if b > 0 else 0.0
    return X, a, b, neg, beta > 16.0 and p > 0 and p < 1


@_jit
def _j0(x, a, b, tab):
    """``chirp.j0_array`` at one point: (J_0(x; a, b), ok)."""
    X, a, b, neg, swap = _j0_args(x, a, b)
    if swap:
        # by parts: J_0(x; a, b) = I_0(x; -a) I_0(x; b) - conj(J_0(x; b, a))  (chirp._j0_canonical)
        inner, ok = _j0_direct(X, b, a, x, tab)
        out = (x * _fn(-a * X, 0, tab)) * (x * _fn(b * X, 0, tab)) - inner.conjugate()
    else:
        out, ok = _j0_direct(X, a, b, x, tab)
    return (out.conjugate() if neg else out), ok


@_jit
def _j0_covers(x, a, b):
    """Whether :func:`_j0` covers (x; a, b): its own branch tests, nothing evaluated."""
    X, a, b, _neg, swap = _j0_args(x, a, b)
    return (_j0_direct_branch(X, b, a) if swap else _j0_direct_branch(X, a, b))[0] != 0


@_jit
def _n_closed(x, X, a, b, fb, tab):
    """The by-parts closed form of ``chirp.n_integral_array`` (``|a| X >= 1``), ``fb = F_0(b X)`` given."""
    return (complex(math.cos(a * X), math.sin(a * X)) * x * fb - x * _fn((b - a) * X, 0, tab)) / complex(0.0, a)


@_jit
def _n_integral_pair(x, mu, rho, kappa, tab):
    """``_n_integral`` at (x; mu, rho) and (x; kappa, -rho): (N1, N2, ok). Where both take the closed form,
    ``F_0(-rho X) = conj F_0(rho X)`` (exactly: ``_fn`` conjugates for a negative argument) is not formed again."""
    X = 0.5 * x * x
    if _n_branch(X, mu, rho) == 1 and _n_branch(X, kappa, -rho) == 1:
        fr = _fn(rho * X, 0, tab)
        return _n_closed(x, X, mu, rho, fr, tab), _n_closed(x, X, kappa, -rho, fr.conjugate(), tab), True
    n1, o1 = _n_integral(x, mu, rho, tab)
    n2, o2 = _n_integral(x, kappa, -rho, tab)
    return n1, n2, o1 and o2


@_jit
def _n_branch(X, a, b):
    """Branch of :func:`_n_integral`: 1 the closed form, 2 the 32-point rule, 0 none."""
    if abs(a) * X >= 1.0:
        return 1
    return 2 if abs(b) * X <= 16.0 else 0


@_jit
def _n_integral(x, a, b, tab):
    """``chirp.n_integral_array`` at one point: (N(x; a, b), ok)."""
    X = 0.5 * x * x
    br = _n_branch(X, a, b)
    if br == 1:
        return _n_closed(x, X, a, b, _fn(b * X, 0, tab), tab), True
    if br == 2:
        acc = 0j
        x3 = x * x * x
        for i in range(32):
            s = _GL_S[4, i]
            r = b * s * s - a
            acc += x3 * _fn(0.5 * r * x * x, 2, tab) * _GL_W[4, i]  # I_2(x; r) (chirp._i_n_arr)
        return acc, True
    return 0j, False


@_jit
def _f0_minus_one(z, tab):
    """``chirp._f0_minus_one``: F_0(z) - 1."""
    if abs(z) > 1.0:
        return _fn(z, 0, tab) - 1.0
    iz = complex(0.0, -z)
    term = iz
    acc = term / 3.0
    for k in range(2, 30):
        term = term * iz / k
        acc = acc + term / (2 * k + 1)
    return acc


@_jit
def _psi_sines(r, n, beta, ss, sc):
    """``sin^2 h``, ``sin h cos h`` at the n psi nodes of row r into ``ss``, ``sc``,
    ``h = (beta/2) cos^2 psi`` (``|h| <= 32``: a vectorised loop of :func:`_sincos`)."""
    for i in range(n):
        sh, ch = _sincos((0.5 * beta) * _PSI_COS2[r, i])
        ss[i] = sh * sh
        sc[i] = sh * ch


@_jit
def _psi_weights(r, n, c, out):
    """``w_i atan(c tan psi_i) sin psi_i`` at the n psi nodes of row r into ``out`` (chirp._t_psi's
    atan2(c sin psi, cos psi), cos psi > 0 at the nodes): a vectorised loop of :func:`_atan`."""
    for i in range(n):
        out[i] = _PSI_W[r, i] * _atan(c * _PSI_TAN[r, i]) * _PSI_SIN[r, i]


@_jit_inline
def _psi_r(ss, sc, W):
    """``chirp._t_psi``'s ``R1 = -2 sum sin^2 h W + 2i sum sin h cos h W`` over the nodes, in order."""
    s1 = 0.0
    s2 = 0.0
    for i in range(W.size):
        s1 += ss[i] * W[i]
        s2 += sc[i] * W[i]
    return complex(-2.0 * s1, 2.0 * s2)


@_jit
def _t_psi(x, X, lam, b, p, n, tab):
    """``chirp._t_psi`` with n psi nodes."""
    r = n // 8 - 3
    c = math.sqrt((p - 1.0) / p)
    beta = b * X
    ss = _carray(_stack_f64(64), (n,))  # n <= 64 (the psi rules)
    sc = _carray(_stack_f64(64), (n,))
    W = _carray(_stack_f64(64), (n,))
    _psi_sines(r, n, beta, ss, sc)
    _psi_weights(r, n, c, W)
    R1 = _psi_r(ss, sc, W)
    return x / complex(0.0, b) * (R1 / (c * p) - _f0_minus_one(lam * X, tab) * _e_p(p))


@_jit
def _tsd_sums(q, beta, c):
    """The two Gauss-Laguerre sums of ``chirp._t_sd`` for one c (node set q, n <= 20): ``ray`` =
    sum w atan(zeta) c e^{-i pi/4} / sqrt(v), ``zeta = c^-1 e^{i pi/4} sqrt(v) conj(s1) / |1 - i v|``,
    and ``path`` = sum w2 atan(wv) s2 e^{i pi/4} (1 - i y) / (c sqrt(y) (1 + y^2)),
    ``wv = c e^{-i pi/4} sqrt(y) conj(s2) / |1 + i y|`` (``s1 = sqrt(1 - i v)``, ``s2 = sqrt(1 + i y)``),
    in real arithmetic with :func:`_catan`, so that the node loops are vectorised (the set padded to
    a multiple of 8 nodes with zero weights); terms summed in order. The nodes' factors without c first
    (:func:`_tsd_nodes`), then c's terms (:func:`_tsd_c`)."""
    n = (_TSD_N[q] + 7) // 8 * 8  # the padded set (zero-weight nodes past _TSD_N[q])
    nd = _carray(_stack_f64(240), (10, n))  # n <= 24
    _tsd_nodes(q, beta, nd)
    return _tsd_c(q, n, nd, c)


@_jit
def _tsd_sums_pair(q, beta, c1, c2):
    """:func:`_tsd_sums` for two c of one (q, beta), the nodes' factors without c (their square roots) formed
    once for both: ``(ray1, path1, ray2, path2)``, the same bits as two calls."""
    n = (_TSD_N[q] + 7) // 8 * 8
    nd = _carray(_stack_f64(240), (10, n))  # n <= 24
    _tsd_nodes(q, beta, nd)
    r1, p1 = _tsd_c(q, n, nd, c1)
    r2, p2 = _tsd_c(q, n, nd, c2)
    return r1, p1, r2, p2


@_jit
def _tsd_nodes(q, beta, nd):
    """The factors of :func:`_tsd_sums`'s node terms that do not involve c, into the rows of ``nd`` (10, n):
    sqrt(v), |1 - i v|, the two parts of e^{i pi/4} conj(s1) (``s1 = s1r - i s1i``), sqrt(y), |1 + i y|, the
    two parts of e^{-i pi/4} conj(s2) and of s2 e^{i pi/4} (1 - i y) (``s2 = s2r + i s2i``)."""
    h = 0.7071067811865476  # e^{i pi/4} = h (1 + i)
    for i in range(nd.shape[1]):
        v = _TSD_Z[q, i] / beta
        hv, s1r, s1i = _sqrt_1_iy(v)
        y = _TSD_Z2[q, i] / beta
        r2, s2r, s2i = _sqrt_1_iy(y)
        er, ei = h * (s2r - s2i), h * (s2r + s2i)
        nd[0, i] = math.sqrt(v)
        nd[1, i] = hv
        nd[2, i] = h * (s1r - s1i)
        nd[3, i] = h * (s1r + s1i)
        nd[4, i] = math.sqrt(y)
        nd[5, i] = r2
        nd[6, i] = h * (s2r - s2i)
        nd[7, i] = -h * (s2r + s2i)
        nd[8, i] = er + ei * y
        nd[9, i] = ei - er * y


@_jit
def _tsd_c(q, n, nd, c):
    """One c's two sums of :func:`_tsd_sums` from the node table ``nd`` (:func:`_tsd_nodes`)."""
    rr = _carray(_stack_f64(24), (n,))
    ri = _carray(_stack_f64(24), (n,))
    pr = _carray(_stack_f64(24), (n,))
    pi_ = _carray(_stack_f64(24), (n,))
    h = 0.7071067811865476
    for i in range(n):
        sv, hv = nd[0, i], nd[1, i]
        f = sv / (c * hv)
        ar, ai = _catan(nd[2, i] * f, nd[3, i] * f)
        g = c * _TSD_W[q, i] / sv
        rr[i] = h * (ar + ai) * g
        ri[i] = h * (ai - ar) * g
        sy, r2 = nd[4, i], nd[5, i]
        f2 = c * sy / r2
        br, bi = _catan(nd[6, i] * f2, nd[7, i] * f2)
        gr, gi = nd[8, i], nd[9, i]
        wt = _TSD_W2[q, i] / (c * sy * r2 * r2)
        pr[i] = (br * gr - bi * gi) * wt
        pi_[i] = (br * gi + bi * gr) * wt
    return _csum(rr, ri), _csum(pr, pi_)


@_jit
def _t_sd(x, X, lam, b, p, tab):
    """``chirp._t_sd``: the canonical chirp integral of J_0 by steepest descent."""
    beta = b * X
    c = math.sqrt((p - 1.0) / p)
    e4 = complex(math.cos(0.25 * math.pi), math.sin(0.25 * math.pi))
    d = min(1.0, min(abs(p), abs(p - 1.0)))
    bd = beta * d
    if bd >= 40.0:
        j = 0
    elif bd >= 16.0:
        j = 1
    else:
        j = 2
    # chirp._t_sd's atan(zeta)/zeta/s1 with 1/s1 = conj(s1)/|1 - i v| (|s1|^2 = |1 - i v|):
    # = atan(zeta) c e^{-i pi/4}/sqrt(v), no complex division; and atan(w)/w/(1 + i y),
    # w = c e^{-i pi/4} sqrt(y)/s2: = atan(w) s2 e^{i pi/4} (1 - i y)/(c sqrt(y) (1 + y^2))
    ray, path = _tsd_sums(j, beta, c)
    ray = (0.5j / c) * ray / beta
    path = path * beta ** -1.5
    path = path * (0.5j * complex(math.cos(beta), math.sin(beta)) * c * e4.conjugate())
    R = 0.25 * math.pi * e4 * math.sqrt(math.pi / beta) - ray - path
    return x / complex(0.0, b) * (R / (c * p) - _fn(lam * X, 0, tab) * _e_p(p))


@_jit
def _chirp_int_j0(x, lam, a, b, tab):
    """``chirp.chirp_int_j0_array`` at one point: (int_0^x e^{-i lam w^2/2} J_0(w; a, b) dw, ok)."""
    br, q, neg, lam, b, p = _ct_branch(x, lam, a, b)
    if br == 0:
        return 0j, False
    X = 0.5 * x * x
    out = _t_sd(x, X, lam, b, p, tab) if br == 1 else _t_psi(x, X, lam, b, p, q, tab)
    return (out.conjugate() if neg else out), True


@_jit
def _ct_branch(x, lam, a, b):
    """Branch of ``chirp.chirp_int_j0_array`` at one point: (0 none / 1 _t_sd / 2 _t_psi, its node
    set (_t_sd) or node count (_t_psi), conjugate?, lam, b, p after the conjugation of Eq. 39)."""
    neg = b < 0
    if neg:
        lam, a, b = -lam, -a, -b
    X = 0.5 * x * x
    if not b > 0:
        return 0, 0, neg, lam, b, 0.0
    p = a / b
    matched = abs(lam - a + b) <= 8 * _EPS * (abs(lam) + abs(a) + abs(b))
    beta = b * X
    mp = min(abs(p), abs(p - 1.0))
    if not (matched and (p > 1 or p < 0)):
        return 0, 0, neg, lam, b, p
    bd = beta * min(1.0, mp)
    # chirp._BETA_PSI_PREF: the psi rule where the steepest descent would take its 20-node sets
    pref = mp >= 0.25 and beta <= 16.0 and bd < 16.0
    if not pref and beta > 8.0 and beta * mp >= 8.0:
        return 1, (0 if bd >= 40.0 else (1 if bd >= 16.0 else 2)), neg, lam, b, p
    if beta <= 64.0 and mp >= 0.25:
        n = 24 if beta <= 8.0 else int(8 * math.ceil((0.5 * beta + 26.0) / 8.0))  # chirp._psi_nodes
        return 2, n, neg, lam, b, p
    return 0, 0, neg, lam, b, p


@_jit
def _t_pair(br, q, x, X, b, lam1, p1, lam2, p2, tab):
    """``_t_sd`` (br 1, node set q) or ``_t_psi`` (br 2, q nodes) for two (lam, p) of one (x, b):
    the node-dependent factors that do not involve p (square roots, sines) are formed once."""
    beta = b * X
    c1 = math.sqrt((p1 - 1.0) / p1)
    c2 = math.sqrt((p2 - 1.0) / p2)
    if br == 2:
        r = q // 8 - 3
        ss = _carray(_stack_f64(64), (q,))  # q <= 64 (the psi rules)
        sc = _carray(_stack_f64(64), (q,))
        W1 = _carray(_stack_f64(64), (q,))
        W2 = _carray(_stack_f64(64), (q,))
        _psi_sines(r, q, beta, ss, sc)
        _psi_weights(r, q, c1, W1)
        _psi_weights(r, q, c2, W2)
        R1 = _psi_r(ss, sc, W1)
        R2 = _psi_r(ss, sc, W2)
        g1 = _f0_minus_one(lam1 * X, tab)
        # Eq. 84's pair has lam2 = -lam1 (opposite conjugations of Eq. 39): F_0 - 1 there is the conjugate, exactly
        g2 = g1.conjugate() if lam2 == -lam1 else _f0_minus_one(lam2 * X, tab)
        v1 = x / complex(0.0, b) * (R1 / (c1 * p1) - g1 * _e_p(p1))
        v2 = x / complex(0.0, b) * (R2 / (c2 * p2) - g2 * _e_p(p2))
        return v1, v2
    e4 = complex(math.cos(0.25 * math.pi), math.sin(0.25 * math.pi))
    ray1, path1, ray2, path2 = _tsd_sums_pair(q, beta, c1, c2)
    b15 = beta ** -1.5
    eb = 0.5j * complex(math.cos(beta), math.sin(beta))
    R0 = 0.25 * math.pi * e4 * math.sqrt(math.pi / beta)
    f1 = _fn(lam1 * X, 0, tab)
    f2 = f1.conjugate() if lam2 == -lam1 else _fn(lam2 * X, 0, tab)  # as for F_0 - 1 above
    F1 = f1 * _e_p(p1)
    F2 = f2 * _e_p(p2)
    R1 = R0 - (0.5j / c1) * ray1 / beta - path1 * b15 * (eb * c1 * e4.conjugate())
    R2 = R0 - (0.5j / c2) * ray2 / beta - path2 * b15 * (eb * c2 * e4.conjugate())
    return x / complex(0.0, b) * (R1 / (c1 * p1) - F1), x / complex(0.0, b) * (R2 / (c2 * p2) - F2)


@_jit
def _chirp_int_j0_pair(x, lam, a1, b1, a2, b2, tab):
    """``_chirp_int_j0`` at (x; lam, a1, b1) and (x; lam, a2, b2): (v1, v2, ok); the loops shared
    where both take the same rule on the same ``|b|`` (Eq. 84's pair mu, rho and kappa, -rho)."""
    br1, q1, n1, l1, bb1, p1 = _ct_branch(x, lam, a1, b1)
    br2, q2, n2, l2, bb2, p2 = _ct_branch(x, lam, a2, b2)
    if br1 != 0 and br1 == br2 and q1 == q2 and bb1 == bb2:
        v1, v2 = _t_pair(br1, q1, x, 0.5 * x * x, bb1, l1, p1, l2, p2, tab)
        return (v1.conjugate() if n1 else v1), (v2.conjugate() if n2 else v2), True
    v1, o1 = _chirp_int_j0(x, lam, a1, b1, tab)
    v2, o2 = _chirp_int_j0(x, lam, a2, b2, tab)
    return v1, v2, o1 and o2


# ----------------------------------------------------------------------------
# one case: thrusting._params_arr, _taylor_mask, _core_arr, _velocity_arr; spinup.zero_order_batch
# ----------------------------------------------------------------------------
@_jit
def _series_horizon(t, lam, tau0, mu, kappa):
    """``thrusting._taylor_mask``'s horizon test: the phase the horizon t adds is at most the start's."""
    nl = max(abs(mu), abs(kappa))
    phi0 = 0.5 * nl * tau0 * tau0
    hi = tau0 + t / lam
    lo_, hi_ = min(tau0, hi), max(tau0, hi)
    ia = 0.5 * abs(hi_ * hi_ - lo_ * lo_) if lo_ * hi_ >= 0 else 0.5 * (lo_ * lo_ + hi_ * hi_)
    psi = nl * ia
    return psi <= phi0


@_jit
def _series_steps(T, lam, tau0, mu, kappa):
    """``thrusting._taylor_steps`` of one case: the steps of the series on [0, T] (float)."""
    nu = max(abs(mu), abs(kappa)) / abs(lam)
    wmax = max(abs(tau0), abs(tau0 + T / lam))
    need = nu * wmax * T / _SERIES_STEP_PHASE + math.sqrt(0.5 * nu / (abs(lam) * _SERIES_STEP_PHASE)) * T
    return max(1.0, math.ceil(need))


@_jit
def _taylor(t, lam, tau0, mu, kappa):
    """``thrusting._taylor_mask`` at one (t, case): True where the numpy path takes the step series."""
    n = _series_steps(t, lam, tau0, mu, kappa)
    return _series_horizon(t, lam, tau0, mu, kappa) and n <= _SERIES_MAX_STEPS and math.isfinite(t)


@_jit
def _series_step(s, W, cz, Om, phi, v, vz, c, fm, fzm):
    """``thrusting._taylor_sum`` of one state (g = 1: the forcing on), the same recurrences in the same order:
    ``(Omega, phi, v_x + i v_y, v_z)`` after a step ``s`` from a time where ``omega_z = W`` and
    ``exp(i phi_z) = cz`` (the model of Beck & Longuski Eqs. 3, 22, 48 with Eq. 4, by its Taylor series)."""
    lam = c[_P_LAM]
    sk, mul, kap = c[_P_RHO] / lam, c[_P_MU] / lam, c[_P_KAP] / lam
    k1, k2 = c[_P_K1], c[_P_K2]
    Fl = _cget(c, _C_F) / lam
    il = 1.0 / lam
    Ws = W * s
    s2l = s * s * il
    e_p, e = 0j, 1.0 + 0j
    a_p, a = 0j, Om
    A_p, A = 0j, Om
    B_p, B = 0j, Om.conjugate()
    p_p, p = 0j, phi
    psi = phi
    So, Sp, Su, Sz = Om, phi, v, vz
    for n in range(_SERIES_TERMS):  # (the numpy path's s g and g f/m with g = 1: s and f/m)
        r = 1.0 / (n + 1)
        a_n = 1j * sk * (Ws * a + s2l * a_p)
        A_n = 1j * mul * (Ws * A + s2l * A_p) + s * Fl * e
        B_n = 1j * kap * (Ws * B + s2l * B_p) + s * Fl.conjugate() * e
        p_n = s * (k1 * a + k2 * a.conjugate()) - 1j * (Ws * p + s2l * p_p)
        psi_n = s * (k1 * A + k2 * B)
        u_n = s * cz * (fm * e - 1j * fzm * psi)
        z_n = -s * (fm.conjugate() * p).imag
        e_n = 1j * (Ws * e + s2l * e_p)
        if n == 0:
            a_n = a_n + s * Fl
            z_n = z_n + s * fzm
        e_p, e = e, e_n * r
        a_p, a = a, a_n * r
        A_p, A = A, A_n * r
        B_p, B = B, B_n * r
        p_p, p = p, p_n * r
        psi = psi_n * r
        So, Sp, Su, Sz = So + a, Sp + p, Su + u_n * r, Sz + z_n * r
    return So, Sp, Su, Sz


@_jit
def _series_frame(j, h, c, phz0):
    """t_j = j h, omega_z and exp(i phi_z) there (Eqs. 4, 23; thrusting._taylor_arr's ``start``)."""
    tj = j * h
    tau0 = c[_P_TAU0]
    W = tau0 + tj / c[_P_LAM]
    return tj, W, np.exp(1j * (phz0 + 0.5 * tj * (tau0 + W)))


@_jit
def _series_states(T, w0, e0, v0, fb, m, has_v, c):
    """The step series' states at the starts of its steps on [0, T] (thrusting._taylor_arr's ``states``): an
    (n, 7) array of [Re Omega, Im Omega, Re phi, Im phi, v_x, v_y, v_z] and the step h; the state is advanced by
    :func:`_series_step` itself (the numpy path composes the same steps as affine maps: equal to round-off)."""
    n = int(_series_steps(T, c[_P_LAM], c[_P_TAU0], c[_P_MU], c[_P_KAP]))
    h = T / n
    fm, fzm = _series_force(fb, m, has_v)
    X = np.empty((n, 7))
    Om = complex(w0[0] * c[_P_SY], w0[1] * c[_P_SX])  # Eq. 5a (erratum 5)
    phi = complex(e0[0], e0[1])
    v = complex(v0[0], v0[1]) if has_v else 0j
    vz = v0[2] if has_v else 0.0
    for j in range(n):
        X[j, 0], X[j, 1], X[j, 2], X[j, 3] = Om.real, Om.imag, phi.real, phi.imag
        X[j, 4], X[j, 5], X[j, 6] = v.real, v.imag, vz
        if j < n - 1:
            _tj, W, cz = _series_frame(j, h, c, e0[2])
            Om, phi, v, vz = _series_step(h, W, cz, Om, phi, v, vz, c, fm, fzm)
    return X, h


@_jit
def _series_force(fb, m, has_v):
    """(f_x + i f_y)/m and f_z/m of the series (0 without a force, as the numpy path's zero force and unit mass)."""
    if not has_v:
        return 0j, 0.0
    return complex(fb[0], fb[1]) / m, fb[2] / m


@_jit
def _series_point(t, X, h, e0, v0, fb, m, has_v, vz_full, tab, c, out):
    """One output time by the step series from the state at the start of its step (thrusting._taylor_arr's
    outputs), omega by the closed form (:func:`_omega_into`); ``out`` as :func:`_point`'s. False if not covered."""
    if not (t >= 0 and math.isfinite(t)):
        return False
    n = X.shape[0]
    js = math.floor(t / h) if h > 0 else 0.0
    j = int(min(max(js, 0.0), n - 1.0))
    tj, W, cz = _series_frame(j, h, c, e0[2])
    fm, fzm = _series_force(fb, m, has_v)
    _Om, phi, v, vz = _series_step(t - tj, W, cz, complex(X[j, 0], X[j, 1]), complex(X[j, 2], X[j, 3]),
                                   complex(X[j, 4], X[j, 5]), X[j, 6], c, fm, fzm)
    _omega_into(t, tab, c, out)
    tau0 = c[_P_TAU0]
    out[3] = phi.real
    out[4] = phi.imag
    out[5] = e0[2] + 0.5 * t * ((tau0 + t / c[_P_LAM]) + tau0)  # Eq. 23
    if has_v:
        out[6] = v.real
        out[7] = v.imag
        out[8] = vz if vz_full else v0[2] + fb[2] / m * t  # the series' Eq. 84 value, or Eq. 85
    for i in range(9 if has_v else 6):
        if not math.isfinite(out[i]):
            return False
    return True


# The constants of one case, shared by all its output times: float64 slots of a scratch array ``c``
# (complex values as (real, imaginary) pairs); :func:`_params_nb` fills the parameters of Eqs. 5-8, 24,
# 31, 36, :func:`_start` the values at tau0 (the lower ends of every two-point difference), and
# :func:`_point` evaluates one time from them.
_P_LAM, _P_RHO, _P_MU, _P_KAP, _P_K1, _P_K2, _P_SX, _P_SY, _P_TAU0, _P_MIZ, _P_RZ, _P_Q = range(12)
(_C_F, _C_OM0, _C_A1, _C_CPHI, _C_JM0, _C_JK0, _C_IM0, _C_IK0, _C_FH, _C_OH, _C_A0, _C_E0, _C_PH0, _C_IL0,
 _C_I1M0, _C_I1K0, _C_NM0, _C_NK0, _C_SM0, _C_SK0, _C_TM0, _C_TK0) = range(12, 56, 2)
_N_CONST = 56


@_jit_inline
def _cget(c, i):
    return complex(c[i], c[i + 1])


@_jit_inline
def _cset(c, i, z):
    c[i] = z.real
    c[i + 1] = z.imag


@_jit
def _inputs_ok(I, M, w0, e0, v0, fb, m, has_v):
    """The checks of ``thrusting._params_arr`` and ``final_state_batch`` on one case's inputs (time apart)."""
    for v in (I[0], I[1], I[2], M[0], M[1], M[2], w0[0], w0[1], w0[2], e0[0], e0[1], e0[2]):
        if not math.isfinite(v):
            return False
    if has_v:
        for v in (v0[0], v0[1], v0[2], fb[0], fb[1], fb[2]):
            if not math.isfinite(v):
                return False
        if not m > 0:
            return False
    return I[0] > 0 and I[1] > 0 and I[2] > 0 and M[2] != 0.0


@_jit
def _params_nb(I, M, w0, c):
    """``thrusting._params_arr`` for one case into ``c``; False where z is the intermediate axis."""
    Ix, Iy, Iz = I[0], I[1], I[2]
    Mx, My, Mz = M[0], M[1], M[2]
    kx = (Iz - Iy) / Ix  # Eq. 5b
    ky = (Iz - Ix) / Iy
    if not kx * ky > 0:
        return False
    sigma = 1.0 if kx > 0 else -1.0
    sx, sy = math.sqrt(abs(kx)), math.sqrt(abs(ky))
    k = sx * sy  # Eq. 5c
    lam = Iz / Mz  # Eq. 24
    rho = sigma * k * lam  # Eq. 7
    c[_P_LAM], c[_P_RHO], c[_P_MU], c[_P_KAP] = lam, rho, lam + rho, lam - rho  # Eq. 36
    c[_P_K1] = 0.5 * (1.0 / sy + 1.0 / sx)  # Eq. 31
    c[_P_K2] = 0.5 * (1.0 / sy - 1.0 / sx)
    c[_P_SX], c[_P_SY], c[_P_TAU0] = sx, sy, w0[2]
    _cset(c, _C_F, lam * complex(Mx / Ix * sy, My / Iy * sx))  # Eq. 8 (erratum 5)
    # T&L Eqs. 3, 5, 6 (spinup.zero_order_batch, _chirp_solution_arr)
    c[_P_MIZ] = Mz / Iz
    rz = sigma * k * Iz / Mz
    c[_P_RZ] = rz
    c[_P_Q] = math.sqrt(abs(rz) / math.pi)
    Fz = complex(sy * Mx / Ix, sx * My / Iy) * Iz / Mz
    _cset(c, _C_FH, Fz.conjugate() if rz < 0 else Fz)
    return True


@_jit
def _start(w0, e0, fb, m, has_v, vz_full, tab, c):
    """The values at tau0 of one case into ``c`` (after :func:`_params_nb`); False if not covered."""
    lam, rho, mu, kappa, tau0 = c[_P_LAM], c[_P_RHO], c[_P_MU], c[_P_KAP], c[_P_TAU0]
    F = _cget(c, _C_F)
    sx, sy = c[_P_SX], c[_P_SY]
    # --- angles (thrusting._core_arr) ---
    Om0 = complex(w0[0] * sy, w0[1] * sx)  # Eq. 5a (erratum 5)
    I0rho = _i0a(tau0, rho, tab)
    _cset(c, _C_A1, Om0 * np.exp(-0.5j * rho * tau0 * tau0) - F * I0rho)  # Eq. 9 (tau0 != 0 reading)
    _cset(c, _C_CPHI, complex(e0[0], e0[1]) * np.exp(0.5j * lam * tau0 * tau0))  # Eq. 27 (tau0 != 0 reading)
    Jm0, ok0 = _j0(tau0, mu, rho, tab)
    Jk0, ok2 = _j0(tau0, kappa, -rho, tab)
    if not (ok0 and ok2):
        return False
    _cset(c, _C_JM0, Jm0)
    _cset(c, _C_JK0, Jk0)
    im0, ik0 = _i0a(tau0, -mu, tab), _i0a(tau0, -kappa, tab)
    _cset(c, _C_IM0, im0)
    _cset(c, _C_IK0, ik0)
    # --- omega (spinup.zero_order_batch): Omega(tau0) conjugated with rz, and the forced term at x0 ---
    _cset(c, _C_OM0, Om0)
    _cset(c, _C_OH, Om0.conjugate() if c[_P_RZ] < 0 else Om0)
    x0 = tau0 * c[_P_Q]
    _cset(c, _C_A0, _fresnel_tail(x0, tab) * _exp_i_pi_half_sq(x0).conjugate() if x0 != 0 else 0j)
    _cset(c, _C_E0, _fresnel_e(x0, tab))
    if has_v:
        # --- velocity (thrusting._velocity_arr, Eqs. 49-85) ---
        il0 = _i0a(tau0, -lam, tab)  # Eq. 20
        _cset(c, _C_IL0, il0)
        _cset(c, _C_PH0, np.exp(1j * e0[2] - 0.5j * lam * tau0 * tau0))
        _cset(c, _C_I1M0, tau0 * tau0 * _fn(0.5 * -mu * tau0 * tau0, 1, tab))
        _cset(c, _C_I1K0, tau0 * tau0 * _fn(0.5 * -kappa * tau0 * tau0, 1, tab))
        Nm0, Nk0, o0 = _n_integral_pair(tau0, mu, rho, kappa, tab)
        if not o0:
            return False
        _cset(c, _C_NM0, Nm0)
        _cset(c, _C_NK0, Nk0)
        if vz_full:
            Sm0, p1 = _j0(tau0, -lam, -mu, tab)
            Sk0, p3 = _j0(tau0, -lam, -kappa, tab)
            Tm0, Tk0, p5 = _chirp_int_j0_pair(tau0, lam, mu, rho, kappa, -rho, tab)
            if not (p1 and p3 and p5):
                return False
            _cset(c, _C_SM0, Sm0)
            _cset(c, _C_SK0, Sk0)
            _cset(c, _C_TM0, Tm0)
            _cset(c, _C_TK0, Tk0)
    return True


@_jit
def _omega_into(t, tab, c, out):
    """omega at ``t`` into ``out[0:3]`` (spinup.zero_order_batch, _chirp_solution_arr: T&L Eqs. 3, 5, 6), from
    the constants of :func:`_params_nb` and :func:`_start`."""
    tau0 = c[_P_TAU0]
    a1, a2 = c[_P_SX], c[_P_SY]
    rz, q = c[_P_RZ], c[_P_Q]
    dtz = c[_P_MIZ] * t
    r = abs(rz)
    xz = (tau0 + dtz) * q
    x0 = tau0 * q
    theta = 0.5 * r * dtz * (2.0 * tau0 + dtz)
    e_th = complex(math.cos(theta), math.sin(theta))
    ph = _exp_i_pi_half_sq(xz).conjugate()
    if (np.sign(xz) == np.sign(x0)) and xz != 0 and x0 != 0:
        forced = _fresnel_tail(xz, tab) * ph - _cget(c, _C_A0) * e_th
    else:
        forced = ph * (_fresnel_e(xz, tab) - _cget(c, _C_E0))
    Omh = e_th * _cget(c, _C_OH) + (_cget(c, _C_FH) / q) * forced  # T&L Eq. 6
    if rz < 0:
        Omh = Omh.conjugate()
    out[0] = Omh.real / a2  # T&L Eq. 3
    out[1] = Omh.imag / a1
    out[2] = tau0 + dtz


@_jit
def _point(t, e0, v0, fb, m, has_v, vz_full, tab, c, out):
    """One output time of a case whose constants :func:`_start` wrote into ``c``: ``out`` (omega 0:3,
    euler312 3:6, velocity 6:9); returns False if not covered."""
    if not (t >= 0 and math.isfinite(t)):
        return False
    lam, rho, mu, kappa, tau0 = c[_P_LAM], c[_P_RHO], c[_P_MU], c[_P_KAP], c[_P_TAU0]
    k1, k2 = c[_P_K1], c[_P_K2]
    F, A1, Cphi = _cget(c, _C_F), _cget(c, _C_A1), _cget(c, _C_CPHI)
    Jm0, Jk0, im0, ik0 = _cget(c, _C_JM0), _cget(c, _C_JK0), _cget(c, _C_IM0), _cget(c, _C_IK0)
    tau = tau0 + t / lam  # Eq. 4
    # --- angles (thrusting._core_arr) ---
    Jm1, ok1 = _j0(tau, mu, rho, tab)
    Jk1, ok3 = _j0(tau, kappa, -rho, tab)
    if not (ok1 and ok3):
        return False
    im1, ik1 = _i0a(tau, -mu, tab), _i0a(tau, -kappa, tab)
    Iphi1 = A1 * (im1 - im0) + F * (Jm1 - Jm0)  # Eq. 34
    Iphi2 = A1.conjugate() * (ik1 - ik0) + F.conjugate() * (Jk1 - Jk0)  # Eq. 35
    Iphi = k1 * Iphi1 + k2 * Iphi2  # Eq. 30
    phi = np.exp(-0.5j * lam * tau * tau) * (Cphi + lam * Iphi)  # Eq. 27
    phiz = e0[2] + 0.5 * t * ((tau0 + t / lam) + tau0)  # Eq. 23
    _omega_into(t, tab, c, out)
    out[3] = phi.real
    out[4] = phi.imag
    out[5] = phiz
    if has_v:
        # --- velocity (thrusting._velocity_arr, Eqs. 49-85) ---
        f = complex(fb[0], fb[1])  # Eq. 49
        fz = fb[2]
        dtau = t / lam
        il0, il1 = _cget(c, _C_IL0), _i0a(tau, -lam, tab)  # Eq. 20
        ph0 = _cget(c, _C_PH0)
        int_ephiz = ph0 * (il1 - il0)  # Eq. 52
        # Eqs. 54-57: int [I0(u; a) - I0(tau0; a)] du, K0(x) = x I0(x) - I1(x)
        i1m0 = _cget(c, _C_I1M0)
        i1m1 = tau * tau * _fn(0.5 * -mu * tau * tau, 1, tab)
        i1k0 = _cget(c, _C_I1K0)
        i1k1 = tau * tau * _fn(0.5 * -kappa * tau * tau, 1, tab)
        II_mu = ((tau * im1 - i1m1) - (tau0 * im0 - i1m0)) - dtau * im0
        II_ka = ((tau * ik1 - i1k1) - (tau0 * ik0 - i1k0)) - dtau * ik0
        # int [J0(u; a, b) - J0(tau0; a, b)] du, int_0^x J0 = x J0 - N
        Nm0, Nk0 = _cget(c, _C_NM0), _cget(c, _C_NK0)
        Nm1, Nk1, o1 = _n_integral_pair(tau, mu, rho, kappa, tab)
        if not o1:
            return False
        IJ_mu = ((tau * Jm1 - Nm1) - (tau0 * Jm0 - Nm0)) - dtau * Jm0
        IJ_ka = ((tau * Jk1 - Nk1) - (tau0 * Jk0 - Nk0)) - dtau * Jk0
        int_Iphi = k1 * (A1 * II_mu + F * IJ_mu) + k2 * (A1.conjugate() * II_ka + F.conjugate() * IJ_ka)
        int_phi_ephiz = ph0 * (Cphi * dtau + lam * int_Iphi)  # Eq. 53
        vxy = complex(v0[0], v0[1]) + (f / m) * lam * int_ephiz - 1j * (fz / m) * lam * int_phi_ephiz  # Eq. 50
        if vz_full:
            E_lam = il1.conjugate() - il0.conjugate()
            Sm1, p0 = _j0(tau, -lam, -mu, tab)
            Sk1, p2 = _j0(tau, -lam, -kappa, tab)
            Tm1, Tk1, p4 = _chirp_int_j0_pair(tau, lam, mu, rho, kappa, -rho, tab)
            if not (p0 and p2 and p4):
                return False
            S_mu = (Sm1 - _cget(c, _C_SM0)) - im0 * E_lam  # im0 = I_0(tau0; -mu), ik0 = I_0(tau0; -kappa)
            S_ka = (Sk1 - _cget(c, _C_SK0)) - ik0 * E_lam
            T_mu = (Tm1 - _cget(c, _C_TM0)) - Jm0 * E_lam
            T_ka = (Tk1 - _cget(c, _C_TK0)) - Jk0 * E_lam
            int_e_Iphi = k1 * (A1 * S_mu + F * T_mu) + k2 * (A1.conjugate() * S_ka + F.conjugate() * T_ka)
            Phi = Cphi * E_lam + lam * int_e_Iphi
            # Eq. 84 (dt = lam d tau): v_z = v_z0 - (lam/m) Im(f* Phi) + (f_z/m) t
            vzz = v0[2] - (lam / m) * (f.conjugate() * Phi).imag + fz / m * t
        else:
            vzz = v0[2] + fz / m * t  # Eq. 85 (with lam (tau - tau0) = t)
        out[6] = vxy.real
        out[7] = vxy.imag
        out[8] = vzz
    for i in range(9 if has_v else 6):
        if not math.isfinite(out[i]):
            return False
    return True


@_jit
def _point_covers(t, has_v, vz_full, c):
    """Whether :func:`_point` covers the time t of a case (constants ``c``) as far as its integrals go: the
    branch tests of the same functions it calls, with the same arguments, nothing evaluated (tens of ns).
    (_point may still decline a time whose result is not finite.)"""
    lam, rho, mu, kappa = c[_P_LAM], c[_P_RHO], c[_P_MU], c[_P_KAP]
    tau = c[_P_TAU0] + t / lam  # Eq. 4, as _point forms it
    if not (_j0_covers(tau, mu, rho) and _j0_covers(tau, kappa, -rho)):
        return False
    if not has_v:
        return True
    X = 0.5 * tau * tau
    if _n_branch(X, mu, rho) == 0 or _n_branch(X, kappa, -rho) == 0:  # _n_integral_pair
        return False
    if not vz_full:
        return True
    if not (_j0_covers(tau, -lam, -mu) and _j0_covers(tau, -lam, -kappa)):
        return False
    # _chirp_int_j0_pair(tau, lam, mu, rho, kappa, -rho): ok where both branches exist
    return _ct_branch(tau, lam, mu, rho)[0] != 0 and _ct_branch(tau, lam, kappa, -rho)[0] != 0


@_jit
def _case(t, I, M, w0, e0, v0, fb, m, has_v, vz_full, tab, out):
    """One case into ``out`` (omega 0:3, euler312 3:6, velocity 6:9); returns False if not covered."""
    if not (_inputs_ok(I, M, w0, e0, v0, fb, m, has_v) and t >= 0 and math.isfinite(t)):
        return False
    c = _carray(_stack_f64(56), (56,))  # _N_CONST (the stack size must be a literal)
    if not _params_nb(I, M, w0, c):
        return False
    if not _start(w0, e0, fb, m, has_v, vz_full, tab, c):  # also on a series case, as in _trajectory
        return False
    if _taylor(t, c[_P_LAM], c[_P_TAU0], c[_P_MU], c[_P_KAP]):  # the step series (thrusting._taylor_arr)
        X, h = _series_states(t, w0, e0, v0, fb, m, has_v, c)
        return _series_point(t, X, h, e0, v0, fb, m, has_v, vz_full, tab, c, out)
    return _point(t, e0, v0, fb, m, has_v, vz_full, tab, c, out)


@_jit_par
def _batch(tf, I, M, w0, e0, v0, fb, ms, has_v, vz_full, tab, out, status):
    """All cases: ``out[k]`` filled where ``status[k] == 0``; 1 where the numpy path must compute it.

    The cases are shared among numba's threads (``numba.set_num_threads``, ``NUMBA_NUM_THREADS``);
    each is computed by :func:`_case` alone, so the result is :func:`_batch_serial`'s, bit for bit.
    """
    for k in _prange(tf.shape[0]):
        ok = _case(tf[k], I[k], M[k], w0[k], e0[k], v0[k], fb[k], ms[k], has_v, vz_full, tab, out[k])
        status[k] = 0 if ok else 1


@_jit
def _batch_serial(tf, I, M, w0, e0, v0, fb, ms, has_v, vz_full, tab, out, status):
    """:func:`_batch` on one thread, in case order (the reference of the threaded loop's tests)."""
    for k in range(tf.shape[0]):
        ok = _case(tf[k], I[k], M[k], w0[k], e0[k], v0[k], fb[k], ms[k], has_v, vz_full, tab, out[k])
        status[k] = 0 if ok else 1


@_jit_par
def _trajectory(t, I, M, w0, e0, v0, fb, m, has_v, vz_full, threads, tab, out, status, path):
    """One case at the times ``t`` (N,): its constants once (:func:`_params_nb`, :func:`_start`), then every
    time by :func:`_point` (the Fresnel form) or, below, by the step series (:func:`_series_states`,
    :func:`_series_point`), on numba's threads (each time computed alone: no reduction across times).
    ``status[i]`` 1 where the numpy path must compute time i; every entry 1 where the case itself is not
    covered (bad input, a constant not covered, or a step series of the numpy path's (thrusting._taylor_mask,
    decided per case by the last time) that would pass MAX_TAYLOR_STEPS). ``path[0]``: 0 the Fresnel form,
    1 the numpy path's step series, 2 the step series for dense output times with a velocity (below)."""
    path[0] = 0
    n = t.shape[0]
    for i in range(n):
        status[i] = 1
    if not _inputs_ok(I, M, w0, e0, v0, fb, m, has_v):
        return
    c = np.empty(_N_CONST)
    if not _params_nb(I, M, w0, c):
        return
    t_end = 0.0
    for i in range(n):
        if math.isfinite(t[i]) and t[i] > t_end:
            t_end = t[i]
    series = _series_horizon(t_end, c[_P_LAM], c[_P_TAU0], c[_P_MU], c[_P_KAP])
    steps = _series_steps(t_end, c[_P_LAM], c[_P_TAU0], c[_P_MU], c[_P_KAP])
    # the numpy path's step series (thrusting._taylor_mask, decided by the last time): every time by it where its
    # steps stay within MAX_TAYLOR_STEPS (else the numpy path, which mixes series and Fresnel times)
    if series and not steps <= _SERIES_MAX_STEPS:
        return
    # the constants at tau0 also on a series case: the numpy path evaluates the Fresnel form there too (at t = 0)
    # and refuses where its chirp quadrature would not be bounded, so the kernel covers the same cases
    if not _start(w0, e0, fb, m, has_v, vz_full, tab, c):
        return
    # Dense output times with a velocity (derived here, a choice of evaluation only): the Fresnel form costs about
    # 2.5 us a time with the velocity's J_0-type integrals (Eqs. 54-57, 84), the step series about 1.2 us a step
    # (its states, one after another) and a time (in parallel), so where its steps times the threads are no more
    # than the times it is taken for the whole trajectory (the Galileo case at 1,000 times over 222 s: 178 steps).
    # Both evaluate the same model: they agree to the round-off of its phase (eps times the phase, in rad, of the
    # angles' scale; the tests measure it), as the series and the Fresnel form do where the numpy path itself
    # switches. The numpy path keeps the Fresnel form there: it is the reference, and its series would cost more
    # (thrusting._taylor_mask). It covers only the cases the Fresnel form covers: every time by the branch tests of
    # _point's integrals (_point_covers), else the Fresnel loop below leaves the times it does not cover to the
    # numpy path, as before (which computes them by its growing quadratures or refuses, naming the cost).
    dense = has_v and not series and steps * threads <= n and steps <= _SERIES_MAX_STEPS
    if dense:
        missed = 0
        for i in _prange(n):
            if math.isfinite(t[i]) and not _point_covers(t[i], has_v, vz_full, c):
                missed += 1
        dense = missed == 0
    if series or dense:
        path[0] = 1 if series else 2
        X, h = _series_states(t_end, w0, e0, v0, fb, m, has_v, c)
        for i in _prange(n):
            status[i] = 0 if _series_point(t[i], X, h, e0, v0, fb, m, has_v, vz_full, tab, c, out[i]) else 1
        return
    for i in _prange(n):
        status[i] = 0 if _point(t[i], e0, v0, fb, m, has_v, vz_full, tab, c, out[i]) else 1


def _threads() -> int:
    """numba's threads for the kernels (1 without numba)."""
    return numba.get_num_threads() if numba is not None else 1


def trajectory(t, inertia, torque, omega0, euler0, force=None, mass=None, v0=None, *, vz: str = "full",
               with_path: bool = False):
    """One case at many times, compiled: ``(omega (N, 3), euler312 (N, 3), velocity (N, 3) or None)``, or
    None where any time is not covered (the caller then takes the numpy path for the whole trajectory).

    The same values as ``thrusting.angles_and_velocity`` (``fresnel="exact"``) and ``spinup.zero_order``
    to round-off (tests/analytic/test_thrusting_nb.py); the inputs are validated by the caller.
    ``with_path``: also the evaluation taken (``(result, path)``; path as :func:`_trajectory`'s, 0 where the
    result is None; for tests)."""
    tt = kernel_array(np.asarray(t, dtype=float).reshape(-1))
    has_v = force is not None
    vec = [kernel_array(np.asarray(a, dtype=float).reshape(3)) for a in (
        inertia, torque, omega0, euler0, np.zeros(3) if v0 is None else v0, np.zeros(3) if force is None else force)]
    out = np.full((tt.shape[0], 9), np.nan)
    status = np.ones(tt.shape[0], dtype=np.int8)
    path = np.zeros(1, dtype=np.int8)
    with _LOCK:
        _trajectory(tt, *vec, float(mass) if has_v else 1.0, has_v, vz == "full", _threads(), _tables(),
                    out, status, path)
    r = None if np.any(status != 0) else (out[:, 0:3], out[:, 3:6], (out[:, 6:9] if has_v else None))
    return (r, int(path[0]) if r is not None else 0) if with_path else r


@_jit
def _dcm312(a, R):
    """rotations.dcm_from_euler312 of the rows of ``a`` (N, 3) into ``R`` (N, 3, 3): the same products in the
    same order (Beck & Longuski Eq. 47)."""
    for i in range(a.shape[0]):
        cx, sx = math.cos(a[i, 0]), math.sin(a[i, 0])
        cy, sy = math.cos(a[i, 1]), math.sin(a[i, 1])
        cz, sz = math.cos(a[i, 2]), math.sin(a[i, 2])
        sxsy, sxcy = sx * sy, sx * cy
        R[i, 0, 0] = cz * cy - sz * sxsy
        R[i, 0, 1] = -sz * cx
        R[i, 0, 2] = cz * sy + sz * sxcy
        R[i, 1, 0] = sz * cy + cz * sxsy
        R[i, 1, 1] = cz * cx
        R[i, 1, 2] = sz * sy - cz * sxcy
        R[i, 2, 0] = -cx * sy
        R[i, 2, 1] = sx
        R[i, 2, 2] = cx * cy


def dcm_from_euler312(angles):
    """rotations.dcm_from_euler312 of (N, 3) angles, compiled (the same values to round-off: libm's cos and sin)."""
    a = kernel_array(np.asarray(angles, dtype=float).reshape(-1, 3))
    R = np.empty((a.shape[0], 3, 3))
    _dcm312(a, R)
    return R


@_jit_inline
def _cum_simpson(y, out):
    """``scipy.integrate.cumulative_simpson(y, dx=1.0, initial=0.0)`` for one row (n >= 3), in its own order:
    the integral over [x_i, x_i+1] from the parabola through x_i..x_i+2 for even i, through x_i-1..x_i+1 for
    odd i and for the last interval (Cartwright's Eq. 10, scipy's ``_cumulatively_sum_simpson_integrals``),
    then summed cumulatively."""
    n = y.shape[0]
    d = 1.0
    acc = 0.0
    out[0] = 0.0
    for i in range(n - 1):
        if i % 2 == 0 and i < n - 2:
            v = d / 3 * (5 * y[i] / 4 + 2 * y[i + 1] - y[i + 2] / 4)
        else:
            v = d / 3 * (5 * y[i + 1] / 4 + 2 * y[i] - y[i - 1] / 4)
        acc += v
        out[i + 1] = acc


@_jit
def _drift_sums(pts, h, I, fm, has_v, eq85, drift, dv):
    """``thrusting._drift_arr`` and ``_vel_drift_arr`` from the model's states ``pts`` (n, 9: omega,
    euler312) on a uniform grid of step ``h`` > 0 (n >= 3): the phi_z drift (n,) and the velocity error
    (n, 3) into ``drift``, ``dv``; the same rates, in the same order, and the same cumulative Simpson rule."""
    n = pts.shape[0]
    Ix, Iy, Iz = I[0], I[1], I[2]
    y = np.empty(n)
    tmp = np.empty(n)
    # dropped terms of Eq. 21 (phi_z rate) and of Eq. 1c (integrated once into omega_z)
    for i in range(n):
        y[i] = (Ix - Iy) * pts[i, 0] * pts[i, 1] / Iz
    _cum_simpson(y, tmp)
    for i in range(n):
        ax, ay = pts[i, 3], pts[i, 4]
        y[i] = (pts[i, 2] * (ax ** 2 - ay ** 2) / 2 - pts[i, 0] * ay) + tmp[i] * h
    _cum_simpson(y, drift)
    for i in range(n):
        drift[i] *= h
    if not has_v:
        return
    fx, fy, fz = fm[0], fm[1], fm[2]
    r = np.empty((3, n))
    for i in range(n):
        px, py, pz = pts[i, 3], pts[i, 4], pts[i, 5]
        cx, sx, cy, sy, cz, sz = math.cos(px), math.sin(px), math.cos(py), math.sin(py), math.cos(pz), math.sin(pz)
        # R_NB f with R_NB = Rz(phi_z) Rx(phi_x) Ry(phi_y) (Eq. 47), applied right to left
        b0, b2 = cy * fx + sy * fz, -sy * fx + cy * fz
        b1, b2 = cx * fy - sx * b2, sx * fy + cx * b2
        r0, r1 = cz * b0 - sz * b1, sz * b0 + cz * b1
        # A f with the linearised matrix of Eq. 48; the axial row of Eq. 48 or of Eq. 85
        a0 = cz * fx - sz * fy + (py * cz + px * sz) * fz
        a1 = sz * fx + cz * fy + (py * sz - px * cz) * fz
        a2 = fz if eq85 else -py * fx + px * fy + fz
        r[0, i] = r0 - a0 - drift[i] * r1
        r[1, i] = r1 - a1 + drift[i] * r0
        r[2, i] = b2 - a2
    for j in range(3):
        _cum_simpson(r[j], tmp)
        for i in range(n):
            dv[i, j] = tmp[i] * h


def drift(g, inertia, torque, omega0, euler0, force=None, mass=None, *, vz: str = "full", model=None):
    """``thrusting._vel_drift_arr`` (with a force) or ``_drift_arr`` for one case on its uniform estimate grid
    ``g`` (n,) from 0, compiled: ``(drift (n,), dv (n, 3) or None)``, or None where the kernel does not cover
    a grid point (the caller then takes the numpy path). ``model``: :func:`trajectory`'s ``(omega,
    euler312)`` at ``g`` where the caller has them (not evaluated again)."""
    g = kernel_array(np.asarray(g, dtype=float).reshape(-1))
    n = g.shape[0]
    if n < 3 or not g[1] > g[0]:
        return None
    r = model if model is not None else trajectory(g, inertia, torque, omega0, euler0)
    if r is None:
        return None
    pts = np.concatenate(r[:2], axis=1)
    has_v = force is not None
    fm = (np.zeros(3) if force is None else np.asarray(force, dtype=float).reshape(3) / float(mass))
    out_d = np.empty(n)
    out_v = np.empty((n, 3))
    _drift_sums(pts, float(g[1] - g[0]), kernel_array(np.asarray(inertia, dtype=float).reshape(3)),
                kernel_array(fm), has_v, vz == "eq85", out_d, out_v)
    return out_d, (out_v if has_v else None)


# ----------------------------------------------------------------------------
# Levin collocation of the error estimates past the grid (thrusting._levin_estimates, compiled)
# ----------------------------------------------------------------------------
@_jit
def _lu(A, piv):
    """LU with partial pivoting of the complex square ``A`` in place (LAPACK's getrf order, U's diagonal stored
    as its reciprocals); ``piv`` the rows."""
    m = A.shape[0]
    for k in range(m):
        best, r = -1.0, k
        for i in range(k, m):
            v = abs(A[i, k].real) + abs(A[i, k].imag)
            if v > best:
                best, r = v, i
        piv[k] = r
        if r != k:
            for j in range(m):
                A[k, j], A[r, j] = A[r, j], A[k, j]
        inv = 1.0 / A[k, k]
        A[k, k] = inv  # the diagonal held as its reciprocals (:func:`_lu_solve` multiplies)
        for i in range(k + 1, m):
            f = A[i, k] * inv
            A[i, k] = f
            for j in range(k + 1, m):
                A[i, j] -= f * A[k, j]


@_jit
def _lu_solve(A, piv, g, col):
    """Solve in place ``A x = g[:, col]`` with :func:`_lu`'s factors."""
    m = A.shape[0]
    for k in range(m):
        r = piv[k]
        if r != k:
            g[k, col], g[r, col] = g[r, col], g[k, col]
    for i in range(1, m):
        acc = g[i, col]
        for k in range(i):
            acc -= A[i, k] * g[k, col]
        g[i, col] = acc
    for i in range(m - 1, -1, -1):
        acc = g[i, col]
        for k in range(i + 1, m):
            acc -= A[i, k] * g[k, col]
        g[i, col] = acc * A[i, i]


@_jit
def _levin_lus(q, beta, D, h, w, phase, ivp_phase, LU, piv, ivp):
    """Panel ``q``'s collocation matrices ``d/dt + i beta w(t)``, one per distinct beta, LU-factored; where the
    beta's phase over the panel is at most ``ivp_phase``, the first row is the initial value ``p(a) = 0``."""
    nb, m = LU.shape[1], LU.shape[2]
    sc = 2.0 / h[q]
    for b in range(nb):
        A = LU[q, b]
        for i in range(m):
            for j in range(m):
                A[i, j] = D[i, j] * sc
            A[i, i] += 1j * beta[b] * w[q, i]
        ivp[q, b] = abs(beta[b]) * phase[q] <= ivp_phase
        if ivp[q, b]:
            for j in range(m):
                A[0, j] = 0.0
            A[0, 0] = 1.0
        _lu(A, piv[q, b])


@_jit
def _levin_panel(q, order, ptr, src, coef, bkey, c, p, LU, piv, ivp, g):
    """One panel ``q`` of ``special.levin.solve``: each row's target less its couplings to the rows solved before
    it, solved with its beta's factors; ``p[:, q]`` (n, m, R) from ``c[:, q]``."""
    m, R = c.shape[2], c.shape[3]
    for r in order:
        for i in range(m):
            for k in range(R):
                g[i, k] = c[r, q, i, k]
        for e in range(ptr[r], ptr[r + 1]):
            s, f = src[e], coef[e]
            for i in range(m):
                for k in range(R):
                    g[i, k] -= f * p[s, q, i, k]
        b = bkey[r]
        for k in range(R):
            if ivp[q, b]:
                g[0, k] = 0.0
            _lu_solve(LU[q, b], piv[q, b], g, k)
        for i in range(m):
            for k in range(R):
                p[r, q, i, k] = g[i, k]


@_jit_inline
def _mono(X, e, n):
    """The monomial ``prod_v X[v] ** e[n, v]``."""
    y = 1.0 + 0.0j
    for v in range(e.shape[1]):
        for _ in range(e[n, v]):
            y *= X[v]
    return y


@_jit
def _levin_ends(pp, ex, Xe, cum, start):
    """The integrals from 0 to each panel's start (``cum``) and ``p.Y`` at each panel's start (``start``), (P, R):
    ``[p.Y]`` over each panel, summed."""
    n, P, m, R = pp.shape
    for r in range(R):
        cum[0, r] = 0.0
    for q in range(P):
        for r in range(R):
            a = 0.0 + 0.0j
            b = 0.0 + 0.0j
            for k in range(n):
                a += pp[k, q, 0, r] * _mono(Xe[q], ex, k)
                b += pp[k, q, m - 1, r] * _mono(Xe[q + 1], ex, k)
            start[q, r] = a
            if q + 1 < P:
                cum[q + 1, r] = cum[q, r] + b - a


@_jit
def _levin_at(pp, ex, X, cum, start, q, wq, r):
    """The integral from 0 to a time in panel ``q`` of target ``r``: ``cum + p(t).Y(t) - start``, ``p(t)`` by
    the barycentric weights ``wq`` (m,) of the time."""
    n, P, m, R = pp.shape
    acc = cum[q, r] - start[q, r]
    for k in range(n):
        pk = 0.0 + 0.0j
        for j in range(m):
            pk += wq[j] * pp[k, q, j, r]
        acc += pk * _mono(X, ex, k)
    return acc


@_jit_par
def _levin_all(fd, fe, fz, beta, ed, ee, ez, D, ends, h, s, w, phase, xr, bw, ivp_phase, cd, Xe, has_v, q_rows,
               Qv, Bv, times_e, z_rows, Zv, t, Xt, drift, dv):
    """thrusting._levin_estimates after its set-up, compiled (the same operations as the numpy path's, which
    is the reference: equal to round-off, tested). ``fd, fe, fz``: the drift, horizontal and axial velocity
    plans flattened with their couplings' values, each ``(order, ptr, src, coef, bkey)``, ``bkey`` into the
    distinct betas ``beta`` of all three; ``ed, ee, ez`` their exponents; the panels (``D`` on [-1, 1],
    lengths ``h``, nodes ``s``, ``w`` there, phases); ``cd`` the drift's targets; ``Xe`` the model's variables
    at the panel ends; the velocity's rate coefficients; the output times ``t`` and the variables ``Xt`` there
    (``ends``, ``xr``, ``bw``: the panel ends, reference nodes and barycentric weights that place them)."""
    P, m = s.shape
    nb = beta.shape[0]
    nd = ed.shape[0]
    LU = np.empty((P, nb, m, m), dtype=np.complex128)
    piv = np.empty((P, nb, m), dtype=np.int64)
    ivp = np.empty((P, nb), dtype=np.bool_)
    pd = np.zeros((nd, P, m, 3), dtype=np.complex128)
    for q in range(P):
        _levin_lus(q, beta, D, h, w, phase, ivp_phase, LU, piv, ivp)
        g = np.empty((m, 3), dtype=np.complex128)
        _levin_panel(q, fd[0], fd[1], fd[2], fd[3], fd[4], cd, pd, LU, piv, ivp, g)
    cum_d = np.empty((P, 3), dtype=np.complex128)
    st_d = np.empty((P, 3), dtype=np.complex128)
    _levin_ends(pd, ed, Xe, cum_d, st_d)
    ne, nz = ee.shape[0], ez.shape[0]
    pe = np.zeros((ne, P, m, 1), dtype=np.complex128)
    pz = np.zeros((nz, P, m, 1), dtype=np.complex128)
    cum_e = np.zeros((P, 1), dtype=np.complex128)
    st_e = np.zeros((P, 1), dtype=np.complex128)
    cum_z = np.zeros((P, 1), dtype=np.complex128)
    st_z = np.zeros((P, 1), dtype=np.complex128)
    if has_v:
        ce = np.zeros((ne, P, m, 1), dtype=np.complex128)
        cz = np.zeros((nz, P, m, 1), dtype=np.complex128)
        na = q_rows.shape[0]
        for q in range(P):
            K0 = cum_d[q, 0] - st_d[q, 0]
            K1 = cum_d[q, 1] - st_d[q, 1]
            K2 = cum_d[q, 2] - st_d[q, 2]
            for j in range(m):
                kap = K0 + s[q, j] * K1 - K2  # delta phi_z less its sum over the monomials
                for a in range(na):
                    ce[q_rows[a], q, j, 0] += Qv[a] + 1j * Bv[a] * kap
                    cz[z_rows[a], q, j, 0] = Zv[a]
                for k in range(nd):
                    pik = pd[k, q, j, 0] + s[q, j] * pd[k, q, j, 1] - pd[k, q, j, 2]
                    for a in range(na):
                        if times_e[k, a] >= 0:
                            ce[times_e[k, a], q, j, 0] += 1j * Bv[a] * pik
        for qq in _prange(2 * P):  # the velocity's two plans on numba's threads (the bulk of the work)
            q = qq % P
            g = np.empty((m, 1), dtype=np.complex128)
            if qq < P:
                _levin_panel(q, fe[0], fe[1], fe[2], fe[3], fe[4], ce, pe, LU, piv, ivp, g)
            else:
                _levin_panel(q, fz[0], fz[1], fz[2], fz[3], fz[4], cz, pz, LU, piv, ivp, g)
        _levin_ends(pe, ee, Xe, cum_e, st_e)
        _levin_ends(pz, ez, Xe, cum_z, st_z)
    wq = np.empty(m)
    for i in range(t.shape[0]):
        if not t[i] > 0.0:  # at t = 0 exactly 0, as on the grid
            drift[i] = 0.0
            for c in range(3):
                dv[i, c] = 0.0
            continue
        # the time's panel (the last for t = T) and barycentric weights (special.levin.barycentric)
        q = min(max(np.searchsorted(ends, t[i], side="right") - 1, 0), P - 1)
        xq = 2.0 * (t[i] - ends[q]) / h[q] - 1.0 if h[q] > 0 else -1.0
        hit = -1
        tot = 0.0
        for j in range(m):
            d = xq - xr[j]
            if d == 0.0:
                hit = j
            else:
                wq[j] = bw[j] / d
                tot += wq[j]
        for j in range(m):
            wq[j] = (1.0 if j == hit else 0.0) if hit >= 0 else wq[j] / tot
        i0 = _levin_at(pd, ed, Xt[i], cum_d, st_d, q, wq, 0)
        i1 = _levin_at(pd, ed, Xt[i], cum_d, st_d, q, wq, 1)
        i2 = _levin_at(pd, ed, Xt[i], cum_d, st_d, q, wq, 2)
        drift[i] = (i0 + t[i] * i1 - i2).real
        if has_v:
            ve = _levin_at(pe, ee, Xt[i], cum_e, st_e, q, wq, 0)
            vz = _levin_at(pz, ez, Xt[i], cum_z, st_z, q, wq, 0)
            dv[i, 0] = ve.real
            dv[i, 1] = ve.imag
            dv[i, 2] = vz.real


def levin_estimates(plans, pn, sigma, params, cd, Xe, rates, t, Xt):
    """thrusting._levin_estimates's collocation and sums, compiled (:func:`_levin_all`): ``(drift (N,), dv (N, 3)
    or None)``. ``plans`` its _LevinPlans, ``rates`` ``(Q, Z, B)`` at the plans' ``ab`` or None without a
    force, ``Xt`` the variables at the times ``t``."""
    from ..special.levin import IVP_PHASE

    has_v = rates is not None
    k = plans.nb
    fd, fe, fz = ((f[0], f[1], f[2], kernel_array(f[3] * params[f[4]], np.complex128), f[5]) if f is not None
                  else None for f in k.flat)
    if not has_v:
        fe = fz = fd
    beta = kernel_array(k.keys[:, 0] * float(sigma) + k.keys[:, 1])
    if has_v:
        Q, Z, B = rates
        q_rows, z_rows, times_e = plans.q_rows, plans.z_rows, plans.times_e
    else:
        Q = Z = B = np.zeros(1, dtype=complex)
        q_rows = z_rows = np.zeros(1, dtype=np.int64)
        times_e = np.zeros((1, 1), dtype=np.int64)
    t = kernel_array(t)
    drift = np.empty(t.shape[0])
    dv = np.empty((t.shape[0], 3))
    with _LOCK:
        _levin_all(fd, fe, fz, beta, k.exps[0], k.exps[1] if has_v else k.exps[0],
                   k.exps[2] if has_v else k.exps[0], pn.D, pn.t, pn.h, pn.s, pn.w, pn.phase, pn.x, pn.bw,
                   float(IVP_PHASE), kernel_array(cd, np.complex128), kernel_array(Xe, np.complex128), has_v, q_rows,
                   kernel_array(Q, np.complex128), kernel_array(B, np.complex128), times_e, z_rows,
                   kernel_array(Z, np.complex128), t, kernel_array(Xt, np.complex128), drift, dv)
    return drift, (dv if has_v else None)


# ----------------------------------------------------------------------------
# node tables: the numpy path's own (chirp._gl01, _lag, _lag_gen, _gl_psi; fresnel's series
# coefficients), module globals, which numba freezes into the compiled (and cached) code
# ----------------------------------------------------------------------------
def _build_tables():
    from ..special import chirp
    from ..special import fresnel as fr
    from ..special.gauss import gauss_legendre_many

    nmax = 440  # 8 ceil((0.4 * 1024 + 24)/8): the most points of chirp._j0_canonical's GL branch
    gauss_legendre_many(list(range(8, nmax + 1, 8)) + [24, 32, 40, 48, 56, 64])  # every rule below in one pass
    gl_s = np.zeros((nmax // 8 + 1, nmax))
    gl_w = np.zeros((nmax // 8 + 1, nmax))
    for r in range(1, nmax // 8 + 1):
        s, w = chirp._gl01(8 * r)
        gl_s[r, : 8 * r], gl_w[r, : 8 * r] = s, w
    # Gauss-Laguerre sets, padded to a multiple of 8 nodes with nodes z = 1 of weight 0 (terms
    # exactly 0): the vectorised loops then run no scalar remainder (a 6-node loop would be all
    # remainder)
    qn = (8, 12, 24)
    qz, qw = np.ones((3, 24)), np.zeros((3, 24))
    for j, n in enumerate(qn):
        qz[j, :n], qw[j, :n] = chirp._lag(n)
    tn = (6, 12, 20)
    tz, tz2 = np.ones((3, 24)), np.ones((3, 24))
    tw, tw2 = np.zeros((3, 24)), np.zeros((3, 24))
    for j, n in enumerate(tn):
        tz[j, :n], tw[j, :n] = chirp._lag(n)
        tz2[j, :n], tw2[j, :n] = chirp._lag_gen(n, 0.5)
    ps, pc, pc2, pw = (np.zeros((6, 64)) for _ in range(4))
    for r, n in enumerate((24, 32, 40, 48, 56, 64)):
        ps[r, :n], pc[r, :n], pc2[r, :n], pw[r, :n] = chirp._gl_psi(n)
    return (gl_s, gl_w, np.array(qn, dtype=np.int64), qz, qw, np.array(tn, dtype=np.int64), tz, tw, tz2, tw2,
            ps, pc, pc2, pw, ps / np.where(pc > 0, pc, 1.0),
            np.array(fr._F_COEF, dtype=float), np.array(fr._G_COEF, dtype=float),
            np.array(fr._BIN_EDGES[:-1], dtype=float), np.array(fr._BIN_TERMS, dtype=np.int64))


(_GL_S, _GL_W, _QSD_N, _QSD_Z, _QSD_W, _TSD_N, _TSD_Z, _TSD_W, _TSD_Z2, _TSD_W2,
 _PSI_SIN, _PSI_COS, _PSI_COS2, _PSI_W, _PSI_TAN, _F, _G, _EDGES, _TERMS) = _build_tables()


def _tables():
    """The scipy entry points passed to every kernel: (fresnel address, wofz address)."""
    return (np.int64(_FRESNEL_ADDR), np.int64(_WOFZ_ADDR))


@_jit
def _probe(z, x, tab):
    return _c_wofz(z, tab[1]), _fresnel_e(x, tab)


def available() -> bool:
    """True when numba is importable and the compiled scipy bindings agree with scipy (checked once)."""
    global _AVAILABLE
    if _AVAILABLE is None:
        _AVAILABLE = False
        if numba is not None:
            from scipy.special import wofz

            from ..special.fresnel import fresnel_e

            tab = _tables()
            ok = True
            for z, x in ((2.0 + 2.0j, 1.3), (-3.0 + 3.0j, 7.25)):
                w, e = _probe(z, x, tab)
                ok &= abs(w - wofz(z)) <= 1e-15 * abs(w) and abs(e - fresnel_e(x)) <= 1e-15 * abs(e)
            _AVAILABLE = bool(ok)
    return _AVAILABLE


def final_state_batch(t_final, inertia, torque, omega0, force=None, mass=None, euler0=None, v0=None, *,
                      vz: str = "full", chunk: int = 16384) -> dict:
    """:func:`rigidspin.analytic.thrusting.final_state_batch` (``fresnel="exact"``, no estimate), compiled.

    Same arguments and result; cases the kernel does not cover (see the module
    docstring) are computed by the numpy path, which also writes their messages.
    """
    from . import thrusting

    K, vec3, vec1, has_v = thrusting._batch_inputs(t_final, inertia, torque, omega0, force, mass, euler0, v0)
    I, M, w0, e0, vv0, fb = (kernel_array(a) for a in vec3)
    tf, ms = (kernel_array(a) for a in vec1)
    out = np.full((K, 9), np.nan)
    status = np.ones(K, dtype=np.int8)
    with _LOCK:  # one threaded kernel at a time (numba's workqueue layer aborts on concurrent launches)
        _batch(tf, I, M, w0, e0, vv0, fb, ms, has_v, vz == "full", _tables(), out, status)
    omega = out[:, 0:3].copy()
    ang = out[:, 3:6].copy()
    vel = out[:, 6:9].copy() if has_v else None
    errors: dict[int, str] = {}
    rest = np.flatnonzero(status != 0)
    if rest.size:
        r = thrusting.final_state_batch(tf[rest], I[rest], M[rest], w0[rest], force=fb[rest] if has_v else None,
                                        mass=ms[rest] if has_v else None, euler0=e0[rest], v0=vv0[rest],
                                        vz=vz, chunk=chunk, engine="numpy")
        omega[rest], ang[rest] = r["omega"], r["euler312"]
        if has_v:
            vel[rest] = r["velocity"]
        errors = {int(rest[k]): msg for k, msg in sorted(r["errors"].items())}
    return {"omega": omega, "euler312": ang, "velocity": vel, "attitude_error": None, "velocity_error": None,
            "errors": errors}
