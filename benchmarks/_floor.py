"""A lower bound on what any compiled evaluation of Beck & Longuski's solution costs.

Issue 7 asks the Galileo closed form (omega + attitude + velocity at 1,000
output times) to be >= 100x faster than DOP853 and >= 20x faster than
Basilisk at matched accuracy, and a dispersed case in batch to cost <= 2 us.
These goals fix a time budget per output time. This module measures the
cost of a part of the work that every output time needs, in compiled code:

* four Fresnel integrals (chirp rates rho for omega, mu and kappa for the
  angles, lambda for the velocity), timed as scipy's compiled C ``fresnel``
  (cheaper and less accurate than the project's ``fresnel_e``);
* four ``J_0`` values (Eqs. 34-35 and the two of Eq. 84's ``S`` terms), timed
  as the cheapest branch of :func:`rigidspin.special.chirp.j0_array`, its
  16-point Gauss-Legendre rule (valid only for ``|rho| x^2/2 <= 8``; most
  Galileo points need the costlier steepest descent), compiled with numba.

Everything else (Eq. 84's double integrals, the ``N`` integrals of the
velocity, the error estimate, the assembly) is left out, so the sum is a
floor, not an estimate. numba is an optional benchmark dependency
(``pip install -e ".[bench]"``); without it only the Fresnel part is timed.
"""

from __future__ import annotations

import math

import numpy as np
from _timing import best_time
from scipy.special import fresnel, roots_legendre

from rigidspin.special.chirp import j0_array

try:
    import numba
except ImportError:  # optional: only this floor needs it
    numba = None

N_FRESNEL = 4  # rho, mu, kappa, lambda
N_J0 = 4  # J0(mu, rho), J0(kappa, -rho), J0(-lam, -mu), J0(-lam, -kappa)


def _j0_gl16_py(X, a, b, s, w, out_re, out_im):
    """``J_0 = X int_0^1 e^{ih} sin(h)/h ds``, ``h = X (a - b s^2)/2`` (as ``chirp._j0_gl``), one loop per point."""
    for i in range(X.size):
        cr = 0.0
        ci = 0.0
        for k in range(s.size):
            h = 0.5 * X[i] * (a - b * s[k] * s[k])
            sn = math.sin(h)
            q = (sn / h if h != 0.0 else 1.0) * w[k]
            cr += math.cos(h) * q
            ci += sn * q
        out_re[i] = X[i] * cr
        out_im[i] = X[i] * ci


def fresnel_ns(n: int = 1000) -> float:
    """scipy's compiled Fresnel integral, ns per point (n points of Galileo-like argument)."""
    z = np.linspace(0.2, 6.0, n)
    return best_time(lambda: fresnel(z)) / n * 1e9


def j0_ns(n: int = 1000) -> tuple[float, float] | None:
    """Compiled 16-point ``J_0`` (ns per point, largest relative difference from ``j0_array``), or None."""
    if numba is None:
        return None
    kern = numba.njit(cache=False)(_j0_gl16_py)
    s, w = roots_legendre(16)
    s, w = 0.5 * (s + 1.0), 0.5 * w
    a, b = 453.13, 143.28  # Galileo's mu, rho (s^2)
    x = np.linspace(0.05, np.sqrt(16.0 / b), n)  # b x^2 / 2 <= 8: the 16-point branch
    X = 0.5 * x * x
    re, im = np.empty(n), np.empty(n)
    kern(X, a, b, s, w, re, im)  # compile
    ref = j0_array(x, a, b)
    rel = float(np.max(np.abs(re + 1j * im - ref) / np.abs(ref)))
    return best_time(lambda: kern(X, a, b, s, w, re, im)) / n * 1e9, rel
