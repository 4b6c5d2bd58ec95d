"""Error-free transformations of float64 (Dekker 1971; Knuth TAOCP vol. 2, 4.2.2).

The building blocks of the double-double phases that keep the closed forms
accurate at long horizons: ``a + b`` and ``a * b`` returned as an exact
``(hi, lo)`` pair. Vectorised (numpy arrays or floats); no FMA assumed.
"""

from __future__ import annotations

__all__ = ["two_sum", "quick_two_sum", "split", "two_prod", "SPLIT"]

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
