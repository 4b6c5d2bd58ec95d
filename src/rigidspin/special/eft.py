"""Error-free transformations of float64 (Dekker 1971; Knuth TAOCP vol. 2, 4.2.2).

The building blocks of the double-double phases that keep the closed forms
accurate at long horizons: ``a + b`` and ``a * b`` returned as an exact
``(hi, lo)`` pair; on them, double-double arithmetic (``dd_*``, on
``(hi, lo)`` pairs) and the reduction of a double-double phase modulo 2 pi,
shared by Romano's sphere and axisymmetric solutions. Vectorised (numpy
arrays or floats); no FMA assumed.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "two_sum", "quick_two_sum", "split", "two_prod", "SPLIT",
    "dd_add", "dd_mul", "dd_div", "dd_sqrt", "dd_dot", "dd_norm",
    "reduce_2pi", "TWO_PI", "MAX_PHASE", "phase_error",
]

#: Veltkamp splitting constant for float64, 2**27 + 1.
SPLIT = 134217729.0


def two_sum(a, b):
    """``(s, e)`` with ``s = fl(a + b)`` and ``s + e = a + b`` exactly (Knuth)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def quick_two_sum(a, b):
    """As :func:`two_sum`, valid when ``|a| >= |b|`` (Dekker)."""
    s = a + b
    return s, b - (s - a)


def split(a):
    """Veltkamp split ``a = hi + lo`` with 26-bit halves (``|a| < 2**996``)."""
    c = SPLIT * a
    hi = c - (c - a)
    return hi, a - hi


def two_prod(a, b):
    """``(p, e)`` with ``p = fl(a * b)`` and ``p + e = a * b`` exactly (Dekker)."""
    p = a * b
    ah, al = split(a)
    bh, bl = split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


# ---------------------------------------------------------------------------
# double-double arithmetic on (hi, lo) pairs (Dekker 1971; Hida, Li & Bailey's
# "sloppy" add and multiply, renormalised by a full two_sum so that a sum that
# cancels in hi still comes out normalised)
# ---------------------------------------------------------------------------


def dd_add(a, b):
    """``a + b`` for double-double pairs ``a = (hi, lo)``, ``b = (hi, lo)``."""
    s, e = two_sum(a[0], b[0])
    return two_sum(s, e + (a[1] + b[1]))


def dd_mul(a, b):
    """``a * b`` for double-double pairs."""
    p, e = two_prod(a[0], b[0])
    return two_sum(p, e + (a[0] * b[1] + a[1] * b[0]))


def dd_div(a, b):
    """``a / b`` for double-double pairs (one correction of the double quotient)."""
    q1 = a[0] / b[0]
    p, e = two_prod(q1, b[0])
    rem = (((a[0] - p) - e) + a[1] - q1 * b[1]) / b[0]
    return two_sum(q1, rem)


def dd_sqrt(a):
    """Square root of a non-negative double-double pair (one Newton step; 0 for 0)."""
    x = np.sqrt(a[0])
    zero = x == 0.0
    xs = np.where(zero, 1.0, x)
    p, e = two_prod(x, x)
    return two_sum(x, np.where(zero, 0.0, (((a[0] - p) - e) + a[1]) / (2.0 * xs)))


def dd_dot(a, b):
    """``sum_i a_i b_i`` of two sequences of doubles (or of arrays) as a double-double pair.

    Each product is exact (:func:`two_prod`) and the sum is accumulated in
    double-double, so the result carries the dot product of the given doubles
    to about ``2**-104`` of ``sum_i |a_i b_i|`` (relative to the result itself
    where nothing cancels: squared norms, and a norm by :func:`dd_norm`).
    """
    acc = (0.0, 0.0)
    for x, y in zip(a, b, strict=True):
        acc = dd_add(acc, two_prod(x, y))
    return acc


def dd_norm(a):
    """Euclidean norm of a sequence of doubles as a double-double pair: ``dd_sqrt(dd_dot(a, a))``."""
    return dd_sqrt(dd_dot(a, a))


#: 2 pi as the sum of three doubles (each the rounded remainder of the ones before; mpmath, 50 digits)
TWO_PI = (6.283185307179586, 2.4492935982947064e-16, -5.989539619436679e-33)
#: largest phase (rad) :func:`reduce_2pi` takes: beyond, the multiple of 2 pi is no longer an exact double
MAX_PHASE = 2.0**52


def phase_error(value: float | None = None, name: str | None = None) -> str:
    """The message refusing a phase of :data:`MAX_PHASE` or more (``value`` in rad, ``name`` e.g. phi_z)."""
    what = "phase angle" + (f" {name}" if name else "")
    if value is not None and not math.isfinite(value):  # the phase itself overflowed on its way
        return (f"time (the last output time): the {what} overflows double precision (it passes 1e308 rad): t "
                "is far too large, or the inertia far too small, for the attitude to be resolved")
    size = "" if value is None else f" = {value:.3g} rad" if name else f" {value:.3g} rad"
    limit = "2**52 rad" if value is None else f"2**52 = {MAX_PHASE:.3g} rad"
    return (f"time (the last output time): {what}{size} exceeds {limit}: t is too large for the attitude to be "
            "resolved in double precision (one rounding step of t turns the body by about a radian there)")


def reduce_2pi(hi, lo):
    """``hi + lo`` reduced modulo 2 pi into about ``[-pi, pi]``, absolute error ~1e-16.

    ``np.fmod`` by the double ``TWO_PI[0]`` is exact; the integer multiple ``n``
    then still owes ``n (2 pi - TWO_PI[0])``, an error-free product with the
    two-part remainder of 2 pi. Valid while ``n < 2**52``.

    Raises
    ------
    ValueError
        ``|hi| >= MAX_PHASE`` (or not finite): the phase cannot be resolved in double precision.
    """
    hi = np.asarray(hi, dtype=float)
    lo = np.asarray(lo, dtype=float)
    big = np.abs(hi).max(initial=0.0)
    if not big < MAX_PHASE:
        raise ValueError(phase_error(float(big)))
    c0, c1, c2 = TWO_PI
    r1 = np.fmod(hi, c0)  # exact
    n = np.rint((hi - r1) / c0)  # hi = n c0 + r1
    p, e = two_prod(n, c1)
    r = ((r1 - p) - (e + n * c2)) + lo
    k = np.rint(r / c0)
    return (r - k * c0) - k * c1
