"""Argument handling shared by the closed-form modules (numeric core: floats and arrays only)."""

from __future__ import annotations

import threading

import numpy as np
from numpy.typing import ArrayLike, NDArray


def as_times(t: ArrayLike, *, nonnegative: bool = False) -> tuple[NDArray[np.float64], bool]:
    """Output times as a finite 1-D float array, and whether ``t`` was a scalar.

    Raises ValueError for a >1-D array, non-finite times, or (``nonnegative``)
    times before the initial state at ``t = 0``.
    """
    t_arr = np.asarray(t, dtype=float)
    t1 = np.atleast_1d(t_arr)
    if t1.ndim != 1:
        raise ValueError(f"t must be a scalar or a 1-D array of times (s), got shape {t_arr.shape}")
    if not np.all(np.isfinite(t1)):
        raise ValueError("t must be finite")
    if nonnegative and t1.size and t1.min() < 0:
        raise ValueError(f"t must be >= 0 (initial state at t = 0), got min(t) = {t1.min():g} s")
    return t1, t_arr.ndim == 0


def kernel_array(a, dtype=np.float64) -> NDArray:
    """``a`` as the compiled kernels take every array: C-contiguous, aligned and writeable, of ``dtype``.

    numba compiles one specialisation per combination of argument types, and a read-only array (a Case's
    frozen arrays, ``np.broadcast_to`` views) is another type than a writeable one: the zero order's kernel
    had 9 specialisations (about 10 s of compiling each) from the same call with read-only and writeable
    inputs mixed. A copy where one is needed (read-only, strided or another dtype) keeps it to one; the
    values are unchanged."""
    return np.require(a, dtype=dtype, requirements=("C", "A", "W"))


def resolve_engine(engine: str) -> str:
    """Resolve ``engine`` ("auto", "numpy", "numba"): "auto" is "numba" where numba imports.

    The compiled kernels (``analytic/_*_nb.py``, optional extra ``fast``) are second
    implementations of the numpy paths, which stay the tested references.
    """
    if engine not in ("auto", "numpy", "numba"):
        raise ValueError(f"engine must be 'auto', 'numpy' or 'numba', got {engine!r}")
    if engine == "numpy":
        return engine
    try:
        import numba  # noqa: F401
    except ImportError:
        if engine == "numba":
            raise ImportError("engine='numba' needs numba (pip install 'rigidspin[fast]')") from None
        return "numpy"
    return "numba"


#: One threaded (numba ``parallel=True``) kernel at a time, across every compiled module: numba's
#: default workqueue threading layer aborts when two Python threads launch parallel kernels at once
#: (e.g. ``solve_batch`` on a thread pool).
PARALLEL_LOCK = threading.Lock()
