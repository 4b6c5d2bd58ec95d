"""Argument handling shared by the closed-form modules (numeric core: floats and arrays only)."""

from __future__ import annotations

import contextlib
import sys
import threading
import time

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
    if type(a) is np.ndarray and a.dtype is _DTYPES.get(dtype):  # already fit: as is (np.require costs 2 us)
        fl = a.flags
        if fl.c_contiguous and fl.writeable and fl.aligned:
            return a
    return np.require(a, dtype=dtype, requirements=("C", "A", "W"))


_DTYPES = {d: np.dtype(d) for d in (np.float64, np.int64, np.int32, np.complex128, np.bool_, float, int, complex,
                                     bool)}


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
def thread_setting(local: threading.local, value):
    """Within the block, ``local.on`` is ``value`` in this thread, and what it was (None if unset) afterwards, also
    after an exception: the flag of :func:`pinned_auto` and of ``registry.motion_only``."""
    prev = getattr(local, "on", None)
    local.on = value
    try:
        yield
    finally:
        local.on = prev


def pinned_auto(engine: str = "numba"):
    """Within the block (a context manager, per thread), "auto" is ``engine`` ("numba" only where numba imports),
    whatever this process did before: the blocks of one solve_batch / disperse call run on the engine the caller
    chose for the whole call (:func:`batch_engine`), and give the same bits in one process, in worker processes
    and on Dask workers (the rent-or-buy rule depends on each process's history). A first compile is still
    announced."""
    if engine not in ("numpy", "numba"):
        raise ValueError(f"engine must be 'numpy' or 'numba', got {engine!r}")
    return thread_setting(_pinned, engine)


def _numba_importable() -> bool:
    if not _importable:
        from importlib.util import find_spec

        _importable.append(find_spec("numba") is not None)  # without importing it (0.3 s); once per process
    return _importable[0]


def _cache_warm(family: str) -> bool:
    """Whether numba's on-disk cache holds the family's kernels for the current source (its index files in the
    module's ``__pycache__``, newer than the source, and no compile of them under way in another process, which
    writes them one by one): loading them costs LOAD_SECONDS, compiling COMPILE_SECONDS."""
    import glob
    import os

    mod = FAMILIES[family]
    here = os.path.dirname(__file__)
    src = os.path.join(here, mod + ".py")
    if os.environ.get("NUMBA_CACHE_DIR"):  # numba then caches there only
        roots = [os.environ["NUMBA_CACHE_DIR"]]
    elif os.access(here, os.W_OK):  # beside the source (numba's in-tree locator)
        roots = [os.path.join(here, "__pycache__")]
    else:  # a read-only installation: numba's user-wide cache
        roots = [os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "numba")]
    try:
        stamp = os.path.getmtime(src)
    except OSError:
        return False
    if _lock_alive(family):
        return False
    for root in roots:
        found = glob.glob(os.path.join(root, "**", mod + ".*.nbi"), recursive=True)
        if found and max(os.path.getmtime(f) for f in found) >= stamp:  # old entries (moved functions) stay
            return True
    return False


# --------------------------------------------------------------------------
# Compiling in the background
# --------------------------------------------------------------------------

#: Environment variable: "0" stops ``engine="auto"`` from compiling a family in a background process (it then
#: compiles in the calling process once the numpy work reaches COMPILE_SECONDS, as ``RIGIDSPIN_ENGINE`` unset did).
BACKGROUND_ENV = "RIGIDSPIN_BACKGROUND_COMPILE"
#: A compile lock older than this (s) is stale (its process died without removing it).
LOCK_STALE_SECONDS = 600.0

_compiling: dict[str, object] = {}  # family -> the Popen of this process's background compile
_bg_failed: set[str] = set()  # families whose background compile ended without a warm cache: not tried again


