"""Argument handling shared by the closed-form modules (numeric core: floats and arrays only)."""

from __future__ import annotations

import contextlib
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


#: Environment variable that pins what ``engine="auto"`` means: "numpy" or "numba" (unset: the policy below).
ENGINE_ENV = "RIGIDSPIN_ENGINE"
#: Seconds a kernel family's first compile takes (measured 16-27 s per family on a 2-core machine).
COMPILE_SECONDS = 20.0
#: Seconds a new process takes to load a family's compiled kernels from numba's on-disk cache
#: (measured 0.45-0.7 s per family).
LOAD_SECONDS = 0.6
#: The compiled modules of each kernel family (``engine`` choices are made per family).
FAMILIES = {"thrusting": "_thrusting_nb", "spherical": "_spherical_nb", "torque_free": "_torque_free_nb"}

_spent: dict[str, float] = {}
_loaded: set[str] = set()
_announced: set[str] = set()
_warm: dict[str, bool] = {}
_importable: list[bool] = []
_pinned = threading.local()  # batch blocks: "auto" independent of the process's history (see pinned_auto)


@contextlib.contextmanager
def pinned_auto():
    """Within the block (a context manager, per thread), "auto" is "numba" wherever numba imports, whatever
    this process did before: the blocks of solve_batch / disperse give the same bits in one process, in
    worker processes and on Dask workers (the rent-or-buy rule depends on each process's history; a batch is
    the work that pays for the kernels anyway). A first compile is still announced."""
    prev = getattr(_pinned, "on", False)
    _pinned.on = True
    try:
        yield
    finally:
        _pinned.on = prev


def _numba_importable() -> bool:
    if not _importable:
        from importlib.util import find_spec

        _importable.append(find_spec("numba") is not None)  # without importing it (0.3 s); once per process
    return _importable[0]


def _cache_warm(family: str) -> bool:
    """Whether numba's on-disk cache holds the family's kernels for the current source (its index files in the
    module's ``__pycache__``, newer than the source): loading them costs LOAD_SECONDS, compiling COMPILE_SECONDS."""
    import glob
    import os

    mod = FAMILIES[family]
    src = os.path.join(os.path.dirname(__file__), mod + ".py")
    roots = [os.path.join(os.path.dirname(__file__), "__pycache__")]
    if os.environ.get("NUMBA_CACHE_DIR"):
        roots.append(os.environ["NUMBA_CACHE_DIR"])
    try:
        stamp = os.path.getmtime(src)
    except OSError:
        return False
    for root in roots:
        found = glob.glob(os.path.join(root, "**", mod + ".*.nbi"), recursive=True)
        if found and max(os.path.getmtime(f) for f in found) >= stamp:  # old entries (moved functions) stay
            return True
    return False


def resolve_engine(engine: str, family: str | None = None, work: float = 0.0) -> str:
    """Resolve ``engine`` ("auto", "numpy", "numba") to "numpy" or "numba".

    The compiled kernels (``analytic/_*_nb.py``) are second implementations of the numpy paths,
    which stay the tested references (they agree to round-off, tested). "numba" needs numba
    installed (ImportError otherwise); "numpy" is always available.

    "auto" is ``$RIGIDSPIN_ENGINE`` where that is set ("numpy" or "numba"), "numpy" where numba
    does not import, and otherwise, for a call that names its kernel ``family`` and the seconds
    its numpy path would take (``work``, an estimate), the rent-or-buy rule: the numpy path until
    the numpy work of this process in that family (this call's included) reaches what the
    compiled kernels cost to get (LOAD_SECONDS from a warm cache, COMPILE_SECONDS for a first
    compile), then the compiled kernels for the rest of the process. So a one-off solve never
    waits for a compile or a cache load it would not earn back (its numpy path takes milliseconds),
    a large batch compiles at once (announced on the ``rigidspin`` logger, printed to stderr where
    no handler is set up, with its expected duration), and a long loop of small solves switches
    after a bounded detour: the total never exceeds twice what the better choice in hindsight
    would have cost. Without ``family`` (legacy callers), and inside :func:`pinned_auto` (the
    blocks of a batch: the same bits in every process), "auto" is "numba" where numba imports.
    """
    import os

    if engine not in ("auto", "numpy", "numba"):
        raise ValueError(f"engine must be 'auto', 'numpy' or 'numba', got {engine!r}")
    if engine == "numpy":
        return engine
    if not _numba_importable():
        if engine == "numba":
            raise ImportError("engine='numba' needs numba (pip install numba)")
        return "numpy"
    if engine == "numba":
        return engine
    pinned = os.environ.get(ENGINE_ENV, "").strip().lower()
    if pinned in ("numpy", "numba"):
        return pinned
    if family is None or family in _loaded:
        return "numba"
    warm = _warm.get(family)
    if warm is None:
        warm = _warm[family] = _cache_warm(family)  # once per process (a directory listing)
    spent = _spent.get(family, 0.0) + float(work)
    if spent < (LOAD_SECONDS if warm else COMPILE_SECONDS) and not getattr(_pinned, "on", False):
        _spent[family] = spent
        return "numpy"
    _loaded.add(family)
    if not warm and family not in _announced:
        import logging

        _announced.add(family)
        logging.getLogger("rigidspin").warning(
            "compiling rigidspin's %s kernels once (about %.0f s; later processes load them from numba's cache in "
            "about %.1f s; %s=numpy never compiles)", family, COMPILE_SECONDS, LOAD_SECONDS, ENGINE_ENV)
    return "numba"


#: One threaded (numba ``parallel=True``) kernel at a time, across every compiled module: numba's
#: default workqueue threading layer aborts when two Python threads launch parallel kernels at once
#: (e.g. ``solve_batch`` on a thread pool).
PARALLEL_LOCK = threading.Lock()


#: Estimated seconds of the numpy paths (measured on a 2-core machine, rounded up), for ``resolve_engine``'s
#: ``work``: a fixed cost per call, and per output time of one case or per case of a batch.
NUMPY_COST = {"thrusting": (1e-3, 20e-6, 50e-6), "spherical": (1e-3, 5e-6, 40e-6),
              "torque_free": (3e-4, 5e-6, 20e-6)}


def numpy_work(family: str, times: int = 0, cases: int = 0) -> float:
    """The numpy path's estimated seconds for ``times`` output times of one case or ``cases`` batch cases."""
    fixed, per_time, per_case = NUMPY_COST[family]
    return fixed + per_time * times + per_case * cases