def _lock_path(family: str) -> str:
    """The lock a compile of ``family`` holds while it writes numba's cache (one per installed source and user)."""
    import hashlib
    import os
    import tempfile

    src = os.path.join(os.path.dirname(os.path.abspath(__file__)), FAMILIES[family] + ".py")
    cache = os.environ.get("NUMBA_CACHE_DIR", "")
    tag = hashlib.sha1(f"{src}|{cache}".encode()).hexdigest()[:12]
    uid = os.getuid() if hasattr(os, "getuid") else 0
    return os.path.join(tempfile.gettempdir(), f"rigidspin-compile-{family}-{uid}-{tag}.lock")


def _lock_alive(family: str) -> bool:
    """Whether a compile of ``family`` holds its lock: the lock exists, is younger than LOCK_STALE_SECONDS and
    its process (pid in the file) is alive."""
    import os
    import time

    path = _lock_path(family)
    try:
        age = time.time() - os.path.getmtime(path)
        with open(path) as f:
            pid = int(f.read().strip() or 0)
    except (OSError, ValueError):
        return False
    if age > LOCK_STALE_SECONDS or pid <= 0:
        return False
    if os.name == "nt":  # os.kill(pid, 0) would terminate it there: the lock's age decides
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # alive, another user's (or no permission to ask): trust the lock
        return True
    return True


def acquire_lock(family: str) -> bool:
    """Take ``family``'s compile lock for this process (False: another live compile holds it)."""
    import os

    path = _lock_path(family)
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            if _lock_alive(family):
                return False
            try:
                os.remove(path)  # stale
            except OSError:
                return False
            continue
        with os.fdopen(fd, "w") as f:
            f.write(str(os.getpid()))
        return True
    return False


def release_lock(family: str) -> None:
    import os

    try:
        os.remove(_lock_path(family))
    except OSError:
        pass


def compile_in_background(family: str) -> bool:
    """Start compiling ``family``'s kernels into numba's on-disk cache in a detached process
    (``python -m rigidspin.analytic.warmup FAMILY``, the operations :mod:`.warmup` runs), announced once on the
    ``rigidspin`` logger. Returns whether a compile is now under way (False where it could not start, or
    ``RIGIDSPIN_BACKGROUND_COMPILE=0``). Nothing starts where a live compile of the family already holds its
    lock (another process's), which then counts as under way."""
    import os
    import subprocess
    import sys

    if os.environ.get(BACKGROUND_ENV, "").strip() == "0" or family in _bg_failed:
        return False
    if family in _compiling:
        return True
    if _lock_alive(family):
        _compiling[family] = None
        return True
    env = dict(os.environ, **{ENGINE_ENV: "numba"})
    # the child imports this very rigidspin (the folder holding the package first on its path)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env["PYTHONPATH"] = os.pathsep.join([root, *filter(None, [os.environ.get("PYTHONPATH")])])
    try:
        proc = subprocess.Popen([sys.executable, "-m", "rigidspin.analytic.warmup", family], env=env,
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
    except OSError:
        return False
    _compiling[family] = proc
    if family not in _announced:
        import logging

        _announced.add(family)
        logging.getLogger("rigidspin").warning(
            "compiling rigidspin's %s kernels in a background process (about %.0f s, once; until then this process "
            "runs the numpy path, and later processes load the compiled kernels in about %.1f s; "
            "`rigidspin compile` does it ahead of time, %s=numpy never compiles)",
            family, COMPILE_SECONDS, LOAD_SECONDS, ENGINE_ENV)
    return True


def _background_state(family: str) -> str:
    """"running", "done" (the cache is now warm: a later check costs LOAD_SECONDS) or "none"."""
    if family not in _compiling:
        return "none"
    proc = _compiling[family]
    if proc is not None and proc.poll() is None:
        return "running"
    if proc is None and _lock_alive(family):
        return "running"
    del _compiling[family]
    _warm[family] = _cache_warm(family)
    if not _warm[family]:
        _bg_failed.add(family)  # it failed (or was killed): the in-process rule from now on, no new attempt
    return "done" if _warm[family] else "none"


def _is_warm(family: str) -> bool:
    """Whether loading ``family``'s kernels costs LOAD_SECONDS now (not COMPILE_SECONDS): the cache as found
    once per process (a directory listing), or a background compile of this process's finished since."""
    warm = _warm.get(family)
    if warm is None:
        warm = _warm[family] = _cache_warm(family)
    if not warm and _background_state(family) == "done":  # it set _warm
        warm = True
    return warm


def _auto_pin() -> str | None:
    """``$RIGIDSPIN_ENGINE`` where it pins "numpy" or "numba", else None."""
    import os

    pinned = os.environ.get(ENGINE_ENV, "").strip().lower()
    return pinned if pinned in ("numpy", "numba") else None


def _buy(family: str, warm: bool) -> None:
    """The family's compiled kernels are this process's from now on; a first compile here is announced."""
    _loaded.add(family)
    if not warm and family not in _announced:
        import logging

        _announced.add(family)
        logging.getLogger("rigidspin").warning(
            "compiling rigidspin's %s kernels once (about %.0f s; later processes load them from numba's cache in "
            "about %.1f s; `rigidspin compile` does it ahead of time, %s=numpy never compiles)", family,
            COMPILE_SECONDS, LOAD_SECONDS, ENGINE_ENV)


def _rent_or_buy(family: str, spent: float) -> str:
    """The rule of "auto" for ``spent`` seconds of numpy work in ``family`` (this call's included): "numba"
    (bought, see :func:`_buy`) or "numpy". A warm cache is bought once the work reaches LOAD_SECONDS. A cold
    one is compiled in a background process once the work reaches LOAD_SECONDS (numpy meanwhile, the compiled
    kernels once it is done), or here once it reaches COMPILE_SECONDS where no background compile runs."""
    if _is_warm(family):
        if spent >= LOAD_SECONDS:
            _buy(family, True)
            return "numba"
        return "numpy"
    if family in _compiling:  # running: its kernels are seconds away, and compiling here too would not be faster
        return "numpy"
    if spent >= COMPILE_SECONDS:
        _buy(family, False)
        return "numba"
    if spent >= LOAD_SECONDS:
        compile_in_background(family)
    return "numpy"


def resolve_engine(engine: str, family: str | None = None, work: float = 0.0) -> str:
    """Resolve ``engine`` ("auto", "numpy", "numba") to "numpy" or "numba".

    The compiled kernels (``analytic/_*_nb.py``) are second implementations of the numpy paths,
    which stay the tested references (they agree to round-off, tested). "numba" needs numba
    installed (ImportError otherwise); "numpy" is always available.

    "auto" is ``$RIGIDSPIN_ENGINE`` where that is set ("numpy" or "numba"), "numpy" where numba
    does not import, the caller's engine inside :func:`pinned_auto` (the blocks of a batch: the
    same bits in every process), and otherwise, for a call that names its kernel ``family`` and
    the seconds its numpy path would take (``work``, an estimate), the rent-or-buy rule: the numpy
    path until the numpy work of this process in that family (this call's included) reaches what
    the compiled kernels cost to get, then the compiled kernels for the rest of the process. From a
    warm cache that cost is LOAD_SECONDS. Without one, the family is compiled in a background
    process once the work reaches LOAD_SECONDS (:func:`compile_in_background`, announced on the
    ``rigidspin`` logger, printed to stderr where no handler is set up, with its expected
    duration) while this process goes on with the numpy path, and loaded when it is done; where
    no background compile can run (``RIGIDSPIN_BACKGROUND_COMPILE=0``), it is compiled here once
    the work reaches COMPILE_SECONDS (announced too). So a one-off solve never waits for a compile
    or a cache load it would not earn back (its numpy path takes milliseconds), and the total never
    exceeds about twice what the better choice in hindsight would have cost. Without ``family``
    (legacy callers) "auto" is "numba" where numba imports.
    """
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
    env = _auto_pin()
    if env is not None:
        return env
    block = getattr(_pinned, "on", None)
    if block is not None:
        if block == "numba" and family is not None and family not in _loaded:
            _buy(family, _is_warm(family))  # a worker process's first compile is announced too
        return block
    if family is None or family in _loaded:
        return "numba"
    with _spent_lock:  # threads that solve at once (an Orekit provider's, say) each add their work
        spent = _spent.get(family, 0.0) + float(work)
        got = _rent_or_buy(family, spent)
        if got == "numpy":
            _spent[family] = spent
            m = getattr(_meter, "on", None)
            if m is not None:  # inside metered(): the run's measured time replaces the estimate where it is larger
                m[0] += float(work)
                m[1].add(family)
    return got


_meter = threading.local()  # per thread: [estimated numpy seconds charged, families that rented] of metered()
_spent_lock = threading.Lock()


@contextlib.contextmanager
def metered():
    """Around one solver's run (:func:`rigidspin.solve._run`: a solve, an Ephemeris date; solve_batch decides once
    per call, :func:`batch_engine`): the rent-or-buy rule charges what the run took, not only its numpy paths'
    estimates (``work``, from :data:`NUMPY_COST`). The estimates are per call and per output
    time; a single time's numpy path measured 3.4 ms for Theorem 3 and 9.5 ms for Euler-Poinsot against 1 and
    0.3 ms estimated (their double-double set-up), so a process solving one time after another (an Ephemeris, an
    Orekit provider's dates) rented past the rule's promise of about twice the better choice (1.39-4.65x it over
    1,000 one-time dates, benchmarks/bench_repeated_calls.py). The
    run's CPU time in its thread (``time.thread_time``: threads solving at once are not charged each other's work,
    as wall time charged them while they waited for the interpreter lock; the run's checks and result building are
    in it too), less the estimates it was charged, is added to the families that took the numpy path in it (shared
    equally, families loaded meanwhile left out); nested blocks are measured by the outermost.
    A block that imported modules keeps its estimate: it measured their import (a process's first solve imports
    0.3-0.4 s of modules on this machine), which either engine pays once."""
    if getattr(_meter, "on", None) is not None:
        yield
        return
    m = _meter.on = [0.0, set()]
    n_modules = len(sys.modules)
    start = time.thread_time()
    try:
        yield
    finally:
        _meter.on = None
        extra = time.thread_time() - start - m[0]
        fams = [f for f in m[1] if f not in _loaded]
        if fams and extra > 0.0 and len(sys.modules) == n_modules:
            with _spent_lock:
                for f in fams:
                    _spent[f] = _spent.get(f, 0.0) + extra / len(fams)


def batch_engine(families, work: float) -> str:
    """The engine ("numpy" or "numba") of a whole solve_batch / disperse call, chosen once by the caller for
    every block (:func:`pinned_auto`), from the kernel ``families`` the call's method uses and ``work``, the
    seconds its numpy path would take (:func:`numpy_work`): ``$RIGIDSPIN_ENGINE`` where set; "numba" where the
    families are loaded in this process already; otherwise the rent-or-buy rule of :func:`resolve_engine` for the
    call (numba where its numpy work, with this process's numpy work so far in those families, pays for
    loading or compiling the kernels it still needs, so that many small batches switch too; the numpy path
    otherwise, a cold family compiled in the background for the calls after it). No family (numerical
    integration only): "numpy"."""
    if not _numba_importable():
        return "numpy"
    pin = _auto_pin()
    if pin is not None:
        return pin
    fams = [f for f in families if f in FAMILIES]
    if not fams:
        return "numpy"
    need = [f for f in fams if f not in _loaded]
    if not need:
        return "numba"
    cold = [f for f in need if not _is_warm(f)]
    cost = LOAD_SECONDS if not cold else COMPILE_SECONDS
    spent = float(work) + min(_spent.get(f, 0.0) for f in need)  # this process's numpy work so far counts too
    if cold and any(f in _compiling for f in cold):
        choice = "numpy"  # seconds from ready: the next call takes them
    elif spent >= cost:
        for f in need:
            _buy(f, f not in cold)
        return "numba"
    else:
        choice = "numpy"
        if spent >= 0.1 * LOAD_SECONDS:  # a batch of any size: the next ones are likely to pay for the kernels
            for f in cold:
                compile_in_background(f)
    for f in need:
        _spent[f] = _spent.get(f, 0.0) + float(work)
    return choice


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
